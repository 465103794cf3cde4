# Shared by the cli_*.cmake test scripts (cmake -P): run(WHAT ARG...) runs ${SIDESLIP} with the
# arguments, fails naming WHAT, the exit code and stderr, and leaves stdout in last_out.
function(run what)
  execute_process(COMMAND "${SIDESLIP}" ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out
                  ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${what} failed (${rc}): ${err}")
  endif()
  message(STATUS "${what}: ${out}")
  set(last_out "${out}" PARENT_SCOPE)
endfunction()
