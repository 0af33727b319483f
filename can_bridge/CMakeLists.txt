# SocketCAN I/O and the DBC-driven mapping of frames to partition ports.
#
# configs/engine.dbc is the frame contract. At build time cantools generates
# its C encode/decode (generate_c_source) and codegen/dbc_table.py the C++
# table over it, both into the build folder; nothing generated is committed.
set(HILSIM_DBC ${PROJECT_SOURCE_DIR}/configs/engine.dbc)
execute_process(COMMAND ${HILSIM_PYTHON} -c "import cantools" RESULT_VARIABLE no_cantools OUTPUT_QUIET ERROR_QUIET)
if(no_cantools)
  message(FATAL_ERROR "can_bridge needs cantools to generate the CAN code from ${HILSIM_DBC}, but "
                      "'${HILSIM_PYTHON} -c \"import cantools\"' failed: run tools/setup.sh (it makes the venv) "
                      "or pass -DHILSIM_PYTHON=<python with cantools>")
endif()

set(gen ${CMAKE_CURRENT_BINARY_DIR}/generated)
add_custom_command(
  OUTPUT ${gen}/engine_dbc.c ${gen}/engine_dbc.h ${gen}/engine_dbc_table.cpp
  COMMAND ${CMAKE_COMMAND} -E make_directory ${gen}
  COMMAND ${HILSIM_PYTHON} -m cantools generate_c_source --use-round --database-name engine_dbc
          -o ${gen} ${HILSIM_DBC}
  COMMAND ${HILSIM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/codegen/dbc_table.py ${HILSIM_DBC} engine_dbc
          ${gen}/engine_dbc_table.cpp
  DEPENDS ${HILSIM_DBC} ${CMAKE_CURRENT_SOURCE_DIR}/codegen/dbc_table.py
  COMMENT "Generating the CAN codec from configs/engine.dbc (cantools)"
  VERBATIM)

# cantools' C, compiled as it comes (its own warnings are not ours).
add_library(hilsim_engine_dbc OBJECT ${gen}/engine_dbc.c)
set_target_properties(hilsim_engine_dbc PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_library(hilsim_can_bridge
  src/socketcan.cpp src/memory_bus.cpp src/dbc.cpp src/bindings.cpp src/faults.cpp src/fault_injector.cpp src/can_bridge.cpp src/can_plugin.cpp
  ${gen}/engine_dbc_table.cpp $<TARGET_OBJECTS:hilsim_engine_dbc>)
target_include_directories(hilsim_can_bridge PUBLIC include PRIVATE ${gen})
target_link_libraries(hilsim_can_bridge PUBLIC hilsim_config PRIVATE hilsim_warnings)
