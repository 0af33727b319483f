# Run configuration: YAML read against a schema, with located errors.
add_library(hilsim_config src/keys.cpp src/yaml_schema.cpp src/run_config.cpp src/system_model.cpp)
target_include_directories(hilsim_config PUBLIC include)
target_link_libraries(hilsim_config PUBLIC hilsim_executive hilsim_fmu yaml-cpp PRIVATE hilsim_warnings)
