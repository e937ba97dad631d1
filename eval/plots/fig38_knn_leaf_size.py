#!/usr/bin/env python3
"""Fig 38 from `probgrasp robot collision-map bench --map MAP --out bench.json`.

Blue (left axis): median and mean k-NN query time [ms] per leaf size (log x axis), with
the p99 as a thin line; red (right axis): memory of the KD-tree [MB]. The thesis reports
a lower bound of about 0.5 ms below leaf size 50 and picks leaf size 100.
Usage: /usr/bin/python3 eval/plots/fig38_knn_leaf_size.py bench.json [more.json ...] [--out fig38.png]
"""
import argparse
import json
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("bench", nargs="+", help="JSON(s) written by `probgrasp robot collision-map bench` (rows are merged)")
    ap.add_argument("--out", default=None, help="output PNG (default: beside the JSON, fig38.png)")
    a = ap.parse_args()
    files = [json.load(open(f)) for f in a.bench]
    res = files[0]
    rows = sorted([r for f in files for r in f["rows"]], key=lambda r: r["leaf_size"])
    if not rows:
        raise SystemExit(f"{a.bench}: field 'rows' is empty")
    leaf = [r["leaf_size"] for r in rows]
    fig, ax = plt.subplots(figsize=(7, 4.5))
    ax.plot(leaf, [r["median_ms"] for r in rows], "o-", color="tab:blue", label="median")
    ax.plot(leaf, [r["mean_ms"] for r in rows], "s--", color="tab:blue", alpha=0.6, label="mean")
    ax.plot(leaf, [r["p99_ms"] for r in rows], ":", color="tab:blue", alpha=0.5, label="p99")
    cpu = [(r["leaf_size"], r["median_cpu_ms"]) for r in rows if "median_cpu_ms" in r]
    if cpu:  # thread CPU time: what a loaded machine's preemption does not inflate
        ax.plot([c[0] for c in cpu], [c[1] for c in cpu], "D-", color="tab:green", label="median (thread CPU)")
    ax.set_xscale("log")
    ax.set_xlabel("KD-tree leaf size")
    ax.set_ylabel(f"k = {res['k']} query time [ms]", color="tab:blue")
    # p99 (page faults, preemption) would squash the medians: clip the axis at 3x the largest median.
    ax.set_ylim(0, 3 * max(r["median_ms"] for r in rows))
    ax2 = ax.twinx()
    ax2.plot(leaf, [r["index_bytes"] / 1e6 for r in rows], "^-", color="tab:red", label="index memory")
    ax2.set_ylabel("KD-tree memory [MB]", color="tab:red")
    ax2.set_ylim(bottom=0)
    parts = sorted({r.get("index_parts", 1) for r in rows})
    ax.set_title(f"{res['cells']:.3g} surface cells, {res.get('queries', '?')} random queries per leaf size, "
                 f"{'/'.join(map(str, parts))} subtree(s)", fontsize=9)
    h1, l1 = ax.get_legend_handles_labels()
    h2, l2 = ax2.get_legend_handles_labels()
    ax.legend(h1 + h2, l1 + l2, loc="upper left", fontsize=8)
    fig.tight_layout()
    out = a.out or os.path.join(os.path.dirname(os.path.abspath(a.bench[0])), "fig38.png")
    fig.savefig(out, dpi=130)
    print(out)


if __name__ == "__main__":
    main()
