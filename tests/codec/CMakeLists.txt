# Signal codec (hal/include/sideslip/hal/signal_codec.hpp): hand-computed vectors and
# bit-level property tests against an independent bit-by-bit reference.
add_executable(sideslip_codec_tests test_signal_codec.cpp test_codec_properties.cpp
                                    test_bus_units.cpp test_codec_window.cpp)
target_link_libraries(sideslip_codec_tests PRIVATE sideslip_hal GTest::gtest_main)
sideslip_project_options(sideslip_codec_tests)
gtest_discover_tests(sideslip_codec_tests)
