# Needs the host library (tools/); absent in cross builds (SIDESLIP_BUILD_TOOLS=OFF).
if(NOT TARGET sideslip_host)
  return()
endif()
add_executable(firmware_tests test_ecu_app.cpp)
target_link_libraries(firmware_tests PRIVATE sideslip_host GTest::gtest_main)
target_compile_definitions(firmware_tests PRIVATE ${SIDESLIP_TEST_DEFINES})
sideslip_project_options(firmware_tests)
gtest_discover_tests(firmware_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS firmware)
