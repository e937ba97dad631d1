#!/usr/bin/python3
"""Fig 36 of the thesis for one simulated trial: the camera path (blue), the frustum every ten
policy steps (light blue), the chosen grasp as a green U, the target (red) and the other
objects (dark grey), from the PLY of `probgrasp sim ... --out-figure DIR` (DIR/trial_<i>.ply).

The PLY's header comments give the parts' counts (path_vertices, frusta, grasp); the
vertices come in the order path, frusta, grasp, meshes, so the parts are split by count,
not by colour. Two views: an oblique one and the view from above. Equal axis scales.
Usage: /usr/bin/python3 eval/plots/sim_fig36.py DIR/trial_0.ply [--out fig36.png] [--title T]
"""
import argparse
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from mpl_toolkits.mplot3d.art3d import Line3DCollection, Poly3DCollection  # noqa: E402


def read_figure_ply(path):
    """Vertices (n x 3), vertex colours (n x 3), edges (m x 2), faces (k x 3), face colours, comments."""
    try:
        f = open(path)
    except OSError as e:
        sys.exit(f"{path}: {e.strerror}")
    with f:
        if f.readline().strip() != "ply" or f.readline().strip() != "format ascii 1.0":
            sys.exit(f"{path}: not an ASCII PLY (expected the output of `probgrasp sim --out-figure`)")
        counts, comments = {}, {}
        for line in f:
            w = line.split()
            if not w:
                continue
            if w[0] == "end_header":
                break
            if w[0] == "element":
                counts[w[1]] = int(w[2])
            elif w[0] == "comment" and len(w) > 1:
                comments[w[1]] = w[2:]
        else:
            sys.exit(f"{path}: no end_header")
        for key in ("vertex", "edge", "face"):
            if key not in counts:
                sys.exit(f"{path}: no element {key}")
        for key in ("path_vertices", "frusta", "grasp"):
            if key not in comments:
                sys.exit(f"{path}: no comment {key} (not a trial figure)")
        try:
            rows = [next(f).split() for _ in range(counts["vertex"])]
            v = np.array([[float(x) for x in r[:3]] for r in rows]).reshape(-1, 3)
            vc = np.array([[int(x) for x in r[3:6]] for r in rows]).reshape(-1, 3) / 255.0
            e = np.array([[int(x) for x in next(f).split()[:2]] for _ in range(counts["edge"])]).reshape(-1, 2)
            frows = [next(f).split() for _ in range(counts["face"])]
            fa = np.array([[int(x) for x in r[1:4]] for r in frows], dtype=int).reshape(-1, 3)
            fc = np.array([[int(x) for x in r[4:7]] for r in frows]).reshape(-1, 3) / 255.0
        except (StopIteration, ValueError, IndexError) as ex:
            sys.exit(f"{path}: truncated or malformed body ({ex})")
    return v, vc, e, fa, fc, comments


def draw(ax, v, e, fa, fc, n_path, n_frusta, has_grasp, elev, azim):
    if len(fa):
        ax.add_collection3d(Poly3DCollection(v[fa], facecolors=fc, edgecolors="none", alpha=0.9))
    path_edges = e[:max(0, n_path - 1)]
    frustum_edges = e[len(path_edges):len(path_edges) + 8 * n_frusta]
    grasp_edges = e[len(path_edges) + 8 * n_frusta:len(path_edges) + 8 * n_frusta + (5 if has_grasp else 0)]
    if len(path_edges):
        ax.add_collection3d(Line3DCollection(v[path_edges], colors="tab:blue", linewidths=1.8))
        ax.scatter(*v[0], color="tab:blue", marker="o", s=20)
    if len(frustum_edges):
        ax.add_collection3d(Line3DCollection(v[frustum_edges], colors="#78aaff", linewidths=0.8))
    if len(grasp_edges):
        ax.add_collection3d(Line3DCollection(v[grasp_edges], colors="tab:green", linewidths=3.0))
    lo, hi = v.min(axis=0), v.max(axis=0)
    c, r = (lo + hi) / 2, (hi - lo).max() / 2 * 1.05
    ax.set_xlim(c[0] - r, c[0] + r)
    ax.set_ylim(c[1] - r, c[1] + r)
    ax.set_zlim(c[2] - r, c[2] + r)
    ax.set_box_aspect((1, 1, 1))
    ax.view_init(elev=elev, azim=azim)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("ply")
    ap.add_argument("--out", default="sim_fig36.png", help="PNG file [sim_fig36.png]")
    ap.add_argument("--title", default="", help="figure title [the PLY's outcome]")
    a = ap.parse_args()
    v, _vc, e, fa, fc, com = read_figure_ply(a.ply)
    n_path, n_frusta, has_grasp = int(com["path_vertices"][0]), int(com["frusta"][0]), com["grasp"][0] == "1"
    fig = plt.figure(figsize=(11, 5.2))
    for i, (elev, azim, name) in enumerate([(25, -60, "oblique"), (89, -90, "from above")]):
        ax = fig.add_subplot(1, 2, i + 1, projection="3d")
        draw(ax, v, e, fa, fc, n_path, n_frusta, has_grasp, elev, azim)
        ax.set_title(name)
        if elev > 80:
            ax.set_zticks([])
            ax.set_zlabel("")
    outcome = " ".join(com.get("outcome", ["?"]))
    fig.suptitle(a.title or f"{a.ply}: {outcome}, {n_path} frames, {n_frusta} frusta (every 10 policy steps)")
    fig.tight_layout()
    fig.savefig(a.out, dpi=120)
    print(a.out)


if __name__ == "__main__":
    main()
