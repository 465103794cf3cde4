"""sideslip.fleet on a two-worker LocalCluster on 127.0.0.1."""

import csv
import json
import os
import signal
import shutil
import subprocess
import sys

import pytest

import sideslip
from sideslip import fleet
from conftest import DBC, SOURCE_DIR, VEHICLE, run_cli, simulate

import distributed  # noqa: E402 - Debian python3-distributed (scripts/setup-deps): fails, never skips

assert distributed.__version__


@pytest.fixture(scope="module")
def client():
    from distributed import Client, LocalCluster

    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                           dashboard_address=None, scheduler_port=0, silence_logs=50)
    c = Client(cluster)
    assert c.scheduler.address.startswith("tcp://127.0.0.1:")
    yield c
    c.close()
    cluster.close()


@pytest.fixture(scope="module")
def fleet_dir(tmp_path_factory):
    root = tmp_path_factory.mktemp("fleet")
    for i, m in enumerate(["step-steer", "sine-dwell", "step-steer", "sine-dwell", "step-steer",
                           "sine-dwell"]):
        simulate(root / f"drive{i}", m, seed=10 + i)
    bad = root / "broken"
    bad.mkdir()
    text = (root / "drive0" / "can.log").read_text().splitlines()
    text[40] = "(1.0) can0 not-a-frame"
    (bad / "can.log").write_text("\n".join(text) + "\n")
    return root


def _run(fleet_dir, out, client, **kw):
    return fleet.run(fleet.discover(str(fleet_dir)), str(VEHICLE), str(out), dbc=str(DBC),
                     truth="sibling", client=client, progress=False, **kw)


def test_fleet_summary_lists_every_log_and_reports_errors(fleet_dir, tmp_path, client):
    out = tmp_path / "summary.csv"
    recs = _run(fleet_dir, out, client)
    logs = fleet.discover(str(fleet_dir))
    assert len(logs) == 7 and [r["log"] for r in recs] == logs
    with open(out, newline="") as f:
        rows = list(csv.DictReader(f))
    assert [r["log"] for r in rows] == logs
    bad = [r for r in recs if r["status"] != "ok"]
    assert len(bad) == 1 and bad[0]["log"].endswith("broken/can.log")
    assert bad[0]["error"].startswith(f"{bad[0]['log']}:41:")
    v = sideslip.Vehicle.from_toml(VEHICLE)
    for r in recs:
        if r["status"] != "ok":
            continue
        # The task's numbers are the API's (which equal the CLI's: test_api).
        d = os.path.dirname(r["log"])
        df = sideslip.estimate_log(v, r["log"], DBC, d)
        import numpy as np

        e = df["beta_rad"].to_numpy() - df["beta_true_rad"].to_numpy()
        assert r["beta_rmse_deg"] == pytest.approx(float(np.degrees(np.sqrt(np.mean(e * e)))),
                                                   rel=1e-12)
        rejected = sum(n for k, n in df.attrs["counters"].items() if k.startswith("rejected"))
        assert r["samples"] == len(df) and r["rejected_frames"] == rejected
        assert r["counters"]["rejected_crc"] == 0
        assert r["flag_counts"] == {f: int(df[f].sum()) for f in sideslip.STATUS_FLAGS}
        assert r["duration_s"] > 5
    lines = (tmp_path / "summary.csv.jsonl").read_text().splitlines()
    assert len(lines) == 7
    # A re-run skips what is done: only the failed log runs again.
    again = []
    _run(fleet_dir, out, client, on_result=again.append)
    assert [r["log"] for r in again] == [bad[0]["log"]]
    with open(out, newline="") as f:
        assert [r["log"] for r in csv.DictReader(f)] == logs


def test_killed_worker_logs_are_redone(fleet_dir, tmp_path, client):
    out = tmp_path / "summary.csv"
    pids = client.run(os.getpid)
    state = {}

    def on_result(r):
        if state:
            return
        # Kill the worker that has a task in flight right now.
        processing = client.processing()
        victim = next(a for a, keys in processing.items() if keys)
        state["victim_pid"] = pids[victim]
        state["keys"] = list(processing[victim])
        os.kill(pids[victim], signal.SIGKILL)

    recs = _run(fleet_dir, out, client, task_delay_s=0.8, on_result=on_result)
    assert state["keys"], "no task was in flight on the killed worker"
    logs = fleet.discover(str(fleet_dir))
    assert [r["log"] for r in recs] == logs
    assert sum(r["status"] == "ok" for r in recs) == 6
    lost = [logs[int(k.split("-")[2])] for k in state["keys"]]
    for log in lost:
        r = next(r for r in recs if r["log"] == log)
        assert r["worker"].split(":")[-1] != str(state["victim_pid"])
        assert r["status"] == "ok" or log.endswith("broken/can.log")
    client.wait_for_workers(2, timeout=60)


