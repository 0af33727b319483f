# The LCM logger: message types generated from types/*.lcm at build time
# (C++ for the simulator, Python for the tools in ecu_stub), rings the
# workers push into, and the thread that publishes them.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LCM REQUIRED IMPORTED_TARGET lcm)
find_program(LCM_GEN lcm-gen REQUIRED)

set(lcm_types run_metadata_t signal_catalog_t partition_signals_t step_timing_t run_event_t can_frame_t
  model_message_t log_summary_t)
set(cpp_dir ${CMAKE_CURRENT_BINARY_DIR}/generated)
# The Python tools look here (ecu_stub/ecu_stub/lcm_log.py).
set(py_dir ${CMAKE_CURRENT_BINARY_DIR}/python)
set(lcm_files "")
set(generated "")
foreach(t IN LISTS lcm_types)
  list(APPEND lcm_files ${CMAKE_CURRENT_SOURCE_DIR}/types/${t}.lcm)
  list(APPEND generated ${cpp_dir}/hilsim_lcm/${t}.hpp ${py_dir}/hilsim_lcm/${t}.py)
endforeach()
add_custom_command(
  OUTPUT ${generated} ${py_dir}/hilsim_lcm/__init__.py
  COMMAND ${CMAKE_COMMAND} -E rm -rf ${cpp_dir}/hilsim_lcm ${py_dir}/hilsim_lcm
  COMMAND ${LCM_GEN} --cpp --cpp-std c++11 --cpp-hpath ${cpp_dir} --python --ppath ${py_dir} ${lcm_files}
  DEPENDS ${lcm_files}
  COMMENT "lcm-gen: C++ and Python for the LCM log types"
  VERBATIM)
add_custom_target(hilsim_lcm_types DEPENDS ${generated})

add_library(hilsim_logger src/lcm_logger.cpp src/logger_plugin.cpp)
add_dependencies(hilsim_logger hilsim_lcm_types)
target_include_directories(hilsim_logger PUBLIC include)
# The generated headers are the logger's business (and its tests').
target_include_directories(hilsim_logger SYSTEM PUBLIC ${cpp_dir})
target_link_libraries(hilsim_logger PUBLIC hilsim_config PkgConfig::LCM PRIVATE hilsim_warnings)
