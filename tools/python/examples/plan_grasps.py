#!/usr/bin/python3
"""Fuse a synthetic tabletop scene (or load a fused volume) and plan grasps on the object in
the box; print them ranked.

    PYTHONPATH=build/python /usr/bin/python3 tools/python/examples/plan_grasps.py [--fc-lut fc.bin]
    ... plan_grasps.py --volume scene.pgv --bbox x0,y0,z0,x1,y1,z1
"""
import argparse

import probgrasp


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--spec", default="synth:tabletop?object=cylinder&views=2", help="dataset spec")
    ap.add_argument("--volume", help="a volume file (fuse --out-volume) instead of fusing --spec")
    ap.add_argument("--bbox", default="0.46,-0.04,0.005,0.54,0.04,0.13", help="object box x0,y0,z0,x1,y1,z1 [m]")
    ap.add_argument("--fc-lut", default="", help="force-closure table (probgrasp fc-lut --out); default: the cached one")
    ap.add_argument("--top", type=int, default=5)
    args = ap.parse_args()

    vol = probgrasp.load_volume(args.volume) if args.volume else probgrasp.fuse(args.spec)
    grasps = probgrasp.plan_grasps(vol, args.bbox, top=args.top, fc_lut=args.fc_lut)
    source = args.volume or args.spec
    print(f"{len(grasps)} grasps on {source} ({vol.variant}, {vol.voxel_size * 1000:.2f} mm voxels)")
    print(f"{'rank':>4} {'p_fc':>6} {'score':>7} {'width [mm]':>10}  position [m]            approach")
    for i, g in enumerate(grasps):
        p = g["pose"]["position_m"]
        a = g["approach"]
        print(f"{i + 1:>4} {g['p_fc']:6.3f} {g['score']:7.3f} {g['width_m'] * 1000:10.1f}  "
              f"({p[0]:+.3f}, {p[1]:+.3f}, {p[2]:+.3f})  ({a[0]:+.2f}, {a[1]:+.2f}, {a[2]:+.2f})")


if __name__ == "__main__":
    main()
