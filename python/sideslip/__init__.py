"""sideslip: vehicle sideslip-angle estimation (factor graph over the single-track model).

The estimators are the project's C++ ones (core/), reached through the host library
(tools/host/) exactly as the ``sideslip`` CLI runs them: the same inputs give the same
doubles, bit for bit. The native part runs without the GIL.

Main entry points::

    v = sideslip.Vehicle.from_toml("vehicles/demo_sedan.toml")
    drive = sideslip.load_dataset("out/sim/lap")         # Stanford text layout
    est = sideslip.estimate(v, drive, estimator="fgls", window=5, lag=4)
    log = sideslip.read_log("out/sim/lap/can.log", "dbc/sideslip.dbc", vehicle=v)
    s = sideslip.Smoother(v, window=5); s.step(speed, steering, a_y, r)
    cal, fit = sideslip.calibrate(v, drive)

Units are SI (m/s, rad, rad/s, m/s^2); steering is the road-wheel angle.
Bad input raises :class:`InputError` (a ``ValueError``) with the CLI's
``FILE:LINE: key ...`` message.
"""

from __future__ import annotations

import json
import math
import os
from typing import Any, Dict, Mapping, Optional, Tuple, Union

import numpy as np
import pandas as pd

from . import _sideslip as _native

__all__ = [
    "InputError",
    "CalibrationRefused",
    "Vehicle",
    "STATUS_FLAGS",
    "decode_status",
    "estimate",
    "estimate_log",
    "read_log",
    "load_dataset",
    "write_dataset",
    "format_csv",
    "calibrate",
    "Smoother",
]

InputError = _native.InputError
InputError.__doc__ = (
    "Bad input (file, key, option, array): the message names what and where "
    "(FILE:LINE: key ...), as the CLI prints it."
)
CalibrationRefused = _native.CalibrationRefused
CalibrationRefused.__doc__ = (
    "calibrate refused the drive (the CLI's exit 1): too short, too straight, too slow, "
    "saturated, not informative, or no held-out improvement; the message says which."
)

#: Status bit names (core/status.hpp) in bit order, as they appear as DataFrame columns.
STATUS_FLAGS: Tuple[str, ...] = tuple(name for name, _ in _native.status_bits())
_STATUS_BITS: Dict[str, int] = dict(_native.status_bits())
#: Bits that mean "this estimate must not be used" (column ``valid`` is False).
STATUS_INVALID_MASK: int = int(_native.STATUS_INVALID_MASK)

#: Input column names of a drive DataFrame (load_dataset, read_log, estimate).
INPUT_COLUMNS = ("t_s", "speed_mps", "steering_angle_rad", "lateral_accel_mps2", "yaw_rate_radps")


class Vehicle:
    """A validated vehicle file: parameters, factor noise, limits, Kalman tuning, tyres.

    Make one with :meth:`from_toml` (a file), :meth:`from_toml_string` or
    :meth:`from_dict` (the same keys as the TOML file, nested tables as dicts).
    """

    def __init__(self, native: Any) -> None:
        self._native = native

    @classmethod
    def from_toml(cls, path: Union[str, os.PathLike]) -> "Vehicle":
        """Load a vehicle TOML file; errors name FILE:LINE and the key."""
        return cls(_native.Vehicle.from_file(os.fspath(path)))

    @classmethod
    def from_toml_string(cls, text: str, label: str = "<string>") -> "Vehicle":
        """Parse vehicle TOML text; ``label`` stands for the file name in messages."""
        return cls(_native.Vehicle.from_toml_text(text, label))

    @classmethod
    def from_dict(cls, d: Mapping[str, Any], label: str = "<dict>") -> "Vehicle":
        """Build from a dict with the vehicle file's keys, e.g.
        ``{"sample_period_s": 0.01, "vehicle": {"mass_kg": 1500.0, ...}}``.

        Validated by the same parser as the files (unknown keys, missing keys, wrong
        types and non-physical values are errors naming the key)."""
        return cls.from_toml_string(_dict_to_toml(d), label)

    def to_toml(self) -> str:
        """The vehicle as TOML text (round-trip exact)."""
        return str(self._native.to_toml())

    def to_dict(self) -> Dict[str, Any]:
        """The vehicle as a dict (parsed from :meth:`to_toml`)."""
        import tomllib

        return tomllib.loads(self.to_toml())

    @property
    def name(self) -> str:
        return str(self._native.name)

    @property
    def sample_period_s(self) -> float:
        return float(self._native.sample_period_s)

    def __repr__(self) -> str:
        return f"Vehicle({self.name!r}, sample_period_s={self.sample_period_s})"


