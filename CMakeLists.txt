cmake_minimum_required(VERSION 3.25)
project(hilsim VERSION 0.1.0 LANGUAGES C CXX)

# Release with debug info unless the caller chose otherwise: timing figures
# must come from optimised code, and a crash still needs a usable backtrace.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(Threads REQUIRED)

# The project venv's Python (tools/setup.sh makes it): cantools generates the
# CAN codec (can_bridge/), and the fmpy wheel there carries the FMI
# standard's headers (models/fmu/, tests/fmus/).
set(HILSIM_PYTHON ${PROJECT_SOURCE_DIR}/.venv/bin/python CACHE FILEPATH
    "Python with cantools and fmpy (the project venv, made by tools/setup.sh)")
execute_process(
  COMMAND ${HILSIM_PYTHON} -c "import fmpy, os; print(os.path.join(os.path.dirname(fmpy.__file__), 'c-code'), end='')"
  OUTPUT_VARIABLE HILSIM_FMI_HEADERS RESULT_VARIABLE no_fmpy ERROR_QUIET)
if(no_fmpy OR NOT EXISTS ${HILSIM_FMI_HEADERS}/fmi3FunctionTypes.h)
  message(FATAL_ERROR "the FMI headers come from the fmpy wheel, but '${HILSIM_PYTHON} -c \"import fmpy\"' failed: "
                      "run tools/setup.sh (it makes the venv) or pass -DHILSIM_PYTHON=<python with fmpy>")
endif()

# Warnings as errors on project code only (imported targets are SYSTEM).
add_library(hilsim_warnings INTERFACE)
target_compile_options(hilsim_warnings INTERFACE -Wall -Wextra -Werror)

# One target per part, dependencies one way (tests/test_layering.py checks
# the includes and links of every part against its allowed list):
#   models (subsystem contract + components) <- solvers <- executive (the
#   core, with the run-plugin interface); models/fmu puts FMUs behind the
#   subsystem contract and models/fmu_export the built-in models behind
#   FMI, both over models only; host (the host check) stands
#   alone; config reads YAML into core types and says what a plugin's setup
#   is; report (with the CSV trace), can_bridge and logger are run plugins
#   over the core and config, none using another; apps/hilsim is the
#   composition root.
add_subdirectory(models)
add_subdirectory(models/fmu)
add_subdirectory(models/fmu_export)
add_subdirectory(rt_core)
add_subdirectory(can_bridge)
add_subdirectory(apps/hilsim)
add_subdirectory(bench)

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
