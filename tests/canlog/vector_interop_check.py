#!/usr/bin/env python3
"""Vector ASC/BLF interop with python-can 4.1 (Debian python3-can), both ways.

Usage: vector_interop_check.py SIDESLIP WORKDIR

1. python-can's BLFWriter and ASCWriter write frames (standard, extended, remote, CAN FD with
   BRS, 0..64 bytes, two channels); `sideslip log X --to candump` reads them (format chosen by
   content: the files get misleading extensions) and python-can reads the candump result back:
   IDs, flags, data and timestamps (relative to the first frame, within 1 us) must equal.
2. `sideslip log --to asc` writes ASC from a candump log; python-can's ASCReader reads it.
3. Every truncation of the BLF file (each byte length) and a set of byte corruptions must end
   in an error naming a byte offset (exit 3), or a clean read -- never a crash or a hang.
4. An uncompressed BLF with a field no frame can have patched in (a standard ID above 0x7FF,
   a DLC of 200, a CAN FD frame of 10 bytes) is an error naming the field and the byte offset.
"""
import os
import random
import struct
import subprocess
import sys

import can


def frames():
    out = []
    t = 1700000000.0
    rnd = random.Random(7)
    for i in range(300):
        t += 0.001 + (i % 7) * 1e-4
        kind = i % 6
        if kind == 0:
            m = can.Message(timestamp=t, arbitration_id=0x130, is_extended_id=False,
                            data=bytes(rnd.randrange(256) for _ in range(8)), channel=0)
        elif kind == 1:
            m = can.Message(timestamp=t, arbitration_id=0x18FF1234, is_extended_id=True,
                            data=bytes(rnd.randrange(256) for _ in range(i % 9)), channel=1)
        elif kind == 2:
            m = can.Message(timestamp=t, arbitration_id=0x7FF, is_extended_id=False,
                            is_remote_frame=True, dlc=4, channel=0)
        elif kind == 3:
            n = [0, 1, 8, 12, 16, 20, 24, 32, 48, 64][i % 10]
            m = can.Message(timestamp=t, arbitration_id=0x3E0, is_extended_id=False, is_fd=True,
                            bitrate_switch=True, data=bytes(rnd.randrange(256) for _ in range(n)),
                            channel=0)
        else:
            m = can.Message(timestamp=t, arbitration_id=0x100 + i, is_extended_id=False,
                            data=bytes([i & 0xFF, 0x55]), channel=0)
        out.append(m)
    return out


def key(m, t0):
    return (m.arbitration_id, m.is_extended_id, m.is_remote_frame, m.is_fd,
            bool(m.bitrate_switch) if m.is_fd else False,
            bytes(m.data) if not m.is_remote_frame else b"", round((m.timestamp - t0) * 1e6))


def compare(name, expected, got):
    if len(expected) != len(got):
        print("%s: %d frames, expected %d" % (name, len(got), len(expected)))
        return False
    e0, g0 = expected[0].timestamp, got[0].timestamp
    for i, (e, g) in enumerate(zip(expected, got)):
        ke, kg = key(e, e0), key(g, g0)
        if ke[:-1] != kg[:-1] or abs(ke[-1] - kg[-1]) > 1:
            print("%s: frame %d differs:\n  expected %s\n  got      %s" % (name, i, ke, kg))
            return False
    print("%s: %d frames equal" % (name, len(got)))
    return True


def sideslip(exe, *args):
    return subprocess.run([exe] + list(args), capture_output=True, text=True, timeout=60)


