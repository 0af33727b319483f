find_package(GTest REQUIRED)
include(GoogleTest)

# One test executable per part; each test file is named after what it tests.
function(hilsim_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE GTest::gtest_main hilsim_warnings ${HILSIM_TEST_LIBS})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/fixtures)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 30
    PROPERTIES ENVIRONMENT "HILSIM_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endfunction()

set(HILSIM_TEST_LIBS hilsim_models)
hilsim_test(models_test models/diagram_test.cpp models/assembly_test.cpp models/parameters_test.cpp
  models/message_log_test.cpp)
set(HILSIM_TEST_LIBS hilsim_solvers)
hilsim_test(solvers_test solvers/fixed_step_test.cpp solvers/integrator_test.cpp solvers/cvode_test.cpp
  solvers/linearly_implicit_test.cpp solvers/finite_difference_jacobian_test.cpp)
set(HILSIM_TEST_LIBS hilsim_executive)
hilsim_test(executive_test executive/clock_test.cpp executive/coupling_test.cpp executive/executive_test.cpp executive/timing_stats_test.cpp
  executive/spsc_ring_test.cpp executive/run_plugin_test.cpp executive/output_file_test.cpp)
set(HILSIM_TEST_LIBS hilsim_host)
hilsim_test(host_test host/host_check_test.cpp)
set(HILSIM_TEST_LIBS hilsim_logger)
hilsim_test(executive_no_allocation_test executive/no_allocation_test.cpp)
set(HILSIM_TEST_LIBS hilsim_fmu)
hilsim_test(fmu_test fmu/value_test.cpp)
set(HILSIM_TEST_LIBS hilsim_config)
hilsim_test(config_test config/run_config_test.cpp)
hilsim_test(engine_test models/engine_test.cpp models/cylinder_test.cpp models/gas_dynamics_test.cpp
  models/model_parameters_test.cpp)
set(HILSIM_TEST_LIBS hilsim_can_bridge)
hilsim_test(can_bridge_test can_bridge/socketcan_test.cpp can_bridge/dbc_test.cpp can_bridge/bindings_test.cpp
  can_bridge/can_bridge_test.cpp can_bridge/can_plugin_test.cpp)
set(HILSIM_TEST_LIBS hilsim_logger)
hilsim_test(logger_test logger/lcm_logger_test.cpp logger/logger_plugin_test.cpp)
set(HILSIM_TEST_LIBS hilsim_app_plugins hilsim_fmu_export)
hilsim_test(app_test app/shipped_configs_test.cpp app/errors_test.cpp)
# The compiled DBC codec for the C <-> Python round trip (pytest drives it).
add_executable(dbc_codec_tool can_bridge/dbc_codec_tool.cpp)
target_link_libraries(dbc_codec_tool PRIVATE hilsim_can_bridge hilsim_warnings)
add_subdirectory(fmus)
