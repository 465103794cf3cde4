#!/usr/bin/python3
"""scripts/calibration-harm-stats on a hand-built zoo folder, against hand-computed figures, and
its refusals (a missing file, a drives.csv that is not the zoo's, a file without C_r).
usage: calibration_harm_stats_test.py SCRIPT WORK_DIR"""
import math
import os
import shutil
import subprocess
import sys

script, work = sys.argv[1], sys.argv[2]
shutil.rmtree(work, ignore_errors=True)
TRUE = 100000.0
# seed: (scored, calibration, fgls, fgls_cal, ln(nominal / true), ln(calibrated / true))
DRIVES = {"1": ("1", "ok", 1.0, 0.5, 0.10, 0.02),    # better, moved towards the truth
          "2": ("1", "ok", 1.0, 1.2, -0.01, 0.05),   # harmed, moved away
          "3": ("1", "ok", 1.0, 1.05, 0.20, -0.30),  # 5 % worse: not harmed; moved away
          "4": ("1", "refused: not informative", 1.0, 1.0, 0.0, None),
          "5": ("0", "ok", 1.0, 9.0, 0.0, 0.0)}      # not scored (spun)


def vehicle(path, c):
    with open(path, "w", encoding="utf-8") as f:
        f.write(f'name = "t"\n\n[vehicle]\nmass_kg = 1500\ncornering_stiffness_rear_npr = {c!r}\n'
                "\n[tyre]\nfront_mu = 1\n")


os.makedirs(os.path.join(work, "z", "drives"))
with open(os.path.join(work, "z", "drives.csv"), "w", encoding="utf-8") as f:
    f.write("seed,manoeuvre,scored,calibration,fgls_rmse_deg,fgls_cal_rmse_deg\n")
    for seed, (scored, cal, fg, fg_cal, ln_nom, ln_cal) in DRIVES.items():
        f.write(f'{seed},circle,{scored},"{cal}",{fg},{fg_cal}\n')
        d = os.path.join(work, "z", "drives", seed)
        os.makedirs(d)
        vehicle(os.path.join(d, "truth.toml"), TRUE)
        vehicle(os.path.join(d, "nominal.toml"), TRUE * math.exp(ln_nom))
        if ln_cal is not None:
            vehicle(os.path.join(d, "calibrated.toml"), TRUE * math.exp(ln_cal))


def run(*args):
    return subprocess.run([sys.executable, script, *args], capture_output=True, text=True)


failures = []
r = run(os.path.join(work, "z"))
# By hand: drives 1-3 accepted, 2 harmed; harmed: nominal 0.010, calibrated 0.050, away 1/1; not
# harmed: nominal median(0.10, 0.20) = 0.150, calibrated median(0.02, 0.30) = 0.160, away 1/2;
# the calibrated files' median error median(0.02, 0.05, 0.30) = 0.050, below which only drive
# 2's nominal lies (harmed).
want = [
    "3 accepted calibrations, 1 harmed",
    "harmed 1: median |ln(C_r / true)| nominal 0.010, calibrated 0.050; moved away from the truth "
    "on 1 (100 %)",
    "not harmed 2: median |ln(C_r / true)| nominal 0.150, calibrated 0.160; moved away from the "
    "truth on 1 (50 %)",
    "median error (0.050): 1 drives, 1 of them harmed"]
if r.returncode != 0:
    failures.append(f"the hand-built folder: rc {r.returncode}: {r.stderr}")
failures += [f"no '{w}' in\n{r.stdout}" for w in want if w not in r.stdout]

os.remove(os.path.join(work, "z", "drives", "3", "calibrated.toml"))
r = run(os.path.join(work, "z"))
if r.returncode == 0 or "drives/3/calibrated.toml" not in r.stderr:
    failures.append(f"a missing calibrated.toml: rc {r.returncode}: {r.stderr}")
vehicle(os.path.join(work, "z", "drives", "3", "calibrated.toml"), -1.0)
r = run(os.path.join(work, "z"))
if r.returncode == 0 or "has no positive cornering_stiffness_rear_npr" not in r.stderr:
    failures.append(f"a negative C_r: rc {r.returncode}: {r.stderr}")
with open(os.path.join(work, "z", "drives.csv"), "w", encoding="utf-8") as f:
    f.write("seed,kf_rmse_deg\n1,0.1\n")
r = run(os.path.join(work, "z"))
if r.returncode == 0 or "not a zoo drives.csv" not in r.stderr:
    failures.append(f"a drives.csv without the columns: rc {r.returncode}: {r.stderr}")
r = run()
if r.returncode == 0 or "usage:" not in r.stderr:
    failures.append(f"no folder: rc {r.returncode}: {r.stderr}")

if failures:
    sys.exit("calibration-harm-stats: " + "; ".join(failures))
print("calibration-harm-stats: all checks passed")
