# Shared by the cli_*.cmake test scripts (cmake -P): run(WHAT ARG...) runs ${SIDESLIP} with the
# arguments, fails naming WHAT, the exit code and stderr, and leaves stdout in last_out;
# same_file(A B WHY) fails with WHY unless the two files have the same bytes.
function(run what)
  execute_process(COMMAND "${SIDESLIP}" ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out
                  ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${what} failed (${rc}): ${err}")
  endif()
  message(STATUS "${what}: ${out}")
  set(last_out "${out}" PARENT_SCOPE)
endfunction()
function(same_file a b why)
  file(SHA256 "${a}" ha)
  file(SHA256 "${b}" hb)
  if(NOT ha STREQUAL hb)
    message(FATAL_ERROR "${why}")
  endif()
endfunction()
