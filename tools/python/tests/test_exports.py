"""`fuse --out-npz`, PCD clouds and OBJ meshes, read back by independent readers."""
import json
import zipfile

import numpy as np

import probgrasp
from conftest import SPEC, read_pgv, read_ply_cloud, run_cli


def test_npz_is_readable_by_numpy_and_holds_the_grid(fused, volume):
    z = np.load(fused["npz"])
    assert set(z.files) == {"mu", "W", "tau_sq", "v", "sigma", "box_m", "origin_m", "voxel_size_m", "truncation_m",
                            "metadata_json"}
    h, grids = read_pgv(fused["pgv"])
    shape = tuple(np.array(h["block_dims"]) * h["block_side"])
    for name, grid in zip(("mu", "W", "tau_sq", "v"), grids):
        assert z[name].dtype == np.float32 and z[name].shape == shape
        assert np.array_equal(z[name], grid, equal_nan=True), name
    assert np.array_equal(z["sigma"], volume.sigma)
    assert z["box_m"].shape == (2, 3) and np.array_equal(z["box_m"].ravel(), h["box_m"])
    assert np.array_equal(z["origin_m"], z["box_m"][0])
    assert z["voxel_size_m"].shape == () and float(z["voxel_size_m"]) == h["voxel_size_m"]
    assert float(z["truncation_m"]) == h["truncation_m"]
    assert json.loads(z["metadata_json"].item().decode()) == h["metadata"]
    # Stored without compression (a plain zip any tool opens).
    with zipfile.ZipFile(fused["npz"]) as zf:
        assert all(i.compress_type == zipfile.ZIP_STORED for i in zf.infolist())
    assert fused["json"]["outputs"]["npz"] == str(fused["npz"])
    # Volume.save_npz writes the same arrays.
    path = fused["npz"].with_name("py.npz")
    volume.save_npz(str(path))
    zp = np.load(path)
    for name in z.files:
        assert np.array_equal(zp[name], z[name], equal_nan=z[name].dtype.kind == "f"), name


def read_pcd(path):
    data = path.read_bytes()
    end = data.index(b"DATA binary\n") + len(b"DATA binary\n")
    header = dict(l.split(" ", 1) for l in data[:end].decode().splitlines() if l and not l.startswith("#"))
    fields = header["FIELDS"].split()
    assert header["SIZE"].split() == ["4"] * len(fields) and header["TYPE"].split() == ["F"] * len(fields)
    n = int(header["POINTS"])
    return fields, np.frombuffer(data[end:], dtype="<f4").reshape(n, len(fields))


def test_pcd_cloud_is_the_ply_cloud(fused):
    fields, pcd = read_pcd(fused["pcd"])
    assert fields == ["x", "y", "z", "normal_x", "normal_y", "normal_z", "sigma", "weight"]
    assert np.array_equal(pcd, read_ply_cloud(fused["ply"]))


def read_obj(path):
    v, vn, f = [], [], []
    for line in path.read_text().splitlines():
        parts = line.split()
        if not parts:
            continue
        if parts[0] == "v":
            v.append([float(x) for x in parts[1:4]])
        elif parts[0] == "vn":
            vn.append([float(x) for x in parts[1:4]])
        elif parts[0] == "f":
            f.append([int(p.split("/")[0]) - 1 for p in parts[1:]])
    return np.array(v), np.array(vn), np.array(f)


def test_obj_mesh_is_the_ply_mesh(fused, volume):
    v, vn, f = read_obj(fused["obj"])
    m = volume.mesh()
    assert f.shape == m["triangles"].shape and len(f) > 5
    # Same triangles as the marching-cubes mesh, corner by corner (OBJ prints 6 digits).
    assert np.allclose(v[f], m["vertices"][m["triangles"]], atol=1e-5)
    assert len(vn) > 0
    assert fused["json"]["outputs"].get("mesh_format") == "ply-binary"
    j = json.loads(run_cli("fuse", SPEC, "--out-cloud", fused["pcd"].with_name("x.ply"), "--out-mesh",
                           fused["obj"].with_name("again.obj"))[1])
    assert j["outputs"]["mesh_format"] == "obj"


def test_pcd_by_python_and_bad_output_paths(fused, volume, tmp):
    assert volume.save_cloud(str(tmp / "py.pcd")) == "pcd-binary"
    assert (tmp / "py.pcd").read_bytes() == fused["pcd"].read_bytes()
    assert volume.save_mesh(str(tmp / "py.obj")) == "obj"
    # An output folder that does not exist: exit 1, no file left behind.
    bad = tmp / "missing" / "g.npz"
    _, _, err = run_cli("fuse", SPEC, "--out-cloud", tmp / "c.ply", "--out-npz", bad, expect=1)
    assert str(bad) in err and not bad.exists()
    try:
        volume.save_npz(str(bad))
        assert False, "expected DataError"
    except probgrasp.DataError as e:
        assert str(bad) in str(e)
