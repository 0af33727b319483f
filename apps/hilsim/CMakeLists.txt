# The composition root: the hilsim executable, and the list of its run
# plugins (a library of its own, so that the tests read the shipped configs
# with exactly the plugins hilsim has).
add_library(hilsim_app_plugins STATIC plugins.cpp)
target_include_directories(hilsim_app_plugins PUBLIC .)
target_link_libraries(hilsim_app_plugins PUBLIC hilsim_report hilsim_can_bridge hilsim_logger PRIVATE hilsim_warnings)

add_executable(hilsim hilsim_main.cpp fmu_commands.cpp)
target_compile_definitions(hilsim PRIVATE HILSIM_VERSION="${PROJECT_VERSION}")
target_link_libraries(hilsim PRIVATE hilsim_app_plugins hilsim_report hilsim_host CLI11::CLI11 hilsim_warnings)
# The binary lands at the top of the build folder: build/hilsim.
set_target_properties(hilsim PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
