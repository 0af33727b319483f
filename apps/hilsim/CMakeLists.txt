# The composition root: the hilsim executable.
add_executable(hilsim hilsim_main.cpp)
target_compile_definitions(hilsim PRIVATE HILSIM_VERSION="${PROJECT_VERSION}")
target_link_libraries(hilsim PRIVATE hilsim_report hilsim_host hilsim_can_bridge CLI11::CLI11 hilsim_warnings)
# The binary lands at the top of the build folder: build/hilsim.
set_target_properties(hilsim PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