def _toml_value(key: str, v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, (float, np.floating)):
        x = float(v)
        if math.isnan(x):
            return "nan"
        if math.isinf(x):
            return "inf" if x > 0 else "-inf"
        r = repr(x)
        return r if any(c in r for c in ".en") else r + ".0"
    if isinstance(v, str):
        # JSON's escapes are TOML basic-string escapes: a newline or a control character in a
        # name made TOML the user never wrote (and an error pointing into it).
        return json.dumps(v, ensure_ascii=False)
    raise InputError(f"<dict>: key '{key}': unsupported value type {type(v).__name__}")


def _toml_key(key: Any, where: str = "") -> str:
    """A vehicle-file key as a bare TOML key: "mass kg" or "vehicle.mass_kg" was written into
    the generated TOML as is (a syntax error at a line of it, or a dotted key)."""
    if not isinstance(key, str) or not key or not all(c.isascii() and (c.isalnum() or c in "_-")
                                                      for c in key):
        raise InputError(f"<dict>: key {where}{key!r} is not a vehicle-file key (letters, digits, "
                         "'_' and '-')")
    return key


def _dict_to_toml(d: Mapping[str, Any]) -> str:
    if not isinstance(d, Mapping):
        raise InputError(f"<dict>: expected a mapping of the vehicle file's keys, got "
                         f"{type(d).__name__}")
    lines = []
    tables = []
    for k, v in d.items():
        _toml_key(k)
        if isinstance(v, Mapping):
            tables.append((k, v))
        else:
            lines.append(f"{k} = {_toml_value(k, v)}")
    for name, table in tables:
        lines.append(f"[{name}]")
        for k, v in table.items():
            _toml_key(k, f"in [{name}] ")
            if isinstance(v, Mapping):
                raise InputError(f"<dict>: key '{name}.{k}': tables nest one level only")
            lines.append(f"{k} = {_toml_value(name + '.' + k, v)}")
    return "\n".join(lines) + "\n"


def decode_status(status: Any) -> pd.DataFrame:
    """Status bitfields -> one boolean column per flag (:data:`STATUS_FLAGS`) and ``valid``."""
    s = np.asarray(status, dtype=np.uint32)
    cols: Dict[str, Any] = {name: (s & np.uint32(bit)) != 0 for name, bit in _STATUS_BITS.items()}
    cols["valid"] = (s & np.uint32(STATUS_INVALID_MASK)) == 0
    return pd.DataFrame(cols)


def _rows_frame(t: np.ndarray, rows: Mapping[str, np.ndarray]) -> pd.DataFrame:
    df = pd.DataFrame(
        {
            "t_s": t,
            "beta_rad": rows["beta_rad"],
            "yaw_rate_radps": rows["yaw_rate_radps"],
            "beta_sigma_rad": rows["beta_sigma_rad"],
            "status": rows["status"].astype(np.uint32),
        }
    )
    return pd.concat([df, decode_status(rows["status"])], axis=1)


ArrayLike = Any


