# Needs the host library (tools/); absent in cross builds (SIDESLIP_BUILD_TOOLS=OFF).
if(NOT TARGET sideslip_host)
  return()
endif()
add_executable(firmware_tests test_ecu_app.cpp test_other_estimators.cpp)
target_link_libraries(firmware_tests PRIVATE sideslip_host GTest::gtest_main)
# other_estimators.hpp (the estimators the ECU does not run, with their output digests)
target_include_directories(firmware_tests PRIVATE ${PROJECT_SOURCE_DIR}/firmware/baremetal)
target_compile_definitions(firmware_tests PRIVATE ${SIDESLIP_TEST_DEFINES})
sideslip_project_options(firmware_tests)
gtest_discover_tests(firmware_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS firmware)

# The bare-metal images' configuration from a vehicle file with a [monitor] table, against the
# host's (test_replay_config.cpp): the calibration header generated as the cross builds do
# (cmake/CrossReplay.cmake), here from tests/firmware/monitor_vehicle.toml.
find_program(SIDESLIP_FIRMWARE_TEST_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
find_program(SIDESLIP_FIRMWARE_TEST_PYTHON3 python3 REQUIRED)
set(_gen ${PROJECT_SOURCE_DIR}/firmware/baremetal/gen_replay_data.py)
function(sideslip_replay_config_test name vehicle has_band has_saturating_tables)
  set(_dir ${CMAKE_CURRENT_BINARY_DIR}/${name}_generated)
  add_custom_command(OUTPUT ${_dir}/replay_calibration.hpp ${_dir}/replay_frames_empty.cpp
    COMMAND ${CMAKE_COMMAND} -E make_directory ${_dir}
    COMMAND ${SIDESLIP_FIRMWARE_TEST_PYTHON3} ${_gen} --empty --vehicle ${vehicle}
            --cpp ${_dir}/replay_frames_empty.cpp --header ${_dir}/replay_calibration.hpp
    DEPENDS ${_gen} ${vehicle} VERBATIM)
  add_executable(${name} test_replay_config.cpp ${_dir}/replay_calibration.hpp)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/firmware/baremetal ${_dir})
  target_link_libraries(${name} PRIVATE sideslip_host GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE ${SIDESLIP_TEST_DEFINES}
                             SIDESLIP_MONITOR_VEHICLE="${vehicle}"
                             SIDESLIP_FIXTURE_HAS_BAND=${has_band}
                             SIDESLIP_FIXTURE_HAS_SATURATING_TABLES=${has_saturating_tables})
  sideslip_project_options(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 TEST_PREFIX "${name}."
                       PROPERTIES LABELS firmware)
endfunction()
sideslip_replay_config_test(replay_config_band_and_mu
                            ${CMAKE_CURRENT_SOURCE_DIR}/monitor_vehicle.toml 1 0)
sideslip_replay_config_test(replay_config_mu_only
                            ${CMAKE_CURRENT_SOURCE_DIR}/monitor_road_mu_only.toml 0 0)
# A file with a table the blend image does not carry ([blend]): the image refuses it.
sideslip_replay_config_test(replay_config_saturating_tables
                            ${CMAKE_CURRENT_SOURCE_DIR}/saturating_tables_vehicle.toml 1 1)
