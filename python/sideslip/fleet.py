"""Fleet reprocessing on Dask: estimate + metrics over many logs, one task per log.

    python3 -m sideslip.fleet --logs 'drives/*/can.log' --vehicle V --dbc dbc/sideslip.dbc \\
        --truth sibling --output summary.csv [--scheduler tcp://HOST:8786] [--workers 2]

A log is a candump file (``*.log``, run through the ECU application as ``sideslip
estimate --log``) or a drive folder in the Stanford text layout (run as ``estimate
--dataset``). Results are appended as each task finishes to ``OUTPUT`` (CSV) and
``OUTPUT.jsonl`` (JSON lines); at the end the CSV is rewritten in input order, one row
per input. A log that fails is reported with its error; the rest finish. A re-run
skips logs whose last record is ``ok`` for the same vehicle and options.
See docs/fleet.md.
"""

from __future__ import annotations

import argparse
import csv
import glob
import hashlib
import io
import json
import math
import os
import sys
import time
from typing import Any, Dict, Iterable, List, Optional

import numpy as np

from ._args import count
from ._files import write_text_atomically

FIELDS = [
    "log", "status", "error", "kind", "samples", "duration_s", "beta_rmse_deg",
    "beta_in_2sigma", "frames", "rejected_frames", "valid_samples", "flag_counts",
    "counters", "elapsed_s", "worker", "fingerprint", "report",
]


def discover(spec: str) -> List[str]:
    """Inputs of ``--logs``: a folder (its ``*.log`` files and text-drive folders, at any
    depth) or a glob pattern; sorted, absolute, without duplicates."""
    if os.path.isdir(spec):
        found = set(glob.glob(os.path.join(spec, "**", "*.log"), recursive=True))
        for root, _dirs, files in os.walk(spec):
            if "t.txt" in files and not any(f.endswith(".log") for f in files):
                found.add(root)
    else:
        found = set(glob.glob(spec, recursive=True))
    return sorted(os.path.abspath(p) for p in found)


def _truth_for(log: str, truth: Optional[str]) -> Optional[str]:
    if truth is None:
        return None
    if truth == "sibling":
        d = log if os.path.isdir(log) else os.path.dirname(log)
        if not os.path.exists(os.path.join(d, "beta_true.txt")):
            return None
        if not os.path.exists(os.path.join(d, "t.txt")):  # was "t.txt:0: cannot open file"
            raise ValueError(f"{d}/beta_true.txt: the reference has no t.txt beside it (its "
                             "times, as simulate writes them)")
        return d
    stem = os.path.splitext(os.path.basename(log.rstrip("/")))[0]
    d = os.path.join(truth, stem)
    return d if os.path.isdir(d) else None


