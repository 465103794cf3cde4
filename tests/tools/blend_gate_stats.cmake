# scripts/blend-gate-stats (the blend's friction margin, docs/consistency-monitor.md "A margin")
# on three training drives: it runs, prints the grid with the 3-deg and the 2-deg counts
# (--proxy-deg 2, the shipped rule) and both picks; it refuses a proxy out of range and a directory
# of any held-out pool's seeds (choices are made on training seeds only).
include("${CMAKE_CURRENT_LIST_DIR}/choice_script_common.cmake")
choice_training_drives(1000-1002 --no-calibrate)
choice_run(out rc --proxy-deg 2 "${WORK}/z/drives")
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "blend-gate-stats: rc=${rc} ${out}")
endif()
choice_expect_strings("${out}" "3 training drives" "    0.6 " "    1.2 " "10 (off) ")
foreach(_deg 3 2)
  if(NOT out MATCHES "largest margin with none wrong by > ${_deg} deg and usable: [0-9.]+|no margin of the grid leaves none wrong by > ${_deg} deg")
    message(FATAL_ERROR "blend-gate-stats: no ${_deg}-deg pick line in\n${out}")
  endif()
endforeach()
choice_expect_held_out_refusals()
choice_expect_bad_option("--proxy-deg takes 0.5 ... 3" --proxy-deg x "${WORK}/z/drives")
