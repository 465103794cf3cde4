# sideslip convert / estimate --inputs on another bus layout (DBC + MAP, named LAYOUT): a simulated
# lap is converted into that layout and estimated from it; its beta RMSE must equal the text
# drive's (estimate --dataset) within BOUND_DEG, derived in tests/tools/CMakeLists.txt. With
# SELF_MAP, also dbc/sideslip.dbc through its own signals against the generated codec's path.
file(REMOVE_RECURSE "${WORK}")
include("${CMAKE_CURRENT_LIST_DIR}/cli_run.cmake")
# A float check in Python (CMake has integer math only): fails with `why` unless the code exits 0.
function(check why code)
  execute_process(COMMAND "${PYTHON}" -c "import sys\n${code}" ${ARGN} RESULT_VARIABLE rc
                  OUTPUT_VARIABLE out)
  message(STATUS "${out}")
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${why}: ${out}")
  endif()
endfunction()
run(simulate simulate --vehicle "${VEHICLE}" --manoeuvre lap --duration-s 60
    --output "${WORK}/sim")
# The bound's derivation assumes speeds above 10 m/s and |yaw rate| below 0.7 rad/s.
check("the simulated lap leaves the bound's assumptions"
  "v = [float(x) for x in open(sys.argv[1])]; r = [abs(float(x)) for x in open(sys.argv[2])]; print(f'speed >= {min(v)} m/s, |yaw rate| <= {max(r)} rad/s'); sys.exit(0 if min(v) > 10 and max(r) < 0.7 else 1)"
  "${WORK}/sim/vx.txt" "${WORK}/sim/yawRate.txt")
run(text estimate --dataset "${WORK}/sim" --vehicle "${VEHICLE}" --output "${WORK}/text.csv"
    --json "${WORK}/text.json")
run(convert convert --dataset "${WORK}/sim" --dbc "${DBC}" --inputs "${MAP}"
    --vehicle "${VEHICLE}" --output "${WORK}/car.log")
if(last_out MATCHES "clamped")
  message(FATAL_ERROR "the simulated lap left ${LAYOUT}'s range: ${last_out}")
endif()
run(car estimate --log "${WORK}/car.log" --dbc "${DBC}" --inputs "${MAP}" --vehicle "${VEHICLE}"
    --truth "${WORK}/sim" --output "${WORK}/car.csv" --json "${WORK}/car.json")
# Only the E2E start-up (min good frames) may reject transcoded frames.
if(NOT last_out MATCHES "rejected: crc 0, counter repeated 0, counter jump 0, length 0, initializing [0-9]+, signal 0; e2e timeouts 0 ")
  message(FATAL_ERROR "the ECU rejected transcoded frames: ${last_out}")
endif()
file(READ "${WORK}/text.json" text_json)
file(READ "${WORK}/car.json" car_json)
string(JSON text_rmse GET "${text_json}" beta_rmse_deg whole)
string(JSON car_rmse GET "${car_json}" beta_rmse_deg whole)
check("beta RMSE through ${LAYOUT} differs from the text drive's beyond the bound"
  "a, b, bound = map(float, sys.argv[1:]); d = abs(a - b); print(f'beta RMSE text {a:.6f} deg, ${LAYOUT} {b:.6f} deg, |difference| {d:.6f} deg, bound {bound} deg'); sys.exit(0 if d <= bound else 1)"
  "${text_rmse}" "${car_rmse}" "${BOUND_DEG}")
# The same log rewritten as Vector ASC (read_log chooses by content) gives the same CSV.
run(asc log "${WORK}/car.log" --to asc -o "${WORK}/car.asc")
run(car_asc estimate --log "${WORK}/car.asc" --dbc "${DBC}" --inputs "${MAP}"
    --vehicle "${VEHICLE}" --truth "${WORK}/sim" --output "${WORK}/car_asc.csv")
same_file("${WORK}/car.csv" "${WORK}/car_asc.csv" "the ASC copy of the ${LAYOUT} log gave another estimate")
if(NOT SELF_MAP)
  return()
endif()
# dbc/sideslip.dbc through its own signals as a map (the run-time codec) gives the same CSV, byte
# for byte, as the generated codec's path.
run(own_layout convert --dataset "${WORK}/sim" --dbc "${SIDESLIP_DBC}" --vehicle "${VEHICLE}"
    --output "${WORK}/own.log")
run(generated estimate --log "${WORK}/own.log" --dbc "${SIDESLIP_DBC}" --vehicle "${VEHICLE}"
    --truth "${WORK}/sim" --output "${WORK}/own_generated.csv")
run(runtime estimate --log "${WORK}/own.log" --dbc "${SIDESLIP_DBC}" --inputs "${SELF_MAP}"
    --vehicle "${VEHICLE}" --truth "${WORK}/sim" --output "${WORK}/own_runtime.csv")
same_file("${WORK}/own_generated.csv" "${WORK}/own_runtime.csv"
  "the self map's run-time path differs from the generated codec's")