def process_log(log: str, vehicle_toml: str, vehicle_label: str, dbc: Optional[str],
                truth: Optional[str], options: Dict[str, Any], report_dir: Optional[str] = None,
                task_delay_s: float = 0.0) -> Dict[str, Any]:
    """One task: estimate one log and summarise it. Never raises for a bad log: the error
    (the CLI's FILE:LINE: message) goes into the record."""
    import socket

    import sideslip

    t0 = time.perf_counter()
    rec: Dict[str, Any] = {"log": log, "status": "ok", "error": "",
                           "worker": f"{socket.gethostname()}:{os.getpid()}"}
    try:
        if task_delay_s > 0:
            time.sleep(task_delay_s)  # testing aid: keeps a task in flight (see tests)
        v = sideslip.Vehicle.from_toml_string(vehicle_toml, vehicle_label)
        tdir = _truth_for(log, truth)
        if os.path.isdir(log):
            rec["kind"] = "dataset"
            drive = sideslip.load_dataset(log)
            df = sideslip.estimate(v, drive, **{k: o for k, o in options.items() if k != "inputs"})
            rec["frames"] = 0
            rec["rejected_frames"] = 0
            rec["counters"] = {}
            inputs = drive
        else:
            rec["kind"] = "candump"
            if dbc is None:
                raise sideslip.InputError(f"{log}:0: a candump log needs --dbc")
            opts = {k: options[k] for k in ("estimator", "window", "lag", "prior_mode",
                                            "use_float", "inputs") if k in options}
            df = sideslip.estimate_log(v, log, dbc, tdir, **opts)
            c = df.attrs["counters"]
            rec["frames"] = df.attrs["frames"]
            rec["rejected_frames"] = int(sum(n for k, n in c.items() if k.startswith("rejected")))
            rec["counters"] = c
            inputs = (sideslip.read_log(log, dbc, options.get("inputs"), vehicle=v)
                      if report_dir else None)
        rec["samples"] = int(len(df))
        t = df["t_s"].to_numpy()
        rec["duration_s"] = float(t[-1] - t[0]) if len(t) > 1 else 0.0
        rec["valid_samples"] = int(df["valid"].sum())
        rec["flag_counts"] = {f: int(df[f].sum()) for f in sideslip.STATUS_FLAGS}
        ref = None
        if "beta_true_rad" in df:
            ref = df["beta_true_rad"].to_numpy()
        elif tdir is not None and os.path.isdir(log):
            # Paired by time, not by position: a reference of the same length but other times
            # (another drive) was scored as this one's.
            td = sideslip.load_dataset(tdir)
            if "beta_true_rad" not in td:
                raise sideslip.InputError(f"{tdir}/beta_true.txt:0: the --truth drive has none")
            if len(td) != len(df) or not np.array_equal(td["t_s"].to_numpy(), t):
                raise sideslip.InputError(
                    f"{tdir}/t.txt: its {len(td)} times are not {log}'s {len(df)}: not this "
                    "drive's reference")
            ref = td["beta_true_rad"].to_numpy()
        if ref is not None:
            e = df["beta_rad"].to_numpy() - ref
            rec["beta_rmse_deg"] = float(np.degrees(np.sqrt(np.mean(e * e))))
            rec["beta_in_2sigma"] = float(np.mean(np.abs(e) <= 2 * df["beta_sigma_rad"].to_numpy()))
        if report_dir:
            from . import report

            os.makedirs(report_dir, exist_ok=True)
            name = hashlib.sha1(log.encode()).hexdigest()[:10] + ".html"
            page = os.path.join(report_dir, name)
            est = df.copy()
            if ref is not None and "beta_true_rad" not in est:
                est["beta_true_rad"] = ref
            report.write_drive_page(page, est, inputs, title=log)
            rec["report"] = name
    except Exception as e:  # noqa: BLE001 - any failure of one log is that log's result
        rec["status"] = "error"
        rec["error"] = f"{type(e).__name__}: {e}" if not isinstance(e, ValueError) else str(e)
    rec["elapsed_s"] = time.perf_counter() - t0
    return rec


def fingerprint(vehicle_toml: str, dbc: Optional[str], truth: Optional[str],
                options: Dict[str, Any], report_dir: Optional[str] = None) -> str:
    """What a record was made with: the vehicle text, the DBC's and the input map's contents
    (a path alone kept a result across an edited DBC), the truth, the options and the report
    folder (a re-run asking for pages re-runs the logs that have none)."""
    h = hashlib.sha256()
    h.update(vehicle_toml.encode())
    for path in (dbc, options.get("inputs")):
        if path and os.path.isfile(path):
            with open(path, "rb") as f:
                h.update(hashlib.sha256(f.read()).digest())
    h.update(json.dumps([dbc, truth, options, report_dir], sort_keys=True).encode())
    return h.hexdigest()[:16]


def source_stamp(log: str) -> str:
    """Size and modification time of a log (of each file of a drive folder): a log replaced
    since its record was written is run again (a re-run reported the old drive's figures)."""
    files = ([os.path.join(log, f) for f in sorted(os.listdir(log))] if os.path.isdir(log)
             else [log])
    parts = []
    for f in files:
        st = os.stat(f)
        parts.append(f"{os.path.basename(f)}:{st.st_size}:{st.st_mtime_ns}")
    return hashlib.sha256("|".join(parts).encode()).hexdigest()[:16]


def load_done(jsonl: str) -> Dict[str, Dict[str, Any]]:
    """Last record per log of an earlier run (a torn last line is ignored)."""
    done: Dict[str, Dict[str, Any]] = {}
    if os.path.exists(jsonl):
        # A line that is not a record (a torn write, a foreign line, bytes that are not UTF-8)
        # is passed over: its log is simply run again.
        with open(jsonl, encoding="utf-8", errors="replace") as f:
            for line in f:
                try:
                    r = json.loads(line)
                except json.JSONDecodeError:
                    continue
                if isinstance(r, dict) and isinstance(r.get("log"), str):
                    done[r["log"]] = r
    return done


def _csv_row(r: Dict[str, Any]) -> Dict[str, Any]:
    out = {}
    for k in FIELDS:
        v = r.get(k, "")
        if isinstance(v, dict):
            v = json.dumps(v, sort_keys=True)
        elif isinstance(v, float) and math.isnan(v):
            v = ""
        out[k] = v
    return out


