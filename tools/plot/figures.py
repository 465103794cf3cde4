#!/usr/bin/env python3
"""Figures like the paper's from `sideslip estimate` CSV outputs.

Usage:
  python3 tools/plot/figures.py OUT_DIR [--stanford DIR] [--sim DIR ...]

--stanford DIR: a folder with kf.csv, fgls.csv (paper mode, lag 4), batch.csv
   (authors' parameters) and cal_marginal0.csv (vehicles/ferrari_250lm_tuned.toml,
   marginal mode lag 0), as scripts/demo writes them.
--sim DIR: a simulated-manoeuvre folder with kf.csv and fgls.csv (marginal, lag 0)
   and truth.csv (from `sideslip simulate`); one figure per folder.
Each CSV has the columns of `sideslip estimate` (t_s, beta_rad, ..., beta_sigma_rad,
status, beta_true_rad). Writes PNGs into OUT_DIR. Debian: python3-matplotlib.
"""
import argparse
import csv
import math
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

DEG = 180.0 / math.pi


def load(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    cols = {k: [float(r[k]) for r in rows] for k in rows[0].keys()}
    return cols


def rmse_deg(est, ref, a=0, b=None):
    b = len(est) if b is None else b
    s = sum((est[k] - ref[k]) ** 2 for k in range(a, b))
    return DEG * math.sqrt(s / max(b - a, 1))


def deg(v):
    return [DEG * x for x in v]


def stanford(out, d):
    kf = load(os.path.join(d, "kf.csv"))
    fg = load(os.path.join(d, "fgls.csv"))
    ba = load(os.path.join(d, "batch.csv"))
    t = kf["t_s"]
    ref = kf["beta_true_rad"]
    # 1. beta estimate vs measured, FG and KF (as the paper's figure).
    fig, ax = plt.subplots(figsize=(11, 4.2))
    ax.plot(t, deg(ref), "k", lw=0.8, label="measured (GNSS/INS)")
    ax.plot(t, deg(kf["beta_rad"]), color="tab:orange", lw=0.6,
            label=f"Kalman filter, RMSE {rmse_deg(kf['beta_rad'], ref):.3f}°")
    ax.plot(t, deg(fg["beta_rad"]), color="tab:blue", lw=0.6,
            label=f"factor graph, window 5, RMSE {rmse_deg(fg['beta_rad'], ref):.3f}°")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("β (deg)")
    ax.set_title("Stanford 250 LM lap, authors' parameters")
    ax.legend(loc="lower left", fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "stanford_beta.png"), dpi=110)
    plt.close(fig)
    # 2. zoom on a stretch of small beta.
    a, b = t.index(min(t, key=lambda x: abs(x - 420.0))), t.index(min(t, key=lambda x: abs(x - 440.0)))
    fig, ax = plt.subplots(figsize=(9, 4))
    ax.plot(t[a:b], deg(ref[a:b]), "k", lw=1.0, label="measured")
    ax.plot(t[a:b], deg(kf["beta_rad"][a:b]), color="tab:orange", lw=0.9, label="Kalman filter")
    ax.plot(t[a:b], deg(fg["beta_rad"][a:b]), color="tab:blue", lw=0.9, label="factor graph (window 5)")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("β (deg)")
    ax.set_title("zoom, 420-440 s")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "stanford_zoom.png"), dpi=110)
    plt.close(fig)
    # 3. batch estimate.
    fig, ax = plt.subplots(figsize=(11, 4))
    ax.plot(t, deg(ref), "k", lw=0.8, label="measured")
    ax.plot(t, deg(ba["beta_rad"]), color="tab:green", lw=0.6,
            label=f"batch (all 55,001 samples), RMSE {rmse_deg(ba['beta_rad'], ref):.3f}°")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("β (deg)")
    ax.set_title("batch least squares, authors' parameters")
    ax.legend(loc="lower left", fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "stanford_batch.png"), dpi=110)
    plt.close(fig)
    # 4. calibrated vehicle file: marginal lag 0 with its 2 sigma band, held-out half.
    cal = os.path.join(d, "cal_marginal0.csv")
    if os.path.exists(cal):
        m0 = load(cal)
        half = len(t) // 2
        a = t.index(min(t, key=lambda x: abs(x - 560.0)))
        b = t.index(min(t, key=lambda x: abs(x - 620.0)))
        lo = [DEG * (m0["beta_rad"][k] - 2 * m0["beta_sigma_rad"][k]) for k in range(a, b)]
        hi = [DEG * (m0["beta_rad"][k] + 2 * m0["beta_sigma_rad"][k]) for k in range(a, b)]
        fig, ax = plt.subplots(figsize=(10, 4))
        ax.fill_between(t[a:b], lo, hi, color="tab:blue", alpha=0.2, label="±2σ (marginal covariance)")
        ax.plot(t[a:b], deg(ref[a:b]), "k", lw=1.0, label="measured")
        ax.plot(t[a:b], deg(m0["beta_rad"][a:b]), color="tab:blue", lw=0.9,
                label=f"factor graph, calibrated + tuned, lag 0 (held-out RMSE {rmse_deg(m0['beta_rad'], ref, half):.3f}°)")
        ax.set_xlabel("t (s)")
        ax.set_ylabel("β (deg)")
        ax.set_title("Cf, Cr, Jz calibrated and noise tuned on the first half; held-out 560-620 s")
        ax.legend(fontsize=8, loc="lower left")
        ax.grid(alpha=0.3)
        fig.tight_layout()
        fig.savefig(os.path.join(out, "stanford_sigma_band.png"), dpi=110)
        plt.close(fig)


