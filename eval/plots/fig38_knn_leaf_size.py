#!/usr/bin/env python3
"""Fig 38 from bench_robot's Google Benchmark JSON:

    PROBGRASP_BENCH_MAP=panda7p5.pgcmap build/bench/robot/bench_robot \\
        --benchmark_filter='BM_MapKnn500/' --benchmark_out=fig38.json

Blue (left axis): median (p50) and mean k = 500 query time [ms] per KD-tree leaf size (log
x axis), with the p99 as a thin line and the thread-CPU median in green; red (right axis):
memory of the KD-tree [MB]. The thesis reports a lower bound of about 0.5 ms below leaf
size 50 and picks leaf size 100. Percentiles are nearest-rank (bench/robot).
Usage: /usr/bin/python3 eval/plots/fig38_knn_leaf_size.py fig38.json [more.json ...] [--out fig38.png]
"""
import argparse
import json
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def rows_of(doc, path):
    rows = []
    for b in doc.get("benchmarks", []):
        name = b.get("run_name", b.get("name", ""))
        if not name.startswith("BM_MapKnn500/") or b.get("run_type", "iteration") != "iteration":
            continue
        try:
            leaf = int(name.split("/")[1])
        except (IndexError, ValueError):
            continue
        rows.append({"leaf_size": leaf, **{k: b[k] for k in b if k.endswith(("_p50", "_p99", "_mean")) or k.startswith("index_") or k == "cells"}})
    if not rows:
        raise SystemExit(f"{path}: no BM_MapKnn500/<leaf> rows in 'benchmarks'")
    return rows


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("bench", nargs="+", help="bench_robot --benchmark_out JSON(s) (rows are merged)")
    ap.add_argument("--out", default=None, help="output PNG (default: beside the JSON, fig38.png)")
    a = ap.parse_args()
    rows = []
    for f in a.bench:
        with open(f) as fh:
            rows += rows_of(json.load(fh), f)
    rows.sort(key=lambda r: r["leaf_size"])
    leaf = [r["leaf_size"] for r in rows]
    fig, ax = plt.subplots(figsize=(7, 4.5))
    ax.plot(leaf, [r["ms_p50"] for r in rows], "o-", color="tab:blue", label="median")
    ax.plot(leaf, [r["ms_mean"] for r in rows], "s--", color="tab:blue", alpha=0.6, label="mean")
    ax.plot(leaf, [r["ms_p99"] for r in rows], ":", color="tab:blue", alpha=0.5, label="p99")
    ax.plot(leaf, [r["cpu_ms_p50"] for r in rows], "D-", color="tab:green", label="median (thread CPU)")
    ax.set_xscale("log")
    ax.set_xlabel("KD-tree leaf size")
    ax.set_ylabel("k = 500 query time [ms]", color="tab:blue")
    # p99 (page faults, preemption) would squash the medians: clip the axis at 3x the largest median.
    ax.set_ylim(0, 3 * max(r["ms_p50"] for r in rows))
    ax2 = ax.twinx()
    ax2.plot(leaf, [r["index_bytes"] / 1e6 for r in rows], "^-", color="tab:red", label="index memory")
    ax2.set_ylabel("KD-tree memory [MB]", color="tab:red")
    ax2.set_ylim(bottom=0)
    parts = sorted({int(r.get("index_parts", 1)) for r in rows})
    ax.set_title(f"{rows[0]['cells']:.3g} surface cells, {'/'.join(map(str, parts))} subtree(s)", fontsize=9)
    h1, l1 = ax.get_legend_handles_labels()
    h2, l2 = ax2.get_legend_handles_labels()
    ax.legend(h1 + h2, l1 + l2, loc="upper left", fontsize=8)
    fig.tight_layout()
    out = a.out or os.path.join(os.path.dirname(os.path.abspath(a.bench[0])), "fig38.png")
    fig.savefig(out, dpi=130)
    print(out)


if __name__ == "__main__":
    main()
