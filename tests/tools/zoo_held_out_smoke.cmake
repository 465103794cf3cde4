# A held-out pool's first five seeds (POOL confirmation: 5000-5004, fresh: 6000-6004, fourth:
# 7000-7004, fifth: 8000-8004, sixth: 9000-9004; SEEDS), run by the current code, must be rows of the checked-in run of that pool
# (tests/sim/expected/zoo_POOL_drives.csv, numbers to 1e-6 relative): a change that moves them
# fails until `SEEDS=POOL scripts/run-zoo` is redone and checked in (docs/zoo.md, "A second
# held-out pool", "A third held-out pool", "A fourth held-out pool", "A fifth held-out pool", "A sixth held-out pool").
file(REMOVE_RECURSE "${WORK}")
execute_process(COMMAND "${SIDESLIP}" zoo --seeds ${SEEDS} --output "${WORK}"
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "zoo --seeds ${SEEDS}: rc=${rc} ${err}")
endif()
if(NOT out MATCHES "held out \\(scored, confirmation, fresh, fourth, fifth or sixth\\): report only")
  message(FATAL_ERROR "zoo --seeds ${SEEDS} does not say it is held out:\n${out}")
endif()
execute_process(COMMAND "${PYTHON}" "${TABLE}" "${EXPECTED}/zoo_${POOL}_summary.json"
                        --drives "${EXPECTED}/zoo_${POOL}_drives.csv"
                        --smoke "${WORK}/drives.csv"
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "zoo-table: rc=${rc} ${err}${out}")
endif()

# The choice scripts' held-out pools (scripts/zoo_pools.py) are the ones tools/host/zoo.hpp
# defines.
file(READ "${ZOO_HPP}" _hpp)
set(_want "")
foreach(_name kZooScoredSeeds kZooConfirmationSeeds kZooFreshSeeds kZooFourthSeeds kZooFifthSeeds
              kZooSixthSeeds)
  if(NOT _hpp MATCHES "${_name}\\{([0-9]+), ([0-9]+)\\}")
    message(FATAL_ERROR "${ZOO_HPP}: no ${_name}{FIRST, LAST}")
  endif()
  string(APPEND _want "${CMAKE_MATCH_1}-${CMAKE_MATCH_2};")
endforeach()
execute_process(COMMAND "${PYTHON}" -c
                "import sys; sys.path.insert(0, sys.argv[1]); import zoo_pools; print(';'.join(f'{r.start}-{r.stop - 1}' for _, r in zoo_pools.HELD_OUT) + ';', end='')"
                "${SCRIPTS}"
                RESULT_VARIABLE rc OUTPUT_VARIABLE _got ERROR_VARIABLE err)
if(NOT rc EQUAL 0 OR NOT _got STREQUAL _want)
  message(FATAL_ERROR "scripts/zoo_pools.py holds '${_got}', tools/host/zoo.hpp '${_want}' ${err}")
endif()
