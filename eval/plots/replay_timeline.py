#!/usr/bin/python3
"""The replay timeline from `probgrasp replay SPEC --bbox ... --out T.json`: per policy tick,
the best force-closure probability P_fc of the planned grasps (red, step: it holds until
the next fused frame), the threshold P_thr (grey dashed), the moment a grasp first became
available (green), and the frames fused so far (blue, right axis); filled markers where
the tick fused a new frame and planned again.

Usage: /usr/bin/python3 eval/plots/replay_timeline.py T.json [T2.json ...] --out timeline.png
       (several timelines overlay, e.g. --integrate latest vs all, labelled by file name)
"""
import argparse
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def load(path):
    with open(path) as f:
        doc = json.load(f)
    if doc.get("command") != "replay" or "steps" not in doc:
        sys.exit(f"{path}: steps: missing (not a probgrasp replay timeline)")
    if not doc["steps"]:
        sys.exit(f"{path}: steps: empty")
    return doc


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("timelines", nargs="+", help="JSON written by probgrasp replay")
    ap.add_argument("--out", required=True, help="image file (png, pdf, svg)")
    a = ap.parse_args()
    docs = [(p, load(p)) for p in a.timelines]
    fig, ax = plt.subplots(figsize=(9, 4.5))
    ax2 = ax.twinx()
    colours = plt.get_cmap("tab10")
    p_thr = None
    for i, (path, doc) in enumerate(docs):
        steps = doc["steps"]
        t = [s["time_s"] for s in steps]
        p = [s.get("best_p_fc", 0.0) for s in steps]
        label = os.path.basename(path) if len(docs) > 1 else "best P_fc"
        c = "tab:red" if len(docs) == 1 else colours(i)
        ax.step(t, p, where="post", color=c, lw=1.6, label=label)
        ev = [k for k, s in enumerate(steps) if s.get("evaluated")]
        ax.plot([t[k] for k in ev], [p[k] for k in ev], "o", color=c, ms=3.5)
        ax2.step(t, [s.get("frames_fused", 0) for s in steps], where="post", color="tab:blue", lw=1, alpha=0.6,
                 ls="-" if i == 0 else ":")
        first = doc.get("summary", {}).get("first_grasp_time_s")
        if first is not None:
            ax.axvline(first, color="tab:green", ls="--", lw=1, label=f"first grasp available ({first:.2f} s)")
        p_thr = doc.get("parameters", {}).get("pairs", {}).get("p_threshold", p_thr)
    if p_thr is not None:
        ax.axhline(p_thr, color="0.4", ls="--", lw=1, label=f"P_thr = {p_thr:g}")
    ax.set_ylim(0, 1.02)
    ax.set_xlabel("sequence time [s]")
    ax.set_ylabel("best P_fc of the planned grasps")
    ax2.set_ylabel("frames fused", color="tab:blue")
    ax2.set_ylim(bottom=0)
    ax.grid(alpha=0.3)
    ax.legend(loc="upper left", fontsize=8)
    d = docs[0][1]
    ax.set_title(f"{d.get('dataset', '')}\nrate {d.get('rate_hz')} Hz, integrate {d.get('integrate')}, "
                 f"evaluator {d.get('evaluator')}", fontsize=8)
    fig.tight_layout()
    fig.savefig(a.out, dpi=120)
    print(a.out)


if __name__ == "__main__":
    main()
