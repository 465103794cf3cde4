# Shared by the choice scripts' smoke tests (friction_gate_stats.cmake, blend_gate_stats.cmake,
# coverage_band_stats.cmake, rear_raise_stats.cmake): SIDESLIP, PYTHON, SCRIPT and WORK come from the test's -D options.

# Writes the zoo's drives of SEEDS (training seeds) to ${WORK}/z/drives; extra zoo options after.
function(choice_training_drives seeds)
  file(REMOVE_RECURSE "${WORK}")
  execute_process(COMMAND "${SIDESLIP}" zoo --seeds ${seeds} ${ARGN} --write-drives
                          --output "${WORK}/z"
                  RESULT_VARIABLE rc OUTPUT_QUIET ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "zoo --seeds ${seeds} --write-drives: rc=${rc} ${err}")
  endif()
endfunction()

# Runs the script with ARGN; its stdout in OUT_VAR, its exit code in RC_VAR.
function(choice_run out_var rc_var)
  execute_process(COMMAND ${CMAKE_COMMAND} -E env "SIDESLIP=${SIDESLIP}" "TMPDIR=${WORK}"
                          "${PYTHON}" "${SCRIPT}" ${ARGN}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  set(${out_var} "${out}${err}" PARENT_SCOPE)
  set(${rc_var} "${rc}" PARENT_SCOPE)
endfunction()

# Every string of ARGN occurs in TEXT.
function(choice_expect_strings text)
  foreach(_want ${ARGN})
    string(FIND "${text}" "${_want}" _at)
    if(_at LESS 0)
      message(FATAL_ERROR "${SCRIPT}: no '${_want}' in\n${text}")
    endif()
  endforeach()
endfunction()

# The script refuses a drive folder of a held-out pool: POOL seed SEED of FIRST-LAST.
function(choice_expect_refusal pool seed range)
  file(MAKE_DIRECTORY "${WORK}/${pool}/${seed}")
  choice_run(out rc "${WORK}/${pool}")
  if(rc EQUAL 0 OR NOT out MATCHES "${seed} is a ${pool} seed \\(${range}\\)")
    message(FATAL_ERROR "${SCRIPT} on a ${pool} seed: rc=${rc} ${out}")
  endif()
endfunction()

# The script refuses a drive folder of every held-out pool (tools/host/zoo.hpp, scripts/zoo_pools.py).
function(choice_expect_held_out_refusals)
  choice_expect_refusal(scored 2000 2000-2299)
  choice_expect_refusal(confirmation 5000 5000-5299)
  choice_expect_refusal(fresh 6000 6000-6299)
  choice_expect_refusal(fourth 7000 7000-7299)
  choice_expect_refusal(fifth 8000 8000-8299)
  choice_expect_refusal(sixth 9000 9000-9299)
endfunction()

# The script refuses ARGN (a bad option) with MESSAGE.
function(choice_expect_bad_option message)
  choice_run(out rc ${ARGN})
  string(FIND "${out}" "${message}" _at)
  if(rc EQUAL 0 OR _at LESS 0)
    message(FATAL_ERROR "${SCRIPT} ${ARGN}: rc=${rc} ${out}")
  endif()
endfunction()
