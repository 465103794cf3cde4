# Needs the host library (tools/); absent in cross builds (SIDESLIP_BUILD_TOOLS=OFF).
if(NOT TARGET sideslip_host)
  return()
endif()
add_executable(tools_tests test_inputs.cpp test_input_map.cpp)
target_link_libraries(tools_tests PRIVATE sideslip_host GTest::gtest_main)
target_compile_definitions(tools_tests PRIVATE ${SIDESLIP_TEST_DEFINES})
sideslip_project_options(tools_tests)
gtest_discover_tests(tools_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS tools)

# The firmware's generated car layout against the run-time map (test_car_layout.cpp), once per
# layout: the shipped VW MQB map (AUTOSAR profile 2) and car_p1 (profile 1 in three data ID modes,
# an [output] ID).
foreach(_layout vw_mqb car_p1)
  if(_layout STREQUAL "vw_mqb")
    set(_dbc "${CMAKE_SOURCE_DIR}/vehicles/can/vw_mqb.dbc")
    set(_map "${CMAKE_SOURCE_DIR}/vehicles/can/vw_mqb.toml")
  else()
    set(_dbc "${CMAKE_CURRENT_SOURCE_DIR}/input_map/car_p1.dbc")
    set(_map "${CMAKE_CURRENT_SOURCE_DIR}/input_map/car_p1.toml")
  endif()
  sideslip_car_layout(sideslip_car_layout_test_${_layout} "${_dbc}" "${_map}")
  add_executable(car_layout_tests_${_layout} test_car_layout.cpp)
  target_link_libraries(car_layout_tests_${_layout} PRIVATE sideslip_host
    sideslip_car_layout_test_${_layout} GTest::gtest_main)
  target_compile_definitions(car_layout_tests_${_layout} PRIVATE ${SIDESLIP_TEST_DEFINES}
    SIDESLIP_TEST_CAR_DBC="${_dbc}" SIDESLIP_TEST_CAR_MAP="${_map}")
  sideslip_project_options(car_layout_tests_${_layout})
  gtest_discover_tests(car_layout_tests_${_layout} TEST_PREFIX "${_layout}." DISCOVERY_TIMEOUT 60
    PROPERTIES LABELS tools)
endforeach()

# CLI behaviour: determinism (two runs, byte-identical CSV) and exit codes.
add_test(NAME cli.estimate_is_deterministic
  COMMAND ${CMAKE_COMMAND}
    -DSIDESLIP=$<TARGET_FILE:sideslip>
    -DDATASET=${SIDESLIP_STANFORD_DIR}
    -DVEHICLE=${CMAKE_SOURCE_DIR}/vehicles/ferrari_250lm.toml
    -DWORK=${CMAKE_CURRENT_BINARY_DIR}/determinism
    -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_determinism.cmake)
add_test(NAME cli.bad_input_fails_with_file_and_line
  COMMAND ${CMAKE_COMMAND}
    -DSIDESLIP=$<TARGET_FILE:sideslip>
    -DVEHICLE=${CMAKE_SOURCE_DIR}/vehicles/ferrari_250lm.toml
    -DWORK=${CMAKE_CURRENT_BINARY_DIR}/badinput
    -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_bad_input.cmake)
set_tests_properties(cli.estimate_is_deterministic cli.bad_input_fails_with_file_and_line
  PROPERTIES LABELS tools)
if(TARGET sideslip-ecu)
  add_test(NAME cli.ecu_refuses_bad_options
    COMMAND ${CMAKE_COMMAND} -DECU=$<TARGET_FILE:sideslip-ecu>
      -DVEHICLES=${CMAKE_SOURCE_DIR}/vehicles -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_ecu_bad_options.cmake)
  set_tests_properties(cli.ecu_refuses_bad_options PROPERTIES LABELS tools)
endif()
set_tests_properties(cli.estimate_is_deterministic PROPERTIES SKIP_REGULAR_EXPRESSION "SKIPPED:")