def test_fleet_command_line(fleet_dir, tmp_path):
    out = tmp_path / "s.csv"
    (tmp_path / "s.csv.tmp").write_text("mine\n")  # a user's file: once overwritten, renamed away
    env = dict(os.environ)
    r = subprocess.run([sys.executable, "-m", "sideslip.fleet", "--logs",
                        str(fleet_dir / "drive[01]" / "can.log"), "--vehicle", str(VEHICLE),
                        "--dbc", str(DBC), "--truth", "sibling", "--workers", "1",
                        "--report-dir", str(tmp_path / "pages"), "--output", str(out)],
                       capture_output=True, text=True, env=env, timeout=120)
    assert r.returncode == 0, r.stderr
    assert "fleet: 2 logs (0 failed)" in r.stdout
    assert "2/2" in r.stderr  # the progress bar
    recs = [json.loads(x) for x in (tmp_path / "s.csv.jsonl").read_text().splitlines()]
    assert len(recs) == 2 and all((tmp_path / "pages" / x["report"]).exists() for x in recs)
    assert (tmp_path / "pages" / "index.html").exists()
    assert (tmp_path / "s.csv.tmp").read_text() == "mine\n"
    assert out.read_text().startswith("log,status,")
    assert [f for f in os.listdir(tmp_path) if ".tmp." in f] == []


def test_fleet_with_an_input_map(fleet_dir, tmp_path):
    # Logs in another car's layout (tests/tools/input_map/car_b.*), decoded through the map.
    maps = SOURCE_DIR / "tests" / "tools" / "input_map"
    logs = tmp_path / "car_b"
    for i in (0, 1):
        # The text drive beside the log is the reference (--truth sibling).
        shutil.copytree(fleet_dir / f"drive{i}", logs / f"drive{i}")
        r = run_cli("convert", "--dataset", fleet_dir / f"drive{i}", "--dbc", maps / "car_b.dbc",
                    "--inputs", maps / "car_b.toml", "--vehicle", VEHICLE, "--output",
                    logs / f"drive{i}" / "can.log")
        assert r.returncode == 0, r.stderr
    out = tmp_path / "s.csv"
    r = subprocess.run([sys.executable, "-m", "sideslip.fleet", "--logs",
                        str(logs / "drive*" / "can.log"), "--vehicle", str(VEHICLE),
                        "--dbc", str(maps / "car_b.dbc"), "--inputs", str(maps / "car_b.toml"),
                        "--truth", "sibling", "--workers", "1", "--no-progress",
                        "--output", str(out)], capture_output=True, text=True, timeout=120)
    recs = [json.loads(x) for x in (tmp_path / "s.csv.jsonl").read_text().splitlines()]
    assert r.returncode == 0, (r.stdout, [x["error"] for x in recs])
    assert [x["status"] for x in recs] == ["ok", "ok"]
    # The same numbers as the logs in this build's own layout.
    ref = fleet.run([str(fleet_dir / f"drive{i}" / "can.log") for i in (0, 1)], str(VEHICLE),
                    str(tmp_path / "ref.csv"), dbc=str(DBC), truth="sibling",
                    options={"estimator": "fgls"}, workers=1, progress=False)
    for a, b in zip(recs, ref):
        assert a["samples"] == b["samples"]
        assert abs(a["beta_rmse_deg"] - b["beta_rmse_deg"]) < 0.02  # car_b's bound (tests/tools)


