#!/usr/bin/env bash
# The converted Stanford lap replayed through vcan into sideslip-ecu.
# Host part: prepares the logs and the offline reference (sideslip estimate
# --log, the same firmware application), runs the live part through
# scripts/vcan-run (natively or in the VM), then checks the assertions with
# check_replay.py. Any failed assertion fails the test.
#
# With SIDESLIP_ECU_VW (sideslip-ecu built with the VW MQB car layout), also the lap's first 20 s
# in that layout through it, against `sideslip estimate --log --inputs`.
#
# Usage: replay_through_vcan.sh SOURCE_DIR SIDESLIP SIDESLIP_ECU WORK_DIR DATASET_DIR [SIDESLIP_ECU_VW]
set -euo pipefail
src=$1 sideslip=$2 ecu=$3 work=$4 data=$5 ecu_vw=${6:-}
vw_dbc=$src/vehicles/can/vw_mqb.dbc vw_map=$src/vehicles/can/vw_mqb.toml
vehicle=$src/vehicles/ferrari_250lm.toml
nl_vehicle=$src/vehicles/ferrari_250lm_nonlinear.toml  # the blend's: [nonlinear] (tyre_mu), [blend]
dbc=$src/dbc/sideslip.dbc
py=/usr/bin/python3
if [[ ! -f $data/t.txt ]]; then
  echo "replay_through_vcan: Stanford data missing at $data" >&2
  exit 1  # required: the assertions are about this lap
fi
rm -rf "$work"
mkdir -p "$work"
"$sideslip" convert --dataset "$data" --dbc "$dbc" --vehicle "$vehicle" --output "$work/lap.log"
if [[ -n $ecu_vw ]]; then
  "$sideslip" convert --dataset "$data" --dbc "$vw_dbc" --inputs "$vw_map" --vehicle "$vehicle" \
    --output "$work/vw_lap.log"
fi
"$py" "$src/tests/vcan/check_replay.py" make-logs "$work"
if [[ -n $ecu_vw ]]; then
  "$sideslip" estimate --log "$work/vw.log" --dbc "$vw_dbc" --inputs "$vw_map" --vehicle "$vehicle" \
    --prior-mode marginal --transmit-lag 0 --output "$work/vw.offline.csv" \
    --output-log "$work/vw.offline.log" >"$work/vw.offline.txt"
fi
# --lag 0: the CSV's rows are the transmitted steps' own (their status: the monitor's flags).
for name in excerpt lap faults; do
  "$sideslip" estimate --log "$work/$name.log" --dbc "$dbc" --vehicle "$vehicle" \
    --prior-mode marginal --lag 0 --transmit-lag 0 --output "$work/$name.offline.csv" \
    --output-log "$work/$name.offline.log" >"$work/$name.offline.txt"
done
# The blend as the application's estimator (sideslip-ecu --estimator blend; lag 0 only).
"$sideslip" estimate --log "$work/blend.log" --dbc "$dbc" --vehicle "$nl_vehicle" --estimator blend \
  --output "$work/blend.offline.csv" --output-log "$work/blend.offline.log" >"$work/blend.offline.txt"
SIDESLIP_VCAN_WRITABLE=$work SIDESLIP_VCAN_TIMEOUT=${SIDESLIP_VCAN_TIMEOUT:-900} \
  SIDESLIP_VCAN_VM_MEM=${SIDESLIP_VCAN_VM_MEM:-2048} \
  "$src/scripts/vcan-run" -- "$src/tests/vcan/replay_in_vm.sh" "$work" "$sideslip" "$ecu" "$vehicle" "$ecu_vw" "$nl_vehicle"
"$py" "$src/tests/vcan/check_replay.py" check "$work"
