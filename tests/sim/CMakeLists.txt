# Needs the host library and CLI (tools/); absent in cross builds (SIDESLIP_BUILD_TOOLS=OFF).
if(NOT TARGET sideslip_host OR NOT TARGET sideslip)
  return()
endif()
add_executable(sim_tests test_simulator.cpp test_calibration.cpp test_offset_smoother.cpp
  test_saturating_sim.cpp test_consistency_monitor.cpp)
target_link_libraries(sim_tests PRIVATE sideslip_host sideslip_core GTest::gtest_main)
target_include_directories(sim_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests/core
                                             ${CMAKE_SOURCE_DIR}/tests/common)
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

# The 3-state smoother allocates nothing (counting malloc/new; not under the
# sanitizers, which own those symbols) and builds without exceptions and RTTI.
if(NOT SIDESLIP_SANITIZE)
  add_executable(sim_offset_no_heap_test test_offset_no_heap.cpp)
  target_link_libraries(sim_offset_no_heap_test PRIVATE sideslip_core_strict GTest::gtest_main)
  target_include_directories(sim_offset_no_heap_test PRIVATE ${CMAKE_SOURCE_DIR}/tests/core)
  target_compile_definitions(sim_offset_no_heap_test PRIVATE ${SIDESLIP_TEST_DEFINES})
  sideslip_project_options(sim_offset_no_heap_test)
  gtest_discover_tests(sim_offset_no_heap_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS sim)
endif()
add_library(sim_offset_noexcept STATIC offset_noexcept_check.cpp)
target_link_libraries(sim_offset_noexcept PRIVATE sideslip_core_strict)
target_compile_options(sim_offset_noexcept PRIVATE -fno-exceptions -fno-rtti)
sideslip_project_options(sim_offset_noexcept)

# Vehicle zoo and safe calibration (docs/zoo.md, docs/calibration.md).
add_executable(zoo_tests test_zoo.cpp test_safe_calibration.cpp)
target_link_libraries(zoo_tests PRIVATE sideslip_host sideslip_core GTest::gtest_main)
target_compile_definitions(zoo_tests PRIVATE ${SIDESLIP_TEST_DEFINES})
sideslip_project_options(zoo_tests)
gtest_discover_tests(zoo_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS sim)

# A refused calibration exits 1, names the reason and writes nothing.
add_test(NAME cli.calibrate_refusal_writes_nothing
  COMMAND ${CMAKE_COMMAND}
    -DSIDESLIP=$<TARGET_FILE:sideslip>
    -DVEHICLE=${CMAKE_SOURCE_DIR}/vehicles/demo_sedan.toml
    -DWORK=${CMAKE_CURRENT_BINARY_DIR}/calrefusal
    -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_calibrate_refusal.cmake)
set_tests_properties(cli.calibrate_refusal_writes_nothing PROPERTIES LABELS sim)
