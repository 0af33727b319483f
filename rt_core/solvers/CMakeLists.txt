# Integrators over the subsystem contract; they know nothing of the executive.
find_package(SUNDIALS 6.4 REQUIRED CONFIG)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
add_library(hilsim_solvers
  src/integrator.cpp
  src/fixed_step.cpp
  src/finite_difference_jacobian.cpp
  src/linearly_implicit.cpp
  src/cvode_integrator.cpp)
target_include_directories(hilsim_solvers PUBLIC include)
target_link_libraries(hilsim_solvers
  PUBLIC hilsim_models Eigen3::Eigen
  PRIVATE hilsim_warnings SUNDIALS::cvode_shared SUNDIALS::nvecserial_shared SUNDIALS::sunmatrixdense_shared
          SUNDIALS::sunlinsoldense_shared
          SUNDIALS::sunmatrixsparse_shared SUNDIALS::sunlinsolklu_shared SUNDIALS::sunnonlinsolfixedpoint_shared)
