#!/usr/bin/python3
"""scripts/zoo_pools.py's one reader of `sideslip estimate` output (run_estimate, estimate_drive)
and runs_exit_on_error, against a stand-in `sideslip` that writes a hand-made CSV and JSON: the
columns as floats, the JSON, stdout, the temporary files removed, and each bad output (a
missing column, a cell that is no number, no rows, a failed run) refused naming the drive, the
options and the CSV line.
usage: zoo_pools_run_estimate_test.py SCRIPTS_DIR WORK_DIR"""
import os
import shutil
import stat
import subprocess
import sys

scripts, work = sys.argv[1], sys.argv[2]
sys.path.insert(0, scripts)
import zoo_pools  # noqa: E402

shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
failures = []


def check(ok, what):
    if not ok:
        failures.append(what)


# The stand-in CLI: writes the CSV text held in the environment to --output, a JSON to --json,
# prints a line naming its options, and exits with FAKE_RC.
fake = os.path.join(work, "sideslip")
with open(fake, "w", encoding="utf-8") as f:
    f.write(f"""#!{sys.executable}
import json, os, sys
a = sys.argv[1:]
out = a[a.index("--output") + 1]
with open(out, "w") as f:
    f.write(os.environ["FAKE_CSV"])
if "--json" in a:
    with open(a[a.index("--json") + 1], "w") as f:
        json.dump({{"beta_rmse_deg": {{"whole": 0.25}}}}, f)
print("ran " + " ".join(a[a.index("--output") + 2:]))
sys.stderr.write("fake stderr")
sys.exit(int(os.environ.get("FAKE_RC", "0")))
""")
os.chmod(fake, os.stat(fake).st_mode | stat.S_IXUSR)
tmp = os.path.join(work, "out")
drive = "/drives/1234"


def run(csv_text, columns=("beta_rad", "beta_true_rad"), summary=False, rc=0):
    os.environ["FAKE_CSV"], os.environ["FAKE_RC"] = csv_text, str(rc)
    return zoo_pools.run_estimate(fake, drive, "v.toml", ["--estimator", "kf"], tmp, columns,
                                  summary)


def left_behind():
    return [p for p in (tmp + ".csv", tmp + ".json") if os.path.exists(p)]


GOOD = "t_s,beta_rad,beta_true_rad,status\n0,0.5,0.25,0\n0.01,-1e-3,2.5e-3,2048\n"
cols, js, out = run(GOOD, ("beta_rad", "status"), summary=True)
check(cols == {"beta_rad": [0.5, -1e-3], "status": [0.0, 2048.0]}, f"columns: {cols}")
check(js == {"beta_rmse_deg": {"whole": 0.25}}, f"json: {js}")
check(out.strip() == "ran --json " + tmp + ".json --estimator kf", f"stdout: {out!r}")
check(not left_behind(), f"files left: {left_behind()}")
cols, js, _ = run(GOOD, ())
check(cols == {} and js is None, f"no columns, no summary: {cols} {js}")
rmse, beta, truth = zoo_pools.estimate_drive(fake, drive, "v.toml", [], tmp, samples=True)
check((rmse, beta, truth) == (0.25, [0.5, -1e-3], [0.25, 2.5e-3]), f"estimate_drive: {rmse}")
check(zoo_pools.estimate_drive(fake, drive, "v.toml", [], tmp) == (0.25, None, None),
      "estimate_drive without samples")
check(zoo_pools.whole_drive_rmse_deg(fake, drive, "v.toml", [], tmp) == 0.25, "whole RMSE")

# Each bad output: ValueError naming the drive, the options and what is wrong; no files left.
for text, columns, want in [
        ("t_s,beta_rad\n0,1\n", ("beta_rad", "beta_true_rad"),
         "/drives/1234: sideslip estimate --estimator kf: its CSV has no column beta_true_rad"),
        ("t_s,beta_rad,beta_true_rad\n0,1,2\n0,nan?,2\n", ("beta_rad", "beta_true_rad"),
         "/drives/1234: sideslip estimate --estimator kf: CSV line 3 has no number for "
         "beta_rad"),
        ("t_s,beta_rad,beta_true_rad\n0,1,2\n0,1\n", ("beta_rad", "beta_true_rad"),
         "CSV line 3 has no number for beta_true_rad"),
        ("t_s,beta_rad,beta_true_rad\n0,1,2\n0,nan,2\n", ("beta_rad", "beta_true_rad"),
         "CSV line 3 has no number for beta_rad"),
        ("t_s,beta_rad,beta_true_rad\n0,inf,2\n", ("beta_rad",),
         "CSV line 2 has no number for beta_rad"),
        ("t_s,beta_rad,beta_true_rad\n", ("beta_rad",),
         "/drives/1234: sideslip estimate --estimator kf wrote no rows"),
        ("", ("beta_rad",), "its CSV has no column beta_rad")]:
    try:
        run(text, columns)
        check(False, f"accepted {text!r}")
    except ValueError as e:
        check(want in str(e), f"{text!r}: {e}")
    check(not left_behind(), f"files left after {text!r}: {left_behind()}")

# A failed run raises CalledProcessError; runs_exit_on_error turns it (and a ValueError) into
# an exit naming the command, its exit status and its stderr.
try:
    run(GOOD, rc=3)
    check(False, "a failed run was accepted")
except subprocess.CalledProcessError as e:
    check(e.returncode == 3 and "fake stderr" in e.stderr, f"failed run: {e}")
check(not left_behind(), "files left after a failed run")
for raise_it, want in [(lambda: run(GOOD, rc=3), "exited 3: fake stderr"),
                       (lambda: run("x\n", ("beta_rad",)), "its CSV has no column beta_rad")]:
    try:
        with zoo_pools.runs_exit_on_error():
            raise_it()
        check(False, f"no exit for {want}")
    except SystemExit as e:
        check(isinstance(e.code, str) and want in e.code, f"exit: {e.code!r}")

if failures:
    sys.exit("zoo_pools_run_estimate_test: FAILED\n  " + "\n  ".join(failures))
print("zoo_pools_run_estimate_test: all checks passed")
