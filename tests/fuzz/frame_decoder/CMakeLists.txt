# fuzz_frame_decoder: arbitrary CAN / CAN FD frames into every generated decoder (float and
# double), re-encoding what decodes, plus raw extract/insert with arbitrary layouts.
if(TARGET sideslip_dbc_generated)
  sideslip_add_fuzzer(fuzz_frame_decoder
    SOURCES fuzz_frame_decoder.cpp
    LIBS sideslip_dbc_generated
    CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus)
endif()
