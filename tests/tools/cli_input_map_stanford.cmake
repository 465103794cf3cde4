# The Stanford lap (DATASET) through a car layout (DBC + MAP, named LAYOUT): `sideslip convert`
# encodes it, `sideslip estimate --log` decodes it; the bound and why are in
# tests/tools/CMakeLists.txt. CHECK is tests/tools/stanford_layout_check.py.
#  1. The lateral accelerations the layout cannot carry (AY_SIGNAL, AY_SI_PER_UNIT: SI per unit of
#     the signal) are flagged by convert (as many as CHECK counts from the dataset and the DBC's
#     SG_ line, > 0) and rejected by the ECU (rejected: signal), which holds the last accepted
#     value for HOLD_SAMPLES cycles and then drops it (status bit 4, kStatusLateralAccelRejected).
#     The reference is the text drive treated the same way (CHECK writes it): both must drop the
#     same rows, and their beta RMSEs agree within BOUND_DEG.
#  2. python-can's copies of the log as ASC and BLF give the same estimate (ASC: the same CSV;
#     BLF: the same but for its time base, below).
#  3. With E2E_ID (hex): profile-2 faults injected into that message's frames are rejected and
#     counted: rejected crc and counter repeated grow by exactly twice the injected ones (the
#     message carries two inputs).
file(REMOVE_RECURSE "${WORK}")
file(MAKE_DIRECTORY "${WORK}")
include("${CMAKE_CURRENT_LIST_DIR}/cli_run.cmake")
function(py what)
  execute_process(COMMAND "${PYTHON}" ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out
                  ERROR_VARIABLE err)
  message(STATUS "${what}: ${out}${err}")
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${what} failed (${rc})")
  endif()
  set(last_out "${out}" PARENT_SCOPE)
endfunction()
# The rejection counters of an `estimate --log` line.
function(counters out prefix)
  if(NOT out MATCHES "rejected: crc ([0-9]+), counter repeated ([0-9]+), counter jump ([0-9]+), length ([0-9]+), initializing ([0-9]+), signal ([0-9]+); e2e timeouts ([0-9]+)")
    message(FATAL_ERROR "no counters in: ${out}")
  endif()
  set(${prefix}_crc ${CMAKE_MATCH_1} PARENT_SCOPE)
  set(${prefix}_repeated ${CMAKE_MATCH_2} PARENT_SCOPE)
  set(${prefix}_jump ${CMAKE_MATCH_3} PARENT_SCOPE)
  set(${prefix}_length ${CMAKE_MATCH_4} PARENT_SCOPE)
  set(${prefix}_signal ${CMAKE_MATCH_6} PARENT_SCOPE)
  set(${prefix}_e2e_timeouts ${CMAKE_MATCH_7} PARENT_SCOPE)
endfunction()

# 1. Convert; the flagged samples, counted independently.
run(convert convert --dataset "${DATASET}" --dbc "${DBC}" --inputs "${MAP}" --vehicle "${VEHICLE}"
    --output "${WORK}/car.log")
if(NOT last_out MATCHES "flagged unusable \\(out of the layout's range\\): yaw_rate 0, lateral_accel ([0-9]+), steering_angle 0, speed 0\n")
  message(FATAL_ERROR "convert flagged other inputs, or clamped values it could not flag: ${last_out}")
endif()
set(flagged ${CMAKE_MATCH_1})
py(outside "${CHECK}" outside "${DATASET}" ayCG.txt "${DBC}" "${AY_SIGNAL}" "${AY_SI_PER_UNIT}"
   "${HOLD_SAMPLES}" "${WORK}/masked")
string(REGEX MATCH "outside ([0-9]+)" _ "${last_out}")
set(outside ${CMAKE_MATCH_1})
string(REGEX MATCH "dropped ([0-9]+)" _ "${last_out}")
set(dropped ${CMAKE_MATCH_1})
if(NOT flagged EQUAL outside OR flagged EQUAL 0)
  message(FATAL_ERROR "convert flagged ${flagged} lateral accelerations, ${outside} leave ${LAYOUT}'s range (must be equal and > 0)")
endif()

run(text estimate --dataset "${WORK}/masked" --vehicle "${VEHICLE}" --output "${WORK}/text.csv"
    --json "${WORK}/text.json")
