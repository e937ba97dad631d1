#!/usr/bin/python3
"""Fuse a synthetic tabletop scene with the proposed variant and plot a horizontal slice of
the per-voxel standard deviation sigma = sqrt(1/W) (thesis note 5) through the object.

    PYTHONPATH=build/python /usr/bin/python3 tools/python/examples/fuse_sigma_slice.py out.png
"""
import argparse
import json

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import probgrasp  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out", help="PNG to write")
    ap.add_argument("--spec", default="synth:tabletop?object=cylinder&views=2", help="dataset spec")
    ap.add_argument("--height", type=float, default=0.05, help="slice height above the table z [m]")
    args = ap.parse_args()

    vol = probgrasp.fuse(args.spec)
    k = int(np.clip(round((args.height - vol.origin[2]) / vol.voxel_size - 0.5), 0, vol.shape[2] - 1))
    z = vol.origin[2] + (k + 0.5) * vol.voxel_size
    sigma = vol.sigma[:, :, k]  # [i, j] = (x, y) at this z
    box = vol.box

    fig, ax = plt.subplots(figsize=(5, 4.2))
    shown = np.where(np.isfinite(sigma), sigma, np.nan).T  # rows = y for imshow
    im = ax.imshow(shown, origin="lower", extent=[box[0, 0], box[1, 0], box[0, 1], box[1, 1]], cmap="viridis")
    fig.colorbar(im, ax=ax, label="sigma = sqrt(1/W) [truncation units]")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(f"{vol.variant}: sigma at z = {z:.3f} m (white: unobserved)")
    fig.tight_layout()
    fig.savefig(args.out, dpi=80)
    measured = np.isfinite(sigma)
    print(json.dumps({"png": args.out, "slice_z_m": z, "measured_voxels": int(measured.sum()),
                      "sigma_min": float(sigma[measured].min()), "sigma_median": float(np.median(sigma[measured]))}))


if __name__ == "__main__":
    main()
