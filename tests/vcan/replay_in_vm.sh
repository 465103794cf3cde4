#!/usr/bin/env bash
# Live part of replay_through_vcan.sh, run with vcan0 up (natively or in the VM).
# Each scenario: candump captures vcan0, sideslip-ecu runs on it, sideslip
# replay sends a log; captures and the ECU's stderr land in WORK for checking.
# The ECU's silence fallback (stepping by the clock when no frame arrives) is
# set to 2 s: under emulation the sender can stall for more than the default
# 100 ms, which is a property of the VM, not of the bus.
set -uo pipefail
work=$1 sideslip=$2 ecu=$3 vehicle=$4 ecu_vw=${5:-} nl_vehicle=${6:-}
ip link set up vcan0 2>/dev/null || true
# Receive buffers large enough for a whole lap sent at --max (SO_RCVBUF is capped by this).
sysctl -q -w net.core.rmem_max=268435456 || echo "replay_in_vm: cannot raise rmem_max" >&2
# vcan loops frames back through the per-CPU backlog (default 1000): a --max burst overflows it.
sysctl -q -w net.core.netdev_max_backlog=262144 || echo "replay_in_vm: cannot raise backlog" >&2

# Captures go to local disk first: a capture written over 9p stalls candump.
cap_dir=$(mktemp -d)
# start NAME [ECU [VEHICLE [ARGS...]]]: capture and ECU (default: the dbc/sideslip.dbc build on
# $vehicle) for NAME; ARGS go to the ECU.
start() {
  local prog=${2:-$ecu} veh=${3:-$vehicle}
  local -a extra=("${@:4}")
  candump -L -r 268435456 vcan0 >"$cap_dir/$1.capture.log" 2>"$work/$1.candump.err" &
  cap=$!
  "$prog" --iface vcan0 --vehicle "$veh" --prior-mode marginal --lag 0 \
    --rcvbuf 268435456 --silence-timeout-ms 2000 "${extra[@]}" 2>"$work/$1.ecu.err" &
  ecu_pid=$!
  for _ in $(seq 100); do  # until the ECU listens
    grep -q "running on" "$work/$1.ecu.err" 2>/dev/null && break
    sleep 0.1
  done
  sleep 0.5
}
stop() {  # after the ECU has drained its receive queue (its counters stop moving)
  local prev=-1 cur
  for _ in $(seq 1200); do
    kill -USR1 "$ecu_pid"
    sleep 0.5
    cur=$(grep -o 'received [0-9]*' "$work/$1.ecu.err" | tail -n 1)
    [[ "$cur" == "$prev" ]] && break
    prev=$cur
  done
  kill -TERM "$ecu_pid"; wait "$ecu_pid"; echo "ecu_rc=$?" >>"$work/$1.ecu.err"
  # candump writes text and falls behind at --max: its socket still queues frames when the ECU
  # is done. Stop it only when its capture has stopped growing (else the tail is lost).
  local size=-1 now
  for _ in $(seq 1200); do
    sleep 0.5
    now=$(stat -c %s "$cap_dir/$1.capture.log")
    [[ "$now" == "$size" ]] && break
    size=$now
  done
  kill -TERM "$cap" 2>/dev/null; wait "$cap" 2>/dev/null
  cp "$cap_dir/$1.capture.log" "$work/"
  { cat /proc/net/softnet_stat; ip -s link show vcan0; } >"$work/$1.netstat.txt" 2>&1
}

# 1. The log's own timing.
start excerpt
"$sideslip" replay "$work/excerpt.log" --iface vcan0 >"$work/excerpt.replay.txt" 2>&1
stop excerpt
# 2. As fast as possible, the whole lap.
start lap
"$sideslip" replay "$work/lap.log" --iface vcan0 --max >"$work/lap.replay.txt" 2>&1
stop lap
# 3. Faults: yaw rate silent for 0.5 s, bad-CRC and repeated-counter frames.
start faults
"$sideslip" replay "$work/faults.log" --iface vcan0 --speed 2 >"$work/faults.replay.txt" 2>&1
stop faults
# 4. can-utils' canplayer accepts our log (frames checked against the log).
candump -L -r 268435456 vcan0 >"$cap_dir/canplayer.capture.log" 2>/dev/null &
cap=$!
sleep 0.5
canplayer -I "$work/excerpt.log" vcan0=can0 >"$work/canplayer.txt" 2>&1
echo "canplayer_rc=$?" >>"$work/canplayer.txt"
sleep 0.5
kill -TERM "$cap" 2>/dev/null; wait "$cap" 2>/dev/null
cp "$cap_dir/canplayer.capture.log" "$work/"
# 5. vcan0 deleted and re-created mid-run.
start iface
"$sideslip" replay "$work/excerpt.log" --iface vcan0 --speed 2 >"$work/iface.replay.txt" 2>&1 &
rp=$!
sleep 3
kill -USR1 "$ecu_pid"; sleep 0.3
ip link del vcan0
sleep 1
ip link add dev vcan0 type vcan && ip link set up vcan0
sleep 0.5
kill -USR1 "$ecu_pid"; sleep 3
kill -USR1 "$ecu_pid"; sleep 0.3
wait "$rp"; echo "replay_rc=$?" >>"$work/iface.replay.txt"
stop iface
# 6. The VW-MQB-layout ECU build on the lap's first 20 s in that layout.
if [[ -n $ecu_vw ]]; then
  start vw "$ecu_vw"
  "$sideslip" replay "$work/vw.log" --iface vcan0 >"$work/vw.replay.txt" 2>&1
  stop vw
fi
# 7. The blend as the ECU's estimator, on the excerpt at twice its speed.
if [[ -n $nl_vehicle ]]; then
  start blend "$ecu" "$nl_vehicle" --estimator blend
  "$sideslip" replay "$work/blend.log" --iface vcan0 --speed 2 >"$work/blend.replay.txt" 2>&1
  stop blend
fi
exit 0
