"""fuse / Volume against `probgrasp fuse` (same cloud, same voxels), an independent reader of
the volume file, shapes, dtypes, units, errors, the GIL and leaks."""
import os
import sys
import threading

import numpy as np
import pytest

import probgrasp
from conftest import BBOX, SPEC, cli_error, read_pgv, read_ply_cloud, read_png16, rss_bytes


def test_parameters_and_info_are_the_clis(volume, fused):
    j = fused["json"]
    assert volume.parameters == j["parameters"]
    assert volume.variant == j["variant"] == "proposed"
    info = volume.info
    assert info["bounds_source"] == j["bounds_source"]
    assert info["noise_model"] == j["noise_model"]
    assert info["frames"] == j["frames"]
    assert volume.memory_bytes == j["memory"]["bytes"]
    assert volume.allocated_voxels == j["memory"]["allocated_voxels"]


def test_extract_is_the_cli_cloud(volume, fused):
    s = volume.extract()
    cloud = read_ply_cloud(fused["ply"])
    assert len(s["points"]) == fused["json"]["points"] == len(cloud) > 100
    for key, cols in (("points", slice(0, 3)), ("normals", slice(3, 6))):
        assert s[key].dtype == np.float32 and s[key].shape == (len(cloud), 3)
        assert np.array_equal(s[key], cloud[:, cols])
    assert np.array_equal(s["sigma"], cloud[:, 6]) and np.array_equal(s["weight"], cloud[:, 7])
    # Views of one buffer, kept alive by the arrays.
    assert not s["points"].flags.owndata and s["points"].base is not None
    pts = s.pop("points")
    del s
    assert np.isfinite(pts).all()
    # Units: metres, inside the fused box.
    box = volume.box
    assert (pts >= box[0] - 1e-6).all() and (pts <= box[1] + 1e-6).all()
    # Without the threshold there are at least as many points; a crop keeps only its box.
    assert len(volume.extract(apply_threshold=False)["points"]) >= len(pts)
    crop = volume.extract(crop=BBOX)["points"]
    assert 0 < len(crop) < len(pts)
    assert (crop >= np.array(BBOX[:3], np.float32)).all() and (crop <= np.array(BBOX[3:], np.float32)).all()


def test_dense_channels_match_the_volume_file(volume, fused):
    h, grids = read_pgv(fused["pgv"])
    assert h["channel_names"] == ["mu_normalized", "weight", "tau_sq_normalized", "v_normalized"]
    shape = tuple(np.array(h["block_dims"]) * h["block_side"])
    assert volume.shape == shape
    for name, grid in zip(("mu", "W", "tau_sq", "v"), grids):
        a = getattr(volume, name)
        assert a.dtype == np.float32 and a.shape == shape and a.flags.c_contiguous
        assert np.array_equal(a, grid, equal_nan=True), name
    # The box, origin and voxel size in metres; shape = box extent / voxel size.
    assert volume.voxel_size == h["voxel_size_m"] == fused["json"]["parameters"]["voxel_size_m"]
    assert volume.truncation == h["truncation_m"]
    assert np.array_equal(volume.box.ravel(), np.array(h["box_m"]))
    assert np.allclose((volume.box[1] - volume.box[0]) / volume.voxel_size, shape)
    assert np.array_equal(volume.origin, volume.box[0])
    # The grid holds measured, free (NaN) and unknown (W = 0) voxels.
    W, mu = volume.W, volume.mu
    assert (W > 0).any() and np.isnan(mu).any() and ((W == 0) & np.isfinite(mu)).any()


def test_sigma_is_one_over_sqrt_w(volume):
    W, sigma = volume.W, volume.sigma
    measured = W > 0
    # float32 arithmetic, correctly rounded in both: bit for bit.
    assert np.array_equal(sigma[measured], np.sqrt(np.float32(1) / W[measured]))
    assert sigma.dtype == np.float32
    assert np.isinf(sigma[~measured]).all()
    # The extracted points' sigma are those of voxels: sigma_p = sqrt(1 / min(W1, W2)).
    s = volume.extract()
    assert np.allclose(s["sigma"], 1 / np.sqrt(s["weight"]), rtol=1e-6)


