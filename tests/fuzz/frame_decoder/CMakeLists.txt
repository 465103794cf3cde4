# fuzz_frame_decoder: arbitrary CAN / CAN FD frames into every generated decoder (float and
# double), re-encoding what decodes, plus raw extract/insert with arbitrary layouts.
# Run: build/fuzz/tests/fuzz/frame_decoder/fuzz_frame_decoder -max_total_time=60 <corpus dir>
if(NOT SIDESLIP_FUZZ OR NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  return()
endif()
if(NOT TARGET sideslip_dbc_generated)
  message(WARNING "fuzz_frame_decoder needs the generated DBC header (SIDESLIP_BUILD_TOOLS=ON)")
  return()
endif()
add_executable(fuzz_frame_decoder fuzz_frame_decoder.cpp)
target_link_libraries(fuzz_frame_decoder PRIVATE sideslip_dbc_generated)
target_compile_options(fuzz_frame_decoder PRIVATE -fsanitize=fuzzer,address,undefined
                                                  -fno-sanitize-recover=all -fno-omit-frame-pointer)
target_link_options(fuzz_frame_decoder PRIVATE -fsanitize=fuzzer,address,undefined)
sideslip_project_options(fuzz_frame_decoder)
