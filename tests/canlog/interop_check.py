#!/usr/bin/env python3
"""Checks a candump log written by sideslip against independent readers.

The JSON file (written by sideslip-canlog-selftest together with the log) says which frames
sideslip meant to write; each mode reads the log with another implementation and compares
every frame field that implementation exposes.

  interop_check.py python-can LOG JSON          python-can's CanutilsLogReader
  interop_check.py log2long EXE LOG JSON        can-utils log2long (text dump of each frame)
  interop_check.py log2asc EXE LOG JSON         can-utils log2asc (Vector ASC conversion)

With --expect-mismatch first, one data byte of the expected frames is altered and the check
must fail (negative control: proves the comparison can fail).

Exit 0 and "N passed, 0 failed" when all frames match; 1 with the first mismatches otherwise.
"""
import json
import os
import re
import subprocess
import sys

CAN_ERR_FLAG = 0x20000000


def load_expected(path):
    with open(path, encoding="ascii") as f:
        frames = json.load(f)
    if len(frames) < 10:
        sys.exit(f"{path}: only {len(frames)} frames; the selftest log is too small to mean much")
    return frames


def us_from_text(text):
    """'1436509052.249713' or '...249713000' -> integer microseconds (truncating ns)."""
    sec, frac = text.split(".")
    if len(frac) not in (6, 9):
        raise ValueError(f"timestamp {text!r} has {len(frac)} fractional digits")
    return int(sec) * 1_000_000 + int(frac[:6])


def data_hex(b):
    return "".join(f"{x:02X}" for x in b)


def report(name, expected, got, mismatches):
    if len(got) != len(expected):
        mismatches.insert(0, f"{name} read {len(got)} frames, sideslip wrote {len(expected)}")
    for m in mismatches[:20]:
        print(f"{name}: {m}", file=sys.stderr)
    failed = len(mismatches)
    passed = len(expected) - failed if failed <= len(expected) else 0
    print(f"{name}: {passed} passed, {failed} failed")
    return 0 if failed == 0 else 1


def check_python_can(log, expected):
    import can  # Debian python3-can; imported here so that the other modes do not need it

    got = list(can.CanutilsLogReader(log))
    bad = []
    for i, (e, m) in enumerate(zip(expected, got)):
        where = f"frame {i} (id 0x{e['id']:X})"
        ts_us = round(m.timestamp * 1e6)  # float seconds: exact to < 0.25 us up to year 2106
        if ts_us != e["t_us"]:
            bad.append(f"{where}: timestamp {m.timestamp!r} != {e['t_us']} us")
            continue
        if e["error"]:
            # python-can 4.1 keeps only the error flag (and only for bus-error class frames).
            if not m.is_error_frame:
                bad.append(f"{where}: not read as an error frame")
            continue
        fields = {
            "arbitration_id": (m.arbitration_id, e["id"]),
            "is_extended_id": (m.is_extended_id, e["extended"]),
            "is_remote_frame": (m.is_remote_frame, e["remote"]),
            "is_fd": (m.is_fd, e["fd"]),
            "bitrate_switch": (m.bitrate_switch, bool(e["fd_flags"] & 1)),
            "error_state_indicator": (m.error_state_indicator, bool(e["fd_flags"] & 2)),
            "dlc": (m.dlc, e["len"]),
            "data": (data_hex(m.data), e["data"]),
            "channel": (m.channel, e["ifname"]),
            "is_rx": (m.is_rx, e["dir"] != "T"),
            "is_error_frame": (m.is_error_frame, False),
        }
        for name, (have, want) in fields.items():
            if have != want:
                bad.append(f"{where}: {name} {have!r} != {want!r}")
    return report("python-can", expected, got, bad)


def run_tool(exe, args, stdin_path=None):
    if not os.path.exists(exe):
        sys.exit(f"{exe}: not found; install can-utils (scripts/setup-deps)")
    stdin = open(stdin_path, "rb") if stdin_path else subprocess.DEVNULL
    try:
        proc = subprocess.run([exe] + args, stdin=stdin, capture_output=True, check=False)
    finally:
        if stdin_path:
            stdin.close()
    if proc.returncode != 0:
        sys.exit(f"{exe} exited {proc.returncode}: {proc.stderr.decode(errors='replace')}")
    return proc.stdout.decode("ascii", errors="replace").splitlines()


LOG2LONG_LINE = re.compile(r"^\((\d+\.\d+)\)\s+(\S+)\s+([0-9A-F]+)\s+\[(\d+)\]\s*(.*)$")