def test_mu_changes_sign_at_the_extracted_surface(volume):
    # Independent of the layout convention: the voxel containing each surface point and its
    # neighbours straddle the zero crossing.
    mu, W = volume.mu, volume.W
    pts = volume.extract()["points"][::25].astype(np.float64)
    ijk = np.floor((pts - volume.origin) / volume.voxel_size).astype(int)
    hits = 0
    for i, j, k in ijk:
        block = mu[i - 1:i + 2, j - 1:j + 2, k - 1:k + 2]
        wb = W[i - 1:i + 2, j - 1:j + 2, k - 1:k + 2]
        vals = block[(wb > 0) & np.isfinite(block)]
        hits += int(vals.size > 0 and vals.min() < 0 < vals.max())
    # (A point interpolated between two voxels may have a neighbourhood of unmeasured voxels.)
    assert hits >= 0.9 * len(ijk) and len(ijk) > 10


def test_load_volume_is_the_saved_volume(volume, fused, tmp):
    v = probgrasp.load_volume(str(fused["pgv"]))
    for name in ("mu", "W", "tau_sq", "v", "sigma"):
        assert np.array_equal(getattr(v, name), getattr(volume, name), equal_nan=True), name
    assert v.parameters == volume.parameters
    assert np.array_equal(v.extract()["points"], volume.extract()["points"])
    path = tmp / "py.pgv"
    volume.save(str(path))
    # The same bytes as the CLI's --out-volume of the same fuse.
    assert path.read_bytes() == fused["pgv"].read_bytes()


def test_raycast_matches_the_cli(volume, fused, tmp, cli):
    ds = probgrasp.open_dataset(SPEC)
    k, T = ds.intrinsics, ds[0].T_W_C
    depth, normals = volume.raycast(k, T)
    assert depth.dtype == np.float32 and depth.shape == (k["height"], k["width"])
    assert normals.shape == (k["height"], k["width"], 3)
    hit = depth > 0
    # Unit normals at (almost) every hit (0 where the gradient is not defined).
    norms = np.linalg.norm(normals[hit], axis=1)
    assert (np.abs(norms - 1) < 1e-4).mean() > 0.95 and ((np.abs(norms - 1) < 1e-4) | (norms == 0)).all()
    assert (normals[~hit] == 0).all()
    # The same with a 3x3 K and the image size.
    d2, _ = volume.raycast(ds.K, T, width=k["width"], height=k["height"])
    assert np.array_equal(depth, d2)
    # Against the CLI: same hit count, same 16-bit counts in its PNG.
    (tmp / "k.json").write_text(__import__("json").dumps(k))
    (tmp / "pose.txt").write_text(" ".join(repr(float(x)) for x in T.ravel()))
    out = tmp / "ray.png"
    j = cli("raycast", "--volume", fused["pgv"], "--intrinsics", tmp / "k.json", "--pose", tmp / "pose.txt",
            "--out", out, "--depth-unit", 0.0001)
    assert j["hits"] == int(hit.sum()) > 0.2 * hit.size
    counts = read_png16(out)
    # std::round: halves away from zero (np.round would round them to even).
    assert np.array_equal(counts, np.floor(depth.astype(np.float64) / 0.0001 + 0.5).astype(np.uint16))
    # Units: the rendered depth agrees with the measured frame where both are valid.
    measured = ds[0].depth
    both = hit & (measured > 0)
    assert np.median(np.abs(depth[both] - measured[both])) < 2 * volume.voxel_size


def test_frames_list_fuses_as_the_spec():
    volume = probgrasp.fuse(SPEC)
    ds = probgrasp.open_dataset(SPEC)
    config = os.path.join(probgrasp.config_dir(), "fusion", "simulation.yaml")
    bounds = [float(x) for x in ds.metadata["extra"]["workspace_bounds_m"].split(",")]
    frames = [ds[0], (ds[1].depth, ds[1].T_W_C)]
    v = probgrasp.fuse(frames, intrinsics=ds.intrinsics, config=config, bounds=bounds, sensor="d435")
    assert v.parameters == volume.parameters
    assert np.array_equal(v.mu, volume.mu, equal_nan=True) and np.array_equal(v.W, volume.W)
    # A Dataset object and a frame range: only frame 0.
    v0 = probgrasp.fuse(ds, frames=(0, 1))
    assert v0.info["frames"]["fused"] == 1 and (v0.W <= volume.W).all()


