# Pure core tests (no host library): also built for the cross targets, where the host tools
# are off, and run there under qemu-user.
add_executable(core_tests
  test_batch_streaming.cpp
  test_block_ldlt.cpp
  test_consistency_monitor_ring.cpp
  test_friction_gate.cpp
  test_model_band.cpp
  test_model_blend.cpp
  test_factors.cpp
  test_fixed_lag_window.cpp
  test_nonlinear_smoother.cpp
  test_smoother.cpp)
target_link_libraries(core_tests PRIVATE sideslip_core GTest::gtest_main)
target_compile_definitions(core_tests PRIVATE ${SIDESLIP_TEST_DEFINES})
sideslip_project_options(core_tests)
gtest_discover_tests(core_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS core)

# The Stanford-data tests read the lap through the host library (tools/).
if(NOT TARGET sideslip_host)
  return()
endif()
add_executable(core_stanford_tests test_stanford.cpp test_estimator_fixture.cpp)
target_link_libraries(core_stanford_tests PRIVATE sideslip_core sideslip_host GTest::gtest_main)
target_compile_definitions(core_stanford_tests PRIVATE ${SIDESLIP_TEST_DEFINES})
target_include_directories(core_stanford_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests/common)
sideslip_project_options(core_stanford_tests)
gtest_discover_tests(core_stanford_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS core)

# The zero-allocation proof replaces malloc/new; sanitizers own those symbols,
# so this test exists only in non-sanitizer builds.
if(NOT SIDESLIP_SANITIZE)
  add_executable(core_no_heap_test test_no_heap.cpp)
  target_link_libraries(core_no_heap_test PRIVATE sideslip_core_strict sideslip_host
                        GTest::gtest_main)
  target_compile_definitions(core_no_heap_test PRIVATE ${SIDESLIP_TEST_DEFINES})
  sideslip_project_options(core_no_heap_test)
  gtest_discover_tests(core_no_heap_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS core)

  add_executable(core_nonlinear_no_heap_test test_nonlinear_no_heap.cpp)
  target_link_libraries(core_nonlinear_no_heap_test PRIVATE sideslip_core_strict GTest::gtest_main)
  target_compile_definitions(core_nonlinear_no_heap_test PRIVATE ${SIDESLIP_TEST_DEFINES})
  sideslip_project_options(core_nonlinear_no_heap_test)
  gtest_discover_tests(core_nonlinear_no_heap_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS core)
endif()
