"""sideslip as an estimator for the open sideslip benchmark (hschaefke/sideslip_bench).

The benchmark calls ``fn(rec) -> beta in degrees per sample`` once per recording, with a
pandas DataFrame of CAN channels, causally from the first sample. :func:`estimator`
returns such a callable; :func:`score` is the benchmark's metric (samples at
``speedo_obd >= 5 km/h`` after a 20-sample warm-up); :func:`read_recording` /
:func:`write_recording` handle recordings in its layout (HDF5, one 1-D dataset per
channel, or CSV). See docs/sideslip-bench.md.
"""

from __future__ import annotations

import math
import os
from typing import Any, Callable, Dict, Optional, Union

import numpy as np
import pandas as pd

from . import Vehicle, estimate

#: Steering-wheel zero offset of ReV-StED (rad) that the benchmark's observers subtract.
REVSTED_STEERING_OFFSET_RAD = 0.1911
#: The benchmark protocol: warm-up samples not scored, speed gate (km/h, speedo_obd).
WARMUP_SAMPLES = 20
GATE_KMH = 5.0

SPEED = "speedo_obd"                   # km/h
STEERING_WHEEL = "delta_sw_rad"        # rad, steering-wheel angle with a zero offset
YAW_RATE = "yaw_rate_CAN_rads"         # rad/s
LATERAL_ACCEL = "acc_y_CAN_ms2"        # m/s^2
WHEELS = tuple(f"wheel_vel_{w}_CAN_ms" for w in ("fl", "fr", "rl", "rr"))  # m/s
BRAKE = "brake_pressure_obd"
TARGET = "sideslip_angle_COR_deg"      # the Correvit reference (never an input)


def _with_period(vehicle: Vehicle, period_s: float) -> Vehicle:
    if period_s == vehicle.sample_period_s:
        return vehicle
    d = vehicle.to_dict()
    d["sample_period_s"] = float(period_s)
    return Vehicle.from_dict(d, label=f"<{vehicle.name} at {period_s:g} s>")


def estimator(
    vehicle: Vehicle,
    *,
    steering_offset_rad: float = REVSTED_STEERING_OFFSET_RAD,
    sample_rate_hz: Optional[float] = None,
    time_column: str = "time",
    speed_source: str = "speedo",
    estimator: str = "fgls",
    window: int = 5,
    prior_mode: str = "paper",
    use_float: bool = False,
) -> Callable[[pd.DataFrame], np.ndarray]:
    """A sideslip_bench estimator: ``fn(rec: DataFrame) -> beta (deg), one per sample``.

    Inputs used: ``speedo_obd`` (km/h -> m/s; or with ``speed_source="rear_wheels"`` the
    mean of ``wheel_vel_rl/rr_CAN_ms``), ``delta_sw_rad`` (steering-wheel angle:
    ``steering_offset_rad`` is subtracted, then divided by the vehicle's steering_ratio
    to give the road-wheel angle), ``yaw_rate_CAN_rads``, ``acc_y_CAN_ms2``. The other
    channels (``brake_pressure_obd``, front wheel speeds) may be present and are not used.

    Sample rate: ``sample_rate_hz`` if given, else from the ``time_column`` (median step,
    s) when the recording has one, else the vehicle's ``sample_period_s``. The model is
    discretised at that period (the vehicle file's own period is replaced).

    Causal: the estimate of sample k uses samples 0..k only (lag 0 of the fixed-lag
    smoother, or the Kalman filter); ``estimator="batch"`` is refused for that reason.
    """
    if estimator not in ("fgls", "kf", "nonlinear", "adaptive"):
        raise ValueError(f"estimator '{estimator}' is not causal or not known "
                         "(fgls, kf, nonlinear, adaptive)")
    if speed_source not in ("speedo", "rear_wheels"):
        raise ValueError(f"speed_source '{speed_source}': speedo or rear_wheels")
    ratio = float(vehicle.to_dict()["vehicle"]["steering_ratio"])

    def fn(rec: pd.DataFrame) -> np.ndarray:
        n = len(rec)
        needed = [STEERING_WHEEL, YAW_RATE, LATERAL_ACCEL]
        needed += [SPEED] if speed_source == "speedo" else list(WHEELS[2:])
        missing = [c for c in needed if c not in rec.columns]
        if missing:
            raise ValueError(f"recording: missing channel(s) {', '.join(missing)}")
        if sample_rate_hz is not None:
            period = 1.0 / float(sample_rate_hz)
        elif time_column in rec.columns and n > 1:
            # Rounded to 1 ns: time stamps like k * 0.01 differ in their last bits, and the
            # same rate must give the same model whatever the recording's length.
            period = round(float(np.median(np.diff(np.asarray(rec[time_column],
                                                              dtype=np.float64)))), 9)
        else:
            period = vehicle.sample_period_s
        if not (math.isfinite(period) and period > 0):
            raise ValueError(f"recording: sample period {period} s from '{time_column}' is not "
                             "positive; pass sample_rate_hz")
        v = _with_period(vehicle, period)
        if speed_source == "speedo":
            speed = np.asarray(rec[SPEED], dtype=np.float64) / 3.6
        else:
            speed = 0.5 * (np.asarray(rec[WHEELS[2]], dtype=np.float64)
                           + np.asarray(rec[WHEELS[3]], dtype=np.float64))
        steering = (np.asarray(rec[STEERING_WHEEL], dtype=np.float64) - steering_offset_rad) / ratio
        t = np.arange(n, dtype=np.float64) * period
        lag = None if estimator == "kf" else 0
        est = estimate(v, t, speed, np.asarray(rec[YAW_RATE], dtype=np.float64),
                       np.asarray(rec[LATERAL_ACCEL], dtype=np.float64), steering,
                       estimator=estimator, window=window, lag=lag, prior_mode=prior_mode,
                       use_float=use_float)
        return np.degrees(est["beta_rad"].to_numpy())

    fn.__name__ = f"sideslip_{estimator}"
    return fn