def write_csv(path: str, records: Iterable[Dict[str, Any]]) -> None:
    # Through a temporary of its own (a user's PATH.tmp was overwritten and renamed away).
    buf = io.StringIO(newline="")
    w = csv.DictWriter(buf, fieldnames=FIELDS)
    w.writeheader()
    for r in records:
        w.writerow(_csv_row(r))
    write_text_atomically(path, buf.getvalue(), newline="")


def make_client(scheduler: Optional[str], workers: int):
    """An existing scheduler, or a LocalCluster of ``workers`` single-threaded worker
    processes on 127.0.0.1 only (no dashboard)."""
    from distributed import Client, LocalCluster

    if scheduler:
        return Client(scheduler), None
    cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                           host="127.0.0.1", dashboard_address=None, scheduler_port=0,
                           silence_logs=40)
    return Client(cluster), cluster


def run(logs: List[str], vehicle_path: str, output: str, *, dbc: Optional[str] = None,
        truth: Optional[str] = None, options: Optional[Dict[str, Any]] = None,
        client=None, scheduler: Optional[str] = None, workers: int = 2,
        report_dir: Optional[str] = None, progress: bool = True, task_delay_s: float = 0.0,
        on_result=None) -> List[Dict[str, Any]]:
    """Run the fleet; returns one record per input (in input order). ``on_result`` (if
    given) is called with each record as it arrives (tests use it)."""
    from distributed import as_completed

    options = dict(options or {})
    with open(vehicle_path, encoding="utf-8") as f:
        vehicle_toml = f.read()
    if inputs_missing := [p for p in logs if not os.path.exists(p)]:
        raise SystemExit(f"--logs: {inputs_missing[0]}: no such file or folder")
    fp = fingerprint(vehicle_toml, dbc, truth, options, report_dir)
    stamps = {log: source_stamp(log) for log in logs}
    if report_dir:
        os.makedirs(report_dir, exist_ok=True)  # index.html is written even if every log is done
    jsonl = output + ".jsonl"
    done = load_done(jsonl)
    results: Dict[str, Dict[str, Any]] = {}
    todo = []
    for log in logs:
        prev = done.get(log)
        if prev and prev.get("status") == "ok" and prev.get("fingerprint") == fp and \
                prev.get("source_stamp") == stamps[log]:
            results[log] = prev
        else:
            todo.append(log)
    own = None
    if client is None:
        client, own = make_client(scheduler, workers)
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(logs), initial=len(logs) - len(todo), unit="log", file=sys.stderr)
    new_csv = not os.path.exists(output) or not done
    try:
        futures = [client.submit(process_log, log, vehicle_toml, os.path.abspath(vehicle_path),
                                 dbc, truth, options, report_dir, task_delay_s, pure=False,
                                 key=f"sideslip-log-{i}-{fp}-{time.time_ns()}")
                   for i, log in enumerate(todo)]
        with open(jsonl, "a", encoding="utf-8") as jf, \
                open(output, "w" if new_csv else "a", newline="", encoding="utf-8") as cf:
            w = csv.DictWriter(cf, fieldnames=FIELDS)
            if new_csv:
                w.writeheader()
            for fut in as_completed(futures):
                try:
                    r = fut.result()
                except Exception as e:  # noqa: BLE001 - e.g. a task lost more often than allowed
                    i = futures.index(fut)
                    r = {"log": todo[i], "status": "error", "error": f"{type(e).__name__}: {e}"}
                r["fingerprint"] = fp
                r["source_stamp"] = stamps[r["log"]]
                results[r["log"]] = r
                jf.write(json.dumps(r, sort_keys=True) + "\n")
                jf.flush()
                w.writerow(_csv_row(r))
                cf.flush()
                if bar is not None:
                    bar.update(1)
                    if r["status"] != "ok":
                        bar.write(f"{r['log']}: {r['error']}")
                if on_result is not None:
                    on_result(r)
    finally:
        if bar is not None:
            bar.close()
        if own is not None:
            client.close()
            own.close()
    ordered = [results[log] for log in logs]
    write_csv(output, ordered)
    if report_dir:
        from . import report

        report.write_fleet_page(os.path.join(report_dir, "index.html"), ordered)
    return ordered


