# Bad input: non-zero exit and an error naming file and line.
file(REMOVE_RECURSE "${WORK}")
file(MAKE_DIRECTORY "${WORK}/ds")
file(WRITE "${WORK}/ds/t.txt" "0.00\n0.01\n0.02\n")
foreach(f vx.txt ayCG.txt delta.txt)
  file(WRITE "${WORK}/ds/${f}" "20.0\n20.0\n20.0\n")
endforeach()
file(WRITE "${WORK}/ds/yawRate.txt" "0.1\nfoo\n0.1\n")
execute_process(COMMAND "${SIDESLIP}" estimate --dataset "${WORK}/ds" --vehicle "${VEHICLE}"
                        --output "${WORK}/out.csv"
                RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
if(rc EQUAL 0)
  message(FATAL_ERROR "bad dataset accepted")
endif()
if(NOT err MATCHES "yawRate.txt:2: expected one number, got 'foo'")
  message(FATAL_ERROR "unexpected error text: ${err}")
endif()
if(EXISTS "${WORK}/out.csv")
  message(FATAL_ERROR "a failed run left an output file")
endif()
file(WRITE "${WORK}/bad.toml" "[vehicle]\nmass_kg = 982\n")
execute_process(COMMAND "${SIDESLIP}" eval --dataset "${WORK}/ds" --vehicle "${WORK}/bad.toml"
                RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
if(rc EQUAL 0 OR NOT err MATCHES "missing key 'vehicle.yaw_inertia_kgm2'")
  message(FATAL_ERROR "bad vehicle file: rc=${rc} err=${err}")
endif()
# simulate: a vehicle file without [tyre] is named with the missing table.
execute_process(COMMAND "${SIDESLIP}" simulate --vehicle "${VEHICLE}" --output "${WORK}/sim"
                RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
if(rc EQUAL 0 OR NOT err MATCHES "ferrari_250lm.toml:0: missing table \\[tyre\\]")
  message(FATAL_ERROR "simulate without [tyre]: rc=${rc} err=${err}")
endif()
# `sideslip estimate ARGN --vehicle VEHICLE` is refused: non-zero exit, WANT (a regex) in its
# error, and no output file left (the checks every option refusal below makes).
function(expect_estimate_refused label want)
  execute_process(COMMAND "${SIDESLIP}" estimate ${ARGN} --vehicle "${VEHICLE}"
                          --output "${WORK}/out.csv"
                  RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
  if(rc EQUAL 0 OR NOT err MATCHES "${want}")
    message(FATAL_ERROR "${label}: rc=${rc} err=${err}")
  endif()
  if(EXISTS "${WORK}/out.csv")
    message(FATAL_ERROR "a refused ${label} left an output file")
  endif()
endfunction()
# `sideslip ARGN` is refused: exit 2, WANT (a regex) in its error, and ABSENT (what the run would
# write) not there. (An empty argument cannot pass through ARGN: those cases run directly.)
function(expect_refused label want absent)
  file(REMOVE_RECURSE "${absent}")
  execute_process(COMMAND "${SIDESLIP}" ${ARGN} RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
  if(NOT rc EQUAL 2 OR NOT err MATCHES "${want}" OR EXISTS "${absent}")
    message(FATAL_ERROR "${label}: rc=${rc} err=${err}")
  endif()
endfunction()
get_filename_component(_vehicles "${VEHICLE}" DIRECTORY)
set(_ds --dataset "${WORK}/ds")
set(_log --log "${WORK}/never_read.log" --dbc "${_vehicles}/../dbc/sideslip.dbc")
file(WRITE "${WORK}/never_read.log" "")  # exists (--log is checked so), but is refused unread
# --no-monitor exists for fgls and kf only; elsewhere it is refused, naming the option.
file(WRITE "${WORK}/ds/yawRate.txt" "0.1\n0.1\n0.1\n")
expect_estimate_refused("--no-monitor with batch" "option --no-monitor: only with --estimator fgls"
                        ${_ds} --estimator batch --no-monitor)
# With --log, fgls is the ECU application's monitored two-state smoother: --no-monitor and the
# a_y-offset smoother's options are refused, not ignored (--ay-offset once was).
expect_estimate_refused("--no-monitor with --log" "option --no-monitor: with --log, fgls is the ECU"
                        ${_log} --no-monitor)
foreach(_opt "--ay-offset" "--ay-offset-walk;0.01")
  expect_estimate_refused("${_opt} with --log"
                          "options --ay-offset / --ay-offset-walk: with --log, fgls is"
                          ${_log} ${_opt})
endforeach()
# The model band: refused where there is no monitor (--no-monitor, the a_y-offset smoother's
# included) or it is built in, and out of range named.
expect_estimate_refused("model band (ayoffset)" "--no-monitor turns it off"
                        ${_ds} --ay-offset --no-monitor --model-sigma-base 0)
expect_estimate_refused("model band (log)"
                        "with --log, fgls is the ECU application's smoother, whose monitor has the built-in"
                        ${_log} --model-sigma-rear-slip-fraction 0)
expect_estimate_refused("model band (range)" "'model_sigma_base_rad' must be in \\[0, 1.5\\]"
                        ${_ds} --estimator kf --model-sigma-base -1)
expect_estimate_refused("model band (batch)" "'model_sigma_rear_slip_fraction' must be in \\[0, 10\\]"
                        ${_ds} --estimator batch --model-sigma-rear-slip-fraction 11)
expect_estimate_refused("model band (nomonitor)" "--no-monitor turns it off"
                        ${_ds} --estimator kf --no-monitor --model-sigma-base 0)
# The mismatch floor: the same refusals, and out of range named by the core's field.
expect_estimate_refused("mismatch floor (nomonitor)" "the floor is the consistency monitor's, and --no-monitor turns it off"
                        ${_ds} --estimator kf --no-monitor --mismatch-sigma-floor 0)
expect_estimate_refused("mismatch floor (log)"
                        "whose monitor has the built-in floor"
                        ${_log} --mismatch-sigma-fraction 0)
expect_estimate_refused("mismatch floor (range)" "'mismatch_sigma_floor_rad' must be in \\[0, 1.5\\]"
                        ${_ds} --estimator nonlinear --tyre-mu 1 --mismatch-sigma-floor 2)
expect_estimate_refused("mismatch fraction (range)" "'mismatch_sigma_fraction' must be in \\[0, 10\\]"
                        ${_ds} --mismatch-sigma-fraction -0.1)
# The blend (core/model_blend.hpp): lag 0 only, its weight named and range-checked; with --log
# (the ECU application running the blend) a tyre mu is needed and the lags are 0.
set(_blend_only "options --blend-linear-weight / --blend-sigma-power / --blend-friction-margin: only with --estimator blend")
expect_estimate_refused("blend (lag)" "option --lag: 2: the blend reports lag 0 only"
                        ${_ds} --estimator blend --tyre-mu 1 --lag 2)
expect_estimate_refused("blend (other)" "${_blend_only}"
                        ${_ds} --estimator kf --blend-linear-weight 0.5)
expect_estimate_refused("blend (range)" "'linear_weight' must be finite and within \\[0, 1\\]"
                        ${_ds} --estimator blend --tyre-mu 1 --blend-linear-weight 1.5)
expect_estimate_refused("blend (sigma power)" "'sigma_power' must be 0, 1, 2 or 3"
                        ${_ds} --estimator blend --tyre-mu 1 --blend-sigma-power 4)
expect_estimate_refused("blend (sigma power other)" "${_blend_only}"
                        ${_ds} --estimator fgls --blend-sigma-power 1)
expect_estimate_refused("blend (margin)" "'friction_margin' must be finite and within \\[0.5, 10\\]"
                        ${_ds} --estimator blend --tyre-mu 1 --blend-friction-margin 0.2)
expect_estimate_refused("blend (margin_other)" "${_blend_only}"
                        ${_ds} --estimator nonlinear --tyre-mu 1 --blend-friction-margin 2)
expect_estimate_refused("blend (log_option)" "${_blend_only}"
                        ${_log} --estimator kf --blend-linear-weight 0.5)
expect_estimate_refused("blend (log)" "no \\[tyre\\] table for the saturating-tyre smoother's friction coefficient"
                        ${_log} --estimator blend)
expect_estimate_refused("blend (log lag)" "option --lag: 1: the blend reports lag 0 only"
                        ${_log} --estimator blend --tyre-mu 1 --lag 1)
expect_estimate_refused("blend (log weight)" "'linear_weight' must be finite and within \\[0, 1\\]"
                        ${_log} --estimator blend --tyre-mu 1 --blend-linear-weight 2)
expect_estimate_refused("blend (log sigma power other)" "${_blend_only}"
                        ${_log} --estimator fgls --blend-sigma-power 1)
expect_estimate_refused("blend (log sigma power)" "'sigma_power' must be 0, 1, 2 or 3"
                        ${_log} --estimator blend --tyre-mu 1 --blend-sigma-power 5)
expect_estimate_refused("blend (sigma power count)"
                        "--blend-sigma-power: expected a count \\(decimal digits\\), got '-1'"
                        ${_log} --estimator blend --tyre-mu 1 --blend-sigma-power=-1)
expect_estimate_refused("blend (log window)" "option --window: the ECU application is built with window 5"
                        ${_log} --estimator blend --tyre-mu 1 --window 3)
expect_estimate_refused("blend (log transmit lag)" "option --transmit-lag: the blend runs at lag 0 only"
                        ${_log} --estimator blend --tyre-mu 1 --transmit-lag 1
                        --output-log "${WORK}/tx.log")
expect_estimate_refused("nonlinear (log)" "option --estimator: nonlinear runs from --dataset only \\(the ECU application runs fgls or blend\\)"
                        ${_log} --estimator nonlinear --tyre-mu 1)
# The monitor's friction gate (--road-mu): range named; refused with the blend (its own gate),
# with --no-monitor (no monitor; the a_y-offset smoother's too), and with --log for the ECU's fgls.
expect_estimate_refused("road mu (range)" "option --road-mu: 3.5 is outside \\[0.05, 3\\]"
                        ${_ds} --estimator kf --road-mu 3.5)
expect_estimate_refused("road mu (zero)" "option --road-mu: 0 is outside \\[0.05, 3\\]"
                        ${_ds} --estimator fgls --road-mu 0)
expect_estimate_refused("road mu (blend)" "option --road-mu: not with --estimator blend"
                        ${_ds} --estimator blend --tyre-mu 1 --road-mu 1)
expect_estimate_refused("road mu (ayoffset)"
                        "option --road-mu: arms the consistency monitor's friction gate, which --no-monitor"
                        ${_ds} --ay-offset --no-monitor --road-mu 1)
expect_estimate_refused("road mu (nomonitor)" "option --road-mu: arms the consistency monitor's friction gate"
                        ${_ds} --estimator kf --no-monitor --road-mu 1)
expect_estimate_refused("road mu (log)" "option --road-mu: with --log, fgls is the ECU application's smoother"
                        ${_log} --road-mu 1)
# zoo: a seed set that is none of the names or ranges is named.
execute_process(COMMAND "${SIDESLIP}" zoo --seeds "3000-x" --output "${WORK}/zoo_bad"
                RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
if(rc EQUAL 0 OR NOT err MATCHES "option --seeds: '3000-x' is not training, training-extra, scored, confirmation, fresh, fourth, fifth, sixth, N or FIRST-LAST")
  message(FATAL_ERROR "zoo --seeds 3000-x: rc=${rc} err=${err}")
endif()
# Counts and indices take decimal digits only: CLI11 read --window=-1 as 18446744073709551615,
# 010 as 8 (octal) and 0x5 as 5 (host/cli_count.hpp).
expect_estimate_refused("--window=-1" "--window: expected a count \\(decimal digits\\), got '-1'"
                        ${_ds} --window=-1)
expect_estimate_refused("--lag 010"
                        "--lag: expected a count \\(decimal digits, no leading zero\\), got '010'"
                        ${_ds} --lag 010)
expect_estimate_refused("--window 0x5" "--window: expected a count \\(decimal digits\\), got '0x5'"
                        ${_ds} --window 0x5)
foreach(_cmd eval consistency)
  execute_process(COMMAND "${SIDESLIP}" ${_cmd} --dataset "${WORK}/ds" --vehicle "${VEHICLE}"
                          --window=-1
                  RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
  if(rc EQUAL 0 OR NOT err MATCHES "--window: expected a count \\(decimal digits\\), got '-1'")
    message(FATAL_ERROR "${_cmd} --window=-1: rc=${rc} err=${err}")
  endif()
endforeach()
# calibrate: a --fit-fraction that leaves under 100 rows names --fit-fraction, not the
# --fit-rows the user never gave.
execute_process(COMMAND "${SIDESLIP}" calibrate --dataset "${WORK}/ds" --vehicle "${VEHICLE}"
                        --fit-fraction 0.0001 --output "${WORK}/cal.toml"
                RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
if(rc EQUAL 0 OR NOT err MATCHES "option --fit-fraction: 0.0001 of the drive's 3 rows is 0 rows; calibration needs at least 100"
   OR EXISTS "${WORK}/cal.toml")
  message(FATAL_ERROR "calibrate --fit-fraction 0.0001: rc=${rc} err=${err}")
endif()
execute_process(COMMAND "${SIDESLIP}" calibrate --dataset "${WORK}/ds" --vehicle "${VEHICLE}"
                        --fit-rows 50 --output "${WORK}/cal.toml"
                RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
if(rc EQUAL 0 OR NOT err MATCHES "option --fit-rows: 50 is outside 100..3" OR EXISTS "${WORK}/cal.toml")
  message(FATAL_ERROR "calibrate --fit-rows 50: rc=${rc} err=${err}")
endif()
# A one-row drive: its first half has no sample, so no RMSE: n/a in the tables, null in the JSON
# (an RMSE of 0 there read as a perfect score); the second half and the whole are figures.
file(MAKE_DIRECTORY "${WORK}/one")
foreach(_f t.txt:0.00 vx.txt:20.0 ayCG.txt:0.5 delta.txt:0.01 yawRate.txt:0.02 beta_true.txt:0.001)
  string(REPLACE ":" ";" _pair "${_f}")
  list(GET _pair 0 _name)
  list(GET _pair 1 _value)
  file(WRITE "${WORK}/one/${_name}" "${_value}\n")
endforeach()
execute_process(COMMAND "${SIDESLIP}" eval --dataset "${WORK}/one" --vehicle "${VEHICLE}"
                        --json "${WORK}/one_eval.json"
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
file(READ "${WORK}/one_eval.json" _json)
if(NOT rc EQUAL 0 OR NOT out MATCHES "\nkf +n/a +[0-9]+\\.[0-9]+ +[0-9]+\\.[0-9]+ +n/a +[0-9]"
   OR NOT _json MATCHES "\"first_half\": null, \"second_half\": [0-9]"
   OR _json MATCHES "\"first_half\": 0[,}]")
  message(FATAL_ERROR "eval on a one-row drive: rc=${rc} ${err}\n${out}\n${_json}")
endif()
execute_process(COMMAND "${SIDESLIP}" estimate --dataset "${WORK}/one" --vehicle "${VEHICLE}"
                        --output "${WORK}/one.csv" --json "${WORK}/one_est.json"
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
file(READ "${WORK}/one_est.json" _json)
if(NOT rc EQUAL 0 OR NOT out MATCHES "beta RMSE \\(deg\\): first half n/a, second half [0-9]+\\.[0-9]+, whole [0-9]"
   OR NOT _json MATCHES "\"beta_rmse_deg\": {\"first_half\": null, \"second_half\": [0-9]")
  message(FATAL_ERROR "estimate on a one-row drive: rc=${rc} ${err}\n${out}\n${_json}")
endif()
# Saturating-tyre options where no saturating smoother runs were ignored (fgls --tyre-mu 0.3 ran
# fgls unchanged): refused, naming them; the adaptive-only ones likewise outside adaptive.
expect_estimate_refused("--tyre-mu with fgls"
                        "option --tyre-mu: for the saturating-tyre smoother, only with --estimator nonlinear, adaptive or blend"
                        ${_ds} --estimator fgls --tyre-mu 0.3)
expect_estimate_refused("--ay-gain, --force-error with kf"
                        "options --ay-gain, --force-error: for the saturating-tyre smoother"
                        ${_ds} --estimator kf --ay-gain 1.2 --force-error 0.1)
expect_estimate_refused("--gn-iterations with --log fgls" "option --gn-iterations: for the saturating-tyre smoother"
                        ${_log} --gn-iterations 2)
expect_estimate_refused("--stiffness-walk with nonlinear"
                        "option --stiffness-walk: for the adaptive smoother's online stiffness, only with --estimator adaptive"
                        ${_ds} --estimator nonlinear --tyre-mu 1 --stiffness-walk 0.01)
expect_estimate_refused("--stiffness-initial with blend" "option --stiffness-initial: for the adaptive smoother's"
                        ${_ds} --estimator blend --tyre-mu 1 --stiffness-initial 0.1)
foreach(_cmd eval consistency)
  execute_process(COMMAND "${SIDESLIP}" ${_cmd} --dataset "${WORK}/ds" --vehicle "${VEHICLE}"
                          --tyre-mu 1
                  RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
  if(rc EQUAL 0 OR NOT err MATCHES "option --tyre-mu: for the saturating-tyre smoother, only with --nonlinear or --adaptive")
    message(FATAL_ERROR "${_cmd} --tyre-mu without --nonlinear: rc=${rc} err=${err}")
  endif()
  execute_process(COMMAND "${SIDESLIP}" ${_cmd} --dataset "${WORK}/ds" --vehicle "${VEHICLE}"
                          --nonlinear --stiffness-walk 0.01
                  RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
  if(rc EQUAL 0 OR NOT err MATCHES "option --stiffness-walk: for the adaptive smoother's online stiffness, only with --adaptive")
    message(FATAL_ERROR "${_cmd} --stiffness-walk without --adaptive: rc=${rc} err=${err}")
  endif()
endforeach()
expect_estimate_refused("--gn-iterations 010"
                        "--gn-iterations: expected a count \\(decimal digits, no leading zero\\), got '010'"
                        ${_ds} --estimator nonlinear --tyre-mu 1 --gn-iterations 010)
# simulate: a value given is checked (0 and negative read as "the manoeuvre's default", so
# --speed-mps -5 and --duration-s -1 ran the defaults), and an option the manoeuvre ignores is
# refused; --seed takes decimal digits.
get_filename_component(_sedan "${_vehicles}/demo_sedan.toml" ABSOLUTE)
foreach(case
    "circle;--speed-mps;-5;option --speed-mps: -5 is outside 3..80 m/s"
    "circle;--duration-s;-1;option --duration-s: -1 is outside \\(0, 3600\\] s"
    "circle;--steer-ramp-radps;-1;option --steer-ramp-radps: -1 is outside \\[0, 1\\] rad/s"
    "lap;--steer-ramp-radps;0.001;option --steer-ramp-radps: only with circle"
    "lane-change;--steer-rad;0.05;option --steer-rad: the lane-change is steered by the path-following driver"
    "step-steer;--steer-rad;0;option --steer-rad: 0 steers nothing"
    "circle;--lap-lateral-accel-mps2;4;option --lap-lateral-accel-mps2: only with lap"
    "lap;--lap-lateral-accel-mps2;nan;option --lap-lateral-accel-mps2: nan is outside"
    "lap;--seed;0x10;--seed: expected a count \\(decimal digits\\), got '0x10'")
  list(GET case 0 _m)
  list(GET case 1 _opt)
  list(GET case 2 _val)
  list(GET case 3 _want)
  expect_refused("simulate --manoeuvre ${_m} ${_opt}=${_val}" "${_want}" "${WORK}/sim_bad"
                 simulate --vehicle "${_sedan}" --manoeuvre ${_m} ${_opt}=${_val} --output
                 "${WORK}/sim_bad")
endforeach()
# tune on a drive too short for its default first half blames the drive, not --fit-rows.
execute_process(COMMAND "${SIDESLIP}" tune --dataset "${WORK}/one" --vehicle "${VEHICLE}"
                        --output "${WORK}/tuned.toml"
                RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
if(NOT rc EQUAL 2 OR err MATCHES "--fit-rows:" OR EXISTS "${WORK}/tuned.toml"
   OR NOT err MATCHES "one: the first half of the drive's 1 rows is 0 rows; tune fits on at least 100")
  message(FATAL_ERROR "tune on a one-row drive: rc=${rc} err=${err}")
endif()
# A log whose frames the layout never maps (another car's bus) gives no estimator step: exit 3
# naming the log and the counters, no CSV (it was placeholder rows, and with --truth a β RMSE
# of them, exit 0).
file(WRITE "${WORK}/foreign.log"
     "(0.000000) vcan0 7FF#0011223344556677\n(0.010000) vcan0 7FF#0011223344556677\n")
execute_process(COMMAND "${SIDESLIP}" estimate --log "${WORK}/foreign.log"
                        --dbc "${_vehicles}/../dbc/sideslip.dbc" --vehicle "${VEHICLE}"
                        --output "${WORK}/out.csv"
                RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
if(NOT rc EQUAL 3 OR EXISTS "${WORK}/out.csv"
   OR NOT err MATCHES "foreign.log:0: 2 CAN frames but no estimator step .*0 accepted, 2 ignored id")
  message(FATAL_ERROR "estimate on a log of unmapped frames: rc=${rc} err=${err}")
endif()
# A folder or a missing file given as the log is a bad option (exit 2), as for `sideslip log`
# (a folder read as 'basic_string::_M_create', a missing log exited 3).
file(MAKE_DIRECTORY "${WORK}/a_folder")
foreach(case "a_folder;File is actually a directory" "no_such.log;File does not exist")
  list(GET case 0 _name)
  list(GET case 1 _want)
  execute_process(COMMAND "${SIDESLIP}" estimate --log "${WORK}/${_name}"
                          --dbc "${_vehicles}/../dbc/sideslip.dbc" --vehicle "${VEHICLE}"
                          --output "${WORK}/out.csv"
                  RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
  if(NOT rc EQUAL 2 OR EXISTS "${WORK}/out.csv" OR NOT err MATCHES "--log: ${_want}")
    message(FATAL_ERROR "estimate --log ${_name}: rc=${rc} err=${err}")
  endif()
endforeach()
# Window options nothing reads are refused, naming them (kf and batch gave the same CSV with any
# --lag, --window or --prior-mode; the saturating smoothers ignored --prior-mode).
foreach(case
    "kf;--lag;3;option --lag: kf is a causal filter \\(no lag"
    "kf;--window;7;option --window: kf is a causal filter \\(no window"
    "kf;--prior-mode;marginal;option --prior-mode: kf is a causal filter"
    "batch;--lag;2;option --lag: batch solves the whole drive \\(no lag"
    "nonlinear;--prior-mode;marginal;option --prior-mode: for fgls only \\(the nonlinear")
  list(GET case 0 _est)
  list(GET case 1 _opt)
  list(GET case 2 _val)
  list(GET case 3 _want)
  set(_mu)
  if(_est STREQUAL "nonlinear")
    set(_mu --tyre-mu 1)
  endif()
  expect_estimate_refused("${_est} ${_opt}" "${_want}" ${_ds} --estimator ${_est} ${_opt} ${_val}
                          ${_mu})
endforeach()
# --transmit-lag shapes only the frames --output-log writes: alone it is refused, and past the
# window its error names it (it named --lag).
expect_estimate_refused("--transmit-lag without --output-log" "--transmit-lag requires --output-log"
                        --log "${WORK}/foreign.log" --dbc "${_vehicles}/../dbc/sideslip.dbc"
                        --transmit-lag 1)
expect_estimate_refused("--transmit-lag 5" "option --transmit-lag: 5 must be below the window length 5"
                        --log "${WORK}/foreign.log" --dbc "${_vehicles}/../dbc/sideslip.dbc"
                        --transmit-lag 5 --output-log "${WORK}/tx.log")
# Empty values and hexadecimal numbers are refused for every option (CLI11 took "" as "not
# given": --speed-mps "" ran the default and --json "" wrote no JSON; strtod read 0x10 as 16).
foreach(case
    "simulate;--speed-mps;<empty>;--speed-mps: expected a number, got an empty value"
    "simulate;--speed-mps;0x10;--speed-mps: expected a decimal number, got '0x10'"
    "estimate;--json;<empty>;--json: expected a value, got an empty one"
    "estimate;--model-sigma-base;0x1p-9;--model-sigma-base: expected a decimal number"
    "estimate;--ay-gain;0x1;--ay-gain: expected a decimal number, got '0x1'"
    "estimate;--ay-gain;<empty>;--ay-gain: Value  not in range")
  list(GET case 0 _cmd)
  list(GET case 1 _opt)
  list(GET case 2 _val)
  list(GET case 3 _want)
  if(_val STREQUAL "<empty>")
    set(_val "")
  endif()
  file(REMOVE_RECURSE "${WORK}/num_out")
  if(_cmd STREQUAL "simulate")
    set(_args simulate --vehicle "${_sedan}" --manoeuvre step-steer --output "${WORK}/num_out")
  else()
    set(_args estimate ${_ds} --vehicle "${VEHICLE}" --output "${WORK}/num_out")
  endif()
  execute_process(COMMAND "${SIDESLIP}" ${_args} ${_opt} "${_val}"
                  RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
  if(NOT rc EQUAL 2 OR NOT err MATCHES "${_want}" OR EXISTS "${WORK}/num_out")
    message(FATAL_ERROR "${_cmd} ${_opt} '${_val}': rc=${rc} err=${err}")
  endif()
endforeach()
# simulate writes no drive file over its vehicle file (a vehicle file named truth.csv in the
# output folder was overwritten), and an --output that is not a folder is a bad option.
file(MAKE_DIRECTORY "${WORK}/sim_into")
file(COPY_FILE "${_sedan}" "${WORK}/sim_into/truth.csv")
file(SHA256 "${WORK}/sim_into/truth.csv" _before)
execute_process(COMMAND "${SIDESLIP}" simulate --vehicle "${WORK}/sim_into/truth.csv"
                        --manoeuvre step-steer --output "${WORK}/sim_into"
                RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
file(SHA256 "${WORK}/sim_into/truth.csv" _after)
if(NOT rc EQUAL 2 OR NOT _before STREQUAL _after OR EXISTS "${WORK}/sim_into/t.txt"
   OR NOT err MATCHES "option --output: .*truth.csv is also the input .*\\(--vehicle\\)")
  message(FATAL_ERROR "simulate over its vehicle file: rc=${rc} err=${err}")
endif()
execute_process(COMMAND "${SIDESLIP}" simulate --vehicle "${_sedan}" --manoeuvre step-steer
                        --output "${WORK}/sim_into/truth.csv"
                RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
if(NOT rc EQUAL 2 OR NOT err MATCHES "option --output: .*truth.csv exists and is not a folder")
  message(FATAL_ERROR "simulate --output FILE: rc=${rc} err=${err}")
endif()
# Seeds are exact: a [simulation] seed past 2^53 (toml++ has no double for it: it ran seed 0) and
# --seed 2^53 + 1 (read as a double it ran 2^53's drive) are refused; a table's range error
# names the key's line.
file(READ "${_sedan}" _sedan_text)
string(REGEX REPLACE "\nseed = [0-9]+" "\nseed = 18014398509481984" _big "${_sedan_text}")
file(WRITE "${WORK}/big_seed.toml" "${_big}")
string(REGEX REPLACE "\nfront_b = [0-9.]+" "\nfront_b = 500" _fb "${_sedan_text}")
file(WRITE "${WORK}/front_b.toml" "${_fb}")
foreach(case
    "${WORK}/big_seed.toml;-;big_seed.toml:[0-9]+: key 'simulation.seed' is an integer too large"
    "${_sedan};--seed=9007199254740993;option --seed: 9007199254740993 is above 2\\^53"
    "${_sedan};--seed=18446744073709551616;--seed: expected a count up to 2\\^64 - 1, got '18446744073709551616'"
    "${WORK}/front_b.toml;-;front_b.toml:[0-9]+: key 'tyre.front_b' must be in \\[0.1, 100\\]")
  list(GET case 0 _veh)
  list(GET case 1 _extra)
  list(GET case 2 _want)
  if(_extra STREQUAL "-")
    set(_extra)
  endif()
  expect_refused("simulate ${_veh} ${_extra}" "${_want}" "${WORK}/seed_out" simulate --vehicle
                 "${_veh}" --manoeuvre step-steer ${_extra} --output "${WORK}/seed_out")
endforeach()
# zoo: seeds are decimal digits ('-5' was 2^64 - 5), the range ends at its last seed (at 2^64 - 1
# it wrapped to 0 and ran on), and the calibration's options are refused with --no-calibrate.
expect_refused("zoo --seeds -5" "option --seeds: '-5' is not" "${WORK}/zoo_bad" zoo --seeds -5
               --output "${WORK}/zoo_bad")
execute_process(COMMAND "${SIDESLIP}" zoo --seeds 18446744073709551615 --no-calibrate
                        --output "${WORK}/zoo_last" TIMEOUT 120
                RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_VARIABLE out)
string(REGEX MATCHALL "\n  [0-9]+ " _seed_lines "${out}")
list(LENGTH _seed_lines _n)
if(NOT rc EQUAL 0 OR NOT _n EQUAL 1)
  message(FATAL_ERROR "zoo --seeds 2^64-1: rc=${rc} (${_n} seeds run) err=${err}")
endif()
foreach(_opt "--fit-offsets" "--min-heldout-improvement=0.5" "--calibration-prior-sigma=0.5"
        "--max-rear-stiffness-raise=2")
  expect_refused("zoo --no-calibrate ${_opt}" "which --no-calibrate skips" "${WORK}/zoo_bad" zoo
                 --seeds 1000 --no-calibrate ${_opt} --output "${WORK}/zoo_bad")
endforeach()
# tune fits only where an estimator fuses its model: a drive standing still (every speed 0) wrote
# a "tuned" file of the start values, a one-row training drive a yaw-rate sigma of 4e-7; each
# mode refuses the other's options (they did nothing).
execute_process(COMMAND "${SIDESLIP}" simulate --vehicle "${_sedan}" --manoeuvre step-steer
                        --output "${WORK}/standing" RESULT_VARIABLE rc OUTPUT_QUIET)
file(STRINGS "${WORK}/standing/vx.txt" _vx)
list(LENGTH _vx _n)
string(REPEAT "0\n" ${_n} _zeros)
file(WRITE "${WORK}/standing/vx.txt" "${_zeros}")
foreach(case
    "--dataset;${WORK}/standing;standing: rows \\[0, 400\\) holds 0 samples at or above \\[limits\\] min_speed_mps"
    "--saturating=nonlinear;--train=${WORK}/standing;standing: the training drive holds 0 samples"
    "--saturating=nonlinear;--train=${WORK}/one;one: the training drive holds 1 samples"
    "--saturating=nonlinear;--dataset=${WORK}/standing;option --dataset: with --saturating"
    "--dataset=${WORK}/standing;--train=${WORK}/one;option --train: only with --saturating")
  list(GET case 0 _o1)
  list(GET case 1 _o2)
  list(GET case 2 _want)
  expect_refused("tune ${_o1} ${_o2}" "${_want}" "${WORK}/tuned.toml" tune ${_o1} ${_o2}
                 --vehicle "${_sedan}" --output "${WORK}/tuned.toml")
endforeach()
# calibrate --keep-stiffness leaves the noise fit only: alone it wrote the start values labelled
# "(noise calibrated)", and the stiffness fit's options did nothing.
foreach(case
    "--keep-stiffness;option --keep-stiffness: nothing left to fit"
    "--keep-stiffness --fit-noise --fit-inertia;they belong to the stiffness fit"
    "--keep-stiffness --fit-noise --max-rear-stiffness-raise=2;they belong to the stiffness fit")
  list(GET case 0 _opts)
  list(GET case 1 _want)
  separate_arguments(_opts)
  expect_refused("calibrate ${_opts}" "${_want}" "${WORK}/cal.toml" calibrate --dataset
                 "${WORK}/standing" --vehicle "${_sedan}" ${_opts} --output "${WORK}/cal.toml")
endforeach()
# consistency: a refusal leaves no half table on stdout; --sigma-scale beside --fit-scale (which
# chooses the factor) is refused (it did nothing).
execute_process(COMMAND "${SIDESLIP}" consistency --dataset "${WORK}/standing" --vehicle "${_sedan}"
                RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_VARIABLE out)
if(NOT rc EQUAL 2 OR NOT out STREQUAL "" OR NOT err MATCHES "nothing to score")
  message(FATAL_ERROR "consistency on a standing drive: rc=${rc} out=${out} err=${err}")
endif()
execute_process(COMMAND "${SIDESLIP}" consistency ${_ds} --vehicle "${VEHICLE}" --sigma-scale 2
                        --fit-scale
                RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
if(NOT rc EQUAL 2 OR NOT err MATCHES "excludes")
  message(FATAL_ERROR "consistency --sigma-scale --fit-scale: rc=${rc} err=${err}")
endif()
# A column file that is a folder is named as one (it read as "read error").
file(REMOVE_RECURSE "${WORK}/folder_col")
file(COPY "${WORK}/ds/" DESTINATION "${WORK}/folder_col")
file(REMOVE "${WORK}/folder_col/vx.txt")
file(MAKE_DIRECTORY "${WORK}/folder_col/vx.txt")
expect_estimate_refused("vx.txt a folder" "folder_col/vx.txt:0: is a folder, not a column file"
                        --dataset "${WORK}/folder_col")
# --ay-offset-walk holds [ay_offset]'s range and names itself (1e7 ran; NaN was a
# "configuration: 'offset_walk_mps2'" error).
expect_estimate_refused("--ay-offset-walk 1e7" "option --ay-offset-walk: 10000000 is outside \\[1e-9, 10\\]"
                        ${_ds} --ay-offset-walk 1e7)
expect_estimate_refused("--ay-offset-walk nan" "option --ay-offset-walk: nan is outside"
                        ${_ds} --ay-offset-walk nan)
# tune --saturating on a vehicle file without [tyre] names the file and the table (it suggested
# --tyre-mu, which tune does not take).
execute_process(COMMAND "${SIDESLIP}" tune --saturating nonlinear --vehicle "${VEHICLE}"
                        --train "${WORK}/standing" --output "${WORK}/tuned.toml"
                RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
if(NOT rc EQUAL 2 OR err MATCHES "--tyre-mu" OR EXISTS "${WORK}/tuned.toml"
   OR NOT err MATCHES "ferrari_250lm.toml:0: missing table \\[tyre\\]: tune --saturating")
  message(FATAL_ERROR "tune --saturating without [tyre]: rc=${rc} err=${err}")
endif()
# calibrate --fit-rows and --fit-fraction exclude each other (the fraction beside the rows did
# nothing).
expect_refused("calibrate --fit-rows --fit-fraction" "excludes" "${WORK}/cal.toml" calibrate
               --dataset "${WORK}/standing" --vehicle "${_sedan}" --fit-rows 400 --fit-fraction 0.3
               --output "${WORK}/cal.toml")
# replay (SocketCAN builds): --speed in [0.001, 1e6] (1e-300 waited past the end of time and
# overflowed the deadline; inf is --max), refused before the interface is opened; a missing log
# is a bad argument (exit 2), as for `sideslip log`.
execute_process(COMMAND "${SIDESLIP}" --help OUTPUT_VARIABLE _help ERROR_QUIET)
if(_help MATCHES "\n  replay ")
  foreach(_speed 1e-300 inf 0 nan)
    expect_refused("replay --speed ${_speed}" "option --speed: .* is outside \\[0.001, 1e6\\]"
                   "${WORK}/none" replay "${WORK}/foreign.log" --iface vcan0 --speed ${_speed})
  endforeach()
  expect_refused("replay of a missing log" "File does not exist" "${WORK}/none" replay
                 "${WORK}/no_such.log" --iface vcan0)
else()
  message(STATUS "replay: not in this build (no SocketCAN): its checks not run")
endif()
# --tyre-mu is a finite number in [tyre] mu's range (NaN passed CLI11's Range; "0.8abc" read as
# "Value 0.8abc not in range").
foreach(_mu nan 0.8abc 5)
  expect_refused("--tyre-mu ${_mu}" "--tyre-mu: expected a number in \\[0.05, 3\\], got '${_mu}'"
                 "${WORK}/out.csv" estimate ${_ds} --vehicle "${_sedan}" --estimator nonlinear
                 --tyre-mu ${_mu} --output "${WORK}/out.csv")
endforeach()
