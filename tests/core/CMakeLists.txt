add_executable(core_tests
  test_block_tridiagonal.cpp
  test_factors.cpp
  test_smoother.cpp
  test_stanford.cpp)
target_link_libraries(core_tests PRIVATE sideslip_core sideslip_host GTest::gtest_main)
target_compile_definitions(core_tests PRIVATE ${SIDESLIP_TEST_DEFINES})
sideslip_project_options(core_tests)
gtest_discover_tests(core_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS core)

# The zero-allocation proof replaces malloc/new; sanitizers own those symbols,
# so this test exists only in non-sanitizer builds.
if(NOT SIDESLIP_SANITIZE)
  add_executable(core_no_heap_test test_no_heap.cpp)
  target_link_libraries(core_no_heap_test PRIVATE sideslip_core_strict sideslip_host
                        GTest::gtest_main)
  target_compile_definitions(core_no_heap_test PRIVATE ${SIDESLIP_TEST_DEFINES})
  sideslip_project_options(core_no_heap_test)
  gtest_discover_tests(core_no_heap_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS core)
endif()
