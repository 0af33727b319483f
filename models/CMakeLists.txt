# The subsystem contract, model components and their assemblies.
add_library(hilsim_models
  src/error.cpp
  src/parameters.cpp
  src/message_log.cpp
  src/diagram.cpp
  src/assembly.cpp
  src/component.cpp
  src/first_order_lag.cpp
  src/catalog.cpp
  src/engine/airpath.cpp
  src/engine/crankshaft.cpp
  src/engine/cylinder.cpp
  src/engine/engine_model.cpp
  src/engine/friction.cpp
  src/engine/sensors.cpp)
target_include_directories(hilsim_models PUBLIC include)
target_link_libraries(hilsim_models PRIVATE hilsim_warnings)
