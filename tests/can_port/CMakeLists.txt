# The portable CanPort contract (hal/include/sideslip/hal/can_port.hpp) and its
# in-memory implementation; no OS, runs everywhere.
add_executable(can_port_test can_port_test.cpp)
target_link_libraries(can_port_test PRIVATE sideslip_hal GTest::gtest GTest::gtest_main)
sideslip_project_options(can_port_test)
gtest_discover_tests(can_port_test DISCOVERY_MODE PRE_TEST)

# Proves the port header builds as firmware builds it.
add_library(sideslip_can_port_noexcept STATIC can_port_noexcept_check.cpp)
target_link_libraries(sideslip_can_port_noexcept PRIVATE sideslip_hal)
target_compile_options(sideslip_can_port_noexcept PRIVATE -fno-exceptions -fno-rtti)
sideslip_project_options(sideslip_can_port_noexcept)
