# Bad input maps: each error class names the map's file:line and the DBC, exits 2 (InputError),
# and neither `convert` nor `estimate --log` writes its output.
cmake_policy(SET CMP0007 NEW)  # keep empty list elements
file(REMOVE_RECURSE "${WORK}")
file(MAKE_DIRECTORY "${WORK}")
execute_process(COMMAND "${SIDESLIP}" simulate --vehicle "${VEHICLE}" --manoeuvre lap
                        --duration-s 2 --output "${WORK}/sim" RESULT_VARIABLE rc OUTPUT_QUIET)
execute_process(COMMAND "${SIDESLIP}" convert --dataset "${WORK}/sim" --dbc "${DBC}"
                        --inputs "${MAP}" --vehicle "${VEHICLE}" --output "${WORK}/good.log"
                RESULT_VARIABLE rc2 OUTPUT_QUIET ERROR_VARIABLE err)
if(NOT rc EQUAL 0 OR NOT rc2 EQUAL 0)
  message(FATAL_ERROR "setup failed: ${err}")
endif()
file(READ "${MAP}" good)
# name|text in the good map|replacement|expected error (regex, after "bad_<name>.toml:")
set(cases
  "unknown_unit|unit = \"deg/s\"|unit = \"furlong/s\"|5: \\[yaw_rate\\]: unknown unit 'furlong/s'"
  "unfit_unit|unit = \"deg/s\"|unit = \"km/h\"|5: \\[yaw_rate\\]: unit 'km/h' does not fit"
  "missing_unit|unit = \"deg/s\"              # the DBC has none\n|<none>|4: \\[yaw_rate\\]: signal 'ESP12.YAW_RATE' has no unit in the DBC"
  "no_message|message = \"ESP12\"|message = \"ESP99\"|3: \\[yaw_rate\\]: message 'ESP99' is not in the DBC"
  "no_signal|signal = \"YAW_RATE\"|signal = \"YAW_RATE_X\"|4: \\[yaw_rate\\]: message 'ESP12' has no signal 'YAW_RATE_X'"
  "no_sign_signal|sign_signal = \"SAS_Sign\"|sign_signal = \"SAS_Sgn\"|17: \\[steering_angle\\]: message 'SAS11' has no signal 'SAS_Sgn'"
  "no_speed_signal|\"WHL_SPD_RR\"|\"WHL_SPD_RX\"|23: \\[speed\\]: message 'WHL_SPD11' has no signal 'WHL_SPD_RX'"
  "unknown_key|invert = true|inverted = true|12: \\[lateral_accel\\]: unknown key 'inverted'"
  "valid_value_too_wide|valid_value = 0|valid_value = 4|7: \\[yaw_rate\\]: valid_value = 4 does not fit signal 'YAW_RATE_STAT' \\(2 bits, unsigned\\)"
  "bad_position|position = \"hand_wheel\"|position = \"column\"|19: \\[steering_angle\\]: position 'column'")
foreach(c IN LISTS cases)
  string(REPLACE "|" ";" parts "${c}")
  list(GET parts 0 name)
  list(GET parts 1 from)
  list(GET parts 2 to)
  list(GET parts 3 expected)
  string(REPLACE "\\n" "\n" from "${from}")
  if(to STREQUAL "<none>")
    set(to "")
  endif()
  string(FIND "${good}" "${from}" at)
  if(at LESS 0)
    message(FATAL_ERROR "${name}: '${from}' not in ${MAP}")
  endif()
  string(REPLACE "${from}" "${to}" bad "${good}")
  set(map "${WORK}/bad_${name}.toml")
  file(WRITE "${map}" "${bad}")
  foreach(cmd convert estimate)
    if(cmd STREQUAL convert)
      set(args convert --dataset "${WORK}/sim" --output "${WORK}/out.log")
      set(out "${WORK}/out.log")
    else()
      set(args estimate --log "${WORK}/good.log" --output "${WORK}/out.csv")
      set(out "${WORK}/out.csv")
    endif()
    execute_process(COMMAND "${SIDESLIP}" ${args} --dbc "${DBC}" --inputs "${map}"
                            --vehicle "${VEHICLE}"
                    RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
    if(NOT rc EQUAL 2)
      message(FATAL_ERROR "${name} (${cmd}): exit ${rc}, not 2: ${err}")
    endif()
    if(NOT err MATCHES "bad_${name}\\.toml:${expected}")
      message(FATAL_ERROR "${name} (${cmd}): unexpected error text: ${err}")
    endif()
    if(NOT err MATCHES "car_b\\.dbc")
      message(FATAL_ERROR "${name} (${cmd}): the error does not name the DBC: ${err}")
    endif()
    if(EXISTS "${out}" OR EXISTS "${out}.tmp")
      message(FATAL_ERROR "${name} (${cmd}): a failed run left ${out}")
    endif()
  endforeach()
  message(STATUS "${name}: ${err}")
endforeach()