def check_log2long(exe, log, expected):
    lines = [l for l in run_tool(exe, [], stdin_path=log) if l.strip()]
    bad = []
    got = []
    for n, line in enumerate(lines, 1):
        m = LOG2LONG_LINE.match(line)
        if not m:
            bad.append(f"output line {n} not understood: {line!r}")
            continue
        got.append(m.groups())
    for i, (e, (ts, ifname, id_text, len_text, rest)) in enumerate(zip(expected, got)):
        where = f"frame {i} (id 0x{e['id']:X})"
        raw_id = int(id_text, 16)
        want_id = e["id"] | (CAN_ERR_FLAG if e["error"] else 0)
        want_digits = 8 if (e["extended"] or e["error"]) else 3
        checks = {
            "timestamp_us": (us_from_text(ts), e["t_us"]),
            "interface": (ifname, e["ifname"]),
            "id": (raw_id, want_id),
            "id digits": (len(id_text), want_digits),
            # log2long prints the FD length with two digits, classic with one.
            "fd": (len(len_text) == 2, e["fd"]),
            "len": (int(len_text), e["len"]),
            "remote": (rest.startswith("remote request"), e["remote"]),
            "error": (rest.endswith("ERRORFRAME"), e["error"]),
        }
        if not e["remote"]:
            tokens = rest.split()[: e["len"]]
            checks["data"] = ("".join(tokens), e["data"])
        for name, (have, want) in checks.items():
            if have != want:
                bad.append(f"{where}: {name} {have!r} != {want!r}")
    return report("log2long", expected, got, bad)


def check_log2asc(exe, log, expected):
    ifnames = []
    for e in expected:
        if e["ifname"] not in ifnames:
            ifnames.append(e["ifname"])
    lines = run_tool(exe, ["-I", log] + ifnames)
    # Frame lines start with a relative time; a "date" header (re)starts the time base at the
    # next frame (log2asc restarts it while the absolute time is still 0).
    got = []
    restart = True
    for line in lines:
        tokens = line.split()
        if not tokens:
            continue
        if tokens[0] == "date":
            restart = True
            continue
        if not re.fullmatch(r"\d+\.\d{6}", tokens[0]):
            continue
        got.append((restart, tokens))
        restart = False
    bad = []
    base = None
    for i, (e, (restart, tok)) in enumerate(zip(expected, got)):
        where = f"frame {i} (id 0x{e['id']:X})"
        if restart:
            base = e["t_us"]
        checks = {"relative time": (us_from_text(tok[0]), e["t_us"] - base)}
        channel = str(ifnames.index(e["ifname"]) + 1)
        want_dir = "Tx" if e["dir"] == "T" else "Rx"
        if e["error"]:
            checks["kind"] = (tok[1:3], [channel, "ErrorFrame"])
        elif e["fd"]:
            # time CANFD ch dir id brs esi dlc len data...
            checks["channel"] = (tok[1:3], ["CANFD", channel])
            checks["dir"] = (tok[3], want_dir)
            checks["id"] = (tok[4], f"{e['id']:X}" + ("x" if e["extended"] else ""))
            checks["brs esi"] = (tok[5:7], [str(e["fd_flags"] & 1), str((e["fd_flags"] >> 1) & 1)])
            checks["len"] = (int(tok[8]), e["len"])
            checks["data"] = ("".join(tok[9 : 9 + e["len"]]), e["data"])
        else:
            # time ch id dir d|r dlc data...
            checks["channel"] = (tok[1], channel)
            checks["id"] = (tok[2], f"{e['id']:X}" + ("x" if e["extended"] else ""))
            checks["dir"] = (tok[3], want_dir)
            checks["kind"] = (tok[4], "r" if e["remote"] else "d")
            checks["len"] = (int(tok[5], 16), e["len"])
            if not e["remote"]:
                checks["data"] = ("".join(tok[6 : 6 + e["len"]]), e["data"])
        for name, (have, want) in checks.items():
            if have != want:
                bad.append(f"{where}: {name} {have!r} != {want!r}")
    return report("log2asc", expected, got, bad)


def corrupt(frames):
    for e in frames:
        if e["data"] and not e["error"]:
            first = int(e["data"][:2], 16) ^ 0x01
            e["data"] = f"{first:02X}" + e["data"][2:]
            return frames
    sys.exit("no frame with data to corrupt")


def main(argv):
    if len(argv) > 1 and argv[1] == "--expect-mismatch":
        global load_expected  # pylint: disable=global-statement
        plain = load_expected
        load_expected = lambda path: corrupt(plain(path))  # noqa: E731
        rc = main(argv[:1] + argv[2:])
        if rc == 1:
            print("negative control: the altered frame was detected")
            return 0
        print(f"negative control: expected a mismatch, check returned {rc}", file=sys.stderr)
        return 1
    if len(argv) == 4 and argv[1] == "python-can":
        return check_python_can(argv[2], load_expected(argv[3]))
    if len(argv) == 5 and argv[1] == "log2long":
        return check_log2long(argv[2], argv[3], load_expected(argv[4]))
    if len(argv) == 5 and argv[1] == "log2asc":
        return check_log2asc(argv[2], argv[3], load_expected(argv[4]))
    print(__doc__, file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main(sys.argv))
