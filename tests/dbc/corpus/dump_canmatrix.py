#!/usr/bin/env python3
"""Structure dump of a DBC file as canmatrix (Debian python3-canmatrix) reads it.

Usage: dump_canmatrix.py FILE.dbc            (prints the dump on stdout)
       dump_canmatrix.py --write FILE.dbc... (writes FILE.canmatrix beside each file)
       dump_canmatrix.py --check FILE.dbc... (exit 1 unless each FILE.canmatrix reproduces)

The canonical form is the one `sideslip dbc --dump` prints (tools/dbc/dbc_format.hpp), so the
two can be compared byte for byte:

  message 0x<ID> <std|ext> <name> dlc=<bytes>
    signal <name> start=<bit> len=<bits> <intel|motorola> <signed|unsigned> factor=<f> offset=<f> mux=<m>

Messages are sorted by (extended, ID), signals by (name, start). Start bits are in the
DBC-file convention (Intel: LSB; Motorola: MSB in the sawtooth numbering), which is what
canmatrix's own DBC writer uses (get_startbit(bit_numbering=1)); canmatrix keeps Motorola
start bits internally in another numbering, so the raw attribute is not compared. Numbers are
printed with %.17g. mux is "-" (plain), "M" (multiplexor), "m<n>" (multiplexed by value n),
"m<n>M" (both); SG_MUL_VAL_ ranges are appended as "[<multiplexor>:<lo>-<hi>,...]".
"""
import contextlib
import io
import logging
import os
import sys

import canmatrix.formats


def num(v):
    return "%.17g" % float(v)


def mux_text(s):
    text = "-"
    if s.mux_val is not None and s.is_multiplexer:
        text = "m%dM" % int(s.mux_val)
    elif s.mux_val is not None:
        text = "m%d" % int(s.mux_val)
    elif s.is_multiplexer:
        text = "M"
    if s.mux_val_grp:
        ranges = ",".join("%d-%d" % (int(lo), int(hi)) for lo, hi in s.mux_val_grp)
        text += "[%s:%s]" % (s.muxer_for_signal or "", ranges)
    return text


def dump(path):
    logging.disable(logging.CRITICAL)  # canmatrix logs what it merely tolerates
    with contextlib.redirect_stdout(io.StringIO()):  # canmatrix prints the lines it skips
        db = canmatrix.formats.loadp_flat(path)
    lines = []
    frames = sorted(db.frames,
                    key=lambda f: (bool(f.arbitration_id.extended), f.arbitration_id.id))
    for f in frames:
        ext = bool(f.arbitration_id.extended)
        lines.append("message 0x%X %s %s dlc=%d" % (f.arbitration_id.id, "ext" if ext else "std",
                                                    f.name, int(f.size)))
        sigs = sorted(f.signals, key=lambda s: (s.name, s.get_startbit(bit_numbering=1)))
        for s in sigs:
            lines.append(
                "  signal %s start=%d len=%d %s %s factor=%s offset=%s mux=%s" %
                (s.name, s.get_startbit(bit_numbering=1), int(s.size),
                 "intel" if s.is_little_endian else "motorola",
                 "signed" if s.is_signed else "unsigned", num(s.factor), num(s.offset),
                 mux_text(s)))
    return "".join(line + "\n" for line in lines)


def main(argv):
    if len(argv) >= 2 and argv[0] == "--check":
        bad = 0
        for path in argv[1:]:
            with open(os.path.splitext(path)[0] + ".canmatrix", encoding="utf-8") as fh:
                if fh.read() != dump(path):
                    print("differs from the checked-in dump: " + path)
                    bad += 1
        print("%d of %d dumps reproduce" % (len(argv) - 1 - bad, len(argv) - 1))
        return 1 if bad else 0
    if len(argv) >= 2 and argv[0] == "--write":
        for path in argv[1:]:
            out = os.path.splitext(path)[0] + ".canmatrix"
            with open(out, "w", encoding="utf-8", newline="\n") as fh:
                fh.write(dump(path))
        return 0
    if len(argv) != 1:
        sys.stderr.write(__doc__)
        return 2
    sys.stdout.write(dump(argv[0]))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
