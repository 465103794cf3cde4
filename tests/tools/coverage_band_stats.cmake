# scripts/coverage-band-stats (the model band's choice, docs/consistency-monitor.md section 4)
# on three training drives with the friction gates: it runs, prints the grid and a choice (or
# that none qualifies); it refuses a fresh seed's directory (choices are made on training seeds
# only).
file(REMOVE_RECURSE "${WORK}")
execute_process(COMMAND "${SIDESLIP}" zoo --seeds 1000-1002 --write-drives --output "${WORK}/z"
                RESULT_VARIABLE rc OUTPUT_QUIET ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "zoo --write-drives: rc=${rc} ${err}")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} -E env "SIDESLIP=${SIDESLIP}" "TMPDIR=${WORK}"
                        "${PYTHON}" "${SCRIPT}" --with-friction-gate "${WORK}/z/drives"
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0 AND NOT rc EQUAL 1)
  message(FATAL_ERROR "coverage-band-stats: rc=${rc} ${err}")
endif()
foreach(_want "drives under" "(with the friction gates)" "\n0.000 0.0 | kf " "\n0.003 0.7 | kf "
              " nonlinear_noise ")
  string(FIND "${out}" "${_want}" _at)
  if(_at LESS 0)
    message(FATAL_ERROR "coverage-band-stats: no '${_want}' in\n${out}")
  endif()
endforeach()
if(NOT out MATCHES "chosen: model_sigma_base_rad [0-9.]+, model_sigma_rear_slip_fraction [0-9.]+|no candidate keeps")
  message(FATAL_ERROR "coverage-band-stats: no choice line in\n${out}")
endif()
file(MAKE_DIRECTORY "${WORK}/fresh/6000")
execute_process(COMMAND ${CMAKE_COMMAND} -E env "SIDESLIP=${SIDESLIP}" "${PYTHON}" "${SCRIPT}"
                        "${WORK}/fresh"
                RESULT_VARIABLE rc OUTPUT_QUIET ERROR_VARIABLE err)
if(rc EQUAL 0 OR NOT err MATCHES "6000 is a fresh seed \\(6000-6299\\)")
  message(FATAL_ERROR "coverage-band-stats on a fresh seed: rc=${rc} err=${err}")
endif()
