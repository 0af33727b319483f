# The executive: coupling algorithm, pacing, timing statistics, the run
# plugin interface (a plugin's report section is an nlohmann::json value:
# header-only, the one outside library the core's interface names).
add_library(hilsim_executive
  src/clock.cpp
  src/coupling.cpp
  src/executive.cpp
  src/output_file.cpp
  src/rt_thread.cpp
  src/run_plugin.cpp
  src/state_file.cpp
  src/timing_stats.cpp)
target_include_directories(hilsim_executive PUBLIC include)
target_link_libraries(hilsim_executive PUBLIC hilsim_solvers Threads::Threads nlohmann_json::nlohmann_json PRIVATE hilsim_warnings)
