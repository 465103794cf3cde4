"""Shared fixtures: the CLI under test, the source tree, simulated drives (made once)."""

import os
import shutil
import subprocess
from pathlib import Path

import pytest

SOURCE_DIR = Path(os.environ.get("SIDESLIP_SOURCE_DIR", Path(__file__).resolve().parents[2]))
VEHICLE = SOURCE_DIR / "vehicles" / "demo_sedan.toml"
DBC = SOURCE_DIR / "dbc" / "sideslip.dbc"


def _cli() -> str:
    cli = os.environ.get("SIDESLIP_CLI") or shutil.which("sideslip")
    if not cli:
        pytest.fail("SIDESLIP_CLI is not set and no `sideslip` on PATH (run through ctest)")
    return cli


@pytest.fixture(scope="session")
def cli() -> str:
    return _cli()


def assert_same_text(got: str, want: str, what: str = "text") -> None:
    """Equality of two long texts, reported as the first differing line.

    pytest's own diff of two multi-megabyte strings takes longer than the test's time limit."""
    if got == want:
        return
    g, w = got.splitlines(), want.splitlines()
    for i, (a, b) in enumerate(zip(g, w)):
        if a != b:
            pytest.fail(f"{what} differs at line {i + 1}:\n  got  {a!r}\n  want {b!r}", pytrace=False)
    pytest.fail(f"{what}: {len(g)} lines, want {len(w)} (equal up to the shorter)", pytrace=False)


def run_cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([_cli(), *map(str, args)], capture_output=True, text=True, check=False)


@pytest.fixture(scope="session")
def sim_root(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("sim")


def simulate(out: Path, manoeuvre: str, seed: int = 1, duration_s=None, extra=()) -> Path:
    args = ["simulate", "--vehicle", VEHICLE, "--manoeuvre", manoeuvre, "--seed", str(seed),
            "--output", out, *extra]
    if duration_s is not None:
        args += ["--duration-s", str(duration_s)]
    r = run_cli(*args)
    assert r.returncode == 0, r.stderr
    return out


@pytest.fixture(scope="session")
def lane_change(sim_root) -> Path:
    """A simulated double lane change (text drive with beta_true + can.log)."""
    return simulate(sim_root / "lane-change", "lane-change")


@pytest.fixture(scope="session")
def gentle_lap(sim_root) -> Path:
    """The lap at a gentle speed profile (|a_y| <= 3.5 m/s^2): informative for calibrate."""
    return simulate(sim_root / "gentle-lap", "lap", extra=["--lap-lateral-accel-mps2", "3.5"])


@pytest.fixture(scope="session")
def lap(sim_root) -> Path:
    return simulate(sim_root / "lap", "lap")
