# DBC parser, dump formatting, `sideslip dbc`, and the code generated from dbc/sideslip.dbc.
if(NOT TARGET sideslip_dbc_parser)
  message(STATUS "tests/dbc: skipped, host tools are off (SIDESLIP_BUILD_TOOLS)")
  return()
endif()
find_package(CLI11 REQUIRED)
find_package(Python3 REQUIRED COMPONENTS Interpreter)

add_executable(sideslip_dbc_tests test_dbc_parser.cpp test_dbc_format.cpp test_generated.cpp
                                  alloc_counter.cpp)
target_link_libraries(sideslip_dbc_tests PRIVATE sideslip_dbc_parser sideslip_dbc_generated
                                                 GTest::gtest_main)
target_compile_definitions(sideslip_dbc_tests PRIVATE ${SIDESLIP_TEST_DEFINES})
sideslip_project_options(sideslip_dbc_tests)
gtest_discover_tests(sideslip_dbc_tests)

# The generated header must equal the checked-in golden copy byte for byte. To refresh it after
# changing dbc/sideslip.dbc or the generator:
#   cmake --build build/dev --target sideslip_dbc_refresh_golden
set(_golden "${CMAKE_CURRENT_SOURCE_DIR}/golden/sideslip_dbc.hpp")
add_test(NAME dbc.golden_generated_header
         COMMAND ${CMAKE_COMMAND} -E compare_files ${SIDESLIP_DBC_GENERATED_HEADER} ${_golden})
add_custom_target(sideslip_dbc_refresh_golden
  COMMAND ${CMAKE_COMMAND} -E copy ${SIDESLIP_DBC_GENERATED_HEADER} ${_golden}
  DEPENDS sideslip_dbc_generate
  COMMENT "Refreshing tests/dbc/golden/sideslip_dbc.hpp")
# A golden test must also see the build-time output regenerated from the current DBC.
add_dependencies(sideslip_dbc_tests sideslip_dbc_generate)

# `sideslip dbc` through the real CLI.
set(_run ${CMAKE_CURRENT_SOURCE_DIR}/run_cli.cmake)
set(_drv $<TARGET_FILE:sideslip>)
add_test(NAME dbc.cli_text
         COMMAND ${CMAKE_COMMAND} -DCMD=${_drv} "-DARGS=dbc;${PROJECT_SOURCE_DIR}/dbc/sideslip.dbc"
                 -DEXPECT_RC=0
                 "-DEXPECT_OUT=0x130 ESC_YawRate standard dlc=8 cycle_time_ms=10 transmitter=ESC signals=4.  attributes E2EDataId=2608 GenMsgCycleTime=10.  ESC_YawRate_CRC start_bit=0 length=8 intel unsigned"
                 -P ${_run})
add_test(NAME dbc.cli_warning
         COMMAND ${CMAKE_COMMAND} -DCMD=${_drv}
                 "-DARGS=dbc;${CMAKE_CURRENT_SOURCE_DIR}/data/signal_outside_message.dbc"
                 -DEXPECT_RC=0
                 "-DEXPECT_ERR=signal_outside_message.dbc:4:2: warning: signal 'Late' \\(start bit 56, length 16, Intel\\) does not fit in message 'Short' \\(DLC 8: 64 bits\\)"
                 -P ${_run})
add_test(NAME dbc.cli_json_warnings
         COMMAND ${CMAKE_COMMAND} -DCMD=${_drv}
                 "-DARGS=dbc;--json;${CMAKE_CURRENT_SOURCE_DIR}/data/signal_outside_message.dbc"
                 -DEXPECT_RC=0
                 "-DEXPECT_OUT=\"warnings\":\\[{\"line\":4,\"column\":2,\"kind\":\"signal_outside_message\""
                 -P ${_run})
add_test(NAME dbc.cli_error
         COMMAND ${CMAKE_COMMAND} -DCMD=${_drv}
                 "-DARGS=dbc;${CMAKE_CURRENT_SOURCE_DIR}/data/bad_byte_order.dbc"
                 -DEXPECT_RC=1
                 "-DEXPECT_ERR=bad_byte_order.dbc:3:17: expected byte order 0 \\(Motorola\\) or 1 \\(Intel\\)"
                 -P ${_run})
add_test(NAME dbc.cli_missing_file
         COMMAND ${CMAKE_COMMAND} -DCMD=${_drv} "-DARGS=dbc;/nonexistent/x.dbc" -DEXPECT_RC=1
                 "-DEXPECT_ERR=/nonexistent/x.dbc:0:0: cannot open file" -P ${_run})
# JSON checked by an independent parser (Python's json module).
add_test(NAME dbc.cli_json_valid
         COMMAND sh -c "\"$1\" dbc --json \"$2\" | \"$3\" \"$4\"" sh ${_drv}
                 ${PROJECT_SOURCE_DIR}/dbc/sideslip.dbc ${Python3_EXECUTABLE}
                 ${CMAKE_CURRENT_SOURCE_DIR}/check_json.py)

# sideslip-dbcgen ARGS (a ;-list) exits RC with ERR (a regex) on stderr, and writes no NO_FILE.
function(dbcgen_refusal name rc args err)
  cmake_parse_arguments(PARSE_ARGV 4 opt "" "NO_FILE" "")
  set(no_file)
  if(opt_NO_FILE)
    set(no_file -DEXPECT_NO_FILE=${opt_NO_FILE})
  endif()
  add_test(NAME dbc.${name}
           COMMAND ${CMAKE_COMMAND} -DCMD=$<TARGET_FILE:sideslip-dbcgen> "-DARGS=${args}"
                   -DEXPECT_RC=${rc} "-DEXPECT_ERR=${err}" ${no_file} -P ${_run})
