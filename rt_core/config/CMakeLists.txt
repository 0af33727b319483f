# Run configuration: YAML read against a schema, with located errors.
add_library(hilsim_config src/keys.cpp src/yaml_schema.cpp src/run_config.cpp)
target_include_directories(hilsim_config PUBLIC include)
target_link_libraries(hilsim_config PUBLIC hilsim_executive yaml-cpp PRIVATE hilsim_warnings)
