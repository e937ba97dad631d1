#!/usr/bin/python3
"""A tiny next-best-view policy over a recorded dataset: start from the first view; at each
step ray cast the current volume from every view not yet taken and move to the one whose
image the model explains least (largest fraction of pixels without a predicted surface,
i.e. looking at unknown space); fuse it; stop when every remaining view is explained to
within --stop or none is left. Only the recorded poses are used to choose (the depth of a
view is read once it is taken). One JSON line per step.

    PYTHONPATH=build/python /usr/bin/python3 tools/python/examples/policy_loop.py \\
        'robi:datasets/fixtures/robi_tiny/Tiny/Scene_1?sensor=Ensenso'
"""
import argparse
import json

import numpy as np

import probgrasp


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("spec", help="dataset spec of a recorded sequence")
    ap.add_argument("--voxel-size", type=float, default=None, help="[m] (default: the dataset's fusion config)")
    ap.add_argument("--stop", type=float, default=0.05, help="stop when the best view's unexplained fraction is below this")
    args = ap.parse_args()

    ds = probgrasp.open_dataset(args.spec)
    K = ds.intrinsics
    poses = ds.poses
    taken = [0]
    frames = [ds[0]]
    vol = probgrasp.fuse(ds, frames=(0, 1), voxel_size=args.voxel_size)
    bounds = vol.box.ravel().tolist()  # keep one box for every step
    step = 0
    while True:
        points = len(vol.extract()["points"])
        remaining = [i for i in range(len(ds)) if i not in taken]
        scores = {}
        for i in remaining:
            depth, _ = vol.raycast(K, poses[i])
            scores[i] = 1.0 - float(np.count_nonzero(depth)) / depth.size
        best = max(scores, key=scores.get) if scores else None
        done = best is None or scores[best] < args.stop
        print(json.dumps({"step": step, "views": taken, "surface_points": points,
                          "observed_voxels": int(np.count_nonzero(vol.W)),
                          "unexplained": {str(i): round(s, 4) for i, s in scores.items()},
                          "action": "stop" if done else f"go to view {best}"}), flush=True)
        if done:
            break
        taken.append(best)
        frames.append(ds[best])
        vol = probgrasp.fuse(frames, intrinsics=K, voxel_size=args.voxel_size, bounds=bounds,
                             sensor=ds.metadata["sensor"])
        step += 1


if __name__ == "__main__":
    main()
