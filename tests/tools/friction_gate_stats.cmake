# scripts/friction-gate-stats (the friction gate's choice, docs/consistency-monitor.md section 5)
# on five training drives: it runs, prints each estimator's grid at 3 deg and at the margin's
# 2 deg (--proxy-deg 2, the shipped rule) and a choice; it refuses a proxy out of range and a
# scored, confirmation or fresh seed's directory (choices are made on training seeds only).
file(REMOVE_RECURSE "${WORK}")
execute_process(COMMAND "${SIDESLIP}" zoo --seeds 1000-1004 --write-drives --output "${WORK}/z"
                RESULT_VARIABLE rc OUTPUT_QUIET ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "zoo --write-drives: rc=${rc} ${err}")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} -E env "SIDESLIP=${SIDESLIP}" "TMPDIR=${WORK}"
                        "${PYTHON}" "${SCRIPT}" --proxy-deg 2 "${WORK}/z/drives"
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "friction-gate-stats: rc=${rc} ${err}")
endif()
foreach(_want "5 training drives" "\nkf: wrong by > 3 deg and usable" "\nkf: wrong by > 2 deg and usable"
              "\nfgls: wrong by > 2 deg" "\nnonlinear: wrong by > 2 deg" "  hold 100  0.3: ")
  string(FIND "${out}" "${_want}" _at)
  if(_at LESS 0)
    message(FATAL_ERROR "friction-gate-stats: no '${_want}' in\n${out}")
  endif()
endforeach()
string(REGEX MATCHALL "chosen: utilisation [0-9.]+, hold [0-9]+ samples|no grid point" _choices
       "${out}")
list(LENGTH _choices _n)
if(NOT _n EQUAL 3)
  message(FATAL_ERROR "friction-gate-stats: ${_n} choices, not one per estimator:\n${out}")
endif()
file(MAKE_DIRECTORY "${WORK}/scored/2000")
execute_process(COMMAND ${CMAKE_COMMAND} -E env "SIDESLIP=${SIDESLIP}" "${PYTHON}" "${SCRIPT}"
                        "${WORK}/scored"
                RESULT_VARIABLE rc OUTPUT_QUIET ERROR_VARIABLE err)
if(rc EQUAL 0 OR NOT err MATCHES "2000 is a scored seed \\(2000-2299\\)")
  message(FATAL_ERROR "friction-gate-stats on a scored seed: rc=${rc} err=${err}")
endif()
file(MAKE_DIRECTORY "${WORK}/confirmation/5000")
execute_process(COMMAND ${CMAKE_COMMAND} -E env "SIDESLIP=${SIDESLIP}" "${PYTHON}" "${SCRIPT}"
                        "${WORK}/confirmation"
                RESULT_VARIABLE rc OUTPUT_QUIET ERROR_VARIABLE err)
if(rc EQUAL 0 OR NOT err MATCHES "5000 is a confirmation seed \\(5000-5299\\)")
  message(FATAL_ERROR "friction-gate-stats on a confirmation seed: rc=${rc} err=${err}")
endif()
file(MAKE_DIRECTORY "${WORK}/fresh/6000")
execute_process(COMMAND ${CMAKE_COMMAND} -E env "SIDESLIP=${SIDESLIP}" "${PYTHON}" "${SCRIPT}"
                        "${WORK}/fresh"
                RESULT_VARIABLE rc OUTPUT_QUIET ERROR_VARIABLE err)
if(rc EQUAL 0 OR NOT err MATCHES "6000 is a fresh seed \\(6000-6299\\)")
  message(FATAL_ERROR "friction-gate-stats on a fresh seed: rc=${rc} err=${err}")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} -E env "SIDESLIP=${SIDESLIP}" "${PYTHON}" "${SCRIPT}"
                        --proxy-deg 4 "${WORK}/z/drives"
                RESULT_VARIABLE rc OUTPUT_QUIET ERROR_VARIABLE err)
if(rc EQUAL 0 OR NOT err MATCHES "--proxy-deg takes 0.5 ... 3")
  message(FATAL_ERROR "friction-gate-stats --proxy-deg 4: rc=${rc} err=${err}")
endif()
