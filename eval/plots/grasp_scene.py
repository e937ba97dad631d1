#!/usr/bin/python3
"""Picture of ranked grasps around the reconstruction, for a quick look without MeshLab.

Inputs: the surface cloud of `probgrasp fuse --out-cloud C.ply` (binary or ASCII PLY with
x y z ...) and the gripper mesh of `probgrasp grasp --out-mesh M.ply --out G.json` (one
gripper per reported grasp, in the JSON's order). With --grasps G.json every gripper is
drawn as a wireframe (box edges, no triangle diagonals) coloured by its force-closure
probability P_fc (colour bar), labelled with its rank and P_fc, the best last so it is on
top; the target box comes from the JSON unless --bbox is given. The object's points
(inside the box grown by --margin) are drawn under the grippers, coloured by height. Both
views use equal axis scales.
Usage: /usr/bin/python3 eval/plots/grasp_scene.py C.ply M.ply --grasps G.json [--top 10] [--out grasps.png]
       /usr/bin/python3 eval/plots/grasp_scene.py C.ply M.ply --bbox x0,y0,z0,x1,y1,z1   (no P_fc: colour by rank)
"""
import argparse
import json
import struct
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib import cm, colors  # noqa: E402
from mpl_toolkits.mplot3d.art3d import Line3DCollection  # noqa: E402

_TYPES = {"float": ("f", 4), "float32": ("f", 4), "double": ("d", 8), "float64": ("d", 8),
          "uchar": ("B", 1), "uint8": ("B", 1), "int": ("i", 4), "int32": ("i", 4),
          "uint": ("I", 4), "uint32": ("I", 4)}


def read_ply(path):
    """Vertices (n x 3) and faces (list of index tuples) of a PLY file."""
    with open(path, "rb") as f:
        header, elements = [], []
        while True:
            line = f.readline()
            if not line:
                sys.exit(f"{path}: no end_header")
            line = line.decode("ascii", "replace").strip()
            header.append(line)
            if line.startswith("element"):
                _, name, count = line.split()
                elements.append([name, int(count), []])
            elif line.startswith("property") and elements:
                elements[-1][2].append(line.split()[1:])
            if line == "end_header":
                break
        fmt = [h for h in header if h.startswith("format")][0].split()[1]
        verts, faces = np.zeros((0, 3)), []
        if fmt == "ascii":
            tokens = f.read().decode().split()
            pos, rows = 0, []
            for name, count, props in elements:
                for _ in range(count):
                    if props and props[0][0] == "list":
                        n = int(tokens[pos])
                        faces.append(tuple(int(t) for t in tokens[pos + 1:pos + 1 + n]))
                        pos += 1 + n
                    else:
                        if name == "vertex":
                            rows.append([float(t) for t in tokens[pos:pos + 3]])
                        pos += len(props)
            return (np.array(rows) if rows else np.zeros((0, 3))), faces
        if fmt != "binary_little_endian":
            sys.exit(f"{path}: unsupported PLY format {fmt}")
        for name, count, props in elements:
            if props and props[0][0] == "list":
                ctype, itype = _TYPES[props[0][1]], _TYPES[props[0][2]]
                for _ in range(count):
                    n = struct.unpack("<" + ctype[0], f.read(ctype[1]))[0]
                    faces.append(struct.unpack("<" + itype[0] * n, f.read(itype[1] * n)))
            else:
                dtype = np.dtype([(f"p{i}", "<" + _TYPES[p[0]][0]) for i, p in enumerate(props)])
                data = np.frombuffer(f.read(count * dtype.itemsize), dtype=dtype, count=count)
                if name == "vertex":
                    verts = np.stack([data["p0"], data["p1"], data["p2"]], axis=1).astype(float)
        return verts, faces


