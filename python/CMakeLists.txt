# sideslip Python package: the pybind11 module sideslip._sideslip plus the pure
# Python sources, assembled in ${CMAKE_CURRENT_BINARY_DIR}/sideslip (PYTHONPATH
# for the tests). `pip install .` (setup.py) builds the same target.
if(NOT Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  # Debian's interpreter: its numpy, pandas and pybind11 are the packages used.
  set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python for the sideslip module")
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(Python 3 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG REQUIRED)

set(_pkg_dir ${CMAKE_CURRENT_BINARY_DIR}/sideslip)
pybind11_add_module(_sideslip MODULE src/module.cpp src/facade.cpp)
target_link_libraries(_sideslip PRIVATE sideslip_host)
target_include_directories(_sideslip PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
sideslip_project_options(_sideslip)
set_target_properties(_sideslip PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${_pkg_dir})
# The module is a shared object: the static host libraries it links must be PIC.
foreach(_lib sideslip_host sideslip_canlog sideslip_dbc_parser)
  set_target_properties(${_lib} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endforeach()

# Python sources next to the module (copied on every build: cheap, never stale).
add_custom_target(sideslip_python ALL
  COMMAND ${CMAKE_COMMAND} -E copy_directory ${CMAKE_CURRENT_SOURCE_DIR}/sideslip ${_pkg_dir}
  COMMENT "sideslip Python sources -> ${_pkg_dir}")
add_dependencies(sideslip_python _sideslip)

if(SIDESLIP_BUILD_TESTS AND TARGET sideslip)
  add_test(NAME python.pytest
           COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider
                   ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(python.pytest PROPERTIES
    TIMEOUT 300 RUN_SERIAL TRUE
    ENVIRONMENT "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR};SIDESLIP_CLI=$<TARGET_FILE:sideslip>;SIDESLIP_SOURCE_DIR=${CMAKE_SOURCE_DIR};PYTHONDONTWRITEBYTECODE=1")
  # The fleet benchmark's smoke run (4 logs, 1 worker); the measurement is scripts/bench-fleet.
  add_test(NAME python.bench_fleet_smoke
           COMMAND ${Python_EXECUTABLE} ${CMAKE_SOURCE_DIR}/scripts/bench-fleet --smoke
                   --cli $<TARGET_FILE:sideslip> --out ${CMAKE_CURRENT_BINARY_DIR}/bench-fleet-smoke)
  set_tests_properties(python.bench_fleet_smoke PROPERTIES
    TIMEOUT 180 ENVIRONMENT "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR};PYTHONDONTWRITEBYTECODE=1")
endif()
