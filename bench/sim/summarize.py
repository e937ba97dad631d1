#!/usr/bin/python3
"""Speed summary of `probgrasp sim` trial lines (the `wall` objects): per file the simulated
seconds per wall second of the search (ST_sim / ST_wall), the policy step (frames of one
policy period rendered + noised + fused, grasp evaluation, next-best-view) median and p95,
and trials per minute. Usage: summarize.py trials.jsonl..."""
import json
import statistics
import sys


def pct(v, q):
    v = sorted(v)
    return v[min(len(v) - 1, int(round(q * (len(v) - 1))))] if v else float("nan")


for path in sys.argv[1:]:
    rows = [json.loads(l) for l in open(path) if l.strip()]
    if not rows:
        continue
    steps = [s for r in rows for s in r["wall"]["policy_step_ms"]]
    plan = sum(r["wall"]["stage_total_ms"].get("plan", 0) for r in rows)
    views = sum(r["views"] for r in rows)
    frames = sum(r["frames_fused"] for r in rows)
    wall = sum(r["wall"]["st_wall_s"] + r["wall"]["execution_wall_s"] + r["wall"]["scene_s"] for r in rows)
    ratio = [r["st_sim_s"] / r["wall"]["st_wall_s"] for r in rows if r["wall"]["st_wall_s"] > 0]
    stage = {}
    for r in rows:
        for k, v in r["wall"]["stage_total_ms"].items():
            stage[k] = stage.get(k, 0) + v
    print(f"{path}: {len(rows)} trials, sim/wall median {statistics.median(ratio):.2f}, "
          f"policy step median {statistics.median(steps):.1f} ms p95 {pct(steps, 0.95):.1f} ms, "
          f"per frame " + ", ".join(f"{k} {v / max(frames, 1):.2f} ms" for k, v in sorted(stage.items()) if k not in ("plan", "nbv"))
          + f", plan {plan / max(views, 1):.1f} ms/step"
          + (f", nbv {stage['nbv'] / max(views, 1):.1f} ms/step" if "nbv" in stage else "")
          + f", {60 * len(rows) / wall:.2f} trials/min")
