"""scripts/firmware-budget judges its targets: exit 0 when all are met, 2 when one is missed.

Runs the script on saved measurements (--load-json), so no cross build is needed. The figures are
those of the M4F/M7 table (scripts/run-cross measures the real ones; run-cross also re-judges its
own measurements with a deliberately tight target and requires the failure).
"""
import json
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCRIPT = os.path.join(ROOT, "scripts", "firmware-budget")


def image(scalar, cycle_max):
    steady = {"min": 3158, "median": 3259, "max": cycle_max, "n": 190, "warmup_max": 4000}
    return {"build": f"build/{scalar}", "scalar": scalar, "machine": "mps2", "flash": 26244,
            "flash_log": 200000, "ram": 1584, "stack_region": 16384, "stack_cycle": 1320,
            "stack_chain": [], "stack_unknown": [], "stack_dynamic": [], "stack_total": 1500,
            "stack_hw": 1400, "cycle": steady,
            "step": {"min": 1600, "median": 1650, "max": 1690, "n": 190, "warmup_max": 1700},
            "per_function": []}


def run(tmp_path, results, *args):
    saved = tmp_path / "budget.json"
    saved.write_text(json.dumps(results))
    return subprocess.run([sys.executable, SCRIPT, "--load-json", str(saved), *args],
                          capture_output=True, text=True)


def test_all_targets_met_exits_0(tmp_path):
    r = run(tmp_path, [image("float", 3361), image("double", 3497)])
    assert r.returncode == 0, r.stderr
    assert "NOT met" not in r.stdout
    assert r.stdout.count(": met |") == 5


def test_missed_cycle_target_exits_2_and_names_it(tmp_path):
    r = run(tmp_path, [image("float", 4001), image("double", 3497)])
    assert r.returncode == 2
    assert "target NOT met: cycle 4001 > 4000" in r.stderr
    assert "**NOT met**" in r.stdout  # the table is still the report


def test_tight_override_fails_every_named_target(tmp_path):
    r = run(tmp_path, [image("float", 3361)], "--target", "step=1000", "--target", "flash=1")
    assert r.returncode == 2
    assert "step 1690 > 1000" in r.stderr and "flash 26244 > 1" in r.stderr
    assert "cycle" not in r.stderr


def test_m7_figures_are_not_judged(tmp_path):
    # The targets are the M4F's budget: a double image above them does not fail the run.
    r = run(tmp_path, [image("float", 3361), image("double", 9999)])
    assert r.returncode == 0, r.stderr


def test_bad_target_name_is_an_error(tmp_path):
    r = run(tmp_path, [image("float", 3361)], "--target", "cycles=1")
    assert r.returncode == 1
    assert "--target cycles=1" in r.stderr
