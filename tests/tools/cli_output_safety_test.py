#!/usr/bin/python3
"""Nothing a user already has is lost to a mistaken or failed run, and no output is silently
wrong (host/output_file.hpp and the commands' checks): an output that is an input or another
output is refused before anything is written; --json's need for beta_true is refused before the
CSV is written; a user's FILE.tmp is never touched and no temporary is left behind; a symlink
keeps being a link and /dev/stdout is written, not replaced; an empty log, a --truth drive the
log did not come from, an unbounded --sigma-scale, a drive with nothing to score or off the
sample period, values a frame cannot carry and folders where files belong are refused.
usage: cli_output_safety_test.py SIDESLIP SOURCE_DIR WORK_DIR"""
import hashlib
import os
import shutil
import stat
import subprocess
import sys

exe, src, work = sys.argv[1], sys.argv[2], sys.argv[3]
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
failures = []
DBC = os.path.join(src, "dbc", "sideslip.dbc")
SEDAN = os.path.join(src, "vehicles", "demo_sedan.toml")


def run(*args):
    return subprocess.run([exe, *args], capture_output=True, text=True)


def check(ok, what):
    if not ok:
        failures.append(what)


def digest(path):
    with open(path, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()


def expect_refused(label, r, rc, want):
    check(r.returncode == rc and want in r.stderr,
          f"{label}: rc {r.returncode} (want {rc}), stderr {r.stderr.strip()!r} (want {want!r})")


def strays(d):
    return sorted(f for f in os.listdir(d) if ".tmp." in f)


drive = os.path.join(work, "drive")
r = run("simulate", "--vehicle", SEDAN, "--manoeuvre", "step-steer", "--output", drive)
if r.returncode != 0:
    sys.exit(f"simulate failed: {r.stderr}")
log = os.path.join(drive, "can.log")
before = {f: digest(os.path.join(drive, f)) for f in os.listdir(drive)}
est = ["estimate", "--dataset", drive, "--vehicle", SEDAN]

# An output that is an input: refused, the input unchanged.
for target in ("t.txt", "beta_true.txt"):
    expect_refused(f"--output {target}", run(*est, "--output", os.path.join(drive, target)), 2,
                   f"option --output: {os.path.join(drive, target)} is also the input")
expect_refused("--output = --vehicle", run(*est, "--output", SEDAN), 2, "is also the input")
expect_refused("--json = t.txt", run(*est, "--output", os.path.join(work, "o.csv"), "--json",
                                     os.path.join(drive, "t.txt")), 2, "option --json:")
cal_out = os.path.join(drive, "vx.txt")
expect_refused("calibrate --output vx.txt",
               run("calibrate", "--dataset", drive, "--vehicle", SEDAN, "--output", cal_out), 2,
               "option --output:")
expect_refused("convert --output delta.txt",
               run("convert", "--dataset", drive, "--dbc", DBC, "--vehicle", SEDAN, "--output",
                   os.path.join(drive, "delta.txt")), 2, "option --output:")
expect_refused("log -o LOG", run("log", log, "--to", "asc", "-o", log), 2, "option --output:")
check({f: digest(os.path.join(drive, f)) for f in os.listdir(drive)} == before,
      "a refused run changed the drive's files")

# Two outputs on one path.
same = os.path.join(work, "same.csv")
expect_refused("--output = --json", run(*est, "--output", same, "--json", same), 2,
               "options --output and --json name the same file")
check(not os.path.exists(same), "refused --output = --json wrote a file")

# --json without beta_true: refused before the CSV replaces an earlier one.
no_truth = os.path.join(work, "no_truth")
shutil.copytree(drive, no_truth)
os.remove(os.path.join(no_truth, "beta_true.txt"))
old = os.path.join(work, "old.csv")
with open(old, "w", encoding="utf-8") as f:
    f.write("OLD\n")
expect_refused("--json without beta_true",
               run("estimate", "--dataset", no_truth, "--vehicle", SEDAN, "--output", old,
                   "--json", os.path.join(work, "e.json")), 2, "beta_true.txt is missing")
with open(old, encoding="utf-8") as f:
    check(f.read() == "OLD\n", "a refused --json replaced the earlier CSV")

# A user's FILE.tmp is not touched; a good run leaves no temporary; a failed one neither.
out = os.path.join(work, "out.csv")
with open(out + ".tmp", "w", encoding="utf-8") as f:
    f.write("mine\n")
r = run(*est, "--output", out)
check(r.returncode == 0 and open(out, encoding="utf-8").readline().startswith("t_s,beta_rad"),
      f"a plain run failed: {r.stderr}")
check(open(out + ".tmp", encoding="utf-8").read() == "mine\n", "the user's out.csv.tmp changed")
os.makedirs(os.path.join(work, "a_dir"))
expect_refused("--output DIR", run(*est, "--output", os.path.join(work, "a_dir")), 2,
               "a_dir is a folder, not a file: nothing written")
check(strays(work) == [], f"temporaries left: {strays(work)}")
# An output in a folder that does not exist, or a folder: refused before the run, not after it
# (calibrate fitted, then failed to rename; eval printed its table first).
no_dir = os.path.join(work, "no_such_dir", "x.out")
for label, args in (("calibrate", ["calibrate", "--dataset", drive, "--vehicle", SEDAN, "--output",
                                   no_dir]),
                    ("eval --json", ["eval", "--dataset", drive, "--vehicle", SEDAN, "--json",
                                     no_dir]),
                    ("tune", ["tune", "--dataset", drive, "--vehicle", SEDAN, "--output", no_dir])):
    r = run(*args)
    expect_refused(f"{label} into a missing folder", r, 2, "no_such_dir does not exist")
    check(r.stdout == "", f"{label} into a missing folder printed before refusing: {r.stdout!r}")

# A symlink stays a link, its target gets the CSV; /dev/stdout is written, not replaced.
target = os.path.join(work, "target.csv")
link = os.path.join(work, "link.csv")
with open(target, "w", encoding="utf-8") as f:
    f.write("OLD\n")
os.symlink(target, link)
r = run(*est, "--output", link)
check(r.returncode == 0 and os.path.islink(link) and
      open(target, encoding="utf-8").readline().startswith("t_s,beta_rad"),
      f"through a symlink: rc {r.returncode}, link {os.path.islink(link)}")
r = run(*est, "--output", "/dev/stdout")
check(r.returncode == 0 and r.stdout.startswith("t_s,beta_rad,"),
      f"--output /dev/stdout: rc {r.returncode}, stdout {r.stdout[:40]!r}, {r.stderr}")
check(strays(work) == [], f"temporaries left: {strays(work)}")

# log: -o without --to, an empty log.
expect_refused("log -o without --to", run("log", log, "-o", os.path.join(work, "x.asc")), 2,
               "-o/--output needs --to")
empty = os.path.join(work, "empty.log")
open(empty, "w", encoding="utf-8").close()
expect_refused("log of an empty file", run("log", empty), 3, "no CAN frames")
expect_refused("estimate --log of an empty file",
               run("estimate", "--log", empty, "--dbc", DBC, "--vehicle", SEDAN, "--output",
                   os.path.join(work, "empty.csv")), 3, "no CAN frames")
check(not os.path.exists(os.path.join(work, "empty.csv")), "an empty log wrote a CSV")

# estimate --log --truth of another drive (a circle for the step steer's log): refused.
circle = os.path.join(work, "circle")
r = run("simulate", "--vehicle", SEDAN, "--manoeuvre", "circle", "--output", circle)
check(r.returncode == 0, f"simulate circle: {r.stderr}")
with_log = ["estimate", "--log", log, "--dbc", DBC, "--vehicle", SEDAN]
r = run(*with_log, "--truth", drive, "--output", os.path.join(work, "log.csv"))
check(r.returncode == 0, f"--log with its own --truth: {r.stderr}")
expect_refused("--truth of another drive",
               run(*with_log, "--truth", circle, "--output", os.path.join(work, "wrong.csv")), 2,
               f"option --truth: {circle} is not the drive the log came from")
check(not os.path.exists(os.path.join(work, "wrong.csv")), "a wrong --truth wrote a CSV")

# consistency: an unbounded --sigma-scale (inf NEES in the JSON once); a drive with nothing to
# score (every speed below min_speed_mps) printed 0 % and NEES 0 once.
cons = ["consistency", "--dataset", drive, "--vehicle", SEDAN]
expect_refused("--sigma-scale 1e-300", run(*cons, "--sigma-scale", "1e-300"), 2,
               "option --sigma-scale: 1e-300 must be in [1e-6, 1e6]")
slow = os.path.join(work, "slow")
shutil.copytree(drive, slow)
n = len(open(os.path.join(slow, "t.txt"), encoding="utf-8").read().split())
with open(os.path.join(slow, "vx.txt"), "w", encoding="utf-8") as f:
    f.write("1.0\n" * n)
expect_refused("consistency with nothing to score",
               run("consistency", "--dataset", slow, "--vehicle", SEDAN, "--json",
                   os.path.join(work, "c.json")), 2, "nothing to score")
check(not os.path.exists(os.path.join(work, "c.json")), "nothing to score wrote a JSON")

# convert: a value its DBC signal cannot carry, a time a log cannot carry and a time step
# that is not the file's sample period are refused with file and line, nothing written (a
# clamped a_y once looked valid on the bus; -100 s gave "-99999000 us").
def edited_drive(name, file, edit):
    d = os.path.join(work, name)
    shutil.copytree(drive, d)
    path = os.path.join(d, file)
    with open(path, encoding="utf-8") as f:
        lines = f.read().split()
    with open(path, "w", encoding="utf-8") as f:
        f.write("".join(f"{v}\n" for v in edit(lines)))
    return d


for name, file, edit, want in [
        ("big_ay", "ayCG.txt", lambda v: v[:10] + ["1e30"] + v[11:],
         "ayCG.txt:11: 1e+30 is outside the range of ESC_LateralAccel.LateralAccel"),
        ("negative_t", "t.txt", lambda v: [f"{float(x) - 100:.9e}" for x in v],
         "t.txt:1: time -100 s is outside [0, 1e9) s"),
        ("t_jump", "t.txt", lambda v: v[:300] + [f"{float(x) + 10:.9e}" for x in v[300:]],
         "t.txt:301: time step 10.01 s from the previous sample")]:
    d = edited_drive(name, file, edit)
    out_log = os.path.join(work, name + ".log")
    expect_refused(f"convert {name}", run("convert", "--dataset", d, "--dbc", DBC, "--vehicle",
                                          SEDAN, "--output", out_log), 2, want)
    check(not os.path.exists(out_log), f"convert {name} wrote a log")
check(strays(work) == [], f"temporaries left: {strays(work)}")

# A folder where a file is expected is named as such (a DBC folder read as "messages 0", a
# vehicle folder as "missing table [vehicle]" once).
folder = os.path.join(work, "a_dir")
expect_refused("dbc FOLDER", run("dbc", folder), 1, "is a folder, not a DBC file")
expect_refused("--vehicle FOLDER", run("estimate", "--dataset", drive, "--vehicle", folder,
                                       "--output", os.path.join(work, "v.csv")), 2,
               "is a folder, not a vehicle file")
# A drive sampled off the vehicle file's period (a 10-s gap) is refused, not read as contiguous.
gap = edited_drive("gap", "t.txt", lambda v: v[:300] + [f"{float(x) + 10:.9e}" for x in v[300:]])
expect_refused("estimate on a 10-s gap",
               run("estimate", "--dataset", gap, "--vehicle", SEDAN, "--output",
                   os.path.join(work, "gap.csv")), 2, "t.txt:301: time step 10.01 s")

# A dangling symlink is written through (the link stays, its target appears); an existing
# file keeps its permissions; /dev/stdout redirected to a file with >> appends to it (it once
# was renamed over); /dev/null twice is no clash.
dangling = os.path.join(work, "dangling.csv")
os.symlink("not_yet.csv", dangling)
r = run(*est, "--output", dangling)
check(r.returncode == 0 and os.path.islink(dangling) and
      os.path.isfile(os.path.join(work, "not_yet.csv")), f"dangling link: {r.stderr}")
private = os.path.join(work, "private.csv")
with open(private, "w", encoding="utf-8") as f:
    f.write("OLD\n")
os.chmod(private, 0o600)
r = run(*est, "--output", private)
check(r.returncode == 0 and (os.stat(private).st_mode & 0o777) == 0o600,
      f"permissions: {oct(os.stat(private).st_mode & 0o777)}")
kept = os.path.join(work, "kept.log")
with open(kept, "w", encoding="utf-8") as f:
    f.write("PRECIOUS\n")
sh = subprocess.run(["sh", "-c", '"$0" "$@" --output /dev/stdout >> "$KEPT"', exe, *est],
                    env={**os.environ, "KEPT": kept}, capture_output=True, text=True)
with open(kept, encoding="utf-8") as f:
    text = f.read()
check(sh.returncode == 0 and text.startswith("PRECIOUS\nt_s,beta_rad,") and
      not os.path.islink(kept), f"/dev/stdout >> file: rc {sh.returncode}, {text[:30]!r}")
null_kind = stat.S_IFMT(os.stat("/dev/null").st_mode)
r = run(*est, "--output", "/dev/null", "--json", "/dev/null")
check(r.returncode == 0 and stat.S_IFMT(os.stat("/dev/null").st_mode) == null_kind,
      f"/dev/null twice: rc {r.returncode} {r.stderr}")
# dbc --emit-car-layout onto its own input map: refused (it once overwrote the map).
vw_map = os.path.join(work, "vw_mqb.toml")
shutil.copy(os.path.join(src, "vehicles", "can", "vw_mqb.toml"), vw_map)
vw_before = digest(vw_map)
expect_refused("--emit-car-layout onto --inputs",
               run("dbc", os.path.join(src, "vehicles", "can", "vw_mqb.dbc"), "--inputs",
                   vw_map, "--emit-car-layout", vw_map), 2, "is also the input")
check(digest(vw_map) == vw_before, "the input map changed")
# --layout-name '' is refused, not read as "not given" (it fell back to the map's name).
layout = os.path.join(work, "layout.hpp")
expect_refused("--layout-name ''",
               run("dbc", os.path.join(src, "vehicles", "can", "vw_mqb.dbc"), "--inputs",
                   vw_map, "--emit-car-layout", layout, "--layout-name", ""), 2,
               "--layout-name: expected a value, got an empty one")
check(not os.path.exists(layout), "a refused --layout-name wrote the header")
# convert --interface that no candump line can carry: a bad option (exit 2), not an exit 3 at
# the first frame.
r = run("convert", "--dataset", drive, "--dbc", DBC, "--vehicle", SEDAN, "--interface", "can 0",
        "--output", os.path.join(work, "iface.log"))
expect_refused("convert --interface 'can 0'", r, 2,
               "--interface: 'can 0' is not an interface name")
check(not os.path.exists(os.path.join(work, "iface.log")), "a refused convert wrote its log")
# convert: a negative speed (noise at standstill) is sent as 0 km/h, not refused; with --inputs
# the time checks hold as well.
slow_start = edited_drive("reverse", "vx.txt", lambda v: ["-0.01"] + v[1:])
r = run("convert", "--dataset", slow_start, "--dbc", DBC, "--vehicle", SEDAN, "--output",
        os.path.join(work, "reverse.log"))
check(r.returncode == 0, f"convert of a -0.01 m/s speed: {r.stderr}")
vw = ["--dbc", os.path.join(src, "vehicles", "can", "vw_mqb.dbc"), "--inputs",
      os.path.join(src, "vehicles", "can", "vw_mqb.toml"), "--vehicle", SEDAN]
for name, want in [("negative_t", "t.txt:1: time -100 s is outside [0, 1e9) s"),
                   ("t_jump", "t.txt:301: time step 10.01 s")]:
    expect_refused(f"convert --inputs {name}",
                   run("convert", "--dataset", os.path.join(work, name), *vw, "--output",
                       os.path.join(work, name + "_vw.log")), 2, want)
# A file name of 255 bytes (NAME_MAX) is a valid output: the temporary beside it is shortened
# (".NAME.tmp.PID.N" would be ENAMETOOLONG and the run was refused).
long_name = os.path.join(work, "b" * 251 + ".csv")
r = run(*est, "--output", long_name)
check(r.returncode == 0 and os.path.isfile(long_name) and os.path.getsize(long_name) > 0,
      f"255-byte output name: rc {r.returncode} {r.stderr}")
check(strays(work) == [], f"temporaries left: {strays(work)}")

if failures:
    sys.exit("cli_output_safety_test: FAILED\n  " + "\n  ".join(failures))
print("cli_output_safety_test: all checks passed")
