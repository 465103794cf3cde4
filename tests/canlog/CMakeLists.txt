# candump logs (tools/canlog): parser/writer unit tests and interop with independent readers.
if(NOT TARGET sideslip_canlog)
  return()  # host tools are off (SIDESLIP_BUILD_TOOLS=OFF)
endif()

add_executable(test_canlog candump_test.cpp candump_agreement_test.cpp log_stream_test.cpp)
target_link_libraries(test_canlog PRIVATE sideslip_canlog GTest::gtest_main)
target_compile_definitions(test_canlog PRIVATE ${SIDESLIP_TEST_DEFINES})
sideslip_project_options(test_canlog)
gtest_discover_tests(test_canlog)

# The converted Stanford lap through the scanner, the file reader and the old parser.
if(TARGET sideslip_host)
  add_executable(test_canlog_stanford candump_stanford_test.cpp)
  target_link_libraries(test_canlog_stanford PRIVATE sideslip_canlog sideslip_host
                        GTest::gtest_main)
  target_include_directories(test_canlog_stanford PRIVATE ${CMAKE_SOURCE_DIR}/tests/core)
  target_compile_definitions(test_canlog_stanford PRIVATE ${SIDESLIP_TEST_DEFINES})
  sideslip_project_options(test_canlog_stanford)
  gtest_discover_tests(test_canlog_stanford DISCOVERY_TIMEOUT 60)
endif()