endfunction()
# The generator refuses what it cannot generate, naming file:line:column.
dbcgen_refusal(dbcgen_rejects_multiplexing 1
  "${CMAKE_CURRENT_SOURCE_DIR}/data/multiplexed.dbc;${CMAKE_CURRENT_BINARY_DIR}/mux.hpp"
  "multiplexed.dbc:3:2: signal 'Selector': multiplexed signals are not supported")
dbcgen_refusal(dbcgen_reports_parse_errors 1
  "${CMAKE_CURRENT_SOURCE_DIR}/data/signal_outside_message.dbc;${CMAKE_CURRENT_BINARY_DIR}/x.hpp"
  "signal_outside_message.dbc:4:2: signal 'Late'")

# Two messages with one struct name would be a header that does not compile; a namespace that
# is not one likewise; the input given as the output would be overwritten (all: nothing written).
dbcgen_refusal(dbcgen_rejects_clashing_struct_names 1
  "${CMAKE_CURRENT_SOURCE_DIR}/data/duplicate_struct_name.dbc;${CMAKE_CURRENT_BINARY_DIR}/dup.hpp"
  "duplicate_struct_name.dbc:4:1: message 'Esp': its struct name Esp is also message 'ESP''s"
  NO_FILE ${CMAKE_CURRENT_BINARY_DIR}/dup.hpp)
dbcgen_refusal(dbcgen_rejects_bad_namespace 2
  "${PROJECT_SOURCE_DIR}/dbc/sideslip.dbc;${CMAKE_CURRENT_BINARY_DIR}/ns.hpp;--namespace;a b"
  "option --namespace: 'a b' is not a C\\+\\+ namespace"
  NO_FILE ${CMAKE_CURRENT_BINARY_DIR}/ns.hpp)
add_test(NAME dbc.dbcgen_refuses_output_onto_input
         COMMAND ${CMAKE_COMMAND} -DDBCGEN=$<TARGET_FILE:sideslip-dbcgen>
                 -DSOURCE=${PROJECT_SOURCE_DIR}/dbc/sideslip.dbc
                 -DWORK=${CMAKE_CURRENT_BINARY_DIR}/dbcgen_onto_input
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/dbcgen_onto_input.cmake)

# Real production-car DBCs (tests/dbc/corpus, commaai/opendbc, MIT): `sideslip dbc --dump` must
# equal the structure dump canmatrix produced (checked in as *.canmatrix; regenerate with
# `tests/dbc/corpus/dump_canmatrix.py --write tests/dbc/corpus/*.dbc`).
file(GLOB _corpus_dbcs "${CMAKE_CURRENT_SOURCE_DIR}/corpus/*.dbc")
foreach(_dbc IN LISTS _corpus_dbcs)
  get_filename_component(_name "${_dbc}" NAME_WE)
  add_test(NAME dbc.corpus.${_name}
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/check_corpus.py
                   ${_drv} ${_dbc})
endforeach()
add_test(NAME dbc.corpus_check_negative_control
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/check_corpus.py
                 --negative-control ${_drv} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/vw_mqb.dbc)
# The dump script itself reproduces the checked-in files (canmatrix from Debian).
add_test(NAME dbc.corpus_canmatrix_dumps_reproduce
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/corpus/dump_canmatrix.py --check
                 ${_corpus_dbcs})
# The E2E constants are generated only for the layout hal/e2e.hpp reads; anything else is an
# error naming the message or signal (file:line:column).
dbcgen_refusal(dbcgen_rejects_e2e_message_without_crc 1
  "${CMAKE_CURRENT_SOURCE_DIR}/data/e2e_without_crc.dbc;${CMAKE_CURRENT_BINARY_DIR}/e2e1.hpp"
  "e2e_without_crc.dbc:2:1: message 'Protected': E2EDataId 42 needs the E2E signal 'Protected_CRC'")
# The receiver's E2E policy comes from message attributes in hal::E2eConfig's ranges: a value
# outside them, or none at all (no BA_ and no BA_DEF_DEF_), is an error naming the attribute.
dbcgen_refusal(dbcgen_rejects_e2e_policy_out_of_range 1
  "${CMAKE_CURRENT_SOURCE_DIR}/data/e2e_policy_out_of_range.dbc;${CMAKE_CURRENT_BINARY_DIR}/e2e3.hpp"
  "e2e_policy_out_of_range.dbc:2:1: message 'Protected': E2EMaxDeltaCounter must be an integer in 1..14")
dbcgen_refusal(dbcgen_rejects_missing_e2e_policy 1
  "${CMAKE_CURRENT_SOURCE_DIR}/data/e2e_policy_missing.dbc;${CMAKE_CURRENT_BINARY_DIR}/e2e4.hpp"
  "e2e_policy_missing.dbc:2:1: message 'Protected': E2EMaxDeltaCounter must be an integer in 1..14")
dbcgen_refusal(dbcgen_rejects_misplaced_e2e_crc 1
  "${CMAKE_CURRENT_SOURCE_DIR}/data/e2e_crc_misplaced.dbc;${CMAKE_CURRENT_BINARY_DIR}/e2e2.hpp"
  "e2e_crc_misplaced.dbc:3:2: signal 'Protected_CRC': the E2E layer reads it as 8 unsigned bits at byte 0, bit 0")
