# Needs the host library (tools/); absent in cross builds (SIDESLIP_BUILD_TOOLS=OFF).
if(NOT TARGET sideslip_host)
  return()
endif()
add_executable(firmware_tests test_ecu_app.cpp)
target_link_libraries(firmware_tests PRIVATE sideslip_host GTest::gtest_main)
target_compile_definitions(firmware_tests PRIVATE ${SIDESLIP_TEST_DEFINES})
sideslip_project_options(firmware_tests)
gtest_discover_tests(firmware_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS firmware)

# The bare-metal images' configuration from a vehicle file with a [monitor] table, against the
# host's (test_replay_config.cpp): the calibration header generated as the cross builds do
# (cmake/CrossReplay.cmake), here from tests/firmware/monitor_vehicle.toml.
find_program(SIDESLIP_FIRMWARE_TEST_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
find_program(SIDESLIP_FIRMWARE_TEST_PYTHON3 python3 REQUIRED)
set(_gen ${PROJECT_SOURCE_DIR}/firmware/baremetal/gen_replay_data.py)
set(_vehicle ${CMAKE_CURRENT_SOURCE_DIR}/monitor_vehicle.toml)
set(_dir ${CMAKE_CURRENT_BINARY_DIR}/replay_monitor)
add_custom_command(OUTPUT ${_dir}/replay_calibration.hpp ${_dir}/replay_frames_empty.cpp
  COMMAND ${CMAKE_COMMAND} -E make_directory ${_dir}
  COMMAND ${SIDESLIP_FIRMWARE_TEST_PYTHON3} ${_gen} --empty --vehicle ${_vehicle}
          --cpp ${_dir}/replay_frames_empty.cpp --header ${_dir}/replay_calibration.hpp
  DEPENDS ${_gen} ${_vehicle} VERBATIM)
add_executable(replay_config_tests test_replay_config.cpp ${_dir}/replay_calibration.hpp)
target_include_directories(replay_config_tests PRIVATE ${PROJECT_SOURCE_DIR}/firmware/baremetal
                                                       ${_dir})
target_link_libraries(replay_config_tests PRIVATE sideslip_host GTest::gtest_main)
target_compile_definitions(replay_config_tests PRIVATE ${SIDESLIP_TEST_DEFINES}
                           SIDESLIP_MONITOR_VEHICLE="${_vehicle}")
sideslip_project_options(replay_config_tests)
gtest_discover_tests(replay_config_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS firmware)
