# The subsystem contract, model components and their assemblies.
add_library(hilsim_models
  src/parameters.cpp
  src/diagram.cpp
  src/assembly.cpp
  src/first_order_lag.cpp
  src/catalog.cpp)
target_include_directories(hilsim_models PUBLIC include)
target_link_libraries(hilsim_models PRIVATE hilsim_warnings)
