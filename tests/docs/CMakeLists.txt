# Documentation: every relative link in the markdown files resolves, README.md stays <= 250
# lines, and the firmware-budget markers are where scripts/run-cross points
# (tests/docs/check_links.py). Host builds only: nothing to check on a cross target.
if(CMAKE_CROSSCOMPILING)
  return()
endif()
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME docs.links
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_links.py
                 ${PROJECT_SOURCE_DIR})
# Negative control: planted defects (dangling file, anchor, image, a link out of the tree, a
# 251-line README, missing markers) must each be reported.
add_test(NAME docs.links_self_test
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_links.py --self-test)
set_tests_properties(docs.links docs.links_self_test PROPERTIES LABELS docs)
# The zoo report (docs/zoo.md) against the checked-in scored run, and that run against the CI
# smoke subset (scripts/zoo-table; docs/zoo.md "Checked in and tested for drift"), with its
# negative control.
add_test(NAME docs.zoo_report_matches_the_checked_in_run
         COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/zoo-table
                 ${PROJECT_SOURCE_DIR}/tests/sim/expected/zoo_scored_summary.json
                 --doc ${PROJECT_SOURCE_DIR}/docs/zoo.md --check
                 --drives ${PROJECT_SOURCE_DIR}/tests/sim/expected/zoo_scored_drives.csv
                 --smoke ${PROJECT_SOURCE_DIR}/tests/sim/expected/zoo_smoke.csv
                 --min-drive-coverage 80)
# The confirmation, the fresh, the fourth, the fifth and the sixth seeds' tables (scripts/zoo-table --label
# L): those of the checked-in run, recomputed from its rows, every drive's 2-sigma coverage >= 80 %;
# the fourth pool run with the model band before its margin (0.001 rad, 0.4; commit e03bb25),
# which meets 80 % there too; and the fifth run without calibration's limit on raising C_r
# (--max-rear-stiffness-raise 3).
foreach(_pool confirmation fresh fourth fourth_band_before fifth fifth_no_rear_limit sixth)
  add_test(NAME docs.zoo_${_pool}_report_matches_the_checked_in_run
           COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/zoo-table
                   ${PROJECT_SOURCE_DIR}/tests/sim/expected/zoo_${_pool}_summary.json
                   --doc ${PROJECT_SOURCE_DIR}/docs/zoo.md --label ${_pool} --check
                   --drives ${PROJECT_SOURCE_DIR}/tests/sim/expected/zoo_${_pool}_drives.csv
                   --min-drive-coverage 80)
endforeach()
# The same pool run with the gates before the margin (commit 5737d65): its tables, recomputed
# from its rows (no coverage assertion: those gates miss 80 % on one drive, docs/zoo.md).
add_test(NAME docs.zoo_fresh_before_margin_report_matches_the_checked_in_run
         COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/zoo-table
                 ${PROJECT_SOURCE_DIR}/tests/sim/expected/zoo_fresh_before_margin_summary.json
                 --doc ${PROJECT_SOURCE_DIR}/docs/zoo.md --label fresh-before-margin --check
                 --drives ${PROJECT_SOURCE_DIR}/tests/sim/expected/zoo_fresh_before_margin_drives.csv)
# The oracle tables (scripts/zoo-oracle): the checked-in figures, their smoke subset, and the
# zoo's own checked-in rows for the nominal-file estimators.
add_test(NAME docs.zoo_oracle_scored_table_matches_the_checked_in_run
         COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/zoo-oracle
                 --from-json ${PROJECT_SOURCE_DIR}/tests/sim/expected/zoo_oracle_scored.json
                 --doc ${PROJECT_SOURCE_DIR}/docs/zoo.md --label scored
                 --smoke ${PROJECT_SOURCE_DIR}/tests/sim/expected/zoo_oracle_smoke.json
                 --zoo-csv ${PROJECT_SOURCE_DIR}/tests/sim/expected/zoo_scored_drives.csv)
add_test(NAME docs.zoo_oracle_training_table_matches_the_checked_in_run
         COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/zoo-oracle
                 --from-json ${PROJECT_SOURCE_DIR}/tests/sim/expected/zoo_oracle_training.json
                 --doc ${PROJECT_SOURCE_DIR}/docs/zoo.md --label training)
# The other held-out pools' oracle runs: their nominal-file rows are the checked-in zoo runs',
# and the bounds table of docs/zoo.md is theirs (each summary recomputed from its rows).
set(_bounds_args)
foreach(_pool training scored confirmation fresh fourth fifth sixth)
  list(APPEND _bounds_args ${_pool}=${PROJECT_SOURCE_DIR}/tests/sim/expected/zoo_oracle_${_pool}.json)
  if(NOT _pool MATCHES "^(training|scored)$")
    add_test(NAME docs.zoo_oracle_${_pool}_rows_are_the_checked_in_zoo_run
             COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/zoo-oracle
                     --from-json ${PROJECT_SOURCE_DIR}/tests/sim/expected/zoo_oracle_${_pool}.json
                     --zoo-csv ${PROJECT_SOURCE_DIR}/tests/sim/expected/zoo_${_pool}_drives.csv)
    set_tests_properties(docs.zoo_oracle_${_pool}_rows_are_the_checked_in_zoo_run
                         PROPERTIES LABELS docs)
  endif()
endforeach()
add_test(NAME docs.zoo_oracle_bounds_table_matches_the_checked_in_runs
         COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/zoo-oracle
                 --bounds-table ${_bounds_args} --doc ${PROJECT_SOURCE_DIR}/docs/zoo.md
                 --label bounds)
set_tests_properties(docs.zoo_oracle_bounds_table_matches_the_checked_in_runs
                     PROPERTIES LABELS docs)
add_test(NAME docs.zoo_report_self_test
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/zoo_report_self_test.py
                 ${PROJECT_SOURCE_DIR})
set_tests_properties(docs.zoo_report_matches_the_checked_in_run docs.zoo_report_self_test
                     docs.zoo_confirmation_report_matches_the_checked_in_run
                     docs.zoo_fresh_report_matches_the_checked_in_run
                     docs.zoo_fourth_report_matches_the_checked_in_run
                     docs.zoo_fourth_band_before_report_matches_the_checked_in_run
                     docs.zoo_fresh_before_margin_report_matches_the_checked_in_run
                     docs.zoo_oracle_scored_table_matches_the_checked_in_run
                     docs.zoo_oracle_training_table_matches_the_checked_in_run
                     PROPERTIES LABELS docs)
