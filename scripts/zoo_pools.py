"""The zoo's held-out seed pools (tools/host/zoo.hpp), for the scripts that make a choice: they
refuse a drive folder of any of them, since choices are made on training seeds only; and what
those scripts share (their drive folders, --proxy-deg, the parallel runs)."""
import contextlib
import csv
import json
import math
import multiprocessing
import os
import subprocess
import sys
import tomllib

# name, seeds: kZooHeldOutPools (kZooScoredSeeds ... kZooSixthSeeds).
HELD_OUT = (("scored", range(2000, 2300)), ("confirmation", range(5000, 5300)),
            ("fresh", range(6000, 6300)), ("fourth", range(7000, 7300)),
            ("fifth", range(8000, 8300)), ("sixth", range(9000, 9300)))


def refuse_held_out(dirs):
    for d in dirs:
        base = os.path.basename(d.rstrip("/"))
        if not base.isdigit():
            continue
        for name, seeds in HELD_OUT:
            if int(base) in seeds:
                sys.exit(f"{os.path.basename(sys.argv[0])}: {d} is a {name} seed "
                         f"({seeds.start}-{seeds.stop - 1}): choices are made on training seeds "
                         "only")


def proxy_option(args, prog):
    """--proxy-deg D (0.5 ... 3) at the front of args: (D, the rest); 3 without it."""
    if len(args) < 2 or args[0] != "--proxy-deg":
        return 3.0, args
    try:
        proxy = float(args[1])
    except ValueError:
        proxy = -1.0
    if not 0.5 <= proxy <= 3.0:
        sys.exit(f"{prog}: --proxy-deg takes 0.5 ... 3")
    return proxy, args[2:]


def training_drives(roots, usage):
    """The drive folders under roots (sideslip zoo --write-drives: OUT/drives), none held out."""
    if not roots or not all(os.path.isdir(r) for r in roots):
        sys.exit(usage)
    drives = [os.path.join(r, d) for r in roots for d in sorted(os.listdir(r))
              if os.path.isdir(os.path.join(r, d))]
    if not drives:
        sys.exit(f"{os.path.basename(sys.argv[0])}: {', '.join(roots)}: no drives")
    refuse_held_out(drives)
    return drives


@contextlib.contextmanager
def runs_exit_on_error():
    """Within it, a failed sideslip run, a missing drive file or a ValueError (a bad output,
    naming its drive) ends the script with its message instead of a traceback."""
    prog = os.path.basename(sys.argv[0])
    try:
        yield
    except subprocess.CalledProcessError as e:
        err = e.stderr if isinstance(e.stderr, str) else (e.stderr or b"").decode(errors="replace")
        sys.exit(f"{prog}: {' '.join(e.cmd)} exited {e.returncode}: {err.strip()}")
    except (ValueError, OSError) as e:  # a bad or missing drive file: its path is in e
        sys.exit(f"{prog}: {e}")


def map_drives(run_drive, extra, drives):
    """run_drive(d, extra) for every drive on every core; a failed sideslip run, a missing drive
    file or a ValueError the worker raises (a worker must not sys.exit: the pool would hang) ends
    the script with its message."""
    with runs_exit_on_error():
        with multiprocessing.Pool(os.cpu_count()) as pool:
            return pool.starmap(run_drive, [(d, extra) for d in drives], chunksize=4)


def run_estimate(exe, drive, vehicle, args, tmp_prefix, columns=(), summary=False):
    """Run `sideslip estimate --dataset drive --vehicle vehicle ARGS` and read what it wrote:
    (cols, js, stdout). cols maps each name of columns to that CSV column as a list of floats
    (the reader of the estimate CSV for the scripts that share it); js is the --json object with summary,
    else None. Its files are tmp_prefix.csv and .json, removed afterwards. A failed run raises
    subprocess.CalledProcessError (stderr in e.stderr); a CSV without one of the columns, a row
    without a number in one, or no rows raises ValueError naming the drive, the options and the
    CSV line (a worker of map_drives must not sys.exit)."""
    out, js = tmp_prefix + ".csv", tmp_prefix + ".json"
    what = f"{drive}: sideslip estimate {' '.join(args)}"
    try:
        done = subprocess.run([exe, "estimate", "--dataset", drive, "--vehicle", vehicle,
                               "--output", out, *(["--json", js] if summary else []), *args],
                              check=True, capture_output=True, text=True)
        parsed = None
        if summary:
            with open(js, encoding="utf-8") as f:
                parsed = json.load(f)
        cols = {name: [] for name in columns}
        if columns:
            with open(out, encoding="utf-8", newline="") as f:
                reader = csv.DictReader(f)
                missing = [c for c in columns if c not in (reader.fieldnames or ())]
                if missing:
                    raise ValueError(f"{what}: its CSV has no column {', '.join(missing)}")
                for line, r in enumerate(reader, start=2):
                    for name in columns:
                        try:
                            v = float(r[name])
                        except (TypeError, ValueError):
                            v = math.nan
                        if not math.isfinite(v):  # the CLI never writes nan or inf
                            raise ValueError(f"{what}: CSV line {line} has no number for "
                                             f"{name}")
                        cols[name].append(v)
            if not cols[columns[0]]:
                raise ValueError(f"{what} wrote no rows")
        return cols, parsed, done.stdout
    finally:
        for p in (out, js):
            if os.path.exists(p):
                os.remove(p)


def whole_drive_rmse_deg(exe, drive, vehicle, args, tmp_prefix):
    """The whole drive's beta RMSE (deg) of `sideslip estimate` on a drive folder with the given
    vehicle file and options, read from its --json (10 digits, not the printed line's 4, which
    would decide "better" on rounded values). A failed run raises subprocess.CalledProcessError
    (stderr in e.stderr)."""
    return estimate_drive(exe, drive, vehicle, args, tmp_prefix)[0]


def estimate_drive(exe, drive, vehicle, args, tmp_prefix, samples=False):
    """whole_drive_rmse_deg's run, returning (RMSE deg, beta_rad, beta_true_rad): with samples,
    the two columns of its CSV as lists of floats, else None, None."""
    cols, js, _ = run_estimate(exe, drive, vehicle, args, tmp_prefix,
                               ("beta_rad", "beta_true_rad") if samples else (), summary=True)
    rmse = float(js["beta_rmse_deg"]["whole"])
    if not samples:
        return rmse, None, None
    return rmse, cols["beta_rad"], cols["beta_true_rad"]


def rear_stiffness(path):
    """[vehicle] cornering_stiffness_rear_npr of a vehicle file (N/rad). A file that cannot be
    read or parsed, or whose value is missing or not a positive finite number, raises ValueError
    naming the file (a worker of map_drives must not sys.exit)."""
    try:
        with open(path, "rb") as f:
            c = tomllib.load(f)["vehicle"]["cornering_stiffness_rear_npr"]
    except (OSError, tomllib.TOMLDecodeError, KeyError, TypeError) as e:
        raise ValueError(f"{path}: no [vehicle] cornering_stiffness_rear_npr ({e})") from None
    if isinstance(c, bool) or not isinstance(c, (int, float)) or not 0.0 < c < float("inf"):
        raise ValueError(f"{path}: [vehicle] has no positive cornering_stiffness_rear_npr")
    return float(c)
