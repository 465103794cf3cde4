# scripts/blend-gate-stats (the blend's friction margin, docs/consistency-monitor.md "A margin")
# on three training drives: it runs, prints the grid with the 3-deg and the 2-deg counts
# (--proxy-deg 2, the shipped rule) and both picks; it refuses a proxy out of range and a fresh
# seed's directory (choices are made on training seeds only; zoo_pools.py, as friction-gate-stats).
file(REMOVE_RECURSE "${WORK}")
execute_process(COMMAND "${SIDESLIP}" zoo --seeds 1000-1002 --no-calibrate --write-drives
                        --output "${WORK}/z"
                RESULT_VARIABLE rc OUTPUT_QUIET ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "zoo --write-drives: rc=${rc} ${err}")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} -E env "SIDESLIP=${SIDESLIP}" "TMPDIR=${WORK}"
                        "${PYTHON}" "${SCRIPT}" --proxy-deg 2 "${WORK}/z/drives"
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "blend-gate-stats: rc=${rc} ${err}")
endif()
foreach(_want "3 training drives" "    0.6 " "    1.2 " "10 (off) "
              "with none wrong by > 3 deg and usable" "with none wrong by > 2 deg")
  string(FIND "${out}" "${_want}" _at)
  if(_at LESS 0)
    message(FATAL_ERROR "blend-gate-stats: no '${_want}' in\n${out}")
  endif()
endforeach()
file(MAKE_DIRECTORY "${WORK}/fresh/6000")
execute_process(COMMAND ${CMAKE_COMMAND} -E env "SIDESLIP=${SIDESLIP}" "${PYTHON}" "${SCRIPT}"
                        "${WORK}/fresh"
                RESULT_VARIABLE rc OUTPUT_QUIET ERROR_VARIABLE err)
if(rc EQUAL 0 OR NOT err MATCHES "6000 is a fresh seed \\(6000-6299\\)")
  message(FATAL_ERROR "blend-gate-stats on a fresh seed: rc=${rc} err=${err}")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} -E env "SIDESLIP=${SIDESLIP}" "${PYTHON}" "${SCRIPT}"
                        --proxy-deg x "${WORK}/z/drives"
                RESULT_VARIABLE rc OUTPUT_QUIET ERROR_VARIABLE err)
if(rc EQUAL 0 OR NOT err MATCHES "--proxy-deg takes 0.5 ... 3")
  message(FATAL_ERROR "blend-gate-stats --proxy-deg x: rc=${rc} err=${err}")
endif()
