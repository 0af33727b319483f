# The built-in models as FMI 2.0 and 3.0 model-exchange FMUs.
#   hilsim_fmu_export: what hilsim export-fmu writes (the part's variables,
#     modelDescription.xml, the resource, the archive with libzip).
#   hilsim_fmu_runtime: the FMU's binary, one for every exported part and
#     both versions (the resource says which part it is): the model sources
#     compiled again as position-independent code, only the fmi2*/fmi3*
#     functions visible, nothing linked but the C++ runtime and libm.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBZIP REQUIRED IMPORTED_TARGET libzip)

add_library(hilsim_fmu_export src/exported_part.cpp src/part_resource.cpp src/model_description.cpp src/write_fmu.cpp)
target_include_directories(hilsim_fmu_export PUBLIC include)
target_link_libraries(hilsim_fmu_export PUBLIC hilsim_models PRIVATE PkgConfig::LIBZIP hilsim_warnings)

get_target_property(model_sources hilsim_models SOURCES)
get_target_property(model_dir hilsim_models SOURCE_DIR)
list(TRANSFORM model_sources PREPEND ${model_dir}/)
add_library(hilsim_fmu_runtime MODULE runtime/exported_instance.cpp runtime/fmi2_functions.cpp
  runtime/fmi3_functions.cpp src/exported_part.cpp src/part_resource.cpp ${model_sources})
target_include_directories(hilsim_fmu_runtime PRIVATE include ${model_dir}/include)
target_include_directories(hilsim_fmu_runtime SYSTEM PRIVATE ${HILSIM_FMI_HEADERS})
target_link_libraries(hilsim_fmu_runtime PRIVATE hilsim_warnings)
target_link_options(hilsim_fmu_runtime PRIVATE -Wl,--no-undefined
  -Wl,--version-script=${CMAKE_CURRENT_SOURCE_DIR}/runtime/exports.map)
set_property(TARGET hilsim_fmu_runtime APPEND PROPERTY LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/runtime/exports.map)
# Beside build/hilsim, which copies it into each FMU it exports.
set_target_properties(hilsim_fmu_runtime PROPERTIES PREFIX "" CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
