#!/usr/bin/python3
"""scripts/zoo-oracle's mixture bounds against independent references: a dense grid over the
simplex, hand-computed cases, the scale of the KF's own figure with its tie rule, and bad rows.
usage: zoo_oracle_mixtures_test.py SCRIPTS_DIR (needs python3-numpy)."""
import importlib.machinery
import importlib.util
import os
import sys

import numpy as np

scripts = sys.argv[1]
sys.path.insert(0, scripts)
loader = importlib.machinery.SourceFileLoader("zoo_oracle", os.path.join(scripts, "zoo-oracle"))
spec = importlib.util.spec_from_loader("zoo_oracle", loader)
oracle = importlib.util.module_from_spec(spec)
loader.exec_module(oracle)
failures = []


def check(what, ok):
    if not ok:
        failures.append(what)


# Hand-computed: e and -e mix to zero at w = 1/2; e and 2e are best at the vertex e (mse 1).
e = np.array([1.0, -1.0, 1.0, -1.0])
check("e, -e -> 0", abs(oracle.best_convex_mse(np.stack([e, -e], 1))) < 1e-15)
check("e, 2e -> vertex e", abs(oracle.best_convex_mse(np.stack([e, 2 * e], 1)) - 1.0) < 1e-15)
# Orthogonal unit-mse errors: w = (1/3, 1/3, 1/3), mse 1/3.
o = np.array([[1.0, 0, 0], [0, 1.0, 0], [0, 0, 1.0]]) * np.sqrt(3.0)
check("orthogonal -> 1/3", abs(oracle.best_convex_mse(o) - 1.0 / 3.0) < 1e-14)
# Identical columns: a singular Gram matrix is not an error.
check("identical columns", abs(oracle.best_convex_mse(np.stack([e, e, e], 1)) - 1.0) < 1e-14)

# Random errors: never above a dense grid's minimum, and within its resolution of it.
rng = np.random.default_rng(12)
steps = np.linspace(0.0, 1.0, 201)
for trial in range(40):
    m = 2 + trial % 2
    base = rng.normal(size=(500, 1))
    err = base * rng.uniform(-1, 2, size=m) + 0.3 * rng.normal(size=(500, m))
    exact = oracle.best_convex_mse(err)
    if m == 2:
        grid = [np.array([w, 1 - w]) for w in steps]
    else:
        grid = [np.array([a, b, 1 - a - b]) for a in steps[::4] for b in steps[::4] if a + b <= 1]
    dense = min(float(np.mean((err @ w) ** 2)) for w in grid)
    check(f"trial {trial}: exact {exact} above the grid's {dense}", exact <= dense * (1 + 1e-12))
    check(f"trial {trial}: exact {exact} far below the grid's {dense}", exact >= dense * 0.99)

# mixture_rows: a KF that is nearest everywhere gives every bound the KF's own figure (not a
# rounding "win"); otherwise the mixtures order as they must (mix_all <= mix_kf_nonlinear < kf
# here), and the pick is below each of the three (not below a mixture, which can cancel errors).
truth = np.zeros(300)
kf = 0.01 * np.sin(np.arange(300.0))
row = {"kf": 0.123}
oracle.mixture_rows(row, {"kf": kf, "fgls": 2 * kf, "nonlinear": 3 * kf}, truth, "drive 1")
check(f"kf nearest everywhere: {row}", all(row[n] == 0.123 for n, _ in oracle.MIXTURES))
fg = kf + 0.01 * rng.normal(size=300)
nl = -0.5 * kf + 0.01 * rng.normal(size=300)
kf_deg = float(np.degrees(np.sqrt(np.mean(kf ** 2))))
row = {"kf": kf_deg}
oracle.mixture_rows(row, {"kf": kf, "fgls": fg, "nonlinear": nl}, truth, "drive 2")
check(f"ordering: {row}", row["mix_all"] <= row["mix_kf_nonlinear"] < row["kf"])
check(f"pick below each: {row}", row["pick_per_sample"] < min(
    row["kf"], *(float(np.degrees(np.sqrt(np.mean(x ** 2)))) for x in (fg, nl))))
w = np.linspace(0, 1, 10001)
two = min(float(np.degrees(np.sqrt(np.mean((x * kf + (1 - x) * nl) ** 2)))) for x in w)
check(f"mix_kf_nonlinear {row['mix_kf_nonlinear']} vs grid {two}",
      abs(row["mix_kf_nonlinear"] - two) <= 1e-6 * two)
pick = float(np.degrees(np.sqrt(np.mean(np.minimum(np.minimum(kf ** 2, fg ** 2), nl ** 2)))))
check(f"pick_per_sample {row['pick_per_sample']} vs {pick}",
      abs(row["pick_per_sample"] - pick) <= 1e-12 * pick)

# mix_all against a grid over three weights, and strictly below mix_kf_nonlinear where fgls
# helps (fgls's error cancels part of the KF's that nonlinear cannot).
fg3 = -0.8 * kf + 0.002 * rng.normal(size=300)
nl3 = 0.9 * kf + 0.002 * rng.normal(size=300)
row = {"kf": kf_deg}
oracle.mixture_rows(row, {"kf": kf, "fgls": fg3, "nonlinear": nl3}, truth, "drive 3")
grid3 = min(float(np.degrees(np.sqrt(np.mean((a * kf + b * nl3 + (1 - a - b) * fg3) ** 2))))
            for a in steps for b in steps if a + b <= 1)
check(f"mix_all {row['mix_all']} vs grid {grid3}",
      row["mix_all"] <= grid3 * (1 + 1e-12) and row["mix_all"] >= grid3 * 0.99)
check(f"fgls helps: {row}", row["mix_all"] < 0.5 * row["mix_kf_nonlinear"])

# The scale and the tie: a bound is kf's figure times its ratio to kf's RMSE from the same
# samples, so a win of 1e-6 relative counts (kf's figure given here is not the samples' RMSE),
# and so does one of 1e-11 (drive 2180's margin); 1e-13 relative is a tie, reported as kf's own
# figure.
for rel, win in ((1e-6, True), (1e-11, True), (1e-13, False)):
    row = {"kf": 0.5}
    oracle.mixture_rows(row, {"kf": kf, "fgls": kf * (1 - rel), "nonlinear": 2 * kf}, truth,
                        "drive 4")
    got = row["mix_all"]
    want = 0.5 * (1 - rel) if win else 0.5
    check(f"relative {rel}: mix_all {got!r}, want {want!r}",
          (got < 0.5) == win and abs(got - want) <= 1e-15)

# Bad rows are named with their drive, not a traceback.
for what, beta in (("a shorter run", {"kf": kf[:-1], "fgls": fg, "nonlinear": nl}),
                   ("a NaN", {"kf": kf, "fgls": np.where(np.arange(300) == 7, np.nan, fg),
                              "nonlinear": nl})):
    try:
        oracle.mixture_rows({"kf": 1.0}, beta, truth, "drive 5")
        failures.append(f"{what}: accepted")
    except SystemExit as e:
        check(f"{what}: {e}", str(e).startswith("zoo-oracle: drive 5: ")
              and ("rows, the other runs" in str(e) if "shorter" in what else "not finite" in str(e)))

if failures:
    sys.exit("zoo-oracle mixtures: " + "; ".join(failures))
print("zoo-oracle mixtures: all checks passed")
