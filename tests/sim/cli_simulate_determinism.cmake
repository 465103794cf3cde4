# Two runs of `sideslip simulate` for each manoeuvre give byte-identical files.
file(REMOVE_RECURSE "${WORK}")
foreach(m circle step-steer sine-dwell lane-change lap)
  foreach(run a b)
    execute_process(COMMAND "${SIDESLIP}" simulate --vehicle "${VEHICLE}" --manoeuvre ${m}
                            --duration-s 10 --output "${WORK}/${run}/${m}"
                    RESULT_VARIABLE rc OUTPUT_QUIET ERROR_VARIABLE err)
    if(NOT rc EQUAL 0)
      message(FATAL_ERROR "simulate ${m} failed: ${err}")
    endif()
  endforeach()
  foreach(f t.txt vx.txt ayCG.txt yawRate.txt delta.txt beta_true.txt truth.csv)
    file(SHA256 "${WORK}/a/${m}/${f}" ha)
    file(SHA256 "${WORK}/b/${m}/${f}" hb)
    if(NOT ha STREQUAL hb)
      message(FATAL_ERROR "${m}/${f} differs between two runs")
    endif()
  endforeach()
endforeach()
# A different seed must change the noisy signals (the seed is really used).
execute_process(COMMAND "${SIDESLIP}" simulate --vehicle "${VEHICLE}" --manoeuvre lap
                        --duration-s 10 --seed 7 --output "${WORK}/c/lap" RESULT_VARIABLE rc)
file(SHA256 "${WORK}/a/lap/yawRate.txt" ha)
file(SHA256 "${WORK}/c/lap/yawRate.txt" hc)
if(ha STREQUAL hc)
  message(FATAL_ERROR "seed 7 gave the same yaw-rate signal as seed 1")
endif()
