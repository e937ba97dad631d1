"""Shared fixtures: the CLI (PROBGRASP_CLI), a scratch folder, one small synthetic scene
fused by the CLI (volume, cloud, mesh, NPZ) and a small force-closure table.

CTest sets PYTHONPATH to the build's module folder, PROBGRASP_CLI to the probgrasp binary
and PROBGRASP_TEST_TMP to a scratch folder. A missing variable or file is a failure,
never a skip.
"""
import json
import os
import pathlib
import subprocess

import pytest

# A small scene: 2 views of a cylinder on a table (synth:tabletop, thesis Table 9 grid).
SPEC = "synth:tabletop?object=cylinder&views=2"
# The cylinder (r 3 cm, h 12 cm) at (0.5, 0) on the table z = 0, without the table top.
BBOX = [0.46, -0.04, 0.005, 0.54, 0.04, 0.13]
# Two views give fewer than the default threshold's "about three measurements" per voxel:
# a looser extraction threshold (sigma_i < 1, i.e. W_i > 1) so the cloud is not empty.
CONFIG_TEXT = "fusion:\n  sigma_threshold_normalized: 1.0\n"


def pytest_collection_finish(session):
    # CTest sets PROBGRASP_PYTEST_MIN_TESTS: fewer tests collected is a failure, so a broken
    # import or a renamed folder cannot turn the suite into a silent pass (pytest's own
    # "no tests collected", exit 5, fails CTest as well). By hand, any selection runs.
    minimum = int(os.environ.get("PROBGRASP_PYTEST_MIN_TESTS", "0"))
    if len(session.items) < minimum:
        raise pytest.UsageError(f"only {len(session.items)} tests collected, expected at least {minimum}")


def env(name):
    value = os.environ.get(name)
    assert value, f"{name} is not set (run the suite through ctest, or set it by hand)"
    return value


@pytest.fixture(scope="session")
def tmp():
    p = pathlib.Path(env("PROBGRASP_TEST_TMP"))
    p.mkdir(parents=True, exist_ok=True)
    return p


def run_cli(*args, expect=0):
    """Runs the CLI; returns (exit code, stdout, stderr). Asserts the exit code."""
    r = subprocess.run([env("PROBGRASP_CLI"), *map(str, args)], capture_output=True, text=True)
    assert r.returncode == expect, f"probgrasp {' '.join(map(str, args))}: exit {r.returncode}\n{r.stderr}"
    return r.returncode, r.stdout, r.stderr


def cli_json(*args):
    return json.loads(run_cli(*args)[1])


def cli_error(*args, expect):
    """The CLI's error message (stderr 'probgrasp: error: MESSAGE') for a failing call."""
    _, _, err = run_cli(*args, expect=expect)
    lines = [l for l in err.splitlines() if l.startswith("probgrasp: error: ")]
    assert lines, err
    return lines[-1][len("probgrasp: error: "):]


@pytest.fixture(scope="session")
def cli():
    return cli_json


@pytest.fixture(scope="session")
def config(tmp):
    path = tmp / "fusion.yaml"
    path.write_text(CONFIG_TEXT)
    return path


@pytest.fixture(scope="session")
def fused(tmp, config):
    """The CLI's fuse of SPEC (with --config) with every output, and its JSON."""
    out = {k: tmp / f"scene.{k}" for k in ("pgv", "ply", "npz")}
    out["obj"] = tmp / "scene_mesh.obj"
    out["mesh_ply"] = tmp / "scene_mesh.ply"
    out["pcd"] = tmp / "scene.pcd"
    j = cli_json("--config", config, "fuse", SPEC, "--out-cloud", out["ply"], "--out-volume", out["pgv"], "--out-npz", out["npz"],
                 "--out-mesh", out["mesh_ply"])
    cli_json("--config", config, "fuse", SPEC, "--out-cloud", out["pcd"], "--out-mesh", out["obj"])
    out["json"] = j
    return out


@pytest.fixture(scope="session")
def volume(config):
    import probgrasp
    return probgrasp.fuse(SPEC, config=str(config))


@pytest.fixture(scope="session")
def fc_table(tmp):
    """A small force-closure table (as tests/grasp's CLI tests use)."""
    path = tmp / "fc.bin"
    cli_json("fc-lut", "--out", path, "--trials", 4000, "--angles", 46, "--ratios", 100)
    return path


def read_ply_cloud(path):
    """x y z nx ny nz sigma weight of a binary PLY surface cloud (fusion/surface_io.hpp)."""
    import numpy as np
    data = pathlib.Path(path).read_bytes()
    end = data.index(b"end_header\n") + len(b"end_header\n")
    header = data[:end].decode()
    assert "binary_little_endian" in header
    n = int(next(l.split()[2] for l in header.splitlines() if l.startswith("element vertex")))
    return np.frombuffer(data[end:], dtype="<f4").reshape(n, 8)


def rss_bytes():
    """Resident set size of this process [bytes]."""
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")


