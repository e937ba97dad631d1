#!/usr/bin/env python3
"""Fig 41/43 plots from `probgrasp control fig41 --out fig41.json`.

Left/right: camera trajectories (x-y and x-z projections) of the potential-field law
(eq 90) and the proposed law (eq 89), one line per alpha (red -> blue); markers show the
outcome. Second figure: joint velocities of joints 1, 2 and 4 for one alpha (Fig 43).
The trajectories come from the JSON's per-run "trajectory" (every 0.1 s); with
`--csv-dir` given to fig41, the full-rate CSV files are used instead.
Usage: /usr/bin/python3 eval/plots/control_fig41.py fig41.json [--alpha 0.10] [--out PREFIX]
       (a folder holding fig41.json works too)
"""
import argparse
import csv
import json
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}


def run_series(run, json_dir):
    """Columns t_s, cam_x_m, cam_y_m, cam_z_m, qdot<j>_rad_s of one run: its CSV when fig41
    wrote one (and it still exists), else the JSON's trajectory samples."""
    csv_path = run.get("csv")
    if csv_path:
        for p in (csv_path, os.path.join(json_dir, os.path.basename(csv_path))):
            if os.path.exists(p):
                return read_csv(p)
    tr = run.get("trajectory")
    if tr is None:
        raise SystemExit("control_fig41.py: run %s alpha %s has neither 'csv' nor 'trajectory' "
                         "(written by an older probgrasp?)" % (run["law"], run["alpha"]))
    cam = np.array(tr["camera_m"], dtype=float).reshape(-1, 3)
    qd = np.array(tr["qdot_rad_s"], dtype=float)
    d = {"t_s": np.array(tr["t_s"], dtype=float), "cam_x_m": cam[:, 0], "cam_y_m": cam[:, 1], "cam_z_m": cam[:, 2]}
    for j in range(qd.shape[1] if qd.ndim == 2 else 0):
        d[f"qdot{j + 1}_rad_s"] = qd[:, j]
    return d


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("result", help="fig41.json (or a folder holding fig41.json)")
    ap.add_argument("--alpha", type=float, default=0.10, help="alpha for the joint-velocity figure (default 0.10)")
    ap.add_argument("--out", default=None, help="output PNG prefix (default: the JSON's path without .json)")
    a = ap.parse_args()
    path = os.path.join(a.result, "fig41.json") if os.path.isdir(a.result) else a.result
    with open(path) as f:
        res = json.load(f)
    json_dir = os.path.dirname(os.path.abspath(path))
    prefix = a.out or os.path.splitext(path)[0]
    runs = res["runs"]
    alphas = sorted({r["alpha"] for r in runs})
    cmap = plt.get_cmap("coolwarm_r")
    fig, axes = plt.subplots(2, 2, figsize=(11, 9))
    marker = {"reached": "o", "self_collision": "x", "joint_limit": "s", "low_manipulability": "^", "stalled": "d"}
    for col, law in enumerate(["potential_field", "proposed"]):
        for r in [r for r in runs if r["law"] == law]:
            d = run_series(r, json_dir)
            c = cmap(alphas.index(r["alpha"]) / max(1, len(alphas) - 1))
            for row, (u, v) in enumerate([("cam_x_m", "cam_y_m"), ("cam_x_m", "cam_z_m")]):
                ax = axes[row][col]
                ax.plot(d[u], d[v], color=c, lw=1.2, label=f"a={r['alpha']:.2f} {r['outcome']}" if row == 0 else None)
                ax.plot(d[u][-1], d[v][-1], marker[r["outcome"]], color=c)
        s = res["setup"]
        for row, (i, j) in enumerate([(0, 1), (0, 2)]):
            ax = axes[row][col]
            ax.plot(s["goal_camera_m"][i], s["goal_camera_m"][j], "g*", ms=14)
            ax.plot(s["scan_target_m"][i], s["scan_target_m"][j], "go", ms=8)
            ax.plot(0, 0 if j == 1 else 0.333, "k+", ms=12)
            ax.set_xlabel("x [m]")
            ax.set_ylabel("y [m]" if j == 1 else "z [m]")
            ax.set_aspect("equal")
            ax.grid(alpha=0.3)
        axes[0][col].set_title({"potential_field": "potential field (eq 90)", "proposed": "proposed (eq 89)"}[law])
        axes[0][col].legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(prefix + "_trajectories.png", dpi=130)
    fig2, axes2 = plt.subplots(1, 2, figsize=(11, 4), sharey=True)
    for col, law in enumerate(["potential_field", "proposed"]):
        r = min((r for r in runs if r["law"] == law), key=lambda r: abs(r["alpha"] - a.alpha))
        d = run_series(r, json_dir)
        for jn in (1, 2, 4):
            axes2[col].plot(d["t_s"], d[f"qdot{jn}_rad_s"], label=f"joint {jn}")
        axes2[col].set_title(f"{law}, alpha={r['alpha']:.2f}: {r['outcome']}")
        axes2[col].set_xlabel("t [s]")
        axes2[col].grid(alpha=0.3)
    axes2[0].set_ylabel("joint velocity [rad/s]")
    axes2[0].legend()
    fig2.tight_layout()
    fig2.savefig(prefix + "_joint_velocities.png", dpi=130)
    print(prefix + "_trajectories.png", prefix + "_joint_velocities.png")


if __name__ == "__main__":
    main()
