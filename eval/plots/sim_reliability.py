#!/usr/bin/python3
"""Reliability diagram of grasp scores against executed outcomes (is P_fc a probability?).

Input: the CSV of `probgrasp table trials.jsonl --kind reliability --format csv` (one row per
setup, evaluator and bin, plus an `all` row per setup and evaluator with the Brier score and
its decomposition; every number is computed there, this script only draws). One panel per
setup: per evaluator the mean forecast of each non-empty bin against its observed success
frequency with the Wilson 95 % interval, the diagonal of perfect calibration, and below the
forecasts' histogram (grasps per bin). The legend gives n, the Brier score and the AUC. The
heuristics' forecasts are rank-normalised scores (the Forecast column), not probabilities.
Usage: /usr/bin/python3 eval/plots/sim_reliability.py reliability.csv [--out reliability.png]
"""
import argparse
import csv
import sys
from collections import OrderedDict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

NEEDED = ["Setup", "Evaluator", "Forecast", "Bin", "n", "Mean forecast", "Observed", "CI low", "CI high", "Brier",
          "AUC"]


def read_groups(path):
    """OrderedDict setup -> OrderedDict evaluator -> {'bins': [...], 'all': row}."""
    try:
        with open(path, newline="") as f:
            rows = list(csv.DictReader(f))
    except OSError as e:
        sys.exit(f"{path}: {e.strerror}")
    if not rows:
        sys.exit(f"{path}: no rows (expected `table --kind reliability --format csv` output)")
    missing = [c for c in NEEDED if c not in rows[0]]
    if missing:
        sys.exit(f"{path}: missing column(s) {', '.join(missing)}")
    groups = OrderedDict()
    for i, r in enumerate(rows, start=2):
        g = groups.setdefault(r["Setup"], OrderedDict()).setdefault(r["Evaluator"], {"bins": [], "all": None})
        try:
            if r["Bin"] == "all":
                g["all"] = {"n": int(r["n"]), "brier": float(r["Brier"]), "auc": float(r["AUC"]),
                            "forecast": r["Forecast"]}
            elif int(r["n"]) > 0:
                lo, hi = (float(x) for x in r["Bin"].split("-"))
                g["bins"].append({"lo": lo, "hi": hi, "n": int(r["n"]), "f": float(r["Mean forecast"]),
                                  "o": float(r["Observed"]), "ci": (float(r["CI low"]), float(r["CI high"]))})
        except ValueError as e:
            sys.exit(f"{path}: line {i}: {e}")
    return groups


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("csv")
    ap.add_argument("--out", default="sim_reliability.png", help="PNG file [sim_reliability.png]")
    a = ap.parse_args()
    groups = read_groups(a.csv)
    fig, axes = plt.subplots(2, len(groups), figsize=(5 * len(groups), 6.5), squeeze=False,
                             gridspec_kw={"height_ratios": [3, 1]}, sharex=True)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for col, (setup, evaluators) in enumerate(groups.items()):
        top, bottom = axes[0][col], axes[1][col]
        top.plot([0, 1], [0, 1], color="0.6", lw=1, ls="--", label="calibrated")
        width = 0.8 / max(1, len(evaluators)) * 0.1
        for j, (name, g) in enumerate(evaluators.items()):
            c = colours[j % len(colours)]
            s = g["all"]
            label = name if s is None else f"{name} [{s['forecast']}]: n={s['n']}, Brier {s['brier']:.3f}, " \
                                           f"AUC {s['auc']:.2f}"
            f = [b["f"] for b in g["bins"]]
            o = [b["o"] for b in g["bins"]]
            err = [[b["o"] - b["ci"][0] for b in g["bins"]], [b["ci"][1] - b["o"] for b in g["bins"]]]
            top.errorbar(f, o, yerr=err, color=c, marker="o", capsize=3, lw=1.2, label=label)
            centres = [0.5 * (b["lo"] + b["hi"]) - 0.04 + (j + 0.5) * width for b in g["bins"]]
            bottom.bar(centres, [b["n"] for b in g["bins"]], width=width, color=c)
        top.set_xlim(0, 1)
        top.set_ylim(-0.02, 1.02)
        top.set_aspect("equal", adjustable="box")
        top.set_title(f"{setup}: executed grasps")
        top.set_ylabel("observed success frequency")
        top.legend(fontsize=7, loc="upper left")
        bottom.set_xlabel("forecast (P_fc; rank-normalised score for the heuristics)")
        bottom.set_ylabel("grasps")
    fig.tight_layout()
    fig.savefig(a.out, dpi=120)
    print(a.out)


if __name__ == "__main__":
    main()
