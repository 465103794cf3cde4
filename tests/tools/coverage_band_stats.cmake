# scripts/coverage-band-stats (the model band's choice, docs/consistency-monitor.md section 4)
# on three training drives with the friction gates: it runs, prints the grid and a choice (or
# that none qualifies); it refuses a fresh seed's directory (choices are made on training seeds
# only).
include("${CMAKE_CURRENT_LIST_DIR}/choice_script_common.cmake")
choice_training_drives(1000-1002)
choice_run(out rc --with-friction-gate "${WORK}/z/drives")
if(NOT rc EQUAL 0 AND NOT rc EQUAL 1)
  message(FATAL_ERROR "coverage-band-stats: rc=${rc} ${out}")
endif()
choice_expect_strings("${out}" "drives under" "(with the friction gates)" "\n0.000 0.0 | kf "
                      "\n0.003 0.7 | kf " " nonlinear_noise ")
if(NOT out MATCHES "chosen: model_sigma_base_rad [0-9.]+, model_sigma_rear_slip_fraction [0-9.]+|no candidate keeps")
  message(FATAL_ERROR "coverage-band-stats: no choice line in\n${out}")
endif()
# The gate's floor reaches the written sigma: the band-off row differs without the flag.
choice_run(plain rc "${WORK}/z/drives")
string(REGEX MATCH "\n0.000 0.0 [|] [^\n]*" _gated "${out}")
string(REGEX MATCH "\n0.000 0.0 [|] [^\n]*" _plain "${plain}")
if(_gated STREQUAL "" OR _gated STREQUAL _plain)
  message(FATAL_ERROR "coverage-band-stats: the band-off row is the same with and without the "
                      "friction gates:${_gated}")
endif()
choice_expect_refusal(fresh 6000 6000-6299)
choice_expect_refusal(fourth 7000 7000-7299)
# The margin's option: its percentage heads the grid; out of range it is refused.
choice_run(margin rc --with-friction-gate --min-drive-coverage 85 "${WORK}/z/drives")
choice_expect_strings("${margin}" "drives < 85 %")
choice_expect_bad_option("--min-drive-coverage '79' is not a percentage" --min-drive-coverage 79
                         "${WORK}/z/drives")
