# fuzz_dbc_parser: arbitrary bytes into the DBC parser and both dump formats.
if(TARGET sideslip_dbc_parser)
  sideslip_add_fuzzer(fuzz_dbc_parser
    SOURCES fuzz_dbc_parser.cpp
    LIBS sideslip_dbc_parser
    CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus)
endif()
