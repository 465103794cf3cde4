add_executable(sim_tests test_simulator.cpp test_calibration.cpp test_offset_smoother.cpp)
target_link_libraries(sim_tests PRIVATE sideslip_host sideslip_core GTest::gtest_main)
target_include_directories(sim_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests/core)
target_compile_definitions(sim_tests PRIVATE ${SIDESLIP_TEST_DEFINES})
sideslip_project_options(sim_tests)
gtest_discover_tests(sim_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS sim)

# The CLI writes byte-identical simulated drives on every run.
add_test(NAME cli.simulate_is_deterministic
  COMMAND ${CMAKE_COMMAND}
    -DSIDESLIP=$<TARGET_FILE:sideslip>
    -DVEHICLE=${CMAKE_SOURCE_DIR}/vehicles/demo_sedan.toml
    -DWORK=${CMAKE_CURRENT_BINARY_DIR}/simdeterminism
    -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_simulate_determinism.cmake)
set_tests_properties(cli.simulate_is_deterministic PROPERTIES LABELS sim)
