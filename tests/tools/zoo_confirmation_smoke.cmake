# The confirmation pool's first five seeds (5000-5004), run by the current code, must be rows of
# the checked-in confirmation run (tests/sim/expected/zoo_confirmation_drives.csv, numbers to
# 1e-6 relative): a change that moves them fails until `SEEDS=confirmation scripts/run-zoo` is
# redone and checked in (docs/zoo.md, "A second held-out pool").
file(REMOVE_RECURSE "${WORK}")
execute_process(COMMAND "${SIDESLIP}" zoo --seeds 5000-5004 --output "${WORK}"
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "zoo --seeds 5000-5004: rc=${rc} ${err}")
endif()
if(NOT out MATCHES "held out \\(scored or confirmation\\): report only")
  message(FATAL_ERROR "zoo --seeds 5000-5004 does not say it is held out:\n${out}")
endif()
execute_process(COMMAND "${PYTHON}" "${TABLE}" "${EXPECTED}/zoo_confirmation_summary.json"
                        --drives "${EXPECTED}/zoo_confirmation_drives.csv"
                        --smoke "${WORK}/drives.csv"
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "zoo-table: rc=${rc} ${err}${out}")
endif()