def _output_problem(a: argparse.Namespace, logs: List[str]) -> Optional[str]:
    """Why --output (and OUTPUT.jsonl) cannot be written, else None: a folder, a missing
    folder, or one of the run's inputs (the vehicle file, the DBC, a log, a drive's file: the
    run replaced them), as the CLI refuses such outputs."""
    out = a.output
    if os.path.isdir(out):
        return f"--output {out}: is a folder, not a file"
    folder = os.path.dirname(os.path.abspath(out))
    if not os.path.isdir(folder):
        return f"--output {out}: the folder {folder} does not exist"
    if a.report_dir and os.path.exists(a.report_dir) and not os.path.isdir(a.report_dir):
        return f"--report-dir {a.report_dir}: exists and is not a folder"
    inputs = [a.vehicle, a.dbc, a.inputs]
    for log in logs:
        inputs += ([os.path.join(log, f) for f in os.listdir(log)] if os.path.isdir(log)
                   else [log])
    for target in (out, out + ".jsonl"):
        if not os.path.exists(target):
            continue
        for path in inputs:
            if path and os.path.exists(path) and os.path.samefile(path, target):
                return f"--output {out}: {target} is also the input {path}: nothing written"
    return None


def main(argv: Optional[List[str]] = None) -> int:
    p = argparse.ArgumentParser(prog="python3 -m sideslip.fleet", description=__doc__.split("\n")[0])
    p.add_argument("--logs", required=True, help="folder or glob of candump logs / text drives")
    p.add_argument("--vehicle", required=True, help="vehicle TOML file")
    p.add_argument("--dbc", help="bus DBC (candump logs; must match this build)")
    p.add_argument("--inputs", help="input map onto the car's own DBC given as --dbc "
                                    "(docs/input-map.md)")
    p.add_argument("--truth", help="'sibling' (beta_true.txt next to each log) or a folder "
                                   "holding one text drive per log stem")
    p.add_argument("--scheduler", help="existing Dask scheduler, e.g. tcp://HOST:8786 "
                                       "(default: a LocalCluster on 127.0.0.1)")
    p.add_argument("--workers", type=count, default=2, help="LocalCluster worker processes")
    p.add_argument("--estimator", default="fgls", choices=["fgls", "kf", "batch", "nonlinear",
                                                           "adaptive"])
    p.add_argument("--window", type=count, help="window length (default 5; not kf, batch)")
    p.add_argument("--lag", type=count)
    p.add_argument("--prior-mode", choices=["paper", "marginal"], help="fgls's (default paper)")
    p.add_argument("--report-dir", help="also write an HTML page per log and index.html")
    p.add_argument("--no-progress", action="store_true")
    p.add_argument("--task-delay-s", type=float, default=0.0, help=argparse.SUPPRESS)
    p.add_argument("--output", required=True, help="summary CSV (JSON lines in OUTPUT.jsonl)")
    a = p.parse_args(argv)
    if a.inputs and not a.dbc:
        p.error("--inputs needs --dbc (the car's DBC the map refers to)")
    if a.truth and a.truth != "sibling" and not os.path.isdir(a.truth):
        p.error(f"--truth {a.truth}: neither 'sibling' nor a folder")
    if a.workers == 0:
        p.error("--workers: at least 1 (0 workers waited for ever)")
    if a.estimator in ("kf", "batch") and (a.window is not None or a.lag is not None):
        p.error(f"--window / --lag: {a.estimator} has no window and no lag")
    logs = discover(a.logs)
    if not logs:
        p.error(f"--logs {a.logs}: no logs found")
    for opt, path in (("--vehicle", a.vehicle), ("--dbc", a.dbc), ("--inputs", a.inputs)):
        if path and not os.path.isfile(path):
            p.error(f"{opt} {path}: no such file")
    import sideslip

    try:  # checked once here, not once per log
        sideslip.Vehicle.from_toml(a.vehicle)
    except sideslip.InputError as e:
        p.error(f"--vehicle: {e}")
    if err := _output_problem(a, logs):
        p.error(err)
    options = {"estimator": a.estimator, "window": a.window, "lag": a.lag,
               "prior_mode": a.prior_mode}
    if a.inputs:
        options["inputs"] = os.path.abspath(a.inputs)  # part of the re-run fingerprint
    t0 = time.perf_counter()
    try:
        recs = run(logs, a.vehicle, a.output, dbc=a.dbc, truth=a.truth, options=options,
                   scheduler=a.scheduler, workers=a.workers, report_dir=a.report_dir,
                   progress=not a.no_progress, task_delay_s=a.task_delay_s)
    except OSError as e:  # an unreachable --scheduler, a full disk: named, not a traceback
        where = f"--scheduler {a.scheduler}: " if a.scheduler else ""
        print(f"error: {where}{e}", file=sys.stderr)
        return 3
    bad = [r for r in recs if r["status"] != "ok"]
    samples = sum(int(r.get("samples") or 0) for r in recs)
    print(f"fleet: {len(recs)} logs ({len(bad)} failed), {samples} samples, "
          f"{time.perf_counter() - t0:.2f} s -> {a.output}")
    for r in bad:
        print(f"  {r['log']}: {r['error']}")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