# The fixture python: /usr/bin/python3 (Debian's, with numpy) before any other on PATH.
find_program(SIDESLIP_FIXTURE_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
find_program(SIDESLIP_FIXTURE_PYTHON3 python3 REQUIRED)
# Outputs never clobber inputs, each other, a user's FILE.tmp or a device; wrong --truth, empty
# logs and unscoreable drives are refused (host/output_file.hpp; the fixture python).
add_test(NAME cli.outputs_never_clobber_inputs_and_bad_runs_write_nothing
  COMMAND ${SIDESLIP_FIXTURE_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/cli_output_safety_test.py
          $<TARGET_FILE:sideslip> ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/output_safety)
set_tests_properties(cli.outputs_never_clobber_inputs_and_bad_runs_write_nothing
  PROPERTIES LABELS tools)
# The ECU's output frames for the 60 s excerpt, double and float, byte for byte against the
# frames checked in before the estimator refactor (tests/cross/expected/; cross builds compare
# their replays with the same files in cmake/CrossReplay.cmake).
add_test(NAME cli.ecu_frames_match_fixture
  COMMAND ${CMAKE_COMMAND}
    -DSIDESLIP=$<TARGET_FILE:sideslip>
    -DPYTHON=${SIDESLIP_FIXTURE_PYTHON3}
    -DGEN=${CMAKE_SOURCE_DIR}/firmware/baremetal/gen_replay_data.py
    -DDATASET=${SIDESLIP_STANFORD_DIR}
    -DDBC=${CMAKE_SOURCE_DIR}/dbc/sideslip.dbc
    -DVEHICLE=${CMAKE_SOURCE_DIR}/vehicles/ferrari_250lm.toml
    -DFRAMES=21000
    -DWORK=${CMAKE_CURRENT_BINARY_DIR}/ecu_fixture
    -DEXPECTED_DIR=${CMAKE_SOURCE_DIR}/tests/cross/expected
    -P ${CMAKE_SOURCE_DIR}/tests/cross/ecu_frames_fixture.cmake)
set_tests_properties(cli.ecu_frames_match_fixture PROPERTIES LABELS tools
  SKIP_REGULAR_EXPRESSION "SKIPPED:")

# The choice scripts (numpy: the fixture python) run on a few training drives and refuse
# held-out seeds: the friction gates', the blend's gate, the model band's and calibration's limit on
# raising C_r.
foreach(_choice friction_gate blend_gate coverage_band rear_raise)
  string(REPLACE "_" "-" _script "${_choice}-stats")
  add_test(NAME scripts.${_choice}_stats_runs_and_refuses_held_out_seeds
    COMMAND ${CMAKE_COMMAND}
      -DSIDESLIP=$<TARGET_FILE:sideslip>
      -DPYTHON=${SIDESLIP_FIXTURE_PYTHON3}
      -DSCRIPT=${CMAKE_SOURCE_DIR}/scripts/${_script}
      -DWORK=${CMAKE_CURRENT_BINARY_DIR}/${_choice}_stats
      -P ${CMAKE_CURRENT_SOURCE_DIR}/${_choice}_stats.cmake)
  set_tests_properties(scripts.${_choice}_stats_runs_and_refuses_held_out_seeds
    PROPERTIES LABELS tools)
endforeach()

# The oracle (scripts/zoo-oracle, docs/zoo.md): the true parameters on the smoke drives.
add_test(NAME scripts.zoo_oracle_smoke_matches_the_checked_in_figures
  COMMAND ${CMAKE_COMMAND}
    -DSIDESLIP=$<TARGET_FILE:sideslip>
    -DPYTHON=${SIDESLIP_FIXTURE_PYTHON3}
    -DSCRIPT=${CMAKE_SOURCE_DIR}/scripts/zoo-oracle
    -DEXPECTED=${CMAKE_SOURCE_DIR}/tests/sim/expected
    -DDOC=${CMAKE_SOURCE_DIR}/docs/zoo.md
    -DWORK=${CMAKE_CURRENT_BINARY_DIR}/zoo_oracle
    -P ${CMAKE_CURRENT_SOURCE_DIR}/zoo_oracle.cmake)
set_tests_properties(scripts.zoo_oracle_smoke_matches_the_checked_in_figures
  PROPERTIES LABELS tools)
# scripts/calibration-harm-stats (docs/calibration.md) on a hand-built zoo folder.
add_test(NAME scripts.calibration_harm_stats_matches_hand_computed_figures
  COMMAND ${SIDESLIP_FIXTURE_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/calibration_harm_stats_test.py
          ${CMAKE_SOURCE_DIR}/scripts/calibration-harm-stats
          ${CMAKE_CURRENT_BINARY_DIR}/calibration_harm_stats)
set_tests_properties(scripts.calibration_harm_stats_matches_hand_computed_figures
  PROPERTIES LABELS tools)
# The scripts' one reader of `sideslip estimate` output (scripts/zoo_pools.py) against a
# stand-in CLI: its columns, and each bad output refused naming drive, options and line.
add_test(NAME scripts.zoo_pools_reads_estimate_output_and_refuses_bad_output
  COMMAND ${SIDESLIP_FIXTURE_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/zoo_pools_run_estimate_test.py
          ${CMAKE_SOURCE_DIR}/scripts ${CMAKE_CURRENT_BINARY_DIR}/zoo_pools_run_estimate)
set_tests_properties(scripts.zoo_pools_reads_estimate_output_and_refuses_bad_output
  PROPERTIES LABELS tools)
# Its mixture bounds against a dense grid and hand-computed cases (numpy: the fixture python).
add_test(NAME scripts.zoo_oracle_mixture_bounds_match_independent_references
  COMMAND ${SIDESLIP_FIXTURE_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/zoo_oracle_mixtures_test.py
          ${CMAKE_SOURCE_DIR}/scripts)
set_tests_properties(scripts.zoo_oracle_mixture_bounds_match_independent_references
  PROPERTIES LABELS tools)

# The second to sixth held-out pools (confirmation, fresh, fourth, fifth, sixth seeds): their
# smoke rows against the checked-in runs.
foreach(_pool_seeds confirmation:5000-5004 fresh:6000-6004 fourth:7000-7004 fifth:8000-8004
                    sixth:9000-9004)
  string(REPLACE ":" ";" _ps "${_pool_seeds}")
  list(GET _ps 0 _pool)
  list(GET _ps 1 _seeds)
  add_test(NAME zoo.${_pool}_smoke_rows_are_the_checked_in_run
    COMMAND ${CMAKE_COMMAND}
      -DSIDESLIP=$<TARGET_FILE:sideslip>
      -DPYTHON=${SIDESLIP_FIXTURE_PYTHON3}
      -DTABLE=${CMAKE_SOURCE_DIR}/scripts/zoo-table
      -DSCRIPTS=${CMAKE_SOURCE_DIR}/scripts
      -DZOO_HPP=${CMAKE_SOURCE_DIR}/tools/host/zoo.hpp
      -DEXPECTED=${CMAKE_SOURCE_DIR}/tests/sim/expected
      -DPOOL=${_pool}
      -DSEEDS=${_seeds}
      -DWORK=${CMAKE_CURRENT_BINARY_DIR}/zoo_${_pool}_smoke
      -P ${CMAKE_CURRENT_SOURCE_DIR}/zoo_held_out_smoke.cmake)
  set_tests_properties(zoo.${_pool}_smoke_rows_are_the_checked_in_run PROPERTIES LABELS tools)
endforeach()

# The input map (tools/host/input_map.hpp, docs/input-map.md) on a second bus layout.
# BOUND_DEG, |beta RMSE via car_b - beta RMSE of the text drive|: |RMSE_a - RMSE_b| <= RMS(beta_a -
# beta_b) (Minkowski), and beta moves with each input by at most its steady-state single-track
# sensitivity times the input's quantisation error. That error is half car_b's LSB plus half
# dbc/sideslip.dbc's LSB (the transcoded frames are quantised again; where both grids coincide the
# second term is zero). demo_sedan (m 1500 kg, lf 1.2 m, lr 1.5 m, L 2.7 m, C_r 130428 N/rad,
# ratio 16), speeds above 10 m/s, yaw rate below 0.7 rad/s:
#   steering  0.05 deg / 16 (same 0.1 deg grid in both)   x |dbeta/ddelta| <= lr/L < 1   0.0031 deg
#   a_y       0.0005 g + 0.005 m/s^2 = 0.0099 m/s^2       x m lf / (C_r L) = 0.0051 rad per m/s^2
#                                                                                          0.0029 deg
#   yaw rate  0.005 deg/s (same 0.01 grid)                x lr / v <= 0.15 s             0.0008 deg
#   speed     0.015625 + 0.005 km/h = 0.0057 m/s          x lr r / v^2 <= 0.0105 s/m     0.0034 deg
# Sum 0.0102 deg; doubled (the smoother's gain over its window may exceed the steady-state one):
# 0.02 deg.
add_test(NAME cli.input_map_second_layout_matches_text_drive
  COMMAND ${CMAKE_COMMAND}
    -DSIDESLIP=$<TARGET_FILE:sideslip>
    -DPYTHON=${SIDESLIP_FIXTURE_PYTHON3}
    -DVEHICLE=${CMAKE_SOURCE_DIR}/vehicles/demo_sedan.toml
    -DDBC=${CMAKE_CURRENT_SOURCE_DIR}/input_map/car_b.dbc
    -DMAP=${CMAKE_CURRENT_SOURCE_DIR}/input_map/car_b.toml
    -DLAYOUT=car_b
    -DBOUND_DEG=0.02
    -DSIDESLIP_DBC=${CMAKE_SOURCE_DIR}/dbc/sideslip.dbc
    -DSELF_MAP=${CMAKE_CURRENT_SOURCE_DIR}/input_map/sideslip_self.toml
    -DWORK=${CMAKE_CURRENT_BINARY_DIR}/input_map
    -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_input_map.cmake)
# The shipped Hyundai/Kia C-CAN layout (vehicles/can/hyundai_kia_generic.{dbc,toml}).
# Its bound, derived as car_b's above: yaw rate 0.01 deg/s (offset -40.95, on the same grid as
# dbc/sideslip.dbc) 0.0008 deg; a_y 0.01 m/s^2 (offset -10.23, same grid): 0.005 m/s^2 x 0.0051
# rad per m/s^2 = 0.0015 deg; steering 0.1 deg hand-wheel (same grid) 0.0031 deg; speed as car_b
# 0.0034 deg. Sum 0.0088 deg, doubled: 0.018 deg.
add_test(NAME cli.input_map_hyundai_layout_matches_text_drive
  COMMAND ${CMAKE_COMMAND}
    -DSIDESLIP=$<TARGET_FILE:sideslip>
    -DPYTHON=${SIDESLIP_FIXTURE_PYTHON3}
    -DVEHICLE=${CMAKE_SOURCE_DIR}/vehicles/demo_sedan.toml
    -DDBC=${CMAKE_SOURCE_DIR}/vehicles/can/hyundai_kia_generic.dbc
    -DMAP=${CMAKE_SOURCE_DIR}/vehicles/can/hyundai_kia_generic.toml
    -DLAYOUT=hyundai_kia_generic
    -DBOUND_DEG=0.018
    -DWORK=${CMAKE_CURRENT_BINARY_DIR}/input_map_hyundai
    -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_input_map.cmake)
# The shipped VW MQB layout (vehicles/can/vw_mqb.{dbc,toml}), AUTOSAR E2E profile 2
# on ESP_02, LWI_01 and ESP_21. Its bound, derived as car_b's above: a_y 0.01 g (not on the
# simulator's grid): 0.005 g + 0.005 m/s^2 = 0.054 m/s^2 x 0.0051 rad per m/s^2 = 0.0159 deg;
# steering 0.1 deg hand-wheel magnitude + sign (same grid) 0.0031 deg; yaw rate 0.01 deg/s
# magnitude + sign (same grid) 0.0008 deg; speed 0.01 km/h: 0.0028 m/s x 0.0105 s/m = 0.0017 deg.
# Sum 0.0215 deg, doubled: 0.043 deg.
add_test(NAME cli.input_map_vw_mqb_layout_matches_text_drive
  COMMAND ${CMAKE_COMMAND}
    -DSIDESLIP=$<TARGET_FILE:sideslip>
    -DPYTHON=${SIDESLIP_FIXTURE_PYTHON3}
    -DVEHICLE=${CMAKE_SOURCE_DIR}/vehicles/demo_sedan.toml
    -DDBC=${CMAKE_SOURCE_DIR}/vehicles/can/vw_mqb.dbc
    -DMAP=${CMAKE_SOURCE_DIR}/vehicles/can/vw_mqb.toml
    -DLAYOUT=vw_mqb
    -DBOUND_DEG=0.043
    -DWORK=${CMAKE_CURRENT_BINARY_DIR}/input_map_vw_mqb
    -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_input_map.cmake)
# The Stanford lap (vehicles/ferrari_250lm.toml) in both shipped layouts
# (tests/tools/cli_input_map_stanford.cmake): its 1.69 g leaves Hyundai's LAT_ACCEL (-10.23 ..
# 10.24 m/s^2) and VW's ESP_Querbeschleunigung (+-1.27 g); its 34 deg/s, 370 deg hand-wheel and
# 220 km/h fit both. convert flags the clipped samples (the qualifier, valid_signal, set to not
# valid) and the ECU rejects them: it holds the last accepted a_y while younger than its staleness
# limit (firmware/include/sideslip/firmware/sample_assembler.hpp: 30 ms at a 10 ms cycle, so
# HOLD_SAMPLES 2) and then the estimator drops the a_y factor. The reference is the text drive
# treated the same way (held values, then a_y 1000 m/s^2, beyond the input gate), so both runs use
# the same values and drop the same factors and differ only by quantisation. Bound, derived as car_b's above for
# the 250 LM (m 982 kg, lf 1.33 m, lr 1.07 m, L 2.40 m, C_r 1.2e5 N/rad, ratio 13.529) on the lap
# (speed >= 16.48 m/s, |r| <= 0.596 rad/s: dataset README and its files):
#   a_y sensitivity m lf / (C_r L) = 0.004535 rad per m/s^2; yaw rate lr / v <= 0.0649 s;
#   speed lr r / v^2 <= 0.002348 s/m; steering |dbeta/ddelta| <= lr/L < 1.
# Hyundai: steering 0.1 deg hand-wheel on dbc/sideslip.dbc's grid: 0.05 / 13.529 = 0.0037 deg;
#   a_y 0.01 m/s^2 (offset -10.23, same grid): 0.005 x 0.004535 = 0.0013 deg; yaw rate 0.01 deg/s
#   (offset -40.95, same grid): 0.005 x 0.0649 = 0.0003 deg; speed 0.03125 km/h wheels + 0.01 km/h:
#   0.0057 m/s x 0.002348 = 0.0008 deg. Sum 0.0061 deg, doubled: 0.013 deg (rounded up).
# VW: a_y 0.01 g (off the grid): 0.005 g + 0.005 m/s^2 = 0.054 m/s^2 x 0.004535 = 0.0140 deg;
#   steering 0.1 deg magnitude + sign (same grid) 0.0037 deg; yaw rate 0.0003 deg; speed 0.01 km/h
#   (same grid) 0.0014 m/s x 0.002348 = 0.0002 deg. Sum 0.0182 deg, doubled: 0.037 deg.
# Also: python-can's ASC and BLF copies give the same CSV, and (VW) profile-2 faults injected
# into ESP_02 (0x101) are rejected and counted.
# Registered whether or not the lap is there: without it the test fails and says so (the data
# is required, never a silent skip).
add_test(NAME cli.input_map_hyundai_stanford_lap_flags_clipped_and_matches_text
  COMMAND ${CMAKE_COMMAND}
    -DSIDESLIP=$<TARGET_FILE:sideslip>
    -DPYTHON=${SIDESLIP_FIXTURE_PYTHON3}
    -DCHECK=${CMAKE_CURRENT_SOURCE_DIR}/stanford_layout_check.py
    -DDATASET=${SIDESLIP_STANFORD_DIR}
    -DVEHICLE=${CMAKE_SOURCE_DIR}/vehicles/ferrari_250lm.toml
    -DDBC=${CMAKE_SOURCE_DIR}/vehicles/can/hyundai_kia_generic.dbc
    -DMAP=${CMAKE_SOURCE_DIR}/vehicles/can/hyundai_kia_generic.toml
    -DLAYOUT=hyundai_kia_generic
    -DAY_SIGNAL=LAT_ACCEL
    -DAY_SI_PER_UNIT=1
    -DBOUND_DEG=0.013
    -DHOLD_SAMPLES=2
    -DWORK=${CMAKE_CURRENT_BINARY_DIR}/stanford_hyundai
    -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_input_map_stanford.cmake)
add_test(NAME cli.input_map_vw_mqb_stanford_lap_flags_clipped_matches_text_counts_e2e
  COMMAND ${CMAKE_COMMAND}
    -DSIDESLIP=$<TARGET_FILE:sideslip>
    -DPYTHON=${SIDESLIP_FIXTURE_PYTHON3}
    -DCHECK=${CMAKE_CURRENT_SOURCE_DIR}/stanford_layout_check.py
    -DDATASET=${SIDESLIP_STANFORD_DIR}
    -DVEHICLE=${CMAKE_SOURCE_DIR}/vehicles/ferrari_250lm.toml
    -DDBC=${CMAKE_SOURCE_DIR}/vehicles/can/vw_mqb.dbc
    -DMAP=${CMAKE_SOURCE_DIR}/vehicles/can/vw_mqb.toml
    -DLAYOUT=vw_mqb
    -DAY_SIGNAL=ESP_Querbeschleunigung
    -DAY_SI_PER_UNIT=9.80665
    -DBOUND_DEG=0.037
    -DHOLD_SAMPLES=2
    -DE2E_ID=101
    -DWORK=${CMAKE_CURRENT_BINARY_DIR}/stanford_vw_mqb
    -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_input_map_stanford.cmake)
set_tests_properties(cli.input_map_hyundai_stanford_lap_flags_clipped_and_matches_text
  cli.input_map_vw_mqb_stanford_lap_flags_clipped_matches_text_counts_e2e
  PROPERTIES LABELS tools TIMEOUT 300)
add_test(NAME cli.input_map_bad_input_names_map_line_and_dbc
  COMMAND ${CMAKE_COMMAND}
    -DSIDESLIP=$<TARGET_FILE:sideslip>
    -DVEHICLE=${CMAKE_SOURCE_DIR}/vehicles/demo_sedan.toml
    -DDBC=${CMAKE_CURRENT_SOURCE_DIR}/input_map/car_b.dbc
    -DMAP=${CMAKE_CURRENT_SOURCE_DIR}/input_map/car_b.toml
    -DWORK=${CMAKE_CURRENT_BINARY_DIR}/input_map_bad
    -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_input_map_bad.cmake)
set_tests_properties(cli.input_map_second_layout_matches_text_drive
  cli.input_map_hyundai_layout_matches_text_drive cli.input_map_vw_mqb_layout_matches_text_drive
  cli.input_map_bad_input_names_map_line_and_dbc PROPERTIES LABELS tools)
