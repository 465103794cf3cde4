cmake_minimum_required(VERSION 3.25)
project(sideslip VERSION 0.1.0 LANGUAGES CXX)

# Why: the estimator must give byte-identical results on every target, so the
# floating-point model is fixed here for every project target.
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(SIDESLIP_WERROR "Treat warnings as errors in project code" ON)
option(SIDESLIP_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SIDESLIP_BUILD_TOOLS "Build host tools (CLI11, toml++, fmt)" ON)
option(SIDESLIP_BUILD_TESTS "Build GoogleTest unit tests" ON)
option(SIDESLIP_BAREMETAL "Build the bare-metal ECU image (firmware/baremetal/; toolchains/cortex-m*.cmake)" OFF)
option(SIDESLIP_FUZZ "Build the libFuzzer targets of tests/fuzz (clang only; scripts/run-fuzz)" OFF)
if(SIDESLIP_FUZZ AND NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "SIDESLIP_FUZZ=ON needs clang++ (libFuzzer); configure with "
                      "-DCMAKE_CXX_COMPILER=clang++ or use scripts/run-fuzz")
endif()
# Off by default so that dev/ci builds stay fast; the `bench` preset turns it on.
# The car's own bus (docs/input-map.md): both set, sideslip-ecu and the bare-metal images compile
# in the car layout generated from this input map onto this DBC (cmake/CarLayout.cmake); both
# empty, they speak dbc/sideslip.dbc.
set(SIDESLIP_CAR_DBC "" CACHE FILEPATH "The car's DBC for the firmware's car layout (with SIDESLIP_CAR_INPUT_MAP)")
set(SIDESLIP_CAR_INPUT_MAP "" CACHE FILEPATH "Input map onto SIDESLIP_CAR_DBC for the firmware's car layout")
option(SIDESLIP_BUILD_BENCHMARKS "Build the Google Benchmark suite (tests/bench)" OFF)
# The Python package (python/): on for native host builds with tests; the sanitizer and
# fuzz builds leave it out (an ASan-instrumented module would need libasan preloaded).
if(SIDESLIP_BUILD_TOOLS AND SIDESLIP_BUILD_TESTS AND NOT CMAKE_CROSSCOMPILING
   AND NOT SIDESLIP_SANITIZE AND NOT SIDESLIP_FUZZ AND NOT SIDESLIP_BAREMETAL)
  set(_sideslip_python_default ON)
else()
  set(_sideslip_python_default OFF)
endif()
option(SIDESLIP_BUILD_PYTHON "Build the sideslip Python module (pybind11; python/)"
       ${_sideslip_python_default})
set(SIDESLIP_STANFORD_DIR "${CMAKE_SOURCE_DIR}/../shared/datasets/stanford-250lm"
    CACHE PATH "Folder of the Stanford 250 LM lap (t.txt, vx.txt, ...)")

include(cmake/ProjectOptions.cmake)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)

if(SIDESLIP_BAREMETAL)
  enable_testing()  # the image's qemu tests (firmware/baremetal/); no GoogleTest there
endif()
include(cmake/CarLayout.cmake)
if(SIDESLIP_CAR_DBC OR SIDESLIP_CAR_INPUT_MAP)
  if(NOT SIDESLIP_CAR_DBC OR NOT SIDESLIP_CAR_INPUT_MAP)
    message(FATAL_ERROR "SIDESLIP_CAR_DBC and SIDESLIP_CAR_INPUT_MAP go together (got DBC "
                        "'${SIDESLIP_CAR_DBC}', map '${SIDESLIP_CAR_INPUT_MAP}')")
  endif()
endif()
add_subdirectory(core)
add_subdirectory(hal)
add_subdirectory(firmware)
if(SIDESLIP_BUILD_TOOLS AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/tools/CMakeLists.txt")
  add_subdirectory(tools)
endif()
if(NOT TARGET sideslip_dbc_generated)
  # Without the host tools (cross builds) the generator is not built for the target: the codec is
  # generated at build time from dbc/sideslip.dbc by a host build's sideslip-dbcgen, exactly as
  # the host build does (cmake/HostDbcgen.cmake).
  include(cmake/HostDbcgen.cmake)
endif()
if(SIDESLIP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)  # tests/fuzz and tests/bench come in through the folder glob there
else()
  # Fuzz-only (scripts/run-fuzz) or benchmark-only (bench preset) builds.
  if(SIDESLIP_FUZZ)
    add_subdirectory(tests/fuzz)
  endif()
  if(SIDESLIP_BUILD_BENCHMARKS)
    add_subdirectory(tests/bench)
  endif()
endif()
# After enable_testing(): python/ registers the pytest run with ctest.
if(SIDESLIP_BUILD_PYTHON)
  add_subdirectory(python)
endif()
