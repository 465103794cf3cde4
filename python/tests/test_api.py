"""The Python API against the CLI: same numbers bit for bit, same error messages."""

import math
import re
import threading
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import sideslip
from conftest import DBC, SOURCE_DIR, VEHICLE, assert_same_text, run_cli


def _python_csv(df: pd.DataFrame) -> str:
    """The CLI's CSV layout, formatted by Python itself (not by the module's writer)."""
    truth = "beta_true_rad" in df
    lines = ["t_s,beta_rad,yaw_rate_radps,beta_sigma_rad,status" + (",beta_true_rad" if truth
                                                                   else "")]
    for row in df.itertuples(index=False):
        s = (f"{row.t_s:.6f},{row.beta_rad:.9e},{row.yaw_rate_radps:.9e},"
             f"{row.beta_sigma_rad:.9e},{int(row.status)}")
        if truth:
            s += f",{row.beta_true_rad:.9e}"
        lines.append(s)
    return "\n".join(lines) + "\n"


CASES = [
    ("fgls", []),
    ("fgls", ["--lag", "0"]),
    ("fgls", ["--window", "8", "--prior-mode", "marginal", "--lag", "3"]),
    ("fgls", ["--float"]),
    ("fgls", ["--ay-offset-walk", "0.001"]),
    ("kf", []),
    ("batch", []),
    ("nonlinear", ["--lag", "0"]),
    ("kf", ["--road-mu", "0.3"]),
    ("fgls", ["--lag", "0", "--road-mu", "0.3"]),
    ("nonlinear", ["--lag", "0", "--road-mu", "0.3"]),
]


def _kwargs(extra):
    kw = {}
    it = iter(extra)
    for a in it:
        if a == "--float":
            kw["use_float"] = True
            continue
        v = next(it)
        key = {"--lag": "lag", "--window": "window", "--prior-mode": "prior_mode",
               "--ay-offset-walk": "ay_offset_walk", "--road-mu": "road_mu"}[a]
        kw[key] = (v if key == "prior_mode" else
                   float(v) if key in ("ay_offset_walk", "road_mu") else int(v))
    return kw


@pytest.mark.parametrize("estimator,extra", CASES)
def test_estimate_equals_cli_bit_for_bit(lane_change, tmp_path, estimator, extra):
    out = tmp_path / "cli.csv"
    r = run_cli("estimate", "--dataset", lane_change, "--vehicle", VEHICLE, "--estimator",
                estimator, *extra, "--output", out)
    assert r.returncode == 0, r.stderr
    cli_text = out.read_text()
    v = sideslip.Vehicle.from_toml(VEHICLE)
    drive = sideslip.load_dataset(lane_change)
    df = sideslip.estimate(v, drive, estimator=estimator, **_kwargs(extra))
    assert len(df) == len(drive) > 1000
    assert_same_text(_python_csv(df), cli_text, "python CSV vs CLI")
    assert_same_text(sideslip.format_csv(df), cli_text, "format_csv vs CLI")


def test_road_mu_arms_the_friction_gate(lane_change):
    v = sideslip.Vehicle.from_toml(VEHICLE)
    d = sideslip.load_dataset(lane_change)
    off = sideslip.estimate(v, d, estimator="kf")
    on = sideslip.estimate(v, d, estimator="kf", road_mu=0.3)
    assert np.array_equal(off["beta_rad"].to_numpy(), on["beta_rad"].to_numpy())
    newly = on["model_mismatch"] & ~off["model_mismatch"]
    assert newly.sum() > 100
    assert (on.loc[newly, "beta_sigma_rad"] >= 0.035).all()
    with pytest.raises(sideslip.InputError, match="option --road-mu: 3.5 is outside"):
        sideslip.estimate(v, d, estimator="kf", road_mu=3.5)


def test_estimate_from_numpy_arrays_equals_dataframe(lane_change):
    v = sideslip.Vehicle.from_toml(VEHICLE)
    d = sideslip.load_dataset(lane_change)
    a = sideslip.estimate(v, d["t_s"].to_numpy(), d["speed_mps"].to_numpy(),
                          d["yaw_rate_radps"].to_numpy(), d["lateral_accel_mps2"].to_numpy(),
                          d["steering_angle_rad"].to_numpy())
    b = sideslip.estimate(v, d).drop(columns=["beta_true_rad"])
    pd.testing.assert_frame_equal(a, b, check_exact=True)


