# The composition root: the hilsim executable, and the list of its run
# plugins (a library of its own, so that the tests read the shipped configs
# with exactly the plugins hilsim has).
add_library(hilsim_app_plugins STATIC plugins.cpp)
target_include_directories(hilsim_app_plugins PUBLIC .)
target_link_libraries(hilsim_app_plugins PUBLIC hilsim_report hilsim_can_bridge hilsim_logger PRIVATE hilsim_warnings)

# One file per command, each registering itself (command.hpp); main.cpp turns errors into exit codes.
add_executable(hilsim main.cpp command.cpp run_command.cpp check_host_command.cpp inspect_command.cpp
  export_fmu_command.cpp simulate_command.cpp config_reference_command.cpp parameter_reference_command.cpp)
target_compile_definitions(hilsim PRIVATE HILSIM_VERSION="${PROJECT_VERSION}")
target_link_libraries(hilsim PRIVATE hilsim_app_plugins hilsim_report hilsim_host hilsim_fmu_export CLI11::CLI11
  hilsim_warnings)
# export-fmu copies the FMU binary from beside it.
add_dependencies(hilsim hilsim_fmu_runtime)
# The binary lands at the top of the build folder: build/hilsim.
set_target_properties(hilsim PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

# The seed paper's workflow (configs/engine_fmus.yaml): the engine's
# partitions at the part-load point exported as FMUs by the hilsim just built.
set(engine_fmus_dir ${PROJECT_BINARY_DIR}/engine_fmus)
set(engine_fmus "")
foreach(part airpath cyl1 cyl2 cyl3 cyl4)
  list(APPEND engine_fmus ${engine_fmus_dir}/${part}.fmu)
endforeach()
add_custom_command(
  OUTPUT ${engine_fmus}
  COMMAND hilsim export-fmu --config ${PROJECT_SOURCE_DIR}/configs/engine_2500rpm.yaml --partition "*"
          -o ${engine_fmus_dir}
  DEPENDS hilsim hilsim_fmu_runtime ${PROJECT_SOURCE_DIR}/configs/engine_2500rpm.yaml
          ${PROJECT_SOURCE_DIR}/configs/params/engine.yaml
  COMMENT "Exporting the engine's partitions as FMUs into build/engine_fmus"
  VERBATIM)
add_custom_target(hilsim_engine_fmus ALL DEPENDS ${engine_fmus})
