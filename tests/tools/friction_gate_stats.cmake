# scripts/friction-gate-stats (the friction gate's choice, docs/consistency-monitor.md section 5)
# on five training drives: it runs, prints each estimator's grid at 3 deg and at the margin's
# 2 deg (--proxy-deg 2, the shipped rule) and a choice; it refuses a proxy out of range and a
# scored, confirmation, fresh, fourth, fifth or sixth seed's directory (choices are made on training seeds only).
include("${CMAKE_CURRENT_LIST_DIR}/choice_script_common.cmake")
choice_training_drives(1000-1004)
choice_run(out rc --proxy-deg 2 "${WORK}/z/drives")
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "friction-gate-stats: rc=${rc} ${out}")
endif()
choice_expect_strings("${out}" "5 training drives" "\nkf: wrong by > 3 deg and usable"
                      "\nkf: wrong by > 2 deg and usable" "\nfgls: wrong by > 2 deg"
                      "\nnonlinear: wrong by > 2 deg" "  hold 100  0.3: ")
string(REGEX MATCHALL "chosen: utilisation [0-9.]+, hold [0-9]+ samples|no grid point" _choices
       "${out}")
list(LENGTH _choices _n)
if(NOT _n EQUAL 3)
  message(FATAL_ERROR "friction-gate-stats: ${_n} choices, not one per estimator:\n${out}")
endif()
choice_expect_held_out_refusals()
choice_expect_bad_option("--proxy-deg takes 0.5 ... 3" --proxy-deg 4 "${WORK}/z/drives")
