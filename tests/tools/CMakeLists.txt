# Needs the host library (tools/); absent in cross builds (SIDESLIP_BUILD_TOOLS=OFF).
if(NOT TARGET sideslip_host)
  return()
endif()
add_executable(tools_tests test_inputs.cpp)
target_link_libraries(tools_tests PRIVATE sideslip_host GTest::gtest_main)
target_compile_definitions(tools_tests PRIVATE ${SIDESLIP_TEST_DEFINES})
sideslip_project_options(tools_tests)
gtest_discover_tests(tools_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS tools)

# CLI behaviour: determinism (two runs, byte-identical CSV) and exit codes.
add_test(NAME cli.estimate_is_deterministic
  COMMAND ${CMAKE_COMMAND}
    -DSIDESLIP=$<TARGET_FILE:sideslip>
    -DDATASET=${SIDESLIP_STANFORD_DIR}
    -DVEHICLE=${CMAKE_SOURCE_DIR}/vehicles/ferrari_250lm.toml
    -DWORK=${CMAKE_CURRENT_BINARY_DIR}/determinism
    -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_determinism.cmake)
add_test(NAME cli.bad_input_fails_with_file_and_line
  COMMAND ${CMAKE_COMMAND}
    -DSIDESLIP=$<TARGET_FILE:sideslip>
    -DVEHICLE=${CMAKE_SOURCE_DIR}/vehicles/ferrari_250lm.toml
    -DWORK=${CMAKE_CURRENT_BINARY_DIR}/badinput
    -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_bad_input.cmake)
set_tests_properties(cli.estimate_is_deterministic cli.bad_input_fails_with_file_and_line
  PROPERTIES LABELS tools)
set_tests_properties(cli.estimate_is_deterministic PROPERTIES SKIP_REGULAR_EXPRESSION "SKIPPED:")

# The ECU's output frames for the 60 s excerpt, double and float, byte for byte against the
# frames checked in before the estimator refactor (tests/cross/expected/; cross builds compare
# their replays with the same files in cmake/CrossReplay.cmake).
find_program(SIDESLIP_FIXTURE_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
find_program(SIDESLIP_FIXTURE_PYTHON3 python3 REQUIRED)
add_test(NAME cli.ecu_frames_match_fixture
  COMMAND ${CMAKE_COMMAND}
    -DSIDESLIP=$<TARGET_FILE:sideslip>
    -DPYTHON=${SIDESLIP_FIXTURE_PYTHON3}
    -DGEN=${CMAKE_SOURCE_DIR}/firmware/baremetal/gen_replay_data.py
    -DDATASET=${SIDESLIP_STANFORD_DIR}
    -DDBC=${CMAKE_SOURCE_DIR}/dbc/sideslip.dbc
    -DVEHICLE=${CMAKE_SOURCE_DIR}/vehicles/ferrari_250lm.toml
    -DFRAMES=21000
    -DWORK=${CMAKE_CURRENT_BINARY_DIR}/ecu_fixture
    -DEXPECTED_DIR=${CMAKE_SOURCE_DIR}/tests/cross/expected
    -P ${CMAKE_SOURCE_DIR}/tests/cross/ecu_frames_fixture.cmake)
set_tests_properties(cli.ecu_frames_match_fixture PROPERTIES LABELS tools
  SKIP_REGULAR_EXPRESSION "SKIPPED:")