def read_pgv(path):
    """An independent reader of the .pgv layout (fusion/volume_file.hpp): the header and the
    dense (nx, ny, nz) grid of every channel, unallocated voxels at their initial value."""
    import struct
    import numpy as np
    data = pathlib.Path(path).read_bytes()
    assert data[:8] == b"PGVOLUME" and data[-8:] == b"PGVOLEND"
    version, n = struct.unpack_from("<II", data, 8)
    assert version == 1
    h = json.loads(data[16:16 + n])
    side, channels = h["block_side"], h["channels"]
    dims = np.array(h["block_dims"]) * side
    grids = [np.full(dims, h["initial"][c], dtype=np.float32) for c in range(channels)]
    off = 16 + n
    per_block = 12 + 4 * channels * side ** 3
    for b in range(h["blocks"]):
        bx, by, bz = struct.unpack_from("<iii", data, off)
        vals = np.frombuffer(data, dtype="<f4", count=channels * side ** 3, offset=off + 12)
        # Voxel offset x + 8 (y + 8 z): reshape to [c][z][y][x], then to [x][y][z].
        vals = vals.reshape(channels, side, side, side).transpose(0, 3, 2, 1)
        for c in range(channels):
            grids[c][bx * side:(bx + 1) * side, by * side:(by + 1) * side, bz * side:(bz + 1) * side] = vals[c]
        off += per_block
    assert off + 16 == len(data)
    return h, grids


# A 4 x 6 x 8 cm box standing on a table whose top is z = 0, fully measured: the grasp
# scene of tests/grasp/cli_grasp.cpp (80^3 voxels of 3.75 mm over a 0.3 m cube).
BOX_BBOX = [-0.1, -0.1, 0.005, 0.1, 0.1, 0.2]


def box_sdf(x, y, z):
    import numpy as np
    q = np.stack([np.abs(x) - 0.02, np.abs(y) - 0.03, np.abs(z - 0.04) - 0.04])
    out = np.sqrt((np.maximum(q, 0) ** 2).sum(axis=0))
    inside = np.minimum(q.max(axis=0), 0)
    return np.minimum(out + inside, z)


@pytest.fixture(scope="session")
def box_volume(tmp):
    """Writes the box scene in the .pgv layout (fusion/volume_file.hpp): every voxel measured
    (W = 1000), mu = clamp(sdf / xi, -1, 1), tau^2 = 0.81, v = 0.0375."""
    import struct
    import numpy as np
    h, xi, lo, blocks, side = 0.00375, 0.01125, np.array([-0.15, -0.15, -0.03]), 10, 8
    hi = lo + blocks * side * h
    params = {"variant": "proposed", "voxel_size_m": h, "truncation_m": xi, "tau0_sq_normalized": 0.81,
              "v0_normalized": 0.0375, "sigma_threshold_normalized": 0.5, "weight_threshold": 3.0, "sensor": "d435",
              "allocation": "dense", "bounds_m": [*lo, *hi]}
    hdr = {"box_m": [*lo, *hi], "voxel_size_m": h, "truncation_m": xi, "block_side": side,
           "block_dims": [blocks] * 3, "channels": 4,
           "channel_names": ["mu_normalized", "weight", "tau_sq_normalized", "v_normalized"],
           "initial": [0.0, 0.0, 0.81, 0.0375], "dense": True, "blocks": blocks ** 3,
           "metadata": {"variant": "proposed", "parameters": params}}
    header = json.dumps(hdr).encode()
    parts = [b"PGVOLUME", struct.pack("<II", 1, len(header)), header]
    idx = np.arange(side)
    z, y, x = np.meshgrid(idx, idx, idx, indexing="ij")  # voxel offset x + 8 (y + 8 z)
    for bz in range(blocks):
        for by in range(blocks):
            for bx in range(blocks):
                px = lo[0] + (bx * side + x + 0.5) * h
                py = lo[1] + (by * side + y + 0.5) * h
                pz = lo[2] + (bz * side + z + 0.5) * h
                mu = np.clip(box_sdf(px, py, pz) / xi, -1, 1).astype("<f4").ravel()
                ch = np.concatenate([mu, np.full(512, 1000, "<f4"), np.full(512, 0.81, "<f4"), np.full(512, 0.0375, "<f4")])
                parts += [struct.pack("<iii", bx, by, bz), ch.tobytes()]
    body = b"".join(parts)
    fnv = 1469598103934665603
    for b in body:
        fnv = ((fnv ^ b) * 1099511628211) & 0xFFFFFFFFFFFFFFFF
    path = tmp / "box.pgv"
    path.write_bytes(body + struct.pack("<Q", fnv) + b"PGVOLEND")
    return path


def read_png16(path):
    """A 16-bit greyscale PNG (the depth PNGs the CLI writes) decoded with zlib alone:
    chunks, IDAT inflate, the five PNG row filters."""
    import struct
    import zlib
    import numpy as np
    data = pathlib.Path(path).read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    pos, idat = 8, b""
    while pos < len(data):
        n, kind = struct.unpack_from(">I4s", data, pos)
        body = data[pos + 8:pos + 8 + n]
        if kind == b"IHDR":
            w, h, depth, colour = struct.unpack_from(">IIBB", body)
            assert (depth, colour) == (16, 0), (depth, colour)
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    raw = zlib.decompress(idat)
    bpp, stride = 2, 2 * w
    out = np.zeros((h, stride), np.uint8)
    prev = np.zeros(stride, np.int32)
    for r in range(h):
        f = raw[r * (stride + 1)]
        line = np.frombuffer(raw, np.uint8, stride, r * (stride + 1) + 1).astype(np.int32)
        cur = np.zeros(stride, np.int32)
        for i in range(stride):
            a = cur[i - bpp] if i >= bpp else 0
            b = prev[i]
            c = prev[i - bpp] if i >= bpp else 0
            if f == 0:
                pred = 0
            elif f == 1:
                pred = a
            elif f == 2:
                pred = b
            elif f == 3:
                pred = (a + b) // 2
            else:
                p_ = a + b - c
                pa, pb, pc = abs(p_ - a), abs(p_ - b), abs(p_ - c)
                pred = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
            cur[i] = (line[i] + pred) & 0xFF
        out[r] = cur
        prev = cur
    return out.view(">u2").reshape(h, w).astype(np.uint16)
