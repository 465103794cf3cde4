"""HTML reports in headless Chromium: no console errors, every plot drawn with data."""

import os
import re
import shutil
import subprocess
import tempfile
from pathlib import Path

import pytest

import sideslip
from sideslip import report
from conftest import DBC, VEHICLE, run_cli

CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"


def chromium(page: Path, *extra: str) -> subprocess.CompletedProcess:
    if not os.path.exists(CHROMIUM):
        pytest.fail("chromium is not installed (scripts/setup-deps installs it)")
    with tempfile.TemporaryDirectory() as profile:
        return subprocess.run(
            [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu",
             "--disable-background-networking", "--disable-component-update", "--disable-sync",
             "--no-first-run", "--disable-extensions", f"--user-data-dir={profile}",
             "--enable-logging=stderr", "--v=0", "--virtual-time-budget=5000", *extra,
             page.as_uri()],
            capture_output=True, text=True, timeout=90, check=False)


def check_page(page: Path):
    """Loads the page; returns (plots, points per plot); fails on any console message."""
    r = chromium(page, "--dump-dom")
    assert r.returncode == 0, r.stderr[-2000:]
    console = [line for line in r.stderr.splitlines() if "CONSOLE" in line]
    assert not console, console
    dom = r.stdout
    body = re.search(r"<body([^>]*)>", dom).group(1)
    assert 'data-report-ready="1"' in body, body
    divs = re.findall(r'<div class="plot"[^>]*data-points="(\d+)"', dom)
    n_plots = len(re.findall(r'<div class="plot"', dom))
    assert len(divs) == n_plots > 0
    assert re.search(rf'data-plots="{n_plots}"', body)
    return n_plots, [int(x) for x in divs]


def screenshot(page: Path, png: Path, height: int):
    r = chromium(page, f"--screenshot={png}", f"--window-size=1150,{height}",
                 "--hide-scrollbars")
    assert r.returncode == 0 and png.stat().st_size > 20000


def test_checker_sees_a_broken_page(tmp_path):
    page = tmp_path / "bad.html"
    html = report.fleet_page([])
    page.write_text(html.replace("const D = JSON.parse", "undefinedFunction(); const D = JSON.parse"))
    r = chromium(page, "--dump-dom")
    assert any("CONSOLE" in line for line in r.stderr.splitlines())
    assert 'data-report-ready="0"' in r.stdout


def test_drive_page_from_dataset(lane_change, tmp_path):
    v = sideslip.Vehicle.from_toml(VEHICLE)
    drive = sideslip.load_dataset(lane_change)
    page = tmp_path / "drive.html"
    report.write_drive_page(str(page), sideslip.estimate(v, drive), drive, "lane change")
    text = page.read_text()
    assert "http://" not in text.replace("http://www.w3.org/2000/svg", "")
    assert "https://" not in text
    n, points = check_page(page)
    assert n == 7  # beta, flags, 4 inputs, error histogram
    assert points[0] > 2 * len(drive) and points[-1] == len(drive)
    screenshot(page, tmp_path / "drive.png", 1900)


def test_drive_page_from_log_command(lane_change, tmp_path):
    page = tmp_path / "log.html"
    rc = report.main(["drive", "--vehicle", str(VEHICLE), "--log", str(lane_change / "can.log"),
                      "--dbc", str(DBC), "--truth", str(lane_change), "--output", str(page)])
    assert rc == 0
    n, points = check_page(page)
    assert n == 7 and min(points) > 0


def test_cli_report_command_writes_the_same_page(lane_change, tmp_path):
    # `sideslip report` hands its arguments to this module: the same page, byte for byte.
    cli_page, py_page = tmp_path / "cli.html", tmp_path / "py.html"
    args = ["drive", "--vehicle", str(VEHICLE), "--dataset", str(lane_change)]
    r = run_cli("report", *args, "--output", cli_page)
    assert r.returncode == 0, r.stderr
    assert report.main([*args, "--output", str(py_page)]) == 0
    assert cli_page.read_bytes() == py_page.read_bytes()
    n, points = check_page(cli_page)
    assert n >= 1 and min(points) > 0
    bad = run_cli("report", "drive", "--vehicle", str(tmp_path / "none.toml"), "--dataset",
                  str(lane_change), "--output", tmp_path / "x.html")
    assert bad.returncode == 2 and "none.toml" in bad.stderr and not (tmp_path / "x.html").exists()


