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
# --no-monitor exists for fgls and kf only; elsewhere it is refused, naming the option.
file(WRITE "${WORK}/ds/yawRate.txt" "0.1\n0.1\n0.1\n")
execute_process(COMMAND "${SIDESLIP}" estimate --dataset "${WORK}/ds" --vehicle "${VEHICLE}"
                        --estimator batch --no-monitor --output "${WORK}/out.csv"
                RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
if(rc EQUAL 0 OR NOT err MATCHES "option --no-monitor: only with --estimator fgls")
  message(FATAL_ERROR "--no-monitor with batch: rc=${rc} err=${err}")
endif()
if(EXISTS "${WORK}/out.csv")
  message(FATAL_ERROR "a refused --no-monitor left an output file")
endif()
# With --log, fgls is the ECU application's monitored two-state smoother: --no-monitor and the
# a_y-offset smoother's options are refused, not ignored (--ay-offset once was).
get_filename_component(_vehicles "${VEHICLE}" DIRECTORY)
foreach(_case "--no-monitor|option --no-monitor: with --log, fgls is the ECU"
              "--ay-offset|options --ay-offset / --ay-offset-walk: with --log, fgls is"
              "--ay-offset-walk;0.01|options --ay-offset / --ay-offset-walk: with --log, fgls is")
  string(REPLACE "|" ";" _parts "${_case}")
  list(POP_BACK _parts _want)
  execute_process(COMMAND "${SIDESLIP}" estimate --log "${WORK}/never_read.log" --vehicle "${VEHICLE}"
                          --dbc "${_vehicles}/../dbc/sideslip.dbc" ${_parts}
                          --output "${WORK}/out.csv"
                  RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
  if(rc EQUAL 0 OR NOT err MATCHES "${_want}")
    message(FATAL_ERROR "${_parts} with --log: rc=${rc} err=${err}")
  endif()
  if(EXISTS "${WORK}/out.csv")
    message(FATAL_ERROR "a refused ${_parts} with --log left an output file")
  endif()
endforeach()
# The model band: refused where there is no monitor (--no-monitor, the a_y-offset smoother's
# included) or it is built in, and out of range named.
foreach(_case "ayoffset" "log" "range" "batch" "nomonitor")
  if(_case STREQUAL "ayoffset")
    set(_args --dataset "${WORK}/ds" --ay-offset --no-monitor --model-sigma-base 0)
    set(_want "--no-monitor turns it off")
  elseif(_case STREQUAL "log")
    set(_args --log "${WORK}/never_read.log" --dbc "${_vehicles}/../dbc/sideslip.dbc"
              --model-sigma-rear-slip-fraction 0)
    set(_want "with --log, fgls is the ECU application's smoother, whose monitor has the built-in")
  elseif(_case STREQUAL "range")
    set(_args --dataset "${WORK}/ds" --estimator kf --model-sigma-base -1)
    set(_want "'model_sigma_base_rad' must be in \\[0, 1.5\\]")
  elseif(_case STREQUAL "batch")
    set(_args --dataset "${WORK}/ds" --estimator batch --model-sigma-rear-slip-fraction 11)
    set(_want "'model_sigma_rear_slip_fraction' must be in \\[0, 10\\]")
  else()
    set(_args --dataset "${WORK}/ds" --estimator kf --no-monitor --model-sigma-base 0)
    set(_want "--no-monitor turns it off")
  endif()
  execute_process(COMMAND "${SIDESLIP}" estimate ${_args} --vehicle "${VEHICLE}"
                          --output "${WORK}/out.csv"
                  RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
  if(rc EQUAL 0 OR NOT err MATCHES "${_want}")
    message(FATAL_ERROR "model band (${_case}): rc=${rc} err=${err}")
  endif()
  if(EXISTS "${WORK}/out.csv")
    message(FATAL_ERROR "a refused model band (${_case}) left an output file")
  endif()
endforeach()
# The blend (core/model_blend.hpp): lag 0 only, its weight named and range-checked, and not
# with --log (the ECU application runs fgls).
foreach(_case "lag" "other" "range" "log" "margin" "margin_other" "log_option")
  if(_case STREQUAL "lag")
    set(_args --dataset "${WORK}/ds" --estimator blend --tyre-mu 1 --lag 2)
    set(_want "option --lag: 2: the blend reports lag 0 only")
  elseif(_case STREQUAL "other")
    set(_args --dataset "${WORK}/ds" --estimator kf --blend-linear-weight 0.5)
    set(_want "options --blend-linear-weight / --blend-friction-margin: only with --estimator blend")
  elseif(_case STREQUAL "range")
    set(_args --dataset "${WORK}/ds" --estimator blend --tyre-mu 1 --blend-linear-weight 1.5)
    set(_want "'linear_weight' must be finite and within \\[0, 1\\]")
  elseif(_case STREQUAL "margin")
    set(_args --dataset "${WORK}/ds" --estimator blend --tyre-mu 1 --blend-friction-margin 0.2)
    set(_want "'friction_margin' must be finite and within \\[0.5, 10\\]")
  elseif(_case STREQUAL "margin_other")
    set(_args --dataset "${WORK}/ds" --estimator nonlinear --tyre-mu 1 --blend-friction-margin 2)
    set(_want "options --blend-linear-weight / --blend-friction-margin: only with --estimator blend")
  elseif(_case STREQUAL "log_option")
    set(_args --log "${WORK}/never_read.log" --dbc "${_vehicles}/../dbc/sideslip.dbc"
              --estimator kf --blend-linear-weight 0.5)
    set(_want "only with --estimator blend, which runs from --dataset only")
  else()
    set(_args --log "${WORK}/never_read.log" --dbc "${_vehicles}/../dbc/sideslip.dbc"
              --estimator blend)
    set(_want "option --estimator: blend runs from --dataset only")
  endif()
  execute_process(COMMAND "${SIDESLIP}" estimate ${_args} --vehicle "${VEHICLE}"
                          --output "${WORK}/out.csv"
                  RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
  if(rc EQUAL 0 OR NOT err MATCHES "${_want}")
    message(FATAL_ERROR "blend (${_case}): rc=${rc} err=${err}")
  endif()
  if(EXISTS "${WORK}/out.csv")
    message(FATAL_ERROR "a refused blend (${_case}) left an output file")
  endif()
endforeach()
# The monitor's friction gate (--road-mu): range named; refused with the blend (its own gate),
# with --no-monitor (no monitor; the a_y-offset smoother's too), and with --log for the ECU's fgls.
foreach(_case "range" "zero" "blend" "ayoffset" "nomonitor" "log")
  if(_case STREQUAL "range")
    set(_args --dataset "${WORK}/ds" --estimator kf --road-mu 3.5)
    set(_want "option --road-mu: 3.5 is outside \\[0.05, 3\\]")
  elseif(_case STREQUAL "zero")
    set(_args --dataset "${WORK}/ds" --estimator fgls --road-mu 0)
    set(_want "option --road-mu: 0 is outside \\[0.05, 3\\]")
  elseif(_case STREQUAL "blend")
    set(_args --dataset "${WORK}/ds" --estimator blend --tyre-mu 1 --road-mu 1)
    set(_want "option --road-mu: not with --estimator blend")
  elseif(_case STREQUAL "ayoffset")
    set(_args --dataset "${WORK}/ds" --ay-offset --no-monitor --road-mu 1)
    set(_want "option --road-mu: arms the consistency monitor's friction gate, which --no-monitor")
  elseif(_case STREQUAL "nomonitor")
    set(_args --dataset "${WORK}/ds" --estimator kf --no-monitor --road-mu 1)
    set(_want "option --road-mu: arms the consistency monitor's friction gate")
  else()
    set(_args --log "${WORK}/never_read.log" --dbc "${_vehicles}/../dbc/sideslip.dbc"
              --road-mu 1)
    set(_want "option --road-mu: with --log, fgls is the ECU application's smoother")
  endif()
  execute_process(COMMAND "${SIDESLIP}" estimate ${_args} --vehicle "${VEHICLE}"
                          --output "${WORK}/out.csv"
                  RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
  if(rc EQUAL 0 OR NOT err MATCHES "${_want}")
    message(FATAL_ERROR "road mu (${_case}): rc=${rc} err=${err}")
  endif()
  if(EXISTS "${WORK}/out.csv")
    message(FATAL_ERROR "a refused --road-mu (${_case}) left an output file")
  endif()
endforeach()
# zoo: a seed set that is none of the names or ranges is named.
execute_process(COMMAND "${SIDESLIP}" zoo --seeds "3000-x" --output "${WORK}/zoo_bad"
                RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
if(rc EQUAL 0 OR NOT err MATCHES "option --seeds: '3000-x' is not scored, training, training-extra")
  message(FATAL_ERROR "zoo --seeds 3000-x: rc=${rc} err=${err}")
endif()
