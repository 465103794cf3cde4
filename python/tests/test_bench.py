"""sideslip.bench: the sideslip_bench contract on a synthetic recording in its layout."""

import numpy as np
import pandas as pd
import pytest

import sideslip
from sideslip import bench
from conftest import VEHICLE, run_cli


def _cli_beta_deg(dataset, vehicle_file, tmp_path, *extra):
    out = tmp_path / "cli.csv"
    r = run_cli("estimate", "--dataset", dataset, "--vehicle", vehicle_file, *extra,
                "--output", out)
    assert r.returncode == 0, r.stderr
    return np.degrees(pd.read_csv(out)["beta_rad"].to_numpy())


@pytest.mark.parametrize("suffix", [".h5", ".csv"])
def test_bench_estimator_scores_like_the_cli(lap, tmp_path, suffix):
    v = sideslip.Vehicle.from_toml(VEHICLE)
    drive = sideslip.load_dataset(lap)
    path = tmp_path / f"ReVSTED_synthetic{suffix}"
    bench.write_recording(path, bench.recording_from_drive(drive, v))
    rec = bench.read_recording(path)
    target = rec.pop(bench.TARGET)  # the benchmark never hands the reference to fn
    fn = bench.estimator(v)
    beta = fn(rec)
    assert beta.shape == (len(rec),) and np.isfinite(beta).all()
    ours = bench.score(beta, target, rec[bench.SPEED])
    cli = bench.score(_cli_beta_deg(lap, VEHICLE, tmp_path, "--lag", "0"),
                      np.degrees(drive["beta_true_rad"]), drive["speed_mps"] * 3.6)
    assert ours["n"] == cli["n"] == len(rec) - bench.WARMUP_SAMPLES  # the lap never stops
    # Same estimator, inputs through km/h and the steering-wheel offset and back.
    assert ours["RMSE"] == pytest.approx(cli["RMSE"], abs=1e-6)
    assert 0.01 < ours["RMSE"] < 0.5


def test_bench_estimator_is_causal(lane_change):
    v = sideslip.Vehicle.from_toml(VEHICLE)
    rec = bench.recording_from_drive(sideslip.load_dataset(lane_change), v)
    fn = bench.estimator(v)
    whole = fn(rec)
    for k in (1, 21, 500):
        np.testing.assert_array_equal(fn(rec.iloc[:k].reset_index(drop=True)), whole[:k])


def test_bench_estimator_any_sample_rate(lap, tmp_path):
    # 50 Hz, as ReV-StED: every second sample of the 100 Hz drive.
    v = sideslip.Vehicle.from_toml(VEHICLE)
    drive = sideslip.load_dataset(lap).iloc[::2].reset_index(drop=True)
    sideslip.write_dataset(tmp_path / "d50", drive)
    d = v.to_dict()
    d["sample_period_s"] = 0.02
    d.pop("sensors", None)
    (tmp_path / "v50.toml").write_text(sideslip.Vehicle.from_dict(d).to_toml())
    rec = bench.recording_from_drive(drive, v)
    beta = bench.estimator(v)(rec)
    cli = _cli_beta_deg(tmp_path / "d50", tmp_path / "v50.toml", tmp_path, "--lag", "0")
    np.testing.assert_allclose(beta, cli, rtol=0, atol=1e-6)
    # Without a time column the rate comes from the parameter.
    beta_param = bench.estimator(v, sample_rate_hz=50.0)(rec.drop(columns=["time"]))
    np.testing.assert_array_equal(beta_param, beta)


def test_steering_offset_is_a_parameter(lane_change):
    v = sideslip.Vehicle.from_toml(VEHICLE)
    drive = sideslip.load_dataset(lane_change)
    default = bench.estimator(v)(bench.recording_from_drive(drive, v))
    rec = bench.recording_from_drive(drive, v, steering_offset_rad=0.05)
    right = bench.estimator(v, steering_offset_rad=0.05)(rec)
    wrong = bench.estimator(v)(rec)
    np.testing.assert_allclose(right, default, rtol=0, atol=1e-9)
    assert np.abs(wrong - default).max() > 0.05  # 0.14 rad at the wheel: about 0.5 deg of delta


def test_score_gate_and_warmup():
    p = np.array([1.0] * 30)
    r = np.zeros(30)
    v = np.full(30, 10.0)
    v[25:] = 4.9
    s = bench.score(p, r, v)
    assert s["n"] == 5 and s["RMSE"] == 1.0
    with pytest.raises(ValueError):
        bench.estimator(sideslip.Vehicle.from_toml(VEHICLE), estimator="batch")