def test_fleet_on_an_existing_scheduler(fleet_dir, tmp_path, client):
    out = tmp_path / "s.csv"
    r = subprocess.run([sys.executable, "-m", "sideslip.fleet", "--logs",
                        str(fleet_dir / "drive2" / "can.log"), "--vehicle", str(VEHICLE),
                        "--dbc", str(DBC), "--scheduler", client.scheduler.address,
                        "--no-progress", "--output", str(out)],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    rec = json.loads((tmp_path / "s.csv.jsonl").read_text())
    # Ran on one of the fixture cluster's workers, not in a cluster of its own.
    assert rec["status"] == "ok" and int(rec["worker"].split(":")[-1]) in client.run(
        os.getpid).values()


def test_fleet_refuses_what_it_cannot_run_before_it_starts(fleet_dir, tmp_path):
    # Each was a hang (--workers 0), a traceback, or a run that replaced one of its own inputs.
    log = str(fleet_dir / "drive0" / "can.log")
    vehicle = tmp_path / "v.toml"
    shutil.copy(VEHICLE, vehicle)
    before = vehicle.read_bytes()
    base = [sys.executable, "-m", "sideslip.fleet", "--logs", log, "--dbc", str(DBC),
            "--no-progress"]
    cases = (
        (["--vehicle", str(vehicle), "--workers", "0", "--output", str(tmp_path / "a.csv")],
         "--workers: at least 1"),
        (["--vehicle", str(vehicle), "--window", "-1", "--output", str(tmp_path / "a.csv")],
         "expected a count"),
        (["--vehicle", str(vehicle), "--estimator", "kf", "--lag", "2", "--output",
          str(tmp_path / "a.csv")], "kf has no window and no lag"),
        (["--vehicle", str(tmp_path / "none.toml"), "--output", str(tmp_path / "a.csv")],
         "none.toml: no such file"),
        (["--vehicle", str(DBC), "--output", str(tmp_path / "a.csv")], "--vehicle: "),
        (["--vehicle", str(vehicle), "--output", str(tmp_path / "no" / "a.csv")],
         "does not exist"),
        (["--vehicle", str(vehicle), "--output", str(tmp_path)], "is a folder"),
        (["--vehicle", str(vehicle), "--output", str(vehicle)], "is also the input"),
        (["--vehicle", str(vehicle), "--truth", str(tmp_path / "nothing"), "--output",
          str(tmp_path / "a.csv")], "neither 'sibling' nor a folder"),
    )
    for extra, want in cases:
        r = subprocess.run(base + extra, capture_output=True, text=True, timeout=60)
        assert r.returncode == 2 and want in r.stderr, (extra, r.returncode, r.stderr[-300:])
    assert vehicle.read_bytes() == before
    assert not (tmp_path / "a.csv").exists() and not (tmp_path / "a.csv.jsonl").exists()


def test_a_rerun_redoes_a_log_replaced_since_its_record(tmp_path, client):
    # The fingerprint covered the vehicle and the options only: a log replaced by another drive
    # kept its old figures.
    logs = tmp_path / "logs"
    simulate(logs / "a", "step-steer", seed=3)
    out = tmp_path / "s.csv"
    first = _run(logs, out, client)
    shutil.rmtree(logs / "a")
    simulate(logs / "a", "lane-change", seed=3)
    second = _run(logs, out, client)
    assert first[0]["status"] == second[0]["status"] == "ok"
    assert second[0]["samples"] != first[0]["samples"]
    # Unchanged, it is skipped (its record kept as it was).
    third = _run(logs, out, client)
    assert third[0]["elapsed_s"] == second[0]["elapsed_s"]


def test_a_text_drive_is_paired_with_its_truth_by_time(tmp_path, client):
    # A --truth drive of the same length but other times (another drive) was scored by position.
    logs, truth = tmp_path / "logs", tmp_path / "truth"
    simulate(logs / "x", "step-steer", seed=4)
    shutil.copytree(logs / "x", truth / "x")
    (logs / "x" / "beta_true.txt").unlink()
    (logs / "x" / "can.log").unlink()  # the text drive, not its CAN log
    t = (truth / "x" / "t.txt").read_text().split()
    (truth / "x" / "t.txt").write_text("".join(f"{float(v) + 3.0:.9e}\n" for v in t))
    recs = fleet.run(fleet.discover(str(logs)), str(VEHICLE), str(tmp_path / "s.csv"),
                     truth=str(truth), client=client, progress=False)
    assert recs[0]["status"] == "error" and "not this drive's reference" in recs[0]["error"]
