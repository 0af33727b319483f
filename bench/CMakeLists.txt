# Benchmarks: programs that print figures (bench/results.md records them).
add_executable(rhs_cost rhs_cost.cpp)
target_link_libraries(rhs_cost PRIVATE hilsim_config CLI11::CLI11 hilsim_warnings)
add_executable(clock_cost clock_cost.cpp)
target_link_libraries(clock_cost PRIVATE hilsim_executive CLI11::CLI11 hilsim_warnings)