run(car estimate --log "${WORK}/car.log" --dbc "${DBC}" --inputs "${MAP}" --vehicle "${VEHICLE}"
    --truth "${DATASET}" --output "${WORK}/car.csv" --json "${WORK}/car.json")
counters("${last_out}" car)
# Only the E2E start-up may reject other frames; each flagged sample is one rejected frame.
if(NOT car_crc EQUAL 0 OR NOT car_repeated EQUAL 0 OR NOT car_jump EQUAL 0
   OR NOT car_length EQUAL 0 OR NOT car_e2e_timeouts EQUAL 0 OR NOT car_signal EQUAL flagged)
  message(FATAL_ERROR "expected rejected signal ${flagged} and no E2E rejections: ${last_out}")
endif()
py(flags "${CHECK}" flags "${WORK}/text.csv" "${WORK}/car.csv" 4 "${dropped}")
file(READ "${WORK}/text.json" text_json)
file(READ "${WORK}/car.json" car_json)
string(JSON text_rmse GET "${text_json}" beta_rmse_deg whole)
string(JSON car_rmse GET "${car_json}" beta_rmse_deg whole)
py(rmse -c "import sys
a, b, bound = map(float, sys.argv[1:])
d = abs(a - b)
print(f'beta RMSE text (flagged samples unusable) {a:.6f} deg, ${LAYOUT} {b:.6f} deg, |difference| {d:.6f} deg, bound {bound} deg')
sys.exit(0 if d <= bound else 1)" "${text_rmse}" "${car_rmse}" "${BOUND_DEG}")

# 2. python-can's ASC and BLF copies: the same frames, so the same estimate. ASC keeps the time
#    base: the same CSV. python-can writes a pre-1990 BLF start time as zero (docs/logs.md), so the
#    BLF copy starts at 0 and cannot be matched with --truth: without it, the CSVs must be equal
#    but for t_s, shifted by the first frame's time (and ns truncated to us).
py(pycan_asc "${CHECK}" rewrite "${WORK}/car.log" "${WORK}/car_pycan.asc" asc)
run(car_asc estimate --log "${WORK}/car_pycan.asc" --dbc "${DBC}" --inputs "${MAP}"
    --vehicle "${VEHICLE}" --truth "${DATASET}" --output "${WORK}/car_pycan_asc.csv")
same_file("${WORK}/car.csv" "${WORK}/car_pycan_asc.csv"
  "python-can's ASC copy of the ${LAYOUT} log gave another estimate")
py(pycan_blf "${CHECK}" rewrite "${WORK}/car.log" "${WORK}/car_pycan.blf" blf)
run(car_untimed estimate --log "${WORK}/car.log" --dbc "${DBC}" --inputs "${MAP}"
    --vehicle "${VEHICLE}" --output "${WORK}/car_untimed.csv")
run(car_blf estimate --log "${WORK}/car_pycan.blf" --dbc "${DBC}" --inputs "${MAP}"
    --vehicle "${VEHICLE}" --output "${WORK}/car_pycan_blf.csv")
py(blf_same "${CHECK}" sametimes "${WORK}/car.log" "${WORK}/car_untimed.csv"
   "${WORK}/car_pycan_blf.csv")

# 3. Profile-2 faults.
if(NOT E2E_ID)
  return()
endif()
py(inject "${CHECK}" inject "${WORK}/car.log" "${WORK}/faulty.log" "${E2E_ID}")
string(REGEX MATCH "crc ([0-9]+) repeated ([0-9]+)" _ "${last_out}")
math(EXPR want_crc "2 * ${CMAKE_MATCH_1}")
math(EXPR want_repeated "2 * ${CMAKE_MATCH_2}")
run(faulty estimate --log "${WORK}/faulty.log" --dbc "${DBC}" --inputs "${MAP}"
    --vehicle "${VEHICLE}" --truth "${DATASET}" --output "${WORK}/faulty.csv")
counters("${last_out}" faulty)
if(NOT faulty_crc EQUAL want_crc OR NOT faulty_repeated EQUAL want_repeated)
  message(FATAL_ERROR "expected rejected crc ${want_crc}, counter repeated ${want_repeated}: ${last_out}")
endif()
message(STATUS "injected faults rejected and counted: crc ${faulty_crc}, counter repeated ${faulty_repeated}")
