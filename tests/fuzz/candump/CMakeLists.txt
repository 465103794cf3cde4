# Fuzzers of the candump log reader/writer and of the E2E receiver state machine.
if(TARGET sideslip_canlog)
  sideslip_add_fuzzer(fuzz_candump
    SOURCES fuzz_candump.cpp
    LIBS sideslip_canlog
    CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus/fuzz_candump)
endif()
sideslip_add_fuzzer(fuzz_e2e_receiver
  SOURCES fuzz_e2e_receiver.cpp
  LIBS sideslip_hal
  CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus/fuzz_e2e_receiver)