def _count(name: str, value: Any) -> int:
    """A count argument (window, lag, fit_rows, ...): an integer >= 0. int() took 2.7 as 2 and a
    negative one reached the extension as a TypeError; named here as an InputError."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 0:
        raise InputError(f"{name}: expected a count (an integer >= 0), got {value!r}")
    return int(value)


def _flag(name: str, value: Any) -> bool:
    """A switch argument: True or False ("no" is truthy and ran the float build)."""
    if not isinstance(value, (bool, np.bool_)):
        raise InputError(f"{name}: expected True or False, got {value!r}")
    return bool(value)


def _window_options(estimator: str, window: Optional[int], lag: Optional[int],
                    prior_mode: Optional[str], log: bool) -> Tuple[int, Optional[int], str]:
    """The window, lag and prior mode to run, with those the estimator has no use for refused as
    the CLI refuses them (kf and batch gave the same numbers with any; the prior mode is
    fgls's, with a log also the ECU's under kf and batch). None: the defaults 5 and "paper"."""
    if estimator in ("kf", "batch"):
        if window is not None or lag is not None:
            raise InputError(f"window / lag: {estimator} has no window and no lag")
        if prior_mode is not None and not log:
            raise InputError(f"prior_mode: {estimator} has no window prior (fgls's)")
    if prior_mode is not None and estimator in ("nonlinear", "adaptive", "blend"):
        raise InputError(f"prior_mode: for fgls only (the {estimator} estimator's window prior "
                         "is its own)")
    return (5 if window is None else _count("window", window),
            None if lag is None else _count("lag", lag),
            "paper" if prior_mode is None else prior_mode)


def _channels(
    t: Any, speed: Any, yaw_rate: Any, lateral_accel: Any, steering: Any
) -> Tuple[np.ndarray, ...]:
    if isinstance(t, pd.DataFrame):
        df = t
        given = [n for n, a in (("speed", speed), ("yaw_rate", yaw_rate),
                                ("lateral_accel", lateral_accel), ("steering", steering))
                 if a is not None]
        if given:  # they were ignored beside the DataFrame's columns
            raise InputError(f"inputs: {', '.join(given)} given beside a DataFrame (its columns "
                             "are the inputs)")
        missing = [c for c in INPUT_COLUMNS if c not in df.columns]
        if missing:
            raise InputError(f"DataFrame: missing column(s) {', '.join(missing)}")
        t, speed, yaw_rate, lateral_accel, steering = (
            df["t_s"], df["speed_mps"], df["yaw_rate_radps"], df["lateral_accel_mps2"],
            df["steering_angle_rad"],
        )
    named = {"t": t, "speed": speed, "yaw_rate": yaw_rate, "lateral_accel": lateral_accel,
             "steering": steering}
    for name, a in named.items():
        if a is None:
            raise InputError(f"inputs: '{name}' is required (or pass a DataFrame)")
    arrays = []
    for name, a in named.items():
        try:
            raw = np.asarray(a)
        except (TypeError, ValueError) as e:
            raise InputError(f"inputs: '{name}' is not an array of numbers ({e})") from None
        # Booleans became 0/1 rad, strings were parsed and complex numbers lost their imaginary
        # part: numbers only (pandas' nullable Float64 is taken as float, its NA as NaN).
        if raw.dtype.kind not in "iuf" and not (raw.dtype.kind == "O" and all(
                isinstance(x, (int, float, np.integer, np.floating)) and not isinstance(x, bool)
                for x in raw.ravel())):
            raise InputError(f"inputs: '{name}' holds {raw.dtype} values, not numbers")
        if raw.ndim != 1:
            raise InputError(f"inputs: '{name}' has shape {raw.shape}, expected a 1-D array")
        arrays.append(np.ascontiguousarray(raw.astype(np.float64)))
    n = len(arrays[0])
    for name, a in zip(named, arrays):
        if len(a) != n:
            raise InputError(f"inputs: '{name}' has shape {a.shape}, expected ({n},)")
    return tuple(arrays)


def estimate(
    vehicle: Vehicle,
    t: Union[ArrayLike, pd.DataFrame],
    speed: Optional[ArrayLike] = None,
    yaw_rate: Optional[ArrayLike] = None,
    lateral_accel: Optional[ArrayLike] = None,
    steering: Optional[ArrayLike] = None,
    *,
    estimator: str = "fgls",
    window: Optional[int] = None,
    lag: Optional[int] = None,
    prior_mode: Optional[str] = None,
    use_float: bool = False,
    ay_offset_walk: Optional[float] = None,
    tyre_mu: Optional[float] = None,
    gauss_newton_iterations: Optional[int] = None,
    road_mu: Optional[float] = None,
) -> pd.DataFrame:
    """Run one estimator over a whole drive (``sideslip estimate --dataset``).

    Parameters
    ----------
    vehicle : Vehicle
    t, speed, yaw_rate, lateral_accel, steering : 1-D arrays of equal length
        time (s), longitudinal speed u (m/s), yaw rate r (rad/s), lateral
        acceleration a_y (m/s^2), road-wheel steering angle delta (rad). Or pass a
        DataFrame as ``t`` with columns t_s, speed_mps, yaw_rate_radps,
        lateral_accel_mps2, steering_angle_rad (what :func:`load_dataset` returns).
    estimator : "fgls" | "kf" | "batch" | "nonlinear" | "adaptive"
        fixed-lag factor-graph smoother, linear Kalman filter, full batch smoother,
        saturating-tyre Gauss-Newton smoother, the same with stiffness adaptation.
    window : fixed-lag window length M (1..20; nonlinear 1..10)
    lag : report sample k at this lag (default M-1; must be < M)
    prior_mode : "paper" | "marginal"
    use_float : run the float instantiation (as on Cortex-M4F)
    ay_offset_walk : fgls only: 3-state smoother with a random-walk a_y offset (m/s^2)
    tyre_mu, gauss_newton_iterations : nonlinear/adaptive: override the vehicle file's
        [nonlinear] table (default: its values, as the CLI)
    road_mu : the believed road friction (peak a_y / g, [0.05, 3]): arms the consistency
        monitor's friction gate (``--road-mu``; default: the vehicle file's
        [monitor] road_mu, else off; docs/consistency-monitor.md)

    Returns
    -------
    DataFrame, one row per sample: t_s, beta_rad, yaw_rate_radps, beta_sigma_rad
    (1 sigma), status (bitfield), one boolean column per :data:`STATUS_FLAGS`
    entry and ``valid``; plus beta_true_rad when the input DataFrame has it.
    The numbers are the CLI's, bit for bit.

    Raises
    ------
    InputError
        invalid option or vehicle configuration (message as the CLI's).
    """
    ta, sp, yr, ay, st = _channels(t, speed, yaw_rate, lateral_accel, steering)
    window, lag, prior_mode = _window_options(estimator, window, lag, prior_mode, log=False)
    rows = _native.estimate(
        vehicle._native, ta, sp, st, ay, yr, estimator, window, lag, prior_mode,
        _flag("use_float", use_float),
        None if ay_offset_walk is None else float(ay_offset_walk),
        None if tyre_mu is None else float(tyre_mu),
        None if gauss_newton_iterations is None
        else _count("gauss_newton_iterations", gauss_newton_iterations),
        None if road_mu is None else float(road_mu),
    )
    out = _rows_frame(ta, rows)
    if isinstance(t, pd.DataFrame) and "beta_true_rad" in t.columns:
        out["beta_true_rad"] = np.asarray(t["beta_true_rad"], dtype=np.float64)
    return out


def load_dataset(path: Union[str, os.PathLike]) -> pd.DataFrame:
    """Read a drive in the Stanford text layout (t.txt, vx.txt, ayCG.txt, yawRate.txt,
    delta.txt, optional beta_true.txt) with the CLI's reader -> DataFrame with
    :data:`INPUT_COLUMNS` (+ beta_true_rad)."""
    d = _native.load_dataset(os.fspath(path))
    return pd.DataFrame({k: d[k] for k in (*INPUT_COLUMNS, "beta_true_rad") if k in d})


def write_dataset(path: Union[str, os.PathLike], df: pd.DataFrame) -> None:
    """Write a drive DataFrame (:data:`INPUT_COLUMNS`, optional beta_true_rad) in the
    Stanford text layout, as the simulator does."""
    ta, sp, yr, ay, st = _channels(df, None, None, None, None)
    bt = np.asarray(df["beta_true_rad"], dtype=np.float64) if "beta_true_rad" in df else None
    _native.write_dataset(os.fspath(path), ta, sp, st, ay, yr, bt)


def format_csv(df: pd.DataFrame) -> str:
    """The ``sideslip estimate`` CSV text of an estimate DataFrame (the CLI's writer)."""
    bt = np.asarray(df["beta_true_rad"], dtype=np.float64) if "beta_true_rad" in df else None
    return str(
        _native.format_csv(
            np.asarray(df["t_s"], dtype=np.float64), np.asarray(df["beta_rad"], dtype=np.float64),
            np.asarray(df["yaw_rate_radps"], dtype=np.float64),
            np.asarray(df["beta_sigma_rad"], dtype=np.float64),
            np.asarray(df["status"], dtype=np.uint32), bt,
        )
    )


# Used only to assemble the inputs when read_log() is given no vehicle: the assembled
# samples depend on the bus cycle (sample_period_s), not on the vehicle parameters.
_DECODE_ONLY_VEHICLE = """name = "decode only"
sample_period_s = 0.01
[vehicle]
mass_kg = 1500.0
yaw_inertia_kgm2 = 2500.0
cog_to_front_axle_m = 1.2
cog_to_rear_axle_m = 1.5
cornering_stiffness_front_npr = 130000.0
cornering_stiffness_rear_npr = 130000.0
steering_ratio = 16.0
"""

def _run_log(vehicle: Vehicle, path: str, dbc: str, inputs: Optional[Union[str, os.PathLike]],
             estimator: str, window: Optional[int], lag: Optional[int],
             prior_mode: Optional[str], use_float: bool) -> Dict[str, Any]:
    # The format (candump, ASC, BLF) is chosen by content in C++ (canlog::read_log).
    window, lag, prior_mode = _window_options(estimator, window, lag, prior_mode, log=True)
    return dict(_native.run_log(vehicle._native, path, dbc,
                                None if inputs is None else os.fspath(inputs),
                                estimator, window, lag, prior_mode,
                                _flag("use_float", use_float)))


def read_log(
    path: Union[str, os.PathLike],
    dbc: Union[str, os.PathLike],
    inputs: Optional[Union[str, os.PathLike]] = None,
    *,
    vehicle: Optional[Vehicle] = None,
    estimator: str = "fgls",
    window: Optional[int] = None,
    lag: Optional[int] = None,
    prior_mode: Optional[str] = None,
    use_float: bool = False,
) -> pd.DataFrame:
    """Read a CAN log (candump ``-l``/``-L`` text, Vector ASC or BLF, chosen by content as
    the CLI does) through the ECU application offline.

    The frames are checked (E2E CRC, counters, DLC, signal validity) and assembled into
    one input sample per 10 ms cycle, exactly as ``sideslip estimate --log`` does.
    Without ``inputs``, ``dbc`` must describe the codec this build was generated from
    (dbc/sideslip.dbc; else InputError naming file:line:column). With ``inputs`` (an input
    map TOML, docs/input-map.md) ``dbc`` is the car's own DBC and the map names which of its
    signals are the estimator's inputs, decoded at run time as ``sideslip estimate --log
    --inputs``. A map with ``position = "hand_wheel"`` steering needs ``vehicle`` (its
    steering ratio); without one a ratio of 16 is assumed.

    Returns a DataFrame with one row per ECU step: :data:`INPUT_COLUMNS` (NaN where the
    input was stale), ``stale_mask``, ``estimate_state``; with ``vehicle`` also the
    estimate columns of :func:`estimate` (its ``yaw_rate_radps`` as ``yaw_rate_est_radps``,
    the input keeping its name) (``estimator`` fgls runs in the ECU; kf and
    batch run on the assembled samples). ``df.attrs["counters"]`` holds the ECU frame
    counters (accepted, rejected_crc, ...), ``df.attrs["frames"]`` the frame count and
    ``df.attrs["format"]`` the log format read ("candump", "asc" or "blf").
    """
    v = vehicle if vehicle is not None else Vehicle.from_toml_string(_DECODE_ONLY_VEHICLE,
                                                                     "<decode-only vehicle>")
    r = _run_log(v, os.fspath(path), os.fspath(dbc), inputs, estimator, window, lag, prior_mode,
                 use_float)
    df = pd.DataFrame({k: r[k] for k in INPUT_COLUMNS})
    df["stale_mask"] = r["stale_mask"]
    df["estimate_state"] = r["estimate_state"]
    if vehicle is not None:
        est = _rows_frame(r["t_s"], r["rows"]).drop(columns=["t_s"])
        # The estimated yaw rate beside the measured input of the same name.
        est = est.rename(columns={"yaw_rate_radps": "yaw_rate_est_radps"})
        df = pd.concat([df, est], axis=1)
    df.attrs["counters"] = dict(r["counters"])
    df.attrs["frames"] = int(r["frames"])
    df.attrs["format"] = str(r["format"])
    return df


def estimate_log(
    vehicle: Vehicle,
    path: Union[str, os.PathLike],
    dbc: Union[str, os.PathLike],
    truth: Optional[Union[str, os.PathLike, pd.DataFrame]] = None,
    *,
    inputs: Optional[Union[str, os.PathLike]] = None,
    estimator: str = "fgls",
    window: Optional[int] = None,
    lag: Optional[int] = None,
    prior_mode: Optional[str] = None,
    use_float: bool = False,
) -> pd.DataFrame:
    """``sideslip estimate --log PATH --dbc DBC [--inputs MAP] [--truth DIR]`` as a DataFrame.

    Without ``truth``: one row per ECU step (t_s, estimate columns). With ``truth`` (a
    text-drive folder or a :func:`load_dataset` DataFrame): one row per drive sample,
    matched by time as the CLI does (unmatched rows: zeros with ``no_estimate``), plus
    beta_true_rad. ``attrs`` as in :func:`read_log`.
    """
    r = _run_log(vehicle, os.fspath(path), os.fspath(dbc), inputs, estimator, window, lag,
                 prior_mode, use_float)
    rows = r["rows"]
    if truth is None:
        out = _rows_frame(r["t_s"], rows)
    else:
        tdf = truth if isinstance(truth, pd.DataFrame) else load_dataset(truth)
        if "t_s" not in tdf:  # was a KeyError
            raise InputError("truth: the DataFrame has no column t_s")
        tt = np.asarray(tdf["t_s"], dtype=np.float64)
        bad = np.flatnonzero(~np.isfinite(tt))
        if bad.size:
            raise InputError(f"truth.t_s[{bad[0]}]: {tt[bad[0]]} is not a finite number")
        match = _native.match_log_rows(r["t_s"], tt)
        ok = match >= 0
        no_est = np.uint32(_STATUS_BITS["no_estimate"])
        if len(rows["beta_rad"]) == 0:
            ok = np.zeros(len(tdf), dtype=bool)
            rows = {k: np.zeros(1) for k in ("beta_rad", "yaw_rate_radps", "beta_sigma_rad")}
            rows["status"] = np.zeros(1, dtype=np.uint32)
        idx = np.where(ok, match, 0)
        m = {
            "beta_rad": np.where(ok, rows["beta_rad"][idx], 0.0),
            "yaw_rate_radps": np.where(ok, rows["yaw_rate_radps"][idx], 0.0),
            "beta_sigma_rad": np.where(ok, rows["beta_sigma_rad"][idx], 0.0),
            "status": np.where(ok, rows["status"][idx], no_est).astype(np.uint32),
        }
        out = _rows_frame(np.asarray(tdf["t_s"], dtype=np.float64), m)
        if "beta_true_rad" in tdf:
            out["beta_true_rad"] = np.asarray(tdf["beta_true_rad"], dtype=np.float64)
    out.attrs["counters"] = dict(r["counters"])
    out.attrs["frames"] = int(r["frames"])
    out.attrs["format"] = str(r["format"])  # as read_log's (python.md: "attrs as in read_log")
    return out


def calibrate(
    vehicle: Vehicle,
    t: Union[ArrayLike, pd.DataFrame],
    speed: Optional[ArrayLike] = None,
    yaw_rate: Optional[ArrayLike] = None,
    lateral_accel: Optional[ArrayLike] = None,
    steering: Optional[ArrayLike] = None,
    *,
    fit_fraction: float = 0.5,
    fit_rows: Optional[int] = None,
    fit_noise: bool = False,
    keep_stiffness: bool = False,
    fit_offsets: bool = False,
    fit_inertia: bool = False,
    validation_fraction: float = 0.25,
    road_mu: float = 1.0,
    max_rear_stiffness_raise: Optional[float] = None,
) -> Tuple[Vehicle, Dict[str, float]]:
    """Identify cornering stiffness (and optionally yaw inertia, offsets, factor noise)
    without the sideslip reference, safely, as ``sideslip calibrate``: bounded, regularised
    towards the start values, validated on the held-out tail (``validation_fraction``) of
    rows [0, fit_rows) (default the first half). A fitted rear cornering stiffness above
    ``max_rear_stiffness_raise`` x the start value (1 ... 3; None: the CLI's default, 1, never
    raised) is a refusal, as ``--max-rear-stiffness-raise`` (docs/calibration.md).

    Returns the calibrated vehicle (its :meth:`Vehicle.to_toml` is the file the CLI
    writes) and the report: per fitted vehicle-file key its value, ``<key>_start`` and
    ``<key>_std_error``; ``fisher_condition``, the held-out output errors
    (``heldout_*_start`` / ``heldout_*_fit``), ``iterations``, ``fit_end``, ``rows_used``.

    Raises
    ------
    CalibrationRefused
        when the drive cannot support the fit (the CLI's reason, e.g. "too short").
    InputError
        for an option out of range (``fit_fraction``, ``fit_rows``,
        ``max_rear_stiffness_raise``)."""
    ta, sp, yr, ay, st = _channels(t, speed, yaw_rate, lateral_accel, steering)
    native, rows_used, report = _native.calibrate(
        vehicle._native, ta, sp, st, ay, yr, float(fit_fraction),
        None if fit_rows is None else _count("fit_rows", fit_rows), bool(fit_noise),
        bool(keep_stiffness),
        bool(fit_offsets), bool(fit_inertia), float(validation_fraction), float(road_mu),
        None if max_rear_stiffness_raise is None else float(max_rear_stiffness_raise),
    )
    rep = {str(k): float(v) for k, v in dict(report).items()}
    rep["rows_used"] = float(rows_used)
    return Vehicle(native), rep


class Smoother:
    """Streaming fixed-lag factor-graph smoother (fgls), one sample per :meth:`step`.

    ``step`` returns the lag-0 estimate of the sample just given (the same numbers as
    ``estimate(..., estimator="fgls", window=M, lag=0)``); :meth:`at_lag` gives the
    smoothed estimate of an earlier sample still in the window.
    """

    def __init__(self, vehicle: Vehicle, window: int = 5, prior_mode: str = "paper") -> None:
        self._s = _native.Streaming(vehicle._native, _count("window", window), prior_mode)

    @property
    def window(self) -> int:
        return int(self._s.window)

    def step(self, speed: float, steering: float, lateral_accel: float,
             yaw_rate: float) -> Dict[str, Any]:
        """One sample (u m/s, road-wheel delta rad, a_y m/s^2, r rad/s) -> dict with
        beta_rad, yaw_rate_radps, beta_sigma_rad, status, window_samples."""
        return _step_dict(self._s.step(float(speed), float(steering), float(lateral_accel),
                                       float(yaw_rate)))

    def at_lag(self, lag: int) -> Optional[Dict[str, Any]]:
        """Estimate of the sample ``lag`` steps back, or None if the window is shorter."""
        r = self._s.at_lag(_count("lag", lag))
        return None if r is None else _step_dict(r)


def _step_dict(r: Tuple[float, float, float, int, int]) -> Dict[str, Any]:
    return {"beta_rad": r[0], "yaw_rate_radps": r[1], "beta_sigma_rad": r[2],
            "status": int(r[3]), "window_samples": int(r[4])}
