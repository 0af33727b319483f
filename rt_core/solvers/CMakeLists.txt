# Integrators over the subsystem contract; they know nothing of the executive.
add_library(hilsim_solvers src/integrator.cpp src/fixed_step.cpp)
target_include_directories(hilsim_solvers PUBLIC include)
target_link_libraries(hilsim_solvers PUBLIC hilsim_models PRIVATE hilsim_warnings)
