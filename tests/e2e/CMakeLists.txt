# E2E protection (hal/include/sideslip/hal/e2e.hpp): CRC check values and receiver sequences.
add_executable(test_e2e e2e_test.cpp)
target_link_libraries(test_e2e PRIVATE sideslip_hal GTest::gtest_main)
sideslip_project_options(test_e2e)
gtest_discover_tests(test_e2e)

# Proves the E2E header builds the way the ECU builds it (no exceptions, no RTTI).
add_library(sideslip_e2e_noexcept STATIC e2e_noexcept_check.cpp)
target_link_libraries(sideslip_e2e_noexcept PRIVATE sideslip_hal)
target_compile_options(sideslip_e2e_noexcept PRIVATE -fno-exceptions -fno-rtti)
sideslip_project_options(sideslip_e2e_noexcept)

# The E2E receiver fuzzer's checks, replayed over its seed corpus in every build.
add_executable(test_fuzz_e2e_replay ../fuzz/replay_main.cpp ../fuzz/candump/fuzz_e2e_receiver.cpp)
target_link_libraries(test_fuzz_e2e_replay PRIVATE sideslip_hal)
sideslip_project_options(test_fuzz_e2e_replay)
add_test(NAME e2e.fuzz_corpus_replay
         COMMAND test_fuzz_e2e_replay ${CMAKE_SOURCE_DIR}/tests/fuzz/candump/corpus/fuzz_e2e_receiver)

# AUTOSAR E2E CRC-8H2F / CRC-16 and the profile 2 / 5 CRC layouts (hal/.../e2e_autosar.hpp).
add_executable(test_e2e_autosar e2e_autosar_test.cpp)
target_link_libraries(test_e2e_autosar PRIVATE sideslip_hal GTest::gtest_main)
sideslip_project_options(test_e2e_autosar)
gtest_discover_tests(test_e2e_autosar)