def test_other_variants_and_keywords(fused, tmp, cli):
    v = probgrasp.fuse(SPEC, variant="traditional", voxel_size=0.005)
    assert v.tau_sq is None and v.v is None and v.variant == "traditional"
    assert v.voxel_size == 0.005
    j = cli("fuse", SPEC, "--variant", "traditional", "--voxel-size", 0.005, "--out-cloud", tmp / "t.ply")
    assert v.parameters == j["parameters"]
    assert np.array_equal(v.extract()["points"], read_ply_cloud(tmp / "t.ply")[:, :3])


@pytest.mark.parametrize("kwargs,flags,code", [
    ({"voxel_size": -1.0}, ["--voxel-size", "-1"], 2),
    ({"variant": "nonsense"}, ["--variant", "nonsense"], 2),
    ({"bounds": [0, 0, 0, -1, 1, 1]}, ["--bounds", "0,0,0,-1,1,1"], 2),
    ({"sensor": "/nonexistent.yaml"}, ["--sensor", "/nonexistent.yaml"], 1),
])
def test_bad_parameters_raise_the_cli_message(kwargs, flags, code, tmp):
    expected = probgrasp.UsageError if code == 2 else probgrasp.DataError
    with pytest.raises(expected) as e:
        probgrasp.fuse(SPEC, **kwargs)
    # The library names its parameter field, the CLI its flag (field_flags.hpp); both name
    # the same parameter and fail with the same class (usage 2, data 1).
    names = (*kwargs, *flags, flags[0].lstrip("-").replace("-", "_"))
    assert any(n in str(e.value) for n in names), str(e.value)
    cli_message = cli_error("fuse", SPEC, *flags, "--out-cloud", tmp / "bad.ply", expect=code)
    assert flags[0] in cli_message or code == 1, cli_message
    assert not (tmp / "bad.ply").exists()


def test_bad_inputs_raise():
    with pytest.raises(probgrasp.DataError, match="/nonexistent.pgv"):
        probgrasp.load_volume("/nonexistent.pgv")
    with pytest.raises(probgrasp.UsageError, match="intrinsics"):
        probgrasp.fuse([(np.zeros((4, 4), np.float32), np.eye(4))])
    ds = probgrasp.open_dataset(SPEC)
    with pytest.raises(probgrasp.UsageError, match=r"frames\[0\]\.depth"):
        probgrasp.fuse([(np.zeros((4, 4), np.float32), np.eye(4))], intrinsics=ds.intrinsics)
    with pytest.raises(probgrasp.DataError, match="T_W_C"):
        probgrasp.fuse([(ds[0].depth, 2 * np.eye(4))], intrinsics=ds.intrinsics)
    with pytest.raises(probgrasp.UsageError, match="source"):
        probgrasp.fuse(42)


def test_bad_raycast_inputs(volume):
    with pytest.raises(probgrasp.UsageError, match="K"):
        volume.raycast(np.eye(2), np.eye(4), width=4, height=4)
    with pytest.raises(probgrasp.UsageError, match="width"):
        volume.raycast(np.eye(3), np.eye(4))
    with pytest.raises(probgrasp.UsageError, match="T_W_C"):
        volume.raycast({"width": 4, "height": 4, "fx": 1, "fy": 1, "cx": 2, "cy": 2}, np.eye(3))


def test_fuse_releases_the_gil():
    # Another Python thread keeps running while fuse works in C++.
    ticks = [0]
    done = threading.Event()
    result = {}

    def work():
        result["v"] = probgrasp.fuse(SPEC)
        done.set()

    t = threading.Thread(target=work)
    t.start()
    while not done.is_set():
        ticks[0] += 1
    t.join()
    assert result["v"].info["frames"]["fused"] == 2
    assert ticks[0] > 1000


def test_no_leaks_over_1000_calls(volume):
    base = sys.getrefcount(volume)
    arrays_before = rss_bytes()
    for _ in range(1000):
        s = volume.extract(crop=BBOX)
        assert s["points"].shape[1] == 3
        m = volume.W
        del s, m
    assert sys.getrefcount(volume) == base
    # One dense channel is 2 MB and one extraction some 100 kB: kept, 1000 would be > 2 GB.
    assert rss_bytes() - arrays_before < 64e6
