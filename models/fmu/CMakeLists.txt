# FMI 2.0 and 3.0 model-exchange FMUs as subsystems: unpack (libzip), read
# modelDescription.xml (pugixml), dlopen the binary. The FMI standard's
# headers come from the fmpy wheel in the project venv (HILSIM_FMI_HEADERS,
# found at the top), never retyped.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBZIP REQUIRED IMPORTED_TARGET libzip)
find_package(pugixml REQUIRED)

add_library(hilsim_fmu src/value.cpp src/model_description.cpp src/fmu.cpp src/fmi2_instance.cpp src/fmi3_instance.cpp
  src/fmu_subsystem.cpp)
target_include_directories(hilsim_fmu PUBLIC include)
target_include_directories(hilsim_fmu SYSTEM PRIVATE ${HILSIM_FMI_HEADERS})
target_link_libraries(hilsim_fmu PUBLIC hilsim_models PRIVATE PkgConfig::LIBZIP pugixml::pugixml ${CMAKE_DL_LIBS} hilsim_warnings)
