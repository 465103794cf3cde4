#!/usr/bin/env python3
"""Compare `sideslip dbc --dump FILE.dbc` with the checked-in canmatrix dump FILE.canmatrix.

Usage: check_corpus.py SIDESLIP FILE.dbc
       check_corpus.py --negative-control SIDESLIP FILE.dbc   (passes only if a one-bit change
                                                               to the expected dump is caught)

Both dumps use the canonical form described in dump_canmatrix.py. They must be equal message by
message and signal by signal, with one documented exception: canmatrix drops a message whose ID
is above 0x7FF but lacks the extended flag (bit 31), where sideslip (like cantools) takes it as
a 29-bit ID. Such a message may appear only in sideslip's dump, and only if sideslip warned
about it ("... ID 0x<ID> is above 0x7FF without the extended flag ..."). canmatrix then attaches
the dropped message's SG_ lines to the message before it (chrysler_cusw: BSM_LEFT's and
BSM_RIGHT's signals land in CLUSTER_1); those extra signals are accepted in canmatrix's dump
only when they are exactly signals of such an unflagged message in sideslip's dump.
"""
import os
import re
import subprocess
import sys


def blocks(text):
    out = {}
    key = None
    for line in text.splitlines():
        if line.startswith("message "):
            key = line
            out[key] = []
        elif key is not None:
            out[key].append(line)
    return out


def main(sideslip, dbc, mutate=False):
    expected_path = os.path.splitext(dbc)[0] + ".canmatrix"
    with open(expected_path, encoding="utf-8") as fh:
        text = fh.read()
    if mutate:  # negative control: one start bit off by one must be caught
        text = re.sub(r"start=(\d+)", lambda m: "start=%d" % (int(m.group(1)) + 1), text, count=1)
    expected = blocks(text)
    run = subprocess.run([sideslip, "dbc", "--dump", dbc], capture_output=True, text=True)
    if run.returncode != 0:
        print("sideslip dbc --dump failed (rc %d):\n%s" % (run.returncode, run.stderr))
        return 1
    ours = blocks(run.stdout)
    unflagged = set(re.findall(r"ID 0x([0-9A-F]+) is above 0x7FF without the extended flag",
                               run.stderr))
    problems = []
    orphaned = set()  # signal lines of the unflagged messages canmatrix drops
    for key, sigs in ours.items():
        m = re.match(r"message 0x([0-9A-F]+) ext ", key)
        if m and m.group(1) in unflagged and key not in expected:
            orphaned.update(sigs)
    for key in ours:
        if key in expected:
            extra = set(expected[key]) - set(ours[key])
            if (ours[key] != expected[key] and set(ours[key]) <= set(expected[key]) and
                    extra <= orphaned):
                print("%s: canmatrix also lists %d signals of a dropped unflagged 29-bit "
                      "message here (accepted, documented)" % (key, len(extra)))
            elif ours[key] != expected[key]:
                a, b = set(ours[key]), set(expected[key])
                problems.append("%s: signals differ\n  only sideslip: %s\n  only canmatrix: %s" %
                                (key, sorted(a - b), sorted(b - a)))
        else:
            m = re.match(r"message 0x([0-9A-F]+) ext ", key)
            if not (m and m.group(1) in unflagged):
                problems.append("%s: only in sideslip's dump (and not an unflagged 29-bit ID "
                                "it warned about)" % key)
    for key in expected:
        if key not in ours:
            problems.append("%s: only in canmatrix's dump" % key)
    compared = sum(len(v) for k, v in ours.items() if k in expected)
    if problems:
        print("\n".join(problems))
        return 1
    print("%s: %d messages, %d signals equal to canmatrix; %d unflagged 29-bit IDs kept "
          "(canmatrix drops them); %d warnings" %
          (os.path.basename(dbc), len(expected), compared, len(ours) - len(expected),
           run.stderr.count(": warning: ")))
    return 0


if __name__ == "__main__":
    if len(sys.argv) == 4 and sys.argv[1] == "--negative-control":
        sys.exit(0 if main(sys.argv[2], sys.argv[3], mutate=True) == 1 else 1)
    if len(sys.argv) != 3:
        sys.stderr.write(__doc__)
        sys.exit(2)
    sys.exit(main(sys.argv[1], sys.argv[2]))