def box_edges(verts, tris):
    """The edges of the gripper's boxes: of each right triangle the two legs (the longest
    edge is the face diagonal), each edge once."""
    edges = set()
    for t in tris:
        pairs = [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])]
        lengths = [np.linalg.norm(verts[a] - verts[b]) for a, b in pairs]
        for k, (a, b) in enumerate(pairs):
            if k != int(np.argmax(lengths)):
                edges.add((min(a, b), max(a, b)))
    return [verts[[a, b]] for a, b in sorted(edges)]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("cloud", help="surface cloud PLY (probgrasp fuse --out-cloud)")
    ap.add_argument("gripper", help="gripper meshes PLY (probgrasp grasp --out-mesh), one gripper per grasp")
    ap.add_argument("--grasps", help="the grasp JSON written with the mesh (probgrasp grasp --out): P_fc, ranks, box")
    ap.add_argument("--bbox", help="target box x0,y0,z0,x1,y1,z1 [m] (default: the JSON's bbox_m)")
    ap.add_argument("--top", type=int, default=10, help="draw the best N grasps (default 10)")
    ap.add_argument("--pfc-range", help="colour scale lo,hi of P_fc (default: the shown grasps' range)")
    ap.add_argument("--margin", type=float, default=0.03, help="cloud shown this far around the box [m] (default 0.03)")
    ap.add_argument("--out", default="grasps.png", help="image file (default grasps.png)")
    a = ap.parse_args()
    doc = None
    if a.grasps:
        with open(a.grasps) as f:
            doc = json.load(f)
        if "grasps" not in doc:
            sys.exit(f"{a.grasps}: grasps: missing (not a probgrasp grasp result)")
    if a.bbox:
        b = np.array([float(v) for v in a.bbox.split(",")])
    elif doc and "bbox_m" in doc:
        b = np.array(doc["bbox_m"], dtype=float)
    else:
        sys.exit("--bbox: required without --grasps")
    if b.size != 6:
        sys.exit("--bbox: expected 6 numbers")
    lo, hi = b[:3] - a.margin, b[3:] + a.margin
    pts, _ = read_ply(a.cloud)
    pts = pts[np.all((pts >= lo) & (pts <= hi), axis=1)]
    gv, gf = read_ply(a.gripper)
    n_grasps = len(doc["grasps"]) if doc else None
    if not n_grasps:
        n_grasps = max(1, min(a.top, len(gf) // 36 or 1))  # panda_hand: 3 boxes x 12 triangles
    if len(gf) % n_grasps:
        sys.exit(f"{a.gripper}: {len(gf)} triangles do not split into {n_grasps} grippers (mesh and JSON of one run?)")
    per = len(gf) // n_grasps
    p_fc = [g["p_fc"] for g in doc["grasps"]] if doc else None
    shown = list(range(min(a.top, n_grasps)))
    # Colour scale: the shown grasps' P_fc range (ranks then differ in colour), or --pfc-range.
    if a.pfc_range:
        vmin, vmax = (float(v) for v in a.pfc_range.split(","))
    elif p_fc:
        vals = [p_fc[r] for r in shown]
        vmin, vmax = min(vals), max(vals)
        if vmax - vmin < 1e-6:
            vmin, vmax = vmin - 0.05, vmax + 0.05
    else:
        vmin, vmax = 0.0, 1.0
    norm = colors.Normalize(vmin=vmin, vmax=vmax)
    cmap = cm.get_cmap("RdYlGn")
    rank_cmap = cm.get_cmap("viridis_r")

    fig = plt.figure(figsize=(13, 6.2))
    views = [(22, -60, "oblique"), (89, -90, "top (x right, y up)")]
    centre = (lo + hi) / 2
    half = (hi - lo).max() / 2
    for k, (elev, azim, name) in enumerate(views):
        ax = fig.add_subplot(1, 2, k + 1, projection="3d")
        if len(pts):
            ax.scatter(pts[:, 0], pts[:, 1], pts[:, 2], s=1.5, c="#3b5b92", depthshade=True, alpha=0.6)
        for rank in reversed(shown):  # the best grasp drawn last, on top
            tris = gf[rank * per:(rank + 1) * per]
            col = cmap(norm(p_fc[rank])) if p_fc else rank_cmap(rank / max(1, len(shown) - 1))
            width = 2.2 if rank == 0 else 1.0
            ax.add_collection3d(Line3DCollection(box_edges(gv, tris), colors=[col], linewidths=width, alpha=0.95))
            if doc and k == 0:
                # Labels stacked in a column beside the box (near grasps would overlap), each
                # with a leader line to its gripper's palm.
                g = doc["grasps"][rank]
                palm = np.array(g["pose"]["position_m"]) - 0.06 * np.array(g["approach"])
                at = np.array([centre[0] + 1.1 * half, centre[1] - 1.1 * half,
                               centre[2] + half * (0.9 - 1.8 * rank / max(1, len(shown) - 1))])
                ax.plot([palm[0], at[0]], [palm[1], at[1]], [palm[2], at[2]], color=col, lw=0.5, alpha=0.7)
                ax.text(at[0], at[1], at[2], f"#{rank + 1}  P_fc {g['p_fc']:.3f}", fontsize=7, color="k",
                        bbox=dict(boxstyle="round,pad=0.15", fc=col, ec="none", alpha=0.85))
        ax.set_xlim(centre[0] - half, centre[0] + half)
        ax.set_ylim(centre[1] - half, centre[1] + half)
        ax.set_zlim(centre[2] - half, centre[2] + half)
        ax.set_box_aspect((1, 1, 1))  # equal scales on the equal ranges above
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_zlabel("z [m]")
        ax.view_init(elev, azim)
        ax.set_title(name, fontsize=9)
    if p_fc:
        sm = cm.ScalarMappable(norm=norm, cmap=cmap)
        fig.colorbar(sm, ax=fig.axes, shrink=0.6, label="P_fc (force-closure probability, eq 106)")
        title = f"{len(shown)} of {n_grasps} grasps, ranked as planned (#1 thick); best P_fc {max(p_fc):.3f}"
    else:
        title = f"{len(shown)} grippers coloured by rank (pass --grasps G.json for P_fc)"
    fig.suptitle(f"{title}; {len(pts)} surface points in the box", fontsize=10)
    fig.savefig(a.out, dpi=100)
    print(a.out)


if __name__ == "__main__":
    main()
