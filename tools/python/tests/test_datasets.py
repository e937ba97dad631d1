"""open_dataset against `probgrasp dataset info` on the same spec; arrays, units, errors."""
import gc
import sys

import numpy as np
import pytest

import probgrasp
from conftest import SPEC, cli_error, rss_bytes


@pytest.fixture(scope="module")
def ds():
    return probgrasp.open_dataset(SPEC)


@pytest.fixture(scope="module")
def info(cli):
    return cli("dataset", "info", SPEC)


def test_info_is_the_cli_json(ds, info):
    mine = ds.info()
    for key, value in mine.items():
        assert info[key] == value, key
    assert len(ds) == info["frames"]


def test_intrinsics_and_metadata(ds, info):
    k = ds.intrinsics
    assert all(info["intrinsics"][key] == k[key] for key in ("fx", "fy", "cx", "cy"))
    assert (k["width"], k["height"], k["depth_unit_m"]) == (info["width"], info["height"], info["depth_unit_m"])
    K = ds.K
    assert K.shape == (3, 3) and K.dtype == np.float64
    assert (K[0, 0], K[1, 1], K[0, 2], K[1, 2]) == (k["fx"], k["fy"], k["cx"], k["cy"])
    md = ds.metadata
    assert md["kind"] == "synth"
    assert md["sensor"] == "d435"
    assert "workspace_bounds_m" in md["extra"]
    assert ds.spec == probgrasp.open_dataset(SPEC).spec


def test_frames_are_float32_metres_and_views(ds):
    k = ds.intrinsics
    f = ds[0]
    d = f.depth
    assert d.dtype == np.float32 and d.shape == (k["height"], k["width"])
    valid = d[d > 0]
    # The tabletop camera looks at the table from about 0.3-0.6 m (metres, not millimetres).
    assert valid.size > 0.5 * d.size
    assert 0.1 < float(np.median(valid)) < 1.5
    # A view of the frame's pixels, which the array keeps alive.
    assert d.base is not None and not d.flags.owndata
    del f
    gc.collect()
    assert float(d[d > 0].mean()) == float(valid.mean())
    assert ds[-1].index == len(ds) - 1
    with pytest.raises(IndexError):
        ds[len(ds)]
    assert [fr.index for fr in ds] == list(range(len(ds)))


def test_poses_match_the_cli_pose_bounds(ds, info):
    P = ds.poses
    assert P.shape == (len(ds), 4, 4) and P.dtype == np.float64
    for T in P:
        R = T[:3, :3]
        assert np.allclose(R @ R.T, np.eye(3), atol=1e-9)
        assert np.array_equal(T[3], [0, 0, 0, 1])
    for i in range(len(ds)):
        assert np.array_equal(P[i], ds[i].T_W_C)
    # The CLI reports the camera positions' box.
    bounds = info["pose_bounds"]
    lo, hi = np.array(bounds["min"]), np.array(bounds["max"])
    assert np.allclose(P[:, :3, 3].min(axis=0), lo) and np.allclose(P[:, :3, 3].max(axis=0), hi)


def test_bad_specs_raise_the_cli_message():
    bad = "synth:tabletop?object=cylinder&nonsense=1"
    with pytest.raises(probgrasp.UsageError) as e:
        probgrasp.open_dataset(bad)
    assert str(e.value) == cli_error("dataset", "info", bad, expect=2)
    assert isinstance(e.value, probgrasp.Error) and isinstance(e.value, RuntimeError)
    missing = "robi:/nonexistent/Scene_1"
    with pytest.raises(probgrasp.Error) as e:
        probgrasp.open_dataset(missing)
    code = 2 if isinstance(e.value, probgrasp.UsageError) else 1
    assert str(e.value) == cli_error("dataset", "info", missing, expect=code)
    assert "/nonexistent" in str(e.value)


def test_no_leak_over_1000_frame_reads(ds):
    f = ds[0]
    base = sys.getrefcount(f)
    for _ in range(1000):
        d = f.depth
        del d
    assert sys.getrefcount(f) == base
    before = rss_bytes()
    for _ in range(200):
        ds[0].depth.sum()
    # 200 frames of 640x480 float32 would be 245 MB if any were kept.
    assert rss_bytes() - before < 50e6
