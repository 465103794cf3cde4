# scripts/rear-raise-stats (calibration's limit on raising C_r, docs/calibration.md "A stiffer rear
# axle") on ten training drives: it runs, prints the grid and a pick; its rows for no limit and for
# R 1 are the zoo's own figures with that limit (`sideslip zoo --max-rear-stiffness-raise`: the
# refused calibrations, the fgls_cal drives more than 10 % worse and better than nominal, and the
# fgls_cal median), which is what its shortcut (one unlimited calibration per drive, then the
# ratio against each R) claims; it refuses a directory of any held-out pool's seeds (choices are
# made on training seeds only).
include("${CMAKE_CURRENT_LIST_DIR}/choice_script_common.cmake")
choice_training_drives(1000-1009)
choice_run(out rc "${WORK}/z/drives")
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "rear-raise-stats: rc=${rc} ${out}")
endif()
choice_expect_strings("${out}" "10 training drives" "fgls with the nominal files: median ")
if(NOT out MATCHES "chosen: R [0-9.a-z]+ \\([0-9]+ drives more than 10 % worse, median [0-9.]+ deg\\)|no R of the grid keeps")
  message(FATAL_ERROR "rear-raise-stats: no pick line in\n${out}")
endif()
foreach(_pair "none:3" "1:1")
  string(REPLACE ":" ";" _pair "${_pair}")
  list(GET _pair 0 _name)
  list(GET _pair 1 _limit)
  if(NOT out MATCHES "\n +${_name} +([0-9]+) +[0-9.]+ +([0-9]+) +([0-9]+)   median ([0-9.]+)\n")
    message(FATAL_ERROR "rear-raise-stats: no row for R ${_name} in\n${out}")
  endif()
  set(_refused "${CMAKE_MATCH_1}")
  set(_worse "${CMAKE_MATCH_2}")
  set(_better "${CMAKE_MATCH_3}")
  set(_median "${CMAKE_MATCH_4}")
  execute_process(COMMAND "${SIDESLIP}" zoo --seeds 1000-1009 --max-rear-stiffness-raise ${_limit}
                          --output "${WORK}/zoo_${_limit}"
                  RESULT_VARIABLE rc OUTPUT_QUIET ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "zoo --max-rear-stiffness-raise ${_limit}: rc=${rc} ${err}")
  endif()
  file(READ "${WORK}/zoo_${_limit}/summary.json" _summary)
  string(JSON _zoo_refused GET "${_summary}" calibration_refused)
  string(JSON _zoo_worse GET "${_summary}" calibration_effect fgls_cal_vs_fgls drives_worse_10pct)
  string(JSON _zoo_better GET "${_summary}" calibration_effect fgls_cal_vs_fgls drives_better)
  string(JSON _zoo_median GET "${_summary}" calibration_effect fgls_cal_vs_fgls
         median_rmse_deg_after)
  if(NOT _refused EQUAL _zoo_refused OR NOT _worse EQUAL _zoo_worse
     OR NOT _better EQUAL _zoo_better)
    message(FATAL_ERROR "rear-raise-stats R ${_name}: refused ${_refused}, worse ${_worse}, better "
                        "${_better}; the zoo with that limit: refused ${_zoo_refused}, worse "
                        "${_zoo_worse}, better ${_zoo_better}")
  endif()
  # The median to the script's 6 decimals (CMake has no floating-point comparison).
  execute_process(COMMAND "${PYTHON}" -c "import sys; sys.exit(abs(float(sys.argv[1]) - float(sys.argv[2])) > 6e-7)"
                          "${_median}" "${_zoo_median}" RESULT_VARIABLE _differs)
  if(NOT _differs EQUAL 0)
    message(FATAL_ERROR "rear-raise-stats R ${_name}: median ${_median}, the zoo ${_zoo_median}")
  endif()
endforeach()
choice_expect_held_out_refusals()
