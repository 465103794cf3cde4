find_package(CLI11 REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(fmt REQUIRED)

# Host-only library: file formats, configuration, evaluation (exceptions allowed here).
add_library(sideslip_host STATIC
  host/dataset.cpp
  host/vehicle_file.cpp
  host/run_estimators.cpp
  host/run_fixed_lag.cpp
  host/run_saturating.cpp
  host/run_adaptive.cpp
  host/metrics.cpp
  host/csv_output.cpp
  host/output_file.cpp
  host/can_drive.cpp
  host/simulator.cpp
  host/calibration.cpp
  host/zoo.cpp
  host/input_map.cpp
  host/car_layout_header.cpp)
target_include_directories(sideslip_host PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sideslip_host PUBLIC sideslip_core sideslip_firmware sideslip_canlog
  sideslip_dbc_parser sideslip_dbc_generated tomlplusplus::tomlplusplus fmt::fmt)
sideslip_project_options(sideslip_host)

# The `sideslip` CLI: one file per subcommand, registered in main.cpp.
add_executable(sideslip
  sideslip/main.cpp
  sideslip/cmd_estimate.cpp
  sideslip/cmd_eval.cpp
  sideslip/cmd_convert.cpp
  sideslip/cmd_dbc.cpp
  sideslip/cmd_log.cpp
  sideslip/cmd_simulate.cpp
  sideslip/cmd_calibrate.cpp
  sideslip/cmd_consistency.cpp
  sideslip/cmd_tune.cpp
  sideslip/cmd_zoo.cpp
  sideslip/cmd_report.cpp
  sideslip/noise_overrides.cpp)
target_include_directories(sideslip PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/sideslip)
target_link_libraries(sideslip PRIVATE sideslip_host CLI11::CLI11)
sideslip_project_options(sideslip)
# `sideslip report` runs the Python package's report module (/usr/bin/python3, cmd_report.cpp):
# with the package built here, this build's copy (python/CMakeLists.txt puts it in
# ${CMAKE_BINARY_DIR}/python).
if(SIDESLIP_BUILD_PYTHON)
  target_compile_definitions(sideslip PRIVATE
    SIDESLIP_PYTHON_PACKAGE_DIR="${CMAKE_BINARY_DIR}/python")
endif()
if(TARGET sideslip_hal_linux)
  target_sources(sideslip PRIVATE sideslip/cmd_replay.cpp)
  target_link_libraries(sideslip PRIVATE sideslip_hal_linux)
  target_compile_definitions(sideslip PRIVATE SIDESLIP_HAVE_SOCKETCAN)
endif()

# Host libraries of other areas (dbc/ parser, candump logs, ...) live in
# tools/<area>/ with their own CMakeLists.txt.
foreach(_area dbc canlog ecu)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${_area}/CMakeLists.txt")
    add_subdirectory(${_area})
  endif()
endforeach()