def test_status_decoded_into_flags(lane_change):
    v = sideslip.Vehicle.from_toml(VEHICLE)
    df = sideslip.estimate(v, sideslip.load_dataset(lane_change), lag=0)
    assert df["warming_up"].iloc[0] and not df["warming_up"].iloc[-1]
    for name in sideslip.STATUS_FLAGS:
        assert df[name].dtype == bool
    # The flags rebuild the bitfield exactly.
    rebuilt = np.zeros(len(df), dtype=np.uint32)
    for bit, name in enumerate(sideslip.STATUS_FLAGS):
        rebuilt |= df[name].to_numpy().astype(np.uint32) << np.uint32(bit)
    np.testing.assert_array_equal(rebuilt, df["status"].to_numpy())
    assert df["valid"].all()


@pytest.mark.parametrize("estimator", ["fgls", "kf", "batch"])
def test_estimate_log_equals_cli(lane_change, tmp_path, estimator):
    v = sideslip.Vehicle.from_toml(VEHICLE)
    log = lane_change / "can.log"
    for truth in (None, lane_change):
        out = tmp_path / "cli.csv"
        args = ["estimate", "--log", log, "--dbc", DBC, "--vehicle", VEHICLE, "--estimator",
                estimator, "--output", out]
        if truth is not None:
            args += ["--truth", truth]
        r = run_cli(*args)
        assert r.returncode == 0, r.stderr
        df = sideslip.estimate_log(v, log, DBC, truth, estimator=estimator)
        assert_same_text(_python_csv(df), out.read_text(), "python CSV vs CLI")
        assert f"{df.attrs['counters']['accepted']} accepted" in r.stdout


def test_read_log_inputs_match_the_drive(lane_change):
    drive = sideslip.load_dataset(lane_change)
    df = sideslip.read_log(lane_change / "can.log", DBC)
    assert list(df.columns[:5]) == list(sideslip.INPUT_COLUMNS)
    assert "beta_rad" not in df
    c = df.attrs["counters"]
    assert c["rejected_crc"] == 0 and c["accepted"] > 3 * len(drive) // 2
    # Each step's input is the drive's latest sample, quantised by the DBC.
    j = np.searchsorted(drive["t_s"].to_numpy(), df["t_s"].to_numpy(), "right") - 1
    for col, lsb in [("speed_mps", 0.002), ("steering_angle_rad", 1e-4),
                     ("lateral_accel_mps2", 1e-3), ("yaw_rate_radps", 1e-4)]:
        a = df[col].to_numpy()
        ok = ~np.isnan(a)
        assert ok.mean() > 0.99
        assert np.abs(a[ok] - drive[col].to_numpy()[j][ok]).max() < lsb
    with_est = sideslip.read_log(lane_change / "can.log", DBC,
                                 vehicle=sideslip.Vehicle.from_toml(VEHICLE))
    assert "beta_rad" in with_est and "low_speed" in with_est


def _rewrite_with_python_can(src, dst):
    """The candump log re-written by python-can (an independent writer) as ASC or BLF."""
    import can  # Debian python3-can

    writer = can.ASCWriter(str(dst)) if dst.suffix == ".asc" else can.BLFWriter(str(dst))
    with writer:
        for msg in can.LogReader(str(src)):
            writer.on_message_received(msg)
    return dst


@pytest.mark.parametrize("suffix", [".asc", ".blf"])
def test_read_log_asc_and_blf_equal_candump(lane_change, tmp_path, suffix):
    log = lane_change / "can.log"
    ref = sideslip.read_log(log, DBC, vehicle=sideslip.Vehicle.from_toml(VEHICLE))
    other = _rewrite_with_python_can(log, tmp_path / f"can{suffix}")
    df = sideslip.read_log(other, DBC, vehicle=sideslip.Vehicle.from_toml(VEHICLE))
    assert ref.attrs["format"] == "candump" and df.attrs["format"] == suffix[1:]
    assert df.attrs["frames"] == ref.attrs["frames"] > 1000
    assert df.attrs["counters"] == ref.attrs["counters"]
    # Same frames at the same relative times: the same inputs and estimates bit for bit.
    cols = [c for c in ref.columns if c != "t_s"]
    pd.testing.assert_frame_equal(df[cols], ref[cols], check_exact=True)
    t, t_ref = df["t_s"].to_numpy(), ref["t_s"].to_numpy()
    # Within one microsecond: python-can's BLF writer rounds a float timestamp to integer
    # time units (a 1 us step was measured on some frames); ASC is exact to the microsecond.
    assert np.abs((t - t[0]) - (t_ref - t_ref[0])).max() <= 1e-6 + 1e-9


