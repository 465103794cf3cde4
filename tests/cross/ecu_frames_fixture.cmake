# ctest driver (native builds): the ECU application's output frames for the 60 s excerpt of the
# Stanford lap, from `sideslip estimate --log` (run_ecu_offline, the code the firmware runs),
# must equal the frames checked in under tests/cross/expected/ byte for byte. They were recorded
# before the estimator skeleton was refactored (issue 11); the cross builds check their own
# replays against the same files (cmake/CrossReplay.cmake), so all targets are held to them.
# Usage: cmake -DSIDESLIP=cli -DPYTHON=python3 -DGEN=gen_replay_data.py -DDATASET=dir -DDBC=file
#              -DVEHICLE=file -DFRAMES=21000 -DWORK=dir -DEXPECTED_DIR=dir -P ecu_frames_fixture.cmake
if(NOT EXISTS "${DATASET}/t.txt")
  if("$ENV{CI}" STREQUAL "true")
    message(FATAL_ERROR "Stanford data missing at ${DATASET}; required under CI=true")
  endif()
  message(STATUS "SKIPPED: Stanford data missing at ${DATASET}")
  return()
endif()
file(MAKE_DIRECTORY "${WORK}")
function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_QUIET ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "'${ARGN}' exited ${rc}: ${err}")
  endif()
endfunction()
run("${SIDESLIP}" convert --dataset "${DATASET}" --dbc "${DBC}" --vehicle "${VEHICLE}"
    --output "${WORK}/lap.log")
run("${PYTHON}" "${GEN}" --log "${WORK}/lap.log" --frames ${FRAMES} --vehicle "${VEHICLE}"
    --excerpt "${WORK}/excerpt.log" --cpp "${WORK}/frames.cpp" --header "${WORK}/cal.hpp")
foreach(scalar double float)
  set(flag "")
  if(scalar STREQUAL "float")
    set(flag --float)
  endif()
  run("${SIDESLIP}" estimate --log "${WORK}/excerpt.log" --dbc "${DBC}" --vehicle "${VEHICLE}"
      ${flag} --output "${WORK}/ecu_${scalar}.csv" --output-log "${WORK}/ecu_${scalar}.log")
  set(expected "${EXPECTED_DIR}/ecu_frames_${scalar}.log")
  if(RECORD)
    file(COPY_FILE "${WORK}/ecu_${scalar}.log" "${expected}")
    message(STATUS "recorded ${expected}")
    continue()
  endif()
  execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files "${WORK}/ecu_${scalar}.log"
                  "${expected}" RESULT_VARIABLE same)
  if(NOT same EQUAL 0)
    execute_process(COMMAND diff "${expected}" "${WORK}/ecu_${scalar}.log" OUTPUT_VARIABLE d)
    string(SUBSTRING "${d}" 0 2000 d)
    message(FATAL_ERROR "${scalar}: output frames differ from ${expected}:\n${d}")
  endif()
  file(STRINGS "${expected}" lines)
  list(LENGTH lines n)
  message(STATUS "${scalar}: ${n} output frames identical to ${expected}")
endforeach()
