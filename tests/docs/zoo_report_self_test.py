#!/usr/bin/env python3
"""Negative control of docs.zoo_report_matches_the_checked_in_run: scripts/zoo-table must pass
on the checked-in files and fail on each planted drift (a table figure in the doc, a summary
count, a summary figure, a smoke row that is not the full run's, a worst drive below 80 %
2-sigma coverage)."""
import pathlib
import shutil
import subprocess
import sys
import tempfile

root = pathlib.Path(sys.argv[1])
expected = root / "tests/sim/expected"
tool = [sys.executable, str(root / "scripts/zoo-table")]


def run(d, doc=True):
    args = [str(d / "summary.json"), "--drives", str(d / "drives.csv"), "--smoke",
            str(d / "smoke.csv")]
    if doc:
        args += ["--doc", str(d / "zoo.md"), "--check"]
    return subprocess.run(tool + args, capture_output=True, text=True)


def plant(d, name, old, new):
    p = d / name
    s = p.read_text()
    if old not in s:
        sys.exit(f"self-test: '{old}' not in {name}: update the planted defects")
    p.write_text(s.replace(old, new, 1))


with tempfile.TemporaryDirectory() as tmp:
    base = pathlib.Path(tmp) / "base"
    base.mkdir()
    shutil.copy(expected / "zoo_scored_summary.json", base / "summary.json")
    shutil.copy(expected / "zoo_scored_drives.csv", base / "drives.csv")
    shutil.copy(expected / "zoo_smoke.csv", base / "smoke.csv")
    shutil.copy(root / "docs/zoo.md", base / "zoo.md")
    r = run(base)
    if r.returncode != 0:
        sys.exit(f"self-test: the checked-in files fail: {r.stderr}")
    smoke_lines = (base / "smoke.csv").read_text().splitlines()
    header = smoke_lines[0].split(",")
    smoke_row = smoke_lines[1]
    kf = header.index("kf_rmse_deg")
    # The kf RMSE of the first smoke seed, +0.1 % (counted from the end: the quoted calibration
    # reasons before it may hold commas).
    fields = smoke_row.split(",")
    back = len(header) - kf
    fields[-back] = repr(float(fields[-back]) * 1.001)
    # The summary defects are checked without the doc, so that only the recomputation from the
    # per-drive rows can see them.
    defects = {
        "a table figure in the doc": ("zoo.md", "| kf | ", "| kf | 9", True),
        "a summary count": ("summary.json", '"wins_vs_kf": 0', '"wins_vs_kf": 1', False),
        "a summary figure": ("summary.json", '"p90_rmse_deg": ', '"p90_rmse_deg": 1', False),
        "a smoke row": ("smoke.csv", smoke_row, ",".join(fields), False),
        "an empty smoke run": ("smoke.csv", "\n".join(smoke_lines[1:]) + "\n", "", False),
    }
    for what, (name, old, new, doc) in defects.items():
        d = pathlib.Path(tmp) / what.replace(" ", "_")
        shutil.copytree(base, d)
        plant(d, name, old, new)
        if run(d, doc).returncode == 0:
            sys.exit(f"self-test: zoo-table did not report {what}")
    # The per-drive coverage target alone (no recomputation that could see the plant too).
    cov = [sys.executable, str(root / "scripts/zoo-table")]
    r = subprocess.run(cov + [str(base / "summary.json"), "--min-drive-coverage", "80"],
                       capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"self-test: the checked-in summary misses the coverage target: {r.stderr}")
    d = pathlib.Path(tmp) / "low_coverage"
    shutil.copytree(base, d)
    plant(d, "summary.json", '"min_drive_within_2sigma_pct": ', '"min_drive_within_2sigma_pct": 79.9, "x": ')
    r = subprocess.run(cov + [str(d / "summary.json"), "--min-drive-coverage", "80"],
                       capture_output=True, text=True)
    if r.returncode == 0 or "worst drive's 2-sigma coverage 79.9 %" not in r.stderr:
        sys.exit(f"self-test: zoo-table did not report a worst drive below 80 %: {r.stderr}")
print(f"self-test: zoo-table reported all {len(defects) + 1} planted drifts")
