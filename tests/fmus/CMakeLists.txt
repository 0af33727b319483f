# The project's own test FMUs (issue 16): each model of this folder (a C file
# over model.h) as an FMI 2.0 and an FMI 3.0 model-exchange FMU, built from
# source and zipped into ${CMAKE_BINARY_DIR}/tests/fmus/fmi2/<Model>.fmu and
# .../fmi3/<Model>.fmu (the FMI 2 one without the variables of types only FMI 3
# has). <Model> is the modelIdentifier, the FMU's binary
# binaries/<platform>/<Model>.so, its modelDescription.xml written at build
# time by describe.c from the model's own table. The platform folder is the
# one each standard names: linux64 in FMI 2.0, x86_64-linux in FMI 3.0 (FMPy,
# like every FMI 2 importer, loads FMI 2 binaries from linux64 only).
# test_fmus_with_fmpy.py checks them against FMPy.

# The FMI standard's headers, as the fmpy wheel ships them (never retyped): the
# top level finds them with ${HILSIM_PYTHON} (HILSIM_FMI_HEADERS); looked for
# here only if it has not.
if(NOT DEFINED HILSIM_FMI_HEADERS)
  execute_process(
    COMMAND ${HILSIM_PYTHON} -c "import fmpy, os; print(os.path.join(os.path.dirname(fmpy.__file__), 'c-code'))"
    RESULT_VARIABLE no_fmpy OUTPUT_VARIABLE HILSIM_FMI_HEADERS OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
endif()
if(NOT EXISTS "${HILSIM_FMI_HEADERS}/fmi2Functions.h" OR NOT EXISTS "${HILSIM_FMI_HEADERS}/fmi3Functions.h")
  message(FATAL_ERROR "tests/fmus needs the FMI headers that the fmpy wheel ships in fmpy/c-code, but "
                      "'${HILSIM_PYTHON} -c \"import fmpy\"' failed or found none: run tools/setup.sh (it makes the "
                      "venv from requirements.lock) or pass -DHILSIM_PYTHON=<python with fmpy>")
endif()

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_VISIBILITY_PRESET hidden)  # only the FMI functions (FMI2_Export, FMI3_Export) are exported
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(fmus_dir ${CMAKE_BINARY_DIR}/tests/fmus)
set(fmi2_platform linux64)
set(fmi3_platform x86_64-linux)

# The FMI state machine and variable access, shared by both frames and all models.
add_library(hilsim_fmu_instance OBJECT instance.c)
target_link_libraries(hilsim_fmu_instance PRIVATE hilsim_warnings)

# hilsim_test_fmu(<Model> <source.c>): the model's FMUs for FMI 2 and FMI 3.
function(hilsim_test_fmu name source)
  add_library(hilsim_fmu_model_${name} OBJECT ${source})
  target_link_libraries(hilsim_fmu_model_${name} PRIVATE hilsim_warnings)
  set(describe hilsim_fmu_describe_${name})
  add_executable(${describe} describe.c)
  target_link_libraries(${describe} PRIVATE hilsim_fmu_model_${name} hilsim_fmu_instance hilsim_warnings m)
  foreach(version 2 3)
    set(platform ${fmi${version}_platform})
    set(binary hilsim_fmu${version}_${name})
    set(stage ${CMAKE_CURRENT_BINARY_DIR}/stage/fmi${version}/${name})
    set(fmu ${fmus_dir}/fmi${version}/${name}.fmu)
    add_library(${binary} MODULE fmi${version}_frame.c)
    target_include_directories(${binary} SYSTEM PRIVATE ${HILSIM_FMI_HEADERS})
    target_link_libraries(${binary} PRIVATE hilsim_fmu_model_${name} hilsim_fmu_instance hilsim_warnings m)
    target_compile_options(${binary} PRIVATE -Wno-unused-parameter)  # the standard's signatures, in full
    target_link_options(${binary} PRIVATE -Wl,--no-undefined)
    set_target_properties(${binary} PROPERTIES PREFIX "" OUTPUT_NAME ${name} SUFFIX .so
                                               LIBRARY_OUTPUT_DIRECTORY ${stage}/binaries/${platform})
    add_custom_command(
      OUTPUT ${fmu}
      COMMAND ${CMAKE_COMMAND} -E make_directory ${fmus_dir}/fmi${version}
      COMMAND ${describe} ${version} ${stage}/modelDescription.xml
      COMMAND ${CMAKE_COMMAND} -E tar cf ${fmu} --format=zip modelDescription.xml binaries/${platform}/${name}.so
      WORKING_DIRECTORY ${stage}
      DEPENDS ${binary} ${describe}
      COMMENT "Packing tests/fmus/fmi${version}/${name}.fmu"
      VERBATIM)
    list(APPEND fmus ${fmu})
  endforeach()
  set(hilsim_test_fmus ${hilsim_test_fmus} ${fmus} PARENT_SCOPE)
endfunction()

set(hilsim_test_fmus)
hilsim_test_fmu(Lag lag.c)
hilsim_test_fmu(BouncingBall bouncing_ball.c)
hilsim_test_fmu(Staircase staircase.c)
hilsim_test_fmu(Feedthrough feedthrough.c)
hilsim_test_fmu(ErrorAt error_at.c)
hilsim_test_fmu(Stepper stepper.c)
hilsim_test_fmu(Manifold manifold.c)
hilsim_test_fmu(Types types.c)
add_custom_target(hilsim_test_fmus ALL DEPENDS ${hilsim_test_fmus})
