"""The three examples in tools/python/examples, run as a user would."""
import json
import os
import pathlib
import subprocess
import sys

from conftest import BOX_BBOX

EXAMPLES = pathlib.Path(__file__).resolve().parent.parent / "examples"
ROOT = pathlib.Path(__file__).resolve().parents[3]


def run(script, *args):
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(os.path.abspath(p) for p in env.get("PYTHONPATH", "").split(os.pathsep) if p)
    r = subprocess.run([sys.executable, str(EXAMPLES / script), *map(str, args)], capture_output=True, text=True,
                       cwd=ROOT, env=env)
    assert r.returncode == 0, r.stderr
    return r.stdout


def test_fuse_sigma_slice_writes_a_png(tmp):
    out = tmp / "sigma.png"
    j = json.loads(run("fuse_sigma_slice.py", out))
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and out.stat().st_size > 2000
    assert j["measured_voxels"] > 0 and 0 < j["sigma_min"] <= j["sigma_median"]
    import matplotlib.image
    img = matplotlib.image.imread(str(out))
    assert img.shape[0] > 100 and img.shape[1] > 100


def test_plan_grasps_prints_ranked_grasps(fc_table, box_volume, cli):
    out = run("plan_grasps.py", "--volume", box_volume, "--bbox=" + ",".join(map(str, BOX_BBOX)), "--fc-lut", fc_table,
              "--top", 3).splitlines()
    j = cli("grasp", "--volume", box_volume, "--bbox", ",".join(map(str, BOX_BBOX)), "--fc-lut", fc_table, "--top", 3)
    assert out[0].startswith(f"{len(j['grasps'])} grasps")
    rows = out[2:]
    assert len(rows) == len(j["grasps"]) > 0
    for row, g in zip(rows, j["grasps"]):
        assert float(row.split()[1]) == round(g["p_fc"], 3)
    assert [int(r.split()[0]) for r in rows] == list(range(1, len(rows) + 1))


def test_policy_loop_over_the_recorded_fixture():
    spec = "robi:datasets/fixtures/robi_tiny/Tiny/Scene_1?sensor=Ensenso"
    assert (ROOT / "datasets/fixtures/robi_tiny/Tiny/Scene_1").is_dir()
    steps = [json.loads(l) for l in run("policy_loop.py", spec).splitlines()]
    assert steps[-1]["action"] == "stop"
    views = steps[-1]["views"]
    assert views[0] == 0 and len(set(views)) == len(views)
    # Each step adds one view and never loses observed voxels.
    assert [len(s["views"]) for s in steps] == list(range(1, len(steps) + 1))
    assert all(a["observed_voxels"] <= b["observed_voxels"] for a, b in zip(steps, steps[1:]))
    for s, nxt in zip(steps, steps[1:]):
        best = max(s["unexplained"], key=s["unexplained"].get)
        assert nxt["views"][-1] == int(best)