def test_truncated_blf_names_its_byte_offset(lane_change, tmp_path):
    blf = _rewrite_with_python_can(lane_change / "can.log", tmp_path / "can.blf")
    cut = tmp_path / "cut.blf"
    cut.write_bytes(blf.read_bytes()[: blf.stat().st_size // 2])
    with pytest.raises(sideslip.InputError, match=r"cut\.blf.*(byte|offset)"):
        sideslip.read_log(cut, DBC)


CAR_B = SOURCE_DIR / "tests" / "tools" / "input_map"


def test_input_map_log_equals_cli(lane_change, tmp_path):
    # The drive in another car's layout (tests/tools/input_map/car_b.*), decoded at run time.
    log = tmp_path / "car_b.log"
    r = run_cli("convert", "--dataset", lane_change, "--dbc", CAR_B / "car_b.dbc", "--inputs",
                CAR_B / "car_b.toml", "--vehicle", VEHICLE, "--output", log)
    assert r.returncode == 0, r.stderr
    out = tmp_path / "cli.csv"
    r = run_cli("estimate", "--log", log, "--dbc", CAR_B / "car_b.dbc", "--inputs",
                CAR_B / "car_b.toml", "--vehicle", VEHICLE, "--truth", lane_change,
                "--output", out)
    assert r.returncode == 0, r.stderr
    v = sideslip.Vehicle.from_toml(VEHICLE)
    df = sideslip.estimate_log(v, log, CAR_B / "car_b.dbc", lane_change,
                               inputs=CAR_B / "car_b.toml")
    assert_same_text(_python_csv(df), out.read_text(), "python CSV vs CLI (--inputs)")
    ins = sideslip.read_log(log, CAR_B / "car_b.dbc", CAR_B / "car_b.toml", vehicle=v)
    assert ins.attrs["counters"]["rejected_signal"] == 0
    assert ins["yaw_rate_radps"].notna().mean() > 0.99 and "yaw_rate_est_radps" in ins


def test_input_map_errors_name_the_map_line(lane_change, tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text((CAR_B / "car_b.toml").read_text().replace('unit = "deg/s"', 'unit = "furlong"', 1))
    assert bad.read_text() != (CAR_B / "car_b.toml").read_text()
    with pytest.raises(sideslip.InputError) as e:
        sideslip.read_log(lane_change / "can.log", CAR_B / "car_b.dbc", bad)
    assert f"{bad}:" in str(e.value) and "furlong" in str(e.value)
    with pytest.raises(sideslip.InputError, match="cannot open"):
        sideslip.read_log(lane_change / "missing.log", DBC)


def test_candump_error_names_file_line_column(tmp_path):
    bad = tmp_path / "bad.log"
    bad.write_text("(1.000000) can0 123#00\n(2.0) can0 123#00\n")
    with pytest.raises(sideslip.InputError) as e:
        sideslip.read_log(bad, DBC)
    r = run_cli("estimate", "--log", bad, "--dbc", DBC, "--vehicle", VEHICLE, "--output",
                tmp_path / "o.csv")
    assert r.returncode != 0
    assert f"{bad}:2:" in str(e.value)
    assert str(e.value) in r.stderr


def test_vehicle_errors_carry_the_cli_message(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(VEHICLE.read_text().replace("mass_kg = 1500.0", "mass_kg = -3.0"))
    with pytest.raises(sideslip.InputError) as e:
        sideslip.Vehicle.from_toml(bad)
    msg = str(e.value)
    assert msg.startswith(f"{bad}:") and "mass_kg" in msg
    r = run_cli("estimate", "--dataset", tmp_path, "--vehicle", bad, "--output",
                tmp_path / "o.csv")
    assert r.returncode != 0 and msg in r.stderr
    assert isinstance(e.value, ValueError)


def test_option_errors_carry_the_cli_message(lane_change, tmp_path):
    v = sideslip.Vehicle.from_toml(VEHICLE)
    with pytest.raises(sideslip.InputError) as e:
        sideslip.estimate(v, sideslip.load_dataset(lane_change), window=5, lag=5)
    r = run_cli("estimate", "--dataset", lane_change, "--vehicle", VEHICLE, "--lag", "5",
                "--output", tmp_path / "o.csv")
    assert str(e.value) == "option --lag: 5 must be below the window length 5"
    assert str(e.value) in r.stderr
    with pytest.raises(sideslip.InputError, match="differ in length|shape"):
        sideslip.estimate(v, [0.0, 0.01], [1.0], [0.0, 0.0], [0.0, 0.0], [0.0, 0.0])
    # A saturating-tyre option with a linear estimator was ignored: refused as the CLI refuses it.
    d = sideslip.load_dataset(lane_change)
    with pytest.raises(sideslip.InputError) as e:
        sideslip.estimate(v, d, estimator="fgls", tyre_mu=0.3)
    assert str(e.value) == ("option tyre_mu: for the saturating-tyre smoother, only with "
                            "estimator nonlinear or adaptive (elsewhere ignored)")
    with pytest.raises(sideslip.InputError, match="^options tyre_mu, gauss_newton_iterations: "):
        sideslip.estimate(v, d, estimator="kf", tyre_mu=0.3, gauss_newton_iterations=2)
    r = run_cli("estimate", "--dataset", lane_change, "--vehicle", VEHICLE, "--tyre-mu", "0.3",
                "--output", tmp_path / "o.csv")
    assert r.returncode == 2 and "option --tyre-mu: for the saturating-tyre smoother" in r.stderr


def test_a_gap_in_the_times_is_refused_as_the_cli_refuses_it(lane_change):
    """The estimators step by the vehicle file's sample period: a 10-s gap read as one step gave
    a valid-looking estimate; it is refused naming the sample, by estimate and calibrate alike."""
    v = sideslip.Vehicle.from_toml(VEHICLE)
    d = sideslip.load_dataset(lane_change)
    t = d["t_s"].to_numpy().copy()
    t[300:] += 10.0
    gapped = d.assign(t_s=t)
    want = r"^inputs\.t_s\[300\]: time step 10\.01 s from the previous sample, not the vehicle"
    with pytest.raises(sideslip.InputError, match=want):
        sideslip.estimate(v, gapped)
    with pytest.raises(sideslip.InputError, match=want):
        sideslip.calibrate(v, gapped, fit_fraction=1.0)
    t = d["t_s"].to_numpy().copy()
    t[301] = float("nan")  # a NaN step is off the period too
    with pytest.raises(sideslip.InputError, match=r"^inputs\.t_s\[301\]: nan is not a finite number"):
        sideslip.estimate(v, d.assign(t_s=t))
    assert len(sideslip.estimate(v, d)) == len(d)  # the drive itself still runs


def test_vehicle_from_dict_equals_file():
    v = sideslip.Vehicle.from_toml(VEHICLE)
    d = v.to_dict()
    assert d["vehicle"]["mass_kg"] == 1500.0
    w = sideslip.Vehicle.from_dict(d)
    assert w.to_toml() == v.to_toml()
    d["vehicle"]["wheel_count"] = 4
    with pytest.raises(sideslip.InputError, match="wheel_count"):
        sideslip.Vehicle.from_dict(d)


def test_smoother_streams_the_batch_numbers(lane_change):
    v = sideslip.Vehicle.from_toml(VEHICLE)
    d = sideslip.load_dataset(lane_change)
    m = 5
    lag0 = sideslip.estimate(v, d, window=m, lag=0)
    lagm = sideslip.estimate(v, d, window=m, lag=m - 1)
    s = sideslip.Smoother(v, window=m)
    full = 0
    for k, row in enumerate(d.itertuples(index=False)):
        out = s.step(row.speed_mps, row.steering_angle_rad, row.lateral_accel_mps2,
                     row.yaw_rate_radps)
        assert out["beta_rad"] == lag0["beta_rad"].iloc[k]
        assert out["beta_sigma_rad"] == lag0["beta_sigma_rad"].iloc[k]
        assert out["status"] == lag0["status"].iloc[k]
        if out["window_samples"] == m and k < len(d) - 1:
            back = s.at_lag(m - 1)
            assert back["beta_rad"] == lagm["beta_rad"].iloc[k - m + 1]
            full += 1
    assert full > len(d) // 2
    assert s.at_lag(m) is None


def test_calibrate_writes_the_cli_file(gentle_lap, tmp_path):
    out = tmp_path / "cal.toml"
    # A start with C_f 25 % low (the demo file is the simulated car itself: nothing to improve),
    # on the whole gentle lap.
    start = tmp_path / "start.toml"
    text = Path(VEHICLE).read_text()
    text, n = re.subn(r"(?m)^cornering_stiffness_front_npr = .*$",
                      "cornering_stiffness_front_npr = 99000.0", text)
    assert n == 1
    start.write_text(text)
    r = run_cli("calibrate", "--dataset", gentle_lap, "--vehicle", start, "--fit-fraction", 1,
                "--output", out)
    assert r.returncode == 0, r.stderr
    d = sideslip.load_dataset(gentle_lap)
    v, fit = sideslip.calibrate(sideslip.Vehicle.from_toml(str(start)), d, fit_fraction=1.0)
    assert v.to_toml() == out.read_text()
    assert fit["rows_used"] == len(d)
    # The CLI prints "  <key>  start -> value  (SE ...)" per fitted value.
    for key in ("cornering_stiffness_front_npr", "cornering_stiffness_rear_npr"):
        line = next(ln for ln in r.stdout.splitlines() if ln.split()[:1] == [key])
        assert f"{fit[key]:.6g}" in line and f"SE {fit[key + '_std_error']:.3g}" in line
    assert fit["fisher_condition"] > 0


def test_calibrate_refuses_what_the_cli_refuses(lane_change, tmp_path):
    out = tmp_path / "cal.toml"
    r = run_cli("calibrate", "--dataset", lane_change, "--vehicle", VEHICLE, "--output", out)
    assert r.returncode == 1 and not out.exists()
    with pytest.raises(sideslip.CalibrationRefused) as e:
        sideslip.calibrate(sideslip.Vehicle.from_toml(VEHICLE), sideslip.load_dataset(lane_change))
    assert str(e.value) in r.stderr and "too short" in str(e.value)
    assert isinstance(e.value, sideslip.InputError)


def test_keep_stiffness_alone_is_refused_as_the_cli_refuses_it(gentle_lap, tmp_path):
    # keep_stiffness leaves the noise fit only: alone (or with the stiffness fit's options) it
    # returned the start values as "(noise calibrated)".
    v = sideslip.Vehicle.from_toml(VEHICLE)
    d = sideslip.load_dataset(gentle_lap)
    for kwargs, want in (({}, "keep_stiffness leaves nothing to fit"),
                         ({"fit_noise": True, "fit_inertia": True}, "which keep_stiffness skips"),
                         ({"fit_noise": True, "max_rear_stiffness_raise": 2.0},
                          "which keep_stiffness skips")):
        with pytest.raises(sideslip.InputError, match=want):
            sideslip.calibrate(v, d, keep_stiffness=True, **kwargs)
    out = tmp_path / "cal.toml"
    r = run_cli("calibrate", "--dataset", gentle_lap, "--vehicle", VEHICLE, "--keep-stiffness",
                "--output", out)
    assert r.returncode == 2 and "nothing left to fit" in r.stderr and not out.exists()


def test_calibrate_refuses_raising_the_rear_stiffness_as_the_cli(gentle_lap, tmp_path):
    # A start with C_r 25 % low: the gentle lap asks for a stiffer rear axle, which the default
    # limit (never raise) refuses and --max-rear-stiffness-raise 3 (no limit) writes.
    start = tmp_path / "soft_rear.toml"
    text, n = re.subn(r"(?m)^cornering_stiffness_rear_npr = .*$",
                      "cornering_stiffness_rear_npr = 97821.3", Path(VEHICLE).read_text())
    assert n == 1
    start.write_text(text)
    d = sideslip.load_dataset(gentle_lap)
    out = tmp_path / "cal.toml"
    r = run_cli("calibrate", "--dataset", gentle_lap, "--vehicle", start, "--fit-fraction", 1,
                "--output", out)
    assert r.returncode == 1 and not out.exists()
    with pytest.raises(sideslip.CalibrationRefused) as e:
        sideslip.calibrate(sideslip.Vehicle.from_toml(str(start)), d, fit_fraction=1.0)
    assert str(e.value) in r.stderr
    assert str(e.value).startswith("calibrate: raises cornering_stiffness_rear_npr 97821.3 -> ")
    r = run_cli("calibrate", "--dataset", gentle_lap, "--vehicle", start, "--fit-fraction", 1,
                "--max-rear-stiffness-raise", 3, "--output", out)
    assert r.returncode == 0, r.stderr
    v, fit = sideslip.calibrate(sideslip.Vehicle.from_toml(str(start)), d, fit_fraction=1.0,
                                max_rear_stiffness_raise=3.0)
    assert v.to_toml() == out.read_text()
    assert fit["cornering_stiffness_rear_npr"] > 97821.3
    for bad in (0.5, 3.5, float("nan")):
        with pytest.raises(sideslip.InputError, match="max-rear-stiffness-raise"):
            sideslip.calibrate(sideslip.Vehicle.from_toml(str(start)), d, fit_fraction=1.0,
                               max_rear_stiffness_raise=bad)


def test_gil_is_released_while_a_drive_runs(lap):
    v = sideslip.Vehicle.from_toml(VEHICLE)
    d = sideslip.load_dataset(lap)
    # Long enough that the native call takes >= 0.2 s on this build (Debug or Release).
    reps = 2
    while True:
        big = pd.concat([d] * reps, ignore_index=True)
        big["t_s"] = np.arange(len(big)) * 0.01
        t0 = time.perf_counter()
        sideslip.estimate(v, big, estimator="batch")
        alone = time.perf_counter() - t0
        if alone >= 0.2 or reps >= 512:
            break
        reps *= 2
    done = threading.Event()
    span = {}

    def work():
        span["start"] = time.perf_counter()
        sideslip.estimate(v, big, estimator="batch")
        span["end"] = time.perf_counter()
        done.set()

    th = threading.Thread(target=work)
    stamps = []
    th.start()
    while not done.is_set():
        stamps.append(time.perf_counter())  # Python code running concurrently
        sum(range(200))
    th.join()
    inside = [x for x in stamps if span["start"] <= x <= span["end"]]
    gaps = np.diff(inside) if len(inside) > 1 else np.array([math.inf])
    assert alone >= 0.2, "drive too short to tell"
    # With the GIL held, this thread would stall for the whole native call.
    assert len(inside) > 100 and gaps.max() < 0.5 * (span["end"] - span["start"])


def test_help_is_useful():
    doc = sideslip.estimate.__doc__
    for word in ("Parameters", "estimator", "fgls", "beta_sigma_rad", "InputError", "lag"):
        assert word in doc
    assert sideslip.Smoother.step.__doc__ and sideslip.read_log.__doc__


def test_a_count_argument_that_is_not_one_is_an_input_error(gentle_lap):
    # A negative window reached the extension as a TypeError; 2.7 was taken as 2.
    v = sideslip.Vehicle.from_toml(VEHICLE)
    d = sideslip.load_dataset(gentle_lap)
    for kwargs in ({"window": -1}, {"window": 2.7}, {"lag": -1}, {"window": True}):
        with pytest.raises(sideslip.InputError, match="expected a count"):
            sideslip.estimate(v, d, **kwargs)
    with pytest.raises(sideslip.InputError, match="fit_rows: expected a count"):
        sideslip.calibrate(v, d, fit_rows=-5)


def test_nan_and_empty_inputs_options_without_effect_and_road_mu_are_refused(gentle_lap,
                                                                             tmp_path):
    # A NaN speed was estimated through (status 0 at lag 4) and moved calibrate's fit; an empty
    # drive returned no rows; kf took any window; road_mu nan switched the saturation check off.
    v = sideslip.Vehicle.from_toml(VEHICLE)
    d = sideslip.load_dataset(gentle_lap)
    for col in ("speed_mps", "yaw_rate_radps", "lateral_accel_mps2", "steering_angle_rad"):
        x = d.copy()
        x.loc[300, col] = float("nan")
        with pytest.raises(sideslip.InputError, match=rf"^inputs\.{col}\[300\]: nan is not a"):
            sideslip.estimate(v, x)
        with pytest.raises(sideslip.InputError, match=rf"^inputs\.{col}\[300\]"):
            sideslip.calibrate(v, x)
    with pytest.raises(sideslip.InputError, match="inputs: no samples"):
        sideslip.estimate(v, [], [], [], [], [])
    for kwargs in ({"window": 7}, {"lag": 2}, {"prior_mode": "marginal"}):
        with pytest.raises(sideslip.InputError, match="kf has no"):
            sideslip.estimate(v, d, estimator="kf", **kwargs)
    with pytest.raises(sideslip.InputError, match="prior_mode: for fgls only"):
        sideslip.estimate(v, d, estimator="nonlinear", prior_mode="marginal")
    for mu in (float("nan"), float("inf"), 100.0, -1.0):
        with pytest.raises(sideslip.InputError, match="road_mu .* is outside"):
            sideslip.calibrate(v, d, road_mu=mu)
    r = run_cli("calibrate", "--dataset", gentle_lap, "--vehicle", VEHICLE, "--mu", "nan",
                "--output", tmp_path / "c.toml")
    assert r.returncode == 2 and "option --mu: nan is outside" in r.stderr
    # write_dataset: a drive without beta_true into a folder holding another drive's reference.
    folder = tmp_path / "drive"
    sideslip.write_dataset(str(folder), d)
    with pytest.raises(sideslip.InputError, match="another drive's reference"):
        sideslip.write_dataset(str(folder), d.drop(columns=["beta_true_rad"]))


def test_estimate_log_refuses_a_truth_out_of_time_order(lane_change):
    v = sideslip.Vehicle.from_toml(VEHICLE)
    truth = sideslip.load_dataset(lane_change)
    with pytest.raises(sideslip.InputError, match=r"^truth\.t_s\[\d+\]: .* is not after"):
        sideslip.estimate_log(v, lane_change / "can.log", DBC,
                              truth.sample(frac=1, random_state=3).reset_index(drop=True))


def test_inputs_that_are_not_numbers_are_refused(gentle_lap):
    # Booleans ran as 0/1 rad, strings were parsed, a scalar ran as a one-row drive, arrays
    # beside a DataFrame were ignored, use_float="no" ran the float build.
    v = sideslip.Vehicle.from_toml(VEHICLE)
    d = sideslip.load_dataset(gentle_lap)
    cols = [d[c].to_numpy() for c in ("t_s", "speed_mps", "yaw_rate_radps",
                                      "lateral_accel_mps2", "steering_angle_rad")]
    t, s, r, a, st = cols
    for args, want in (((t, s, r, a, st > 0), "'steering' holds bool values"),
                       ((t, s, r, a, st.astype(str)), "'steering' holds <U"),
                       ((t, s, r, a, st.astype(complex)), "'steering' holds complex128"),
                       ((0.0, 1.0, 1.0, 1.0, 1.0), "'t' has shape \\(\\), expected a 1-D"),
                       ((d, s), "speed given beside a DataFrame")):
        with pytest.raises(sideslip.InputError, match=want):
            sideslip.estimate(v, *args)
    with pytest.raises(sideslip.InputError, match="use_float: expected True or False"):
        sideslip.estimate(v, d, use_float="no")
    assert len(sideslip.estimate(v, *cols)) == len(d)


def test_estimate_log_truth_checks_and_attrs(lane_change):
    v = sideslip.Vehicle.from_toml(VEHICLE)
    truth = sideslip.load_dataset(lane_change)
    log = lane_change / "can.log"
    with pytest.raises(sideslip.InputError, match="truth: the DataFrame has no column t_s"):
        sideslip.estimate_log(v, log, DBC, truth.drop(columns=["t_s"]))
    bad = truth.copy()
    bad.loc[5, "t_s"] = float("nan")
    with pytest.raises(sideslip.InputError, match=r"^truth\.t_s\[5\]: nan is not a finite"):
        sideslip.estimate_log(v, log, DBC, bad)
    assert sideslip.estimate_log(v, log, DBC, truth).attrs["format"] == "candump"


def test_from_dict_keys_are_vehicle_file_keys():
    # "mass kg" and dotted keys went into the generated TOML as written (errors pointing at
    # lines the user never saw); a name with a newline round-trips.
    d = sideslip.Vehicle.from_toml(VEHICLE).to_dict()
    for bad in ({"mass kg": 1.0}, {1: 2.0}, {"vehicle": {"vehicle.mass_kg": 3.0}}, [1, 2]):
        with pytest.raises(sideslip.InputError, match="vehicle-file key|expected a mapping"):
            sideslip.Vehicle.from_dict(bad)
    d["name"] = 'a "quoted"\nname'
    assert sideslip.Vehicle.from_dict(d).name == 'a "quoted"\nname'
