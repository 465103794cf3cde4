# `sideslip calibrate` on a 6-s sine with dwell (too short) and on the demo
# sedan's limit circle (saturation): exit 1, the reason on stderr, no file.
file(REMOVE_RECURSE "${WORK}")
execute_process(COMMAND "${SIDESLIP}" simulate --vehicle "${VEHICLE}" --manoeuvre sine-dwell
                        --output "${WORK}/short" RESULT_VARIABLE rc OUTPUT_QUIET)
execute_process(COMMAND "${SIDESLIP}" simulate --vehicle "${VEHICLE}" --manoeuvre circle
                        --output "${WORK}/circle" RESULT_VARIABLE rc2 OUTPUT_QUIET)
if(NOT rc EQUAL 0 OR NOT rc2 EQUAL 0)
  message(FATAL_ERROR "simulate failed")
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
