#!/usr/bin/env python3
"""Independent checks for the Stanford lap through a car layout (tests/tools/cli_input_map_stanford.cmake).

  outside DATASET FILE DBC SIGNAL SI_PER_UNIT HOLD OUT_DIR
      The samples of DATASET/FILE (SI, one a line) whose raw value in DBC signal SIGNAL (the
      value in the signal's unit is SI / SI_PER_UNIT) falls outside the signal's [min|max], read
      from the SG_ line with a regular expression (not the project's parser) and rounded half away
      from zero as a CAN encoder does. Prints "outside N" and "held H dropped D". OUT_DIR gets the
      drive as the ECU uses it once those samples are rejected: for up to HOLD samples after the
      last accepted one its value is held (the ECU's staleness limit), later ones are 1000
      (beyond every vehicle file's input gate, so the estimator drops them, as it drops the
      ECU's stale NaN).
  flags CSV_A CSV_B BIT EXPECTED
      The rows of two estimate CSVs whose status has BIT set must be the same rows, EXPECTED many.
  rewrite LOG OUT FORMAT
      python-can (Debian 4.1) reads the candump LOG and writes it as FORMAT (asc, blf).
  sametimes LOG CSV_A CSV_B
      CSV_B, estimated from a copy of LOG whose times start at 0 (python-can's BLF of a pre-1990
      log, docs/logs.md), equals CSV_A in every column but t_s, which is CSV_A's minus LOG's
      first frame time and 0 or 1 us less (the copy's ns times truncated to us).
  inject LOG OUT ID
      Writes LOG to OUT with profile-2 faults in the frames of ID (hex): one data bit flipped
      (bit 4 of byte 5, covered by the CRC) in every 97th, and every 89th (not after a flipped
      one) replaced by the previous frame of ID (the sender repeated it: same counter, valid
      CRC). Prints "crc N repeated M".
"""
import math
import os
import re
import shutil
import sys


def round_half_away(x):
    return math.floor(x + 0.5) if x >= 0 else -math.floor(-x + 0.5)


def dbc_signal(dbc, name):
    pat = re.compile(
        r"^\s*SG_\s+" + re.escape(name) +
        r"\s*:\s*(\d+)\|(\d+)@([01])([+-])\s*\(([^,]+),([^)]+)\)\s*\[([^|]+)\|([^\]]+)\]")
    with open(dbc, encoding="latin-1") as f:
        for line in f:
            m = pat.match(line)
            if m:
                return {"factor": float(m.group(5)), "offset": float(m.group(6)),
                        "min": float(m.group(7)), "max": float(m.group(8))}
    sys.exit(f"{dbc}: no signal {name}")


def outside(dataset, name_of_file, dbc, name, si_per_unit, hold, out_dir):
    s = dbc_signal(dbc, name)
    raw_lo = round_half_away((s["min"] - s["offset"]) / s["factor"])
    raw_hi = round_half_away((s["max"] - s["offset"]) / s["factor"])
    values = [float(x) for x in open(os.path.join(dataset, name_of_file), encoding="ascii")]
    out = set()
    for k, x in enumerate(values):
        raw = round_half_away((x / si_per_unit - s["offset"]) / s["factor"])
        if raw < raw_lo or raw > raw_hi:
            out.add(k)
    print(f"{name}: raw range {raw_lo}..{raw_hi} ({s['min']} .. {s['max']}); {len(values)} samples,"
          f" SI {min(values):.4f} .. {max(values):.4f}")
    print(f"outside {len(out)}")
    os.makedirs(out_dir, exist_ok=True)
    for f in os.listdir(dataset):
        if f.endswith(".txt") and f != name_of_file:
            shutil.copyfile(os.path.join(dataset, f), os.path.join(out_dir, f))
    # The ECU holds the last accepted value of a rejected signal while it is younger than the
    # staleness limit (hold samples); after that the signal is NaN and the estimator drops it.
    held = dropped = 0
    last_good = None
    with open(os.path.join(out_dir, name_of_file), "w", encoding="ascii") as f:
        for k, x in enumerate(values):
            if k not in out:
                last_good = k
                f.write(f"{x!r}\n")
            elif last_good is not None and k - last_good <= hold:
                held += 1
                f.write(f"{values[last_good]!r}\n")
            else:
                dropped += 1
                f.write("1000\n")
    print(f"held {held} dropped {dropped}")
    return 0


