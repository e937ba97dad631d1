#!/usr/bin/env python3
"""Picture of ranked grasps around the reconstruction, for a quick look without MeshLab.

Inputs: the surface cloud of `probgrasp fuse --out-cloud C.ply` (binary or ASCII PLY with
x y z ...) and the gripper mesh of `probgrasp grasp --out-mesh M.ply` (triangles). Draws the
cloud points inside --bbox (grown by --margin) coloured by height, and the gripper boxes in
red, from two viewpoints.
Usage: /usr/bin/python3 eval/plots/grasp_scene.py C.ply M.ply --bbox x0,y0,z0,x1,y1,z1 [--out grasps.png]
"""
import argparse
import struct

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from mpl_toolkits.mplot3d.art3d import Poly3DCollection  # noqa: E402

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
                raise SystemExit(f"{path}: no end_header")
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
            raise SystemExit(f"{path}: unsupported PLY format {fmt}")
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


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("cloud")
    ap.add_argument("gripper")
    ap.add_argument("--bbox", required=True, help="target box x0,y0,z0,x1,y1,z1 [m]")
    ap.add_argument("--margin", type=float, default=0.05, help="cloud shown this far around the box [m]")
    ap.add_argument("--out", default="grasps.png")
    a = ap.parse_args()
    b = np.array([float(v) for v in a.bbox.split(",")])
    if b.size != 6:
        raise SystemExit("--bbox: expected 6 numbers")
    lo, hi = b[:3] - a.margin, b[3:] + a.margin
    pts, _ = read_ply(a.cloud)
    keep = np.all((pts >= lo) & (pts <= hi), axis=1)
    pts = pts[keep]
    gv, gf = read_ply(a.gripper)
    tris = [gv[list(f)] for f in gf]
    fig = plt.figure(figsize=(12, 6))
    for k, (elev, azim) in enumerate([(20, 30), (60, 120)]):
        ax = fig.add_subplot(1, 2, k + 1, projection="3d")
        ax.scatter(pts[:, 0], pts[:, 1], pts[:, 2], s=0.3, c=pts[:, 2], cmap="viridis")
        ax.add_collection3d(Poly3DCollection(tris, alpha=0.35, facecolor="red", edgecolor="k", linewidths=0.2))
        centre, half = (lo + hi) / 2, (hi - lo).max() / 2
        ax.set_xlim(centre[0] - half, centre[0] + half)
        ax.set_ylim(centre[1] - half, centre[1] + half)
        ax.set_zlim(lo[2], lo[2] + 2 * half)
        ax.set_xlabel("x [m]"); ax.set_ylabel("y [m]"); ax.set_zlabel("z [m]")
        ax.view_init(elev, azim)
    fig.suptitle(f"{a.gripper}: {len(gf)} gripper triangles, {len(pts)} surface points")
    fig.savefig(a.out, dpi=80)
    print(a.out)


if __name__ == "__main__":
    main()