def sim(out, d):
    name = os.path.basename(os.path.normpath(d))
    kf = load(os.path.join(d, "kf.csv"))
    fg = load(os.path.join(d, "fgls.csv"))
    tr = load(os.path.join(d, "truth.csv"))
    t = fg["t_s"]
    ref = fg["beta_true_rad"]
    lo = [DEG * (b - 2 * s) for b, s in zip(fg["beta_rad"], fg["beta_sigma_rad"])]
    hi = [DEG * (b + 2 * s) for b, s in zip(fg["beta_rad"], fg["beta_sigma_rad"])]
    fig, (ax, ax2) = plt.subplots(2, 1, figsize=(9, 6), sharex=True,
                                  gridspec_kw={"height_ratios": [3, 1.3]})
    ax.fill_between(t, lo, hi, color="tab:blue", alpha=0.2, label="±2σ")
    ax.plot(t, deg(ref), "k", lw=1.1, label="true β (simulator)")
    ax.plot(t, deg(kf["beta_rad"]), color="tab:orange", lw=0.9,
            label=f"Kalman filter, RMSE {rmse_deg(kf['beta_rad'], ref):.3f}°")
    ax.plot(t, deg(fg["beta_rad"]), color="tab:blue", lw=0.9,
            label=f"factor graph (marginal, lag 0), RMSE {rmse_deg(fg['beta_rad'], ref):.3f}°")
    ax.set_ylabel("β (deg)")
    ax.set_title(f"simulated manoeuvre: {name}")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    ax2.plot(tr["t_s"], deg(tr["steering_rad"]), color="tab:gray", lw=0.9, label="road-wheel δ (deg)")
    ax2.plot(tr["t_s"], tr["lateral_accel_mps2"], color="tab:red", lw=0.9, label="a_y (m/s²)")
    ax2.set_xlabel("t (s)")
    ax2.legend(fontsize=8)
    ax2.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(out, f"sim_{name}.png"), dpi=110)
    plt.close(fig)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("out")
    p.add_argument("--stanford")
    p.add_argument("--sim", action="append", default=[])
    a = p.parse_args()
    os.makedirs(a.out, exist_ok=True)
    if a.stanford:
        stanford(a.out, a.stanford)
    for d in a.sim:
        sim(a.out, d)
    print(f"figures: written to {a.out}")


if __name__ == "__main__":
    main()