def score(beta_deg: Any, reference_deg: Any, speed_kmh: Any, *,
          warmup: int = WARMUP_SAMPLES, gate_kmh: float = GATE_KMH) -> Dict[str, float]:
    """The benchmark's gated metrics of one recording: RMSE, MAE, P95 and maximum of the
    absolute error (deg) over samples ``k >= warmup`` with ``speed_kmh >= gate_kmh``."""
    p = np.asarray(beta_deg, dtype=np.float64)
    r = np.asarray(reference_deg, dtype=np.float64)
    v = np.asarray(speed_kmh, dtype=np.float64)
    if not (p.shape == r.shape == v.shape):
        raise ValueError(f"score: shapes differ {p.shape} {r.shape} {v.shape}")
    keep = np.zeros(p.shape, dtype=bool)
    keep[warmup:] = True
    keep &= v >= gate_kmh
    e = np.abs(p[keep] - r[keep])
    if e.size == 0:
        return {"n": 0.0, "RMSE": math.nan, "MAE": math.nan, "P95": math.nan, "MaxE": math.nan}
    return {"n": float(e.size), "RMSE": float(np.sqrt(np.mean(e * e))), "MAE": float(e.mean()),
            "P95": float(np.percentile(e, 95)), "MaxE": float(e.max())}


def read_recording(path: Union[str, os.PathLike]) -> pd.DataFrame:
    """A recording in the benchmark's layout: HDF5 (``.h5``/``.hdf5``, one 1-D dataset
    per channel, as its data/revsted/*/ files) or CSV with a header row."""
    p = os.fspath(path)
    if p.endswith((".h5", ".hdf5")):
        import h5py

        with h5py.File(p, "r") as h:
            return pd.DataFrame({k: np.asarray(h[k]) for k in h.keys()
                                 if isinstance(h[k], h5py.Dataset) and h[k].ndim == 1})
    return pd.read_csv(p)


def write_recording(path: Union[str, os.PathLike], rec: pd.DataFrame) -> None:
    """Write a recording as HDF5 (one 1-D float64 dataset per column) or CSV."""
    p = os.fspath(path)
    if p.endswith((".h5", ".hdf5")):
        import h5py

        with h5py.File(p, "w") as h:
            for c in rec.columns:
                h.create_dataset(c, data=np.asarray(rec[c], dtype=np.float64))
    else:
        rec.to_csv(p, index=False, float_format="%.17g")


def recording_from_drive(drive: pd.DataFrame, vehicle: Vehicle, *,
                         steering_offset_rad: float = REVSTED_STEERING_OFFSET_RAD) -> pd.DataFrame:
    """A recording in the benchmark's channel layout made from a drive DataFrame
    (:func:`sideslip.load_dataset`, e.g. of ``sideslip simulate``): speed in km/h,
    steering-wheel angle = road-wheel angle x steering_ratio + offset, four wheel speeds
    equal to the speed (a single-track model has no left and right), brake pressure 0,
    ``time`` and, when the drive has beta_true_rad, the reference ``sideslip_angle_COR_deg``."""
    ratio = float(vehicle.to_dict()["vehicle"]["steering_ratio"])
    u = drive["speed_mps"].to_numpy(dtype=np.float64)
    rec = {
        "time": drive["t_s"].to_numpy(dtype=np.float64),
        SPEED: u * 3.6,
        STEERING_WHEEL: drive["steering_angle_rad"].to_numpy(dtype=np.float64) * ratio
        + steering_offset_rad,
        YAW_RATE: drive["yaw_rate_radps"].to_numpy(dtype=np.float64),
        LATERAL_ACCEL: drive["lateral_accel_mps2"].to_numpy(dtype=np.float64),
        BRAKE: np.zeros(len(drive)),
    }
    for w in WHEELS:
        rec[w] = u.copy()
    if "beta_true_rad" in drive:
        rec[TARGET] = np.degrees(drive["beta_true_rad"].to_numpy(dtype=np.float64))
    return pd.DataFrame(rec)
