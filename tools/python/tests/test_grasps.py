"""plan_grasps and the force-closure table against `probgrasp grasp` / `probgrasp fc-lut`."""
import sys

import numpy as np
import pytest

import probgrasp
from conftest import BBOX, BOX_BBOX, cli_error, rss_bytes

BOX = ",".join(map(str, BOX_BBOX))


@pytest.fixture(scope="module")
def loaded(box_volume):
    return probgrasp.load_volume(str(box_volume))


@pytest.fixture(scope="module")
def cli_grasps(box_volume, fc_table, cli):
    # The CLI's defaults (--support-plane auto: the RANSAC fit of the table).
    return cli("grasp", "--volume", box_volume, "--bbox", BOX, "--fc-lut", fc_table, "--top", 4)


def test_grasps_are_the_clis(loaded, fc_table, cli_grasps):
    grasps = probgrasp.plan_grasps(loaded, BOX_BBOX, fc_lut=str(fc_table), top=4)
    assert isinstance(grasps, list) and all(isinstance(g, dict) for g in grasps)
    assert grasps == cli_grasps["grasps"]
    assert len(grasps) > 0
    # The whole result: stats and parameters as the CLI's.
    full = probgrasp.plan_grasps(loaded, BOX, fc_lut=str(fc_table), top=4, full_result=True)
    # Both fit the same support plane (--support-plane auto) and record it alike.
    assert full["parameters"]["support_plane"]["mode"] == "auto"
    for key, value in full.items():
        assert cli_grasps[key] == value, key


def test_support_plane_keyword_is_the_flag(loaded, box_volume, fc_table, cli):
    # none, and a plane given by its coefficients (z = 0.001: A x + B y + C z = D), as the
    # CLI's --support-plane none | A,B,C,D.
    for keyword, flag in [("none", "none"), ((0.0, 0.0, 1.0, 0.001), "0,0,1,0.001")]:
        j = cli("grasp", "--support-plane", flag, "--volume", box_volume, "--bbox", BOX, "--fc-lut", fc_table,
                "--top", 4)
        full = probgrasp.plan_grasps(loaded, BOX, fc_lut=str(fc_table), top=4, support_plane=keyword,
                                     full_result=True)
        assert full["grasps"] == j["grasps"]
        assert full["parameters"]["support_plane"] == j["parameters"]["support_plane"]
    with pytest.raises(probgrasp.UsageError, match="--support-plane"):
        probgrasp.plan_grasps(loaded, BOX, fc_lut=str(fc_table), support_plane=(0.0, 0.0, 1.0))


def test_grasps_on_the_fused_volume_equal_the_loaded(volume, fused, fc_table, cli):
    # The tabletop scene of two views: few contacts, but every stage's counts must agree.
    a = probgrasp.plan_grasps(volume, BBOX, fc_lut=str(fc_table), top=3, full_result=True)
    b = probgrasp.plan_grasps(probgrasp.load_volume(str(fused["pgv"])), BBOX, fc_lut=str(fc_table), top=3,
                              full_result=True)
    assert a == b
    j = cli("grasp", "--volume", fused["pgv"], "--bbox", ",".join(map(str, BBOX)), "--fc-lut", fc_table, "--top", 3)
    assert a["stats"] == j["stats"] and a["stats"]["contacts"]["crossings"] > 0


def test_grasp_keywords_map_to_flags(loaded, box_volume, fc_table, cli):
    j = cli("grasp", "--volume", box_volume, "--bbox", BOX, "--fc-lut", fc_table, "--top", 2,
            "--evaluator", "antipodal-energy", "--angle-step", 20, "--open-to-width")
    g = probgrasp.plan_grasps(loaded, BOX_BBOX, fc_lut=str(fc_table), top=2, evaluator="antipodal-energy",
                              angle_step_deg=20, open_to_width=True)
    assert g == j["grasps"]


@pytest.mark.parametrize("kwargs,flags,code", [
    ({"bbox": [1, 1, 1, 2, 2, 2]}, ["--bbox", "1,1,1,2,2,2"], 2),
    ({"bbox": [0, 0, 0, -1, 1, 1]}, ["--bbox", "0,0,0,-1,1,1"], 2),
    ({"evaluator": "nonsense"}, ["--evaluator", "nonsense"], 2),
    ({"gripper": "nonsense"}, ["--gripper", "nonsense"], 2),
    ({"robot_base": [0, 0, 0]}, ["--robot-base", "0,0,0"], 2),
])
def test_bad_grasp_inputs_raise_the_cli_message(loaded, box_volume, fc_table, kwargs, flags, code):
    bbox = kwargs.pop("bbox", BOX_BBOX)
    expected = probgrasp.UsageError if code == 2 else probgrasp.DataError
    with pytest.raises(expected) as e:
        probgrasp.plan_grasps(loaded, bbox, fc_lut=str(fc_table), **kwargs)
    args = ["grasp", "--volume", box_volume, "--fc-lut", fc_table]
    if "--bbox" not in flags:
        args += ["--bbox", BOX]
    # The library names its parameter field, the CLI its flag (field_flags.hpp); both name
    # the same parameter and fail with the same class.
    names = (*kwargs, "bbox", *flags, flags[0].lstrip("-").replace("-", "_"))
    assert any(n in str(e.value) for n in names), str(e.value)
    assert flags[0] in cli_error(*args, *flags, expect=code)


def test_fc_table_query_is_the_clis(fc_table, cli):
    t = probgrasp.load_fc_lut(str(fc_table))
    for a, r in ((0.1, 2.0), (0.5, 7.3), (0.0, 0.05), (1.0, 3.0)):
        j = cli("fc-lut", "--table", fc_table, "--query", f"{a},{r}")
        assert np.float32(t.probability(a, r)) == np.float32(j["p"])
    assert t.friction_angle_deg == 25.0
    assert t.values.shape == (46, 100) and t.values.dtype == np.float32
    assert t.angles_rad[0] == 0 and np.isclose(t.angles_rad[-1], np.pi / 4)
    # Vectorized: broadcasting, node values at the nodes.
    p = t.probability(t.angles_rad[:, None], t.ratios[None, :])
    assert p.shape == (46, 100) and np.allclose(p, t.values, atol=1e-6)
    assert t.probability(np.pi, 1.0) == 0.0
    assert t.header["trials"] == 4000


def test_fc_table_build_and_errors(tmp):
    t = probgrasp.build_fc_lut(trials=500, angles=10, ratios=10, seed=3)
    path = tmp / "fc_small.bin"
    t.save(str(path))
    u = probgrasp.load_fc_lut(str(path))
    assert np.array_equal(t.values, u.values)
    with pytest.raises(probgrasp.DataError, match="nonexistent"):
        probgrasp.load_fc_lut("/nonexistent/fc.bin")
    with pytest.raises(probgrasp.UsageError):
        probgrasp.build_fc_lut(trials=10, angles=1)


def test_no_leaks_over_1000_queries(fc_table):
    t = probgrasp.load_fc_lut(str(fc_table))
    base = sys.getrefcount(t)
    before = rss_bytes()
    a = np.linspace(0, 0.7, 1000)
    for _ in range(1000):
        t.probability(a, 3.0)
        t.values
    assert sys.getrefcount(t) == base
    assert rss_bytes() - before < 16e6
