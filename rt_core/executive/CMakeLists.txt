# The executive: coupling algorithm, pacing, timing statistics.
add_library(hilsim_executive
  src/clock.cpp
  src/coupling.cpp
  src/executive.cpp
  src/rt_thread.cpp
  src/timing_stats.cpp)
target_include_directories(hilsim_executive PUBLIC include)
target_link_libraries(hilsim_executive PUBLIC hilsim_solvers Threads::Threads PRIVATE hilsim_warnings)
