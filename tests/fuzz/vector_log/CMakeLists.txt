# fuzz_vector_log: arbitrary bytes into the BLF and ASC readers (and the format detection).
if(TARGET sideslip_canlog)
  sideslip_add_fuzzer(fuzz_vector_log
    SOURCES fuzz_vector_log.cpp
    LIBS sideslip_canlog
    CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus)
endif()