def flagged_rows(csv, bit):
    rows = set()
    with open(csv, encoding="ascii") as f:
        header = f.readline().strip().split(",")
        col = header.index("status")
        for k, line in enumerate(f):
            if int(line.split(",")[col]) & (1 << bit):
                rows.add(k)
    return rows


def flags(csv_a, csv_b, bit, expected):
    a = flagged_rows(csv_a, bit)
    b = flagged_rows(csv_b, bit)
    print(f"status bit {bit}: {len(a)} rows in {csv_a}, {len(b)} in {csv_b}, "
          f"{len(a ^ b)} differ, expected {expected}")
    return 0 if a == b and len(a) == expected else 1


def sametimes(log, csv_a, csv_b):
    """csv_b (from a copy of log that starts at time 0) equals csv_a in every column but t_s,
    and its t_s is csv_a's minus log's first frame time, 0 or 1 us less (ns truncated to us)."""
    first = open(log, encoding="ascii").readline()
    t0_us = int(re.match(r"^\((\d+)\.(\d{6})\)", first).expand(r"\1\2"))
    a = open(csv_a, encoding="ascii").read().splitlines()
    b = open(csv_b, encoding="ascii").read().splitlines()
    if len(a) != len(b) or a[0] != b[0]:
        print(f"{len(a)} and {len(b)} lines, headers {a[0]!r} / {b[0]!r}")
        return 1
    shifts = {}
    for k, (x, y) in enumerate(zip(a[1:], b[1:])):
        xt, xr = x.split(",", 1)
        yt, yr = y.split(",", 1)
        if xr != yr:
            print(f"row {k}: {x!r} != {y!r}")
            return 1
        d = round(float(xt) * 1e6) - t0_us - round(float(yt) * 1e6)
        shifts[d] = shifts.get(d, 0) + 1
    print(f"{len(a) - 1} rows equal but t_s; t_s shifted by {t0_us} us plus (us: rows) {shifts}")
    return 0 if set(shifts) <= {0, 1} else 1


def rewrite(log, out, fmt):
    import can  # Debian python3-can 4.1

    writer = {"asc": can.ASCWriter, "blf": can.BLFWriter}[fmt]
    n = 0
    with writer(out) as w:
        for m in can.CanutilsLogReader(log):
            w.on_message_received(m)
            n += 1
    print(f"python-can: {n} frames -> {out}")
    return 0


def inject(log, out, ident):
    lines = open(log, encoding="ascii").read().splitlines()
    crc = rep = seen = 0
    prev = None
    prev_corrupt = False
    res = []
    for line in lines:
        m = re.match(r"^(\(\d+\.\d+\))\s+(\S+)\s+([0-9A-Fa-f]+)#([0-9A-Fa-f]*)$", line)
        if not m or int(m.group(3), 16) != ident:
            res.append(line)
            continue
        seen += 1
        data = bytearray.fromhex(m.group(4))
        corrupt = seen % 97 == 0
        if corrupt:
            data[5] ^= 0x10
            crc += 1
        elif seen % 89 == 0 and prev is not None and not prev_corrupt:
            data = bytearray(prev)
            rep += 1
        res.append(f"{m.group(1)} {m.group(2)} {m.group(3)}#{data.hex().upper()}")
        prev = bytes(data)
        prev_corrupt = corrupt
    open(out, "w", encoding="ascii").write("\n".join(res) + "\n")
    print(f"{seen} frames of 0x{ident:X}: crc {crc} repeated {rep}")
    return 0 if crc > 0 and rep > 0 else 1


def main(argv):
    if len(argv) == 9 and argv[1] == "outside":
        return outside(argv[2], argv[3], argv[4], argv[5], float(argv[6]), int(argv[7]), argv[8])
    if len(argv) == 6 and argv[1] == "flags":
        return flags(argv[2], argv[3], int(argv[4]), int(argv[5]))
    if len(argv) == 5 and argv[1] == "sametimes":
        return sametimes(argv[2], argv[3], argv[4])
    if len(argv) == 5 and argv[1] == "rewrite":
        return rewrite(argv[2], argv[3], argv[4])
    if len(argv) == 5 and argv[1] == "inject":
        return inject(argv[2], argv[3], int(argv[4], 16))
    print(__doc__, file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main(sys.argv))
