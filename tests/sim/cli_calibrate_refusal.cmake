# `sideslip calibrate` on a 6-s sine with dwell (too short), on the demo sedan's limit circle
# (saturation) and, from a start file with a soft rear axle, on a gentle lap whose fit raises C_r
# x1.27 (refused by default and at --max-rear-stiffness-raise 1.2, written at 1.3 with that C_r):
# exit 1, the reason on stderr, no file; an out-of-range limit is bad input (exit 2, naming the
# option); --help exits 0.
file(REMOVE_RECURSE "${WORK}")
execute_process(COMMAND "${SIDESLIP}" simulate --vehicle "${VEHICLE}" --manoeuvre sine-dwell
                        --output "${WORK}/short" RESULT_VARIABLE rc OUTPUT_QUIET)
execute_process(COMMAND "${SIDESLIP}" simulate --vehicle "${VEHICLE}" --manoeuvre circle
                        --output "${WORK}/circle" RESULT_VARIABLE rc2 OUTPUT_QUIET)
execute_process(COMMAND "${SIDESLIP}" simulate --vehicle "${VEHICLE}" --manoeuvre lap
                        --lap-lateral-accel-mps2 3.5 --output "${WORK}/lap"
                RESULT_VARIABLE rc3 OUTPUT_QUIET)
if(NOT rc EQUAL 0 OR NOT rc2 EQUAL 0 OR NOT rc3 EQUAL 0)
  message(FATAL_ERROR "simulate failed")
endif()
file(READ "${VEHICLE}" _vehicle)
string(REGEX REPLACE "\ncornering_stiffness_rear_npr = [^\n]*" "\ncornering_stiffness_rear_npr = 100000.0"
       _soft "${_vehicle}")
if(_soft STREQUAL _vehicle)
  message(FATAL_ERROR "${VEHICLE}: no cornering_stiffness_rear_npr line")
endif()
file(WRITE "${WORK}/soft_rear.toml" "${_soft}")
# The fit from the soft rear axle: C_r 100000 -> 126900 (x1.269, docs/calibration.md), refused
# with ALLOWED (the limit as the message prints it) by the options after it.
function(expect_raise_refused label allowed)
  execute_process(COMMAND "${SIDESLIP}" calibrate --dataset "${WORK}/lap" --vehicle "${WORK}/soft_rear.toml"
                          --fit-fraction 1 ${ARGN} --output "${WORK}/lap_${label}.toml"
                  RESULT_VARIABLE rc OUTPUT_QUIET ERROR_VARIABLE err)
  if(NOT rc EQUAL 1 OR NOT err MATCHES "refused: calibrate: raises cornering_stiffness_rear_npr 100000 -> [0-9]+ \\(x1\\.2[0-9]+, allowed x${allowed}\\)"
     OR EXISTS "${WORK}/lap_${label}.toml")
    message(FATAL_ERROR "soft rear, ${label}: exit ${rc}, expected 1, the reason, no file (${err})")
  endif()
endfunction()
expect_raise_refused(default "1\\.00")
expect_raise_refused(1.2 "1\\.20" --max-rear-stiffness-raise 1.2)
execute_process(COMMAND "${SIDESLIP}" calibrate --dataset "${WORK}/lap" --vehicle "${WORK}/soft_rear.toml"
                        --fit-fraction 1 --max-rear-stiffness-raise 1.3 --output "${WORK}/lap_1.3.toml"
                RESULT_VARIABLE rc OUTPUT_QUIET ERROR_VARIABLE err)
if(NOT rc EQUAL 0 OR NOT EXISTS "${WORK}/lap_1.3.toml")
  message(FATAL_ERROR "soft rear, limit 1.3: exit ${rc}, expected 0 and a file (${err})")
endif()
file(STRINGS "${WORK}/lap_1.3.toml" _cr REGEX "^cornering_stiffness_rear_npr = ")
if(NOT _cr MATCHES "^cornering_stiffness_rear_npr = 12[0-9][0-9][0-9][0-9]\\.")
  message(FATAL_ERROR "soft rear, limit 1.3: the written C_r is not the fit's ~126900: ${_cr}")
endif()
execute_process(COMMAND "${SIDESLIP}" calibrate --dataset "${WORK}/lap" --vehicle "${WORK}/soft_rear.toml"
                        --fit-fraction 1 --max-rear-stiffness-raise 0.5 --output "${WORK}/lap_0.5.toml"
                RESULT_VARIABLE rc OUTPUT_QUIET ERROR_VARIABLE err)
if(NOT rc EQUAL 2 OR NOT err MATCHES "--max-rear-stiffness-raise" OR EXISTS "${WORK}/lap_0.5.toml")
  message(FATAL_ERROR "limit 0.5: exit ${rc}, expected 2 naming the option, no file (${err})")
endif()
execute_process(COMMAND "${SIDESLIP}" calibrate --help RESULT_VARIABLE rc OUTPUT_VARIABLE out)
if(NOT rc EQUAL 0 OR NOT out MATCHES "--max-rear-stiffness-raise")
  message(FATAL_ERROR "calibrate --help: exit ${rc}, expected 0 and the option listed")
endif()
foreach(case "short;too short" "circle;leaves the linear range (saturation)")
  list(GET case 0 drive)
  list(GET case 1 why)
  execute_process(COMMAND "${SIDESLIP}" calibrate --dataset "${WORK}/${drive}"
                          --vehicle "${VEHICLE}" --fit-fraction 1 --output "${WORK}/${drive}.toml"
                  RESULT_VARIABLE rc OUTPUT_QUIET ERROR_VARIABLE err)
  if(NOT rc EQUAL 1)
    message(FATAL_ERROR "${drive}: exit ${rc}, expected 1 (${err})")
  endif()
  string(FIND "${err}" "refused: calibrate: ${why}" pos)
  if(pos EQUAL -1)
    message(FATAL_ERROR "${drive}: stderr does not name '${why}': ${err}")
  endif()
  if(EXISTS "${WORK}/${drive}.toml")
    message(FATAL_ERROR "${drive}: a refused calibration wrote ${WORK}/${drive}.toml")
  endif()
endforeach()