def test_report_never_clobbers_an_input_or_a_users_tmp(lane_change, tmp_path):
    # --output onto the drive's own t.txt: refused, t.txt keeps its bytes (the page once
    # replaced it); a user's PAGE.tmp is not touched and no temporary is left behind.
    drive = tmp_path / "drive"
    shutil.copytree(lane_change, drive)
    before = (drive / "t.txt").read_bytes()
    args = ["drive", "--vehicle", str(VEHICLE), "--dataset", str(drive)]
    assert report.main([*args, "--output", str(drive / "t.txt")]) == 2
    assert (drive / "t.txt").read_bytes() == before
    page = tmp_path / "page.html"
    (tmp_path / "page.html.tmp").write_text("mine\n")
    assert report.main([*args, "--output", str(page)]) == 0
    assert (tmp_path / "page.html.tmp").read_text() == "mine\n"
    assert page.read_text().startswith("<!DOCTYPE html>")
    assert [f for f in os.listdir(tmp_path) if ".tmp." in f] == []
    # A 255-byte page name (NAME_MAX) is written: the temporary's name is shortened
    # (".NAME.tmp.XXXXXXXX" was ENAMETOOLONG).
    long_page = tmp_path / ("p" * 250 + ".html")
    assert report.main([*args, "--output", str(long_page)]) == 0
    assert long_page.read_text().startswith("<!DOCTYPE html>")
    assert [f for f in os.listdir(tmp_path) if ".tmp." in f] == []


def test_fleet_page(tmp_path, lane_change):
    recs = [{"log": f"/data/drive{i}/can.log", "status": "ok", "samples": 800 + i,
             "beta_rmse_deg": 0.05 + 0.01 * i, "rejected_frames": 0, "valid_samples": 800,
             "report": f"p{i}.html"} for i in range(12)]
    recs.append({"log": "/data/broken/can.log", "status": "error",
                 "error": "/data/broken/can.log:41:12: expected a timestamp"})
    page = tmp_path / "index.html"
    report.write_fleet_page(str(page), recs)
    n, points = check_page(page)
    assert n == 1 and points == [12]
    text = page.read_text()
    assert text.count('<a href="p') == 12 and "can.log:41:12" in text


def test_report_refuses_bad_options_and_summaries_naming_them(lane_change, tmp_path, capsys):
    # Each was a traceback (exit 1), a page of "0 logs" (exit 0) or an option that did nothing.
    page = tmp_path / "page.html"
    drive = ["drive", "--vehicle", str(VEHICLE), "--dataset", str(lane_change)]
    for extra in (["--window", "-1"], ["--lag", "010"], ["--estimator", "kf", "--lag", "2"],
                  ["--estimator", "kf", "--window", "3"], ["--dbc", str(DBC)],
                  ["--truth", str(lane_change)]):
        with pytest.raises(SystemExit) as e:
            report.main([*drive, *extra, "--output", str(page)])
        assert e.value.code == 2, extra
    err = capsys.readouterr().err
    assert "expected a count (decimal digits, no leading zero), got '-1'" in err
    assert "got '010'" in err
    assert "kf has no window and no lag" in err and "only with --log" in err
    assert report.main([*drive, "--output", str(tmp_path / "no" / "page.html")]) == 2
    assert "the folder" in capsys.readouterr().err
    summaries = {"missing.jsonl": None, "empty.jsonl": "", "torn.jsonl": "{",
                 "not_records.jsonl": '[1]\n{"log": "/x.log", "status": "ok"}\n'}
    for name, text in summaries.items():
        path = tmp_path / name
        if text is not None:
            path.write_text(text)
        assert report.main(["fleet", "--summary", str(path), "--output", str(page)]) == 2, name
    err = capsys.readouterr().err
    assert "missing.jsonl: no such file" in err and "empty.jsonl: holds no fleet record" in err
    assert "torn.jsonl: holds no fleet record" in err
    assert "not_records.jsonl:1: not a fleet record" in err
    assert not page.exists()
    # A torn last line (a run cut off) is passed over, as the fleet run's own resume does.
    good = tmp_path / "good.jsonl"
    good.write_text('{"log": "/a.log", "status": "ok", "samples": 10, "beta_rmse_deg": 0.1}\n{"lo')
    assert report.main(["fleet", "--summary", str(good), "--output", str(page)]) == 0