# Interop: python-can and can-utils come from Debian (python3-can, can-utils in
# scripts/setup-deps). Debian's python3-can is importable only by the system interpreter, so
# prefer /usr/bin/python3 over whatever python3 is first on PATH. A missing program makes the
# tests fail (never skip): CI installs both through setup-deps.
find_program(SIDESLIP_SYSTEM_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
find_program(SIDESLIP_SYSTEM_PYTHON3 python3)
find_program(SIDESLIP_LOG2LONG log2long)
find_program(SIDESLIP_LOG2ASC log2asc)
set(_check ${CMAKE_CURRENT_SOURCE_DIR}/interop_check.py)
set(_dir ${CMAKE_CURRENT_BINARY_DIR})

# Two reference logs: 6 fractional digits (candump's default) and 9 (nanoseconds).
foreach(_variant us ns)
  set(_log ${_dir}/interop_selftest_${_variant}.log)
  set(_json ${_dir}/interop_selftest_${_variant}.json)
  set(_flags "")
  if(_variant STREQUAL "ns")
    set(_flags --ns)
  endif()
  add_test(NAME canlog.interop.write_${_variant}
           COMMAND sideslip-canlog-selftest write ${_log} ${_json} ${_flags})
  set_tests_properties(canlog.interop.write_${_variant} PROPERTIES
    FIXTURES_SETUP canlog_log_${_variant})

  set(_readers python-can)
  set(python-can_args python-can)
  set(log2long_args log2long ${SIDESLIP_LOG2LONG})
  set(log2asc_args log2asc ${SIDESLIP_LOG2ASC})
  list(APPEND _readers log2long)
  # log2asc (can-utils 2020.11) reads the fraction as microseconds: 6-digit logs only.
  if(_variant STREQUAL "us")
    list(APPEND _readers log2asc)
  endif()
  foreach(_reader IN LISTS _readers)
    add_test(NAME canlog.interop.${_reader}_${_variant}
             COMMAND ${SIDESLIP_SYSTEM_PYTHON3} ${_check} ${${_reader}_args} ${_log} ${_json})
    add_test(NAME canlog.interop.${_reader}_${_variant}_negative_control
             COMMAND ${SIDESLIP_SYSTEM_PYTHON3} ${_check} --expect-mismatch ${${_reader}_args}
                     ${_log} ${_json})
    set_tests_properties(canlog.interop.${_reader}_${_variant}
                         canlog.interop.${_reader}_${_variant}_negative_control PROPERTIES
      FIXTURES_REQUIRED canlog_log_${_variant})
  endforeach()
endforeach()

# The candump fuzzer's checks, replayed over its seed corpus in every build (no libFuzzer).
add_executable(test_fuzz_candump_replay ../fuzz/replay_main.cpp ../fuzz/candump/fuzz_candump.cpp)
target_link_libraries(test_fuzz_candump_replay PRIVATE sideslip_canlog)
sideslip_project_options(test_fuzz_candump_replay)
add_test(NAME canlog.fuzz_corpus_replay
         COMMAND test_fuzz_candump_replay ${CMAKE_SOURCE_DIR}/tests/fuzz/candump/corpus/fuzz_candump)

# Every feature our reader knows (len8_dlc, FD flags A-F, any error class): the tool re-reads
# its own log and fails unless it gets the written frames back.
add_test(NAME canlog.selftest_full_roundtrip
         COMMAND sideslip-canlog-selftest write ${_dir}/full.log ${_dir}/full.json --full)
# Reading the log back and dumping it gives byte-identical JSON (reader == writer's intent).
add_test(NAME canlog.selftest_dump_matches
         COMMAND sideslip-canlog-selftest dump ${_dir}/full.log ${_dir}/full_dump.json)
add_test(NAME canlog.selftest_dump_compare
         COMMAND ${CMAKE_COMMAND} -E compare_files ${_dir}/full.json ${_dir}/full_dump.json)
set_tests_properties(canlog.selftest_full_roundtrip PROPERTIES FIXTURES_SETUP canlog_full)
set_tests_properties(canlog.selftest_dump_matches PROPERTIES
  FIXTURES_REQUIRED canlog_full FIXTURES_SETUP canlog_full_dump)
set_tests_properties(canlog.selftest_dump_compare PROPERTIES FIXTURES_REQUIRED canlog_full_dump)

# Vector ASC/BLF: python-can (Debian 4.1) writes BLF and ASC, `sideslip log` reads them (format
# by content) and python-can reads the result; sideslip writes ASC, python-can reads it; every
# truncation and random corruption of the BLF is an error with a byte offset, never a crash.
add_test(NAME canlog.vector_interop_python_can
         COMMAND ${SIDESLIP_SYSTEM_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/vector_interop_check.py
                 $<TARGET_FILE:sideslip> ${CMAKE_CURRENT_BINARY_DIR}/vector_interop)
set_tests_properties(canlog.vector_interop_python_can PROPERTIES TIMEOUT 600)

# The Vector-log fuzzer's checks replayed over its seed corpus in every build (no libFuzzer).
add_executable(test_fuzz_vector_log_replay ../fuzz/replay_main.cpp
                                           ../fuzz/vector_log/fuzz_vector_log.cpp)
target_link_libraries(test_fuzz_vector_log_replay PRIVATE sideslip_canlog)
sideslip_project_options(test_fuzz_vector_log_replay)
add_test(NAME canlog.fuzz_vector_log_corpus_replay
         COMMAND test_fuzz_vector_log_replay ${CMAKE_SOURCE_DIR}/tests/fuzz/vector_log/corpus)

# The Stanford lap through Vector ASC: converted to candump, rewritten as ASC by sideslip and by
# python-can's ASCWriter; `sideslip estimate --log` on each ASC gives the candump run's CSV byte
# for byte (ASC keeps the absolute time base in its "Begin Triggerblock" date).
# Registered whether or not the lap is there: without it the test fails and says so (the data
# is required, never a silent skip).
add_test(NAME canlog.stanford_lap_via_asc_identical
         COMMAND sh -c "set -e; S=\"$1\"; D=\"$2\"; V=\"$3\"; B=\"$4\"; P=\"$5\"; W=\"$6\"
mkdir -p \"$W\"; cd \"$W\"
\"$S\" convert --dataset \"$D\" --dbc \"$B\" --vehicle \"$V\" --output lap.log
\"$S\" log lap.log --to asc -o lap.asc
\"$P\" -c 'import can
with can.ASCWriter(\"lap_pycan.asc\") as w:
  [w.on_message_received(m) for m in can.CanutilsLogReader(\"lap.log\")]'
for f in lap.log lap.asc lap_pycan.asc; do \"$S\" estimate --log $f --dbc \"$B\" --vehicle \"$V\" --truth \"$D\" --output $f.csv | tail -1; done
cmp lap.log.csv lap.asc.csv; cmp lap.log.csv lap_pycan.asc.csv; echo identical" sh
                 $<TARGET_FILE:sideslip> ${SIDESLIP_STANFORD_DIR}
                 ${PROJECT_SOURCE_DIR}/vehicles/ferrari_250lm.toml
                 ${PROJECT_SOURCE_DIR}/dbc/sideslip.dbc ${SIDESLIP_SYSTEM_PYTHON3}
                 ${CMAKE_CURRENT_BINARY_DIR}/stanford_asc)
set_tests_properties(canlog.stanford_lap_via_asc_identical PROPERTIES TIMEOUT 1200)

# Vector ASC: the zero-copy AscScanner against the reader it replaced (reference_asc.hpp).
find_package(fmt REQUIRED)
add_executable(test_canlog_asc asc_agreement_test.cpp)
target_link_libraries(test_canlog_asc PRIVATE sideslip_canlog fmt::fmt GTest::gtest_main)
target_compile_definitions(test_canlog_asc PRIVATE ${SIDESLIP_TEST_DEFINES})
sideslip_project_options(test_canlog_asc)
gtest_discover_tests(test_canlog_asc DISCOVERY_TIMEOUT 60)
