#!/usr/bin/python3
"""Builds the logs for replay_through_vcan.sh and checks its results.

make-logs WORK: from WORK/lap.log (sideslip convert of the Stanford lap) write
  excerpt.log (first 20 s) and faults.log (the excerpt with the yaw rate silent
  for 0.5 s, bad-CRC copies and repeated-counter duplicates inserted).
check WORK: every assertion of the vcan replay; prints the measured figures.
"""
import re
import sys

LINE = re.compile(r"^\((\d+)\.(\d+)\) (\S+) ([0-9A-Fa-f]+)#([0-9A-Fa-f]*)$")
OUT_ID = "3E0"
YAW_ID = "130"
failures = []


def parse(path):
    frames = []
    with open(path) as f:
        for line in f:
            m = LINE.match(line.strip())
            if m:
                us = int(m.group(1)) * 1_000_000 + int(m.group(2).ljust(6, "0")[:6])
                frames.append((us, m.group(3), m.group(4).upper(), m.group(5).upper()))
    return frames


def fmt(frame):
    us, iface, ident, data = frame
    return "(%010d.%06d) %s %s#%s\n" % (us // 1_000_000, us % 1_000_000, iface, ident, data)


def write(path, frames):
    with open(path, "w") as f:
        f.writelines(fmt(x) for x in frames)


def make_logs(work):
    lap = parse(work + "/lap.log")
    t0 = lap[0][0]
    excerpt = [x for x in lap if x[0] < t0 + 20_000_000]
    write(work + "/excerpt.log", excerpt)
    write(work + "/blend.log", excerpt)  # the same frames into sideslip-ecu --estimator blend
    try:  # the lap in the VW MQB layout (vw_lap.log), for the VW-layout ECU build
        vw = parse(work + "/vw_lap.log")
        write(work + "/vw.log", [x for x in vw if x[0] < vw[0][0] + 20_000_000])
    except FileNotFoundError:
        pass
    faults, bad, dup = [], 0, 0
    gap = (t0 + 5_000_000, t0 + 5_500_000)
    for i, x in enumerate(excerpt):
        if x[2] == YAW_ID and gap[0] <= x[0] < gap[1]:
            continue
        faults.append(x)
        if x[0] > t0 + 2_000_000 and i % 50 == 0:
            data = bytearray.fromhex(x[3])
            data[3] ^= 0x5A
            faults.append((x[0] + 100, x[1], x[2], data.hex().upper()))
            bad += 1
        elif x[0] > t0 + 2_000_000 and i % 70 == 0:
            faults.append((x[0] + 100, x[1], x[2], x[3]))
            dup += 1
    write(work + "/faults.log", faults)
    with open(work + "/faults.meta", "w") as f:
        f.write("%d %d %d %d\n" % (bad, dup, gap[0], gap[1]))


def check(cond, what):
    print(("ok   " if cond else "FAIL ") + what)
    if not cond:
        failures.append(what)


def counters(path):
    lines = [l for l in open(path) if "counters:" in l and "received" in l]
    return [dict((k, int(v)) for k, v in re.findall(r"([a-z_]+) (\d+)", l)) for l in lines]


def outputs(frames):
    return [x for x in frames if x[2] == OUT_ID]


def compare(work, name, frames_per_input=None):
    """frames_per_input: ID -> frames of dbc/sideslip.dbc the ECU's car layout makes of one frame
    of that ID (the application counts those); None: the log is in dbc/sideslip.dbc."""
    log = parse(work + "/%s.log" % name)
    cap = parse(work + "/%s.capture.log" % name)
    live = outputs(cap)
    offline = outputs(parse(work + "/%s.offline.log" % name))
    inputs = [x for x in cap if x[2] != OUT_ID]
    check(len(inputs) == len(log), "%s: candump saw every input frame (%d of %d)"
          % (name, len(inputs), len(log)))
    c = counters(work + "/%s.ecu.err" % name)
    expect = len(log) if frames_per_input is None else sum(
        frames_per_input.get(x[2], 0) for x in log)
    check(bool(c) and c[-1]["received"] == expect,
          "%s: the ECU received every input frame (%s of %d)"
          % (name, c[-1]["received"] if c else "?", expect))
    # After the log ends the bus is silent: the ECU goes on stepping by its clock
    # and must say its estimate is not usable (EstimateState 2); before that, every
    # output must equal the offline run.
    head, tail = live[:len(offline)], live[len(offline):]
    same = [a[3] for a in head] == [b[3] for b in offline]
    check(len(offline) > 0 and same,
          "%s: output frames equal the offline run bit for bit (%d compared, %d live in all)"
          % (name, len(offline), len(live)))
    check(all((bytearray.fromhex(x[3])[1] >> 4) & 3 == 2 for x in tail[10:]),
          "%s: after the log, on a silent bus, outputs say not usable (%d outputs)"
          % (name, len(tail)))
    if not same:
        for i, (a, b) in enumerate(zip(head, offline)):
            if a[3] != b[3]:
                print("     first difference at output %d: live %s offline %s" % (i, a[3], b[3]))
                break
    return cap, live, c


def mismatch_flags(path):
    """The offline run's model_mismatch bit (2048) per output: its CSV (--lag 0, as the frames)
    has one row per output frame, with that step's status."""
    with open(path) as f:
        column = next(f).strip().split(",").index("status")
        return [(int(line.split(",")[column]) & 2048) != 0 for line in f if line.strip()]


def percentile(values, p):
    v = sorted(values)
    return v[min(len(v) - 1, int(round(p / 100.0 * (len(v) - 1))))]


def main_check(work):
    cap, live, _ = compare(work, "excerpt")
    # Latency: from the trigger (yaw-rate) frame to the output frame it caused.
    lat, last_yaw = [], None
    for x in cap:
        if x[2] == YAW_ID:
            last_yaw = x[0]
        elif x[2] == OUT_ID and last_yaw is not None:
            lat.append(x[0] - last_yaw)
            last_yaw = None
    if lat:
        print("latency trigger -> output (log rate): p50 %d us, p99 %d us, max %d us, n=%d"
              % (percentile(lat, 50), percentile(lat, 99), max(lat), len(lat)))
    check(len(lat) > 1000, "latency measured on %d outputs" % len(lat))
    compare(work, "lap")
    rate = re.search(r"([0-9.]+) frames/s", open(work + "/lap.replay.txt").read())
    print("replay --max: %s frames/s" % (rate.group(1) if rate else "?"))
    # Faults.
    _, live, c = compare(work, "faults")
    bad, dup, g0, g1 = map(int, open(work + "/faults.meta").read().split())
    check(bool(c) and c[-1]["crc"] == bad, "faults: %d bad-CRC frames rejected and counted (%s)"
          % (bad, c[-1]["crc"] if c else "?"))
    check(bool(c) and c[-1]["counter_repeated"] == dup,
          "faults: %d repeated-counter frames rejected and counted (%s)"
          % (dup, c[-1]["counter_repeated"] if c else "?"))
    off = outputs(parse(work + "/faults.offline.log"))
    # Output times come from the offline run (the log's clock); state bits from the frames.
    def state(x):
        return (bytearray.fromhex(x[3])[1] >> 4) & 3
    def yaw_stale(x):
        return (bytearray.fromhex(x[3])[7] >> 4) & 1
    # The consistency monitor may flag a sample anywhere (model_mismatch: not usable, state 2);
    # those outputs are the offline run's flagged ones, and only they may say 2.
    flags = mismatch_flags(work + "/faults.offline.csv")
    check(len(flags) == len(off), "faults: one offline CSV row per output (%d rows, %d outputs)"
          % (len(flags), len(off)))
    flagged = {x[0] for x, m in zip(off, flags) if m}
    def usable_or_flagged(x, usable_state):
        return state(x) == usable_state or (state(x) == 2 and x[0] in flagged)
    during = [x for x in off if g0 + 40_000 <= x[0] < g1]
    after = [x for x in off if x[0] >= g1 + 100_000]
    check(bool(during) and all(usable_or_flagged(x, 1) and yaw_stale(x) for x in during),
          "faults: degraded with the yaw rate stale while it is silent (%d outputs, %d of them "
          "flagged by the monitor)" % (len(during), sum(x[0] in flagged for x in during)))
    first_stale = next((x[0] for x in off if x[0] >= g0 and yaw_stale(x)), None)
    check(first_stale is not None and first_stale - g0 <= 40_000,
          "faults: degraded within the staleness limit (%s us after the last yaw frame window)"
          % (None if first_stale is None else first_stale - g0))
    check(bool(after) and all(usable_or_flagged(x, 0) for x in after),
          "faults: valid again after recovery (%d outputs; not usable only where the monitor "
          "flags: %d)" % (len(after), sum(state(x) == 2 for x in after)))
    # canplayer (can-utils) replays our log: the same frames on the bus, in order.
    played = parse(work + "/canplayer.capture.log")
    log = parse(work + "/excerpt.log")
    check("canplayer_rc=0" in open(work + "/canplayer.txt").read()
          and [(x[2], x[3]) for x in played] == [(x[2], x[3]) for x in log],
          "canplayer: accepted our log and put the same %d frames on vcan0 (%d seen)"
          % (len(log), len(played)))
    # sideslip-ecu --estimator blend on the excerpt: its outputs equal `sideslip estimate --log
    # --estimator blend` bit for bit, and they are not the fixed-lag smoother's.
    _, blend_live, _ = compare(work, "blend")
    check("estimator blend" in open(work + "/blend.ecu.err").read(),
          "blend: the ECU says it runs the blend")
    fgls_off = outputs(parse(work + "/excerpt.offline.log"))
    blend_off = outputs(parse(work + "/blend.offline.log"))
    differ = sum(a[3] != b[3] for a, b in zip(fgls_off, blend_off))
    check(len(blend_off) == len(fgls_off) and differ > len(blend_off) // 2,
          "blend: its frames differ from the fixed-lag smoother's on %d of %d outputs"
          % (differ, len(blend_off)))
    # Interface deleted and re-created.
    err = open(work + "/iface.ecu.err").read()
    check("interface lost" in err, "iface: the ECU reported the lost interface")
    check("interface back, resumed" in err, "iface: the ECU reported that it resumed")
    c = counters(work + "/iface.ecu.err")
    check(len(c) >= 3 and c[2]["transmitted"] > c[1]["transmitted"] > 0,
          "iface: transmitting again after the interface returned (%s)"
          % [x.get("transmitted") for x in c])
    # The VW-MQB-layout ECU build (firmware/car_bus.hpp on the generated car layout) on the lap's
    # first 20 s in that layout: its outputs equal `sideslip estimate --log --inputs` bit for bit.
    # ESP_02 (0x101) carries yaw rate and lateral acceleration: two application frames each.
    import os
    if os.path.exists(work + "/vw.log"):
        compare(work, "vw", {"101": 2, "086": 1, "86": 1, "0FD": 1, "FD": 1})
        c = counters(work + "/vw.ecu.err")
        check(bool(c) and c[-1]["crc"] == 0 and c[-1]["counter_jump"] == 0,
              "vw: no E2E rejection on the clean VW log (crc %s, counter_jump %s)"
              % (c[-1]["crc"] if c else "?", c[-1]["counter_jump"] if c else "?"))
    else:
        check(False, "vw: the VW-layout run is missing (replay_through_vcan.sh ECU_VW)")
    if failures:
        print("%d passed, %d failed" % (0, len(failures)))
        sys.exit(1)


if __name__ == "__main__":
    if sys.argv[1] == "make-logs":
        make_logs(sys.argv[2])
    else:
        main_check(sys.argv[2])
