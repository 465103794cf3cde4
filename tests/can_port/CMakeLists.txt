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

# is_can_port checks what it claims: backends with one defect each must not build (the
# static_assert in CanPort names the contract); variant 0, the same backend without a defect,
# must build. The targets are EXCLUDE_FROM_ALL and built by the tests themselves.
foreach(_variant 0 1 2 3)
  add_library(can_port_bad_backend_${_variant} STATIC EXCLUDE_FROM_ALL bad_backend.cpp)
  target_link_libraries(can_port_bad_backend_${_variant} PRIVATE sideslip_hal)
  target_compile_definitions(can_port_bad_backend_${_variant} PRIVATE
                             SIDESLIP_BAD_BACKEND=${_variant})
  sideslip_project_options(can_port_bad_backend_${_variant})
endforeach()
# The tests run ninja in this build tree: one at a time (RESOURCE_LOCK).
add_test(NAME can_port.accepts_complete_backend
         COMMAND ${CMAKE_COMMAND} --build ${CMAKE_BINARY_DIR} --target can_port_bad_backend_0)
set_tests_properties(can_port.accepts_complete_backend PROPERTIES RESOURCE_LOCK sideslip_build_tree)
set(_names x missing_receive transmit_wrong_return nonconst_bus_status)
foreach(_variant 1 2 3)
  list(GET _names ${_variant} _name)
  add_test(NAME can_port.rejects_${_name}
           COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${CMAKE_BINARY_DIR}
                   -DTARGET=can_port_bad_backend_${_variant}
                   "-DEXPECT=is_can_port: the backend must derive"
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_build_failure.cmake)
  set_tests_properties(can_port.rejects_${_name} PROPERTIES RESOURCE_LOCK sideslip_build_tree)
endforeach()