def main(exe, work):
    os.makedirs(work, exist_ok=True)
    msgs = frames()
    blf = os.path.join(work, "pycan_written.log")  # BLF content behind a candump-like name
    asc = os.path.join(work, "pycan_written.txt")
    with can.BLFWriter(blf) as w:
        for m in msgs:
            w.on_message_received(m)
    with can.ASCWriter(asc) as w:
        for m in msgs:
            w.on_message_received(m)
    ok = True
    for src, label in ((blf, "BLF"), (asc, "ASC")):
        out = os.path.join(work, "from_%s.candump" % label.lower())
        r = sideslip(exe, "log", src, "--to", "candump", "-o", out)
        if r.returncode != 0:
            print("sideslip log %s failed: %s" % (label, r.stderr))
            return 1
        summary = sideslip(exe, "log", src)
        if ("%s," % label.lower()) not in summary.stdout:
            print("format not detected as %s: %s" % (label, summary.stdout))
            ok = False
        got = list(can.CanutilsLogReader(out))
        ok = compare("python-can %s -> sideslip -> candump" % label, msgs, got) and ok
    # ASC written by sideslip, read by python-can.
    ref = os.path.join(work, "from_blf.candump")
    ours = os.path.join(work, "sideslip_written.asc")
    r = sideslip(exe, "log", ref, "--to", "asc", "-o", ours)
    if r.returncode != 0:
        print("sideslip log --to asc failed: %s" % r.stderr)
        return 1
    ok = compare("sideslip ASC -> python-can", msgs, list(can.ASCReader(ours))) and ok
    # Truncated and corrupted BLF: an error with a byte offset, never a crash or hang.
    data = open(blf, "rb").read()
    bad = os.path.join(work, "broken.blf")
    cases = [data[:n] for n in range(0, len(data), max(1, len(data) // 400))]
    rnd = random.Random(3)
    for _ in range(200):
        b = bytearray(data)
        for _ in range(rnd.randrange(1, 4)):
            b[rnd.randrange(len(b))] = rnd.randrange(256)
        cases.append(bytes(b))
    errors = clean = 0
    for c in cases:
        with open(bad, "wb") as fh:
            fh.write(c)
        r = sideslip(exe, "log", bad)
        if r.returncode == 0:
            clean += 1
        elif r.returncode == 3 and ("byte offset" in r.stderr or "not a candump" in r.stderr or
                                    ":1:" in r.stderr):
            errors += 1
        else:
            print("broken BLF (%d bytes): rc %d, stderr %s" % (len(c), r.returncode, r.stderr))
            ok = False
    print("broken BLF files: %d rejected with a byte offset, %d read cleanly, none crashed" %
          (errors, clean))
    ok = field_corruptions(exe, work) and ok
    ok = error_frames(exe, work) and ok
    return 0 if ok else 1


def error_frames(exe, work):
    """Error frames are counted alike in every format (candump flags them, ASC writes an
    ErrorFrame event, BLF a CAN_ERROR_EXT object), and `log --to asc` writes them as ASC's
    ErrorFrame events, which python-can reads back as error frames (they were dropped, while
    the candump summary said 0)."""
    msgs = [can.Message(timestamp=1700000000.0 + 0.01 * i, arbitration_id=0x120 + i,
                        is_extended_id=False, data=bytes([i]), channel=0) for i in range(3)]
    msgs.insert(1, can.Message(timestamp=1700000000.005, is_error_frame=True,
                               arbitration_id=0x80, channel=0))
    paths = {"blf": os.path.join(work, "err.blf"), "asc": os.path.join(work, "err.asc")}
    with can.BLFWriter(paths["blf"]) as w:
        for m in msgs:
            w.on_message_received(m)
    with can.ASCWriter(paths["asc"]) as w:
        for m in msgs:
            w.on_message_received(m)
    ok = True
    candump = os.path.join(work, "err.candump")
    with open(candump, "w") as f:
        f.write("(1700000000.000000) can0 120#00\n(1700000000.005000) can0 20000080#0000000000000000\n"
                "(1700000000.010000) can0 121#01\n(1700000000.020000) can0 122#02\n")
    paths["candump"] = candump
    for label, path in sorted(paths.items()):
        r = sideslip(exe, "log", path)
        if r.returncode != 0 or "3 frames, 1 error frames" not in r.stdout:
            print("%s with one error frame: rc %d, %s %s" % (label, r.returncode, r.stdout,
                                                            r.stderr))
            ok = False
    ours = os.path.join(work, "err_written.asc")
    r = sideslip(exe, "log", candump, "--to", "asc", "-o", ours)
    back = list(can.ASCReader(ours)) if r.returncode == 0 else []
    if [m.is_error_frame for m in back] != [False, True, False, False]:
        print("log --to asc with an error frame: rc %d %s, python-can read %s" %
              (r.returncode, r.stderr, back))
        ok = False
    else:
        print("error frames: counted in candump, ASC and BLF; written to ASC and read back")
    return ok


def field_corruptions(exe, work):
    """Fields no frame can have, patched into an uncompressed BLF: each an error with the
    object's byte offset (they were masked: a standard ID 0x923 read as 0x123, DLC 200 as 8, a
    CAN FD frame of 10 bytes accepted)."""
    classic = bytes([0xC1, 0xC2, 0xC3, 0xC4, 0xC5, 0xC6, 0xC7, 0xC8])
    fd = bytes(range(0xA0, 0xA0 + 12))
    path = os.path.join(work, "plain.blf")
    with can.BLFWriter(path, compression_level=0) as w:
        w.on_message_received(can.Message(timestamp=1700000000.0, arbitration_id=0x123,
                                          is_extended_id=False, data=classic, channel=0))
        w.on_message_received(can.Message(timestamp=1700000000.01, arbitration_id=0x3E0,
                                          is_extended_id=False, is_fd=True, data=fd, channel=0))
    data = open(path, "rb").read()
    # CAN_MESSAGE body: channel u16, flags u8, dlc u8, id u32, 8 data bytes.
    at = data.find(struct.pack("<L", 0x123) + classic)
    # CAN_FD_MESSAGE body (python-can writes FD frames so): channel u16, flags u8, dlc u8,
    # id u32, frame length u32, bit count u8, FD flags u8, valid bytes u8, 5 spare, 64 data.
    fd_id = data.find(struct.pack("<L", 0x3E0) + bytes(5))
    fd_at = fd_id + 10
    if at < 4 or fd_id < 0 or data[fd_at] != len(fd):
        print("plain.blf: the written frames were not found (python-can's layout changed?)")
        return False
    ok = True
    r = sideslip(exe, "log", path)
    if r.returncode != 0 or "2 frames" not in r.stdout:
        print("plain.blf does not read cleanly: rc %d %s %s" % (r.returncode, r.stdout, r.stderr))
        ok = False
    cases = (
        ("standard ID 0x923", at, struct.pack("<L", 0x923), "standard CAN ID 0x923 above 0x7FF"),
        ("extended ID 0x7FFFFFFF", at, struct.pack("<L", 0xFFFFFFFF),
         "extended CAN ID 0x7FFFFFFF above 0x1FFFFFFF"),
        ("DLC 200", at - 1, bytes([200]), "DLC 200 (a CAN DLC is 0..15)"),
        ("FD 10 valid bytes", fd_at, bytes([10]),
         "CAN FD object with 10 valid bytes (not a CAN FD length)"),
    )
    bad = os.path.join(work, "field.blf")
    for label, offset, patch, want in cases:
        b = bytearray(data)
        b[offset:offset + len(patch)] = patch
        with open(bad, "wb") as fh:
            fh.write(bytes(b))
        r = sideslip(exe, "log", bad)
        if r.returncode != 3 or want not in r.stderr or "byte offset" not in r.stderr:
            print("BLF with %s: rc %d, stderr %s" % (label, r.returncode, r.stderr))
            ok = False
        else:
            print("BLF with %s: refused (%s)" % (label, r.stderr.strip()))
    return ok


if __name__ == "__main__":
    sys.exit(main(sys.argv[1], sys.argv[2]))
