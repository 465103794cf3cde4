# scripts/zoo-oracle (docs/zoo.md, "What perfect parameters would reach") on the zoo's five CI
# smoke drives (scored seeds 2000-2004: the oracle chooses nothing). Its figures must be the
# checked-in ones, its nominal-file rows the zoo's own, and its checks must fail on a changed
# figure, a changed doc table and an empty folder.
# Runs the script with ARGN and requires it to fail with stderr matching PATTERN.
function(oracle_refuses what pattern)
  execute_process(COMMAND "${PYTHON}" "${SCRIPT}" ${ARGN}
                  RESULT_VARIABLE rc OUTPUT_QUIET ERROR_VARIABLE err)
  if(rc EQUAL 0 OR NOT err MATCHES "${pattern}")
    message(FATAL_ERROR "zoo-oracle ${what}: rc=${rc} err=${err}")
  endif()
endfunction()

file(REMOVE_RECURSE "${WORK}")
execute_process(COMMAND "${SIDESLIP}" zoo --seeds 2000-2004 --write-drives --output "${WORK}/z"
                RESULT_VARIABLE rc OUTPUT_QUIET ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "zoo --write-drives: rc=${rc} ${err}")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} -E env "SIDESLIP=${SIDESLIP}" "TMPDIR=${WORK}"
                        "${PYTHON}" "${SCRIPT}" "${WORK}/z/drives" --zoo-csv "${WORK}/z/drives.csv"
                        --check "${EXPECTED}/zoo_oracle_smoke.json" --json "${WORK}/got.json"
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "zoo-oracle on the smoke drives: rc=${rc} ${err}\n${out}")
endif()
foreach(_want "drives 5\n" "kf, fgls and nonlinear match" "matches ${EXPECTED}/zoo_oracle_smoke.json"
              "\nfgls_truth " "\nnonlinear_truth ")
  string(FIND "${out}" "${_want}" _at)
  if(_at LESS 0)
    message(FATAL_ERROR "zoo-oracle: no '${_want}' in\n${out}")
  endif()
endforeach()

# A changed per-drive figure: --check fails, and --from-json refuses a summary that is not its
# rows'.
file(READ "${WORK}/got.json" _json)
string(REGEX REPLACE "\"fgls_truth\": ([0-9])" "\"fgls_truth\": 9\\1" _bad "${_json}")
if(_bad STREQUAL _json)
  message(FATAL_ERROR "zoo-oracle test: could not change a figure")
endif()
file(WRITE "${WORK}/bad.json" "${_bad}")
oracle_refuses("--check on a changed figure" "differs from .*bad.json: .per_drive"
               --from-json "${WORK}/got.json" --check "${WORK}/bad.json")
oracle_refuses("--from-json on a changed row" "its summary is not that of its per-drive rows"
               --from-json "${WORK}/bad.json")

# A doc table that is not the checked-in figures' fails.
file(READ "${DOC}" _doc)
string(REGEX REPLACE "(zoo-oracle:scored:begin -->\n[^\n]*\n[^\n]*\n\\| [^|]*\\| )[0-9]" "\\19"
       _bad_doc "${_doc}")
if(_bad_doc STREQUAL _doc)
  message(FATAL_ERROR "zoo-oracle test: could not change the doc table")
endif()
file(WRITE "${WORK}/zoo.md" "${_bad_doc}")
oracle_refuses("--doc on a changed table" "the scored table is not that of the figures"
               --from-json "${EXPECTED}/zoo_oracle_scored.json" --doc "${WORK}/zoo.md" --label scored)

# A JSON without rows is named, not a traceback.
file(WRITE "${WORK}/norows.json" "{}")
oracle_refuses("--from-json on a JSON without rows" "norows.json: no per_drive rows with a seed"
               --from-json "${WORK}/norows.json")

file(MAKE_DIRECTORY "${WORK}/empty")
execute_process(COMMAND ${CMAKE_COMMAND} -E env "SIDESLIP=${SIDESLIP}" "${PYTHON}" "${SCRIPT}"
                        "${WORK}/empty"
                RESULT_VARIABLE rc OUTPUT_QUIET ERROR_VARIABLE err)
if(rc EQUAL 0 OR NOT err MATCHES "no drive folders")
  message(FATAL_ERROR "zoo-oracle on an empty folder: rc=${rc} err=${err}")
endif()

# --bounds-table: a pool's JSON whose summary is not its rows', a spec without '=', and a doc
# bounds table that is not the figures' are each refused.
oracle_refuses("--bounds-table with a changed row" "bad.json: its summary is not that of its per-drive rows"
               --bounds-table "smoke=${WORK}/got.json" "bad=${WORK}/bad.json")
oracle_refuses("--bounds-table without POOL=" "is not POOL=FILE"
               --bounds-table "${WORK}/got.json")
string(REGEX REPLACE "(zoo-oracle:bounds:begin -->\n[^\n]*\n[^\n]*\n\\| training \\| 183 \\| )[0-9]"
       "\\19" _bad_doc "${_doc}")
if(_bad_doc STREQUAL _doc)
  message(FATAL_ERROR "zoo-oracle test: could not change the bounds table")
endif()
file(WRITE "${WORK}/zoo_bounds.md" "${_bad_doc}")
set(_pools)
foreach(_pool training scored confirmation fresh fourth fifth sixth)
  list(APPEND _pools "${_pool}=${EXPECTED}/zoo_oracle_${_pool}.json")
endforeach()
execute_process(COMMAND "${PYTHON}" "${SCRIPT}" --bounds-table ${_pools} --doc "${DOC}"
                        --label bounds
                RESULT_VARIABLE rc OUTPUT_QUIET ERROR_VARIABLE err)
if(NOT rc EQUAL 0)  # the same call on the unchanged doc passes
  message(FATAL_ERROR "zoo-oracle --bounds-table --doc on the doc: rc=${rc} err=${err}")
endif()
oracle_refuses("--bounds-table --doc on a changed table" "the bounds table is not that of the figures"
               --bounds-table ${_pools} --doc "${WORK}/zoo_bounds.md" --label bounds)
