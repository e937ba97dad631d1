"""Robot FK / Jacobian / IK and the collision-map query against `probgrasp robot ...`."""
import sys

import numpy as np
import pytest

import probgrasp
from conftest import cli_error, rss_bytes

Q = [0.1, -0.4, 0.2, -2.0, 0.1, 1.7, 0.6]
QS = ",".join(map(str, Q))


@pytest.fixture(scope="module")
def panda():
    return probgrasp.Robot("panda")


def test_fk_is_the_clis(panda, cli):
    j = cli("robot", "fk", "--robot", "panda", "--q", QS)
    T = panda.fk(Q)
    assert T.shape == (4, 4) and T.dtype == np.float64
    assert T[:3, 3].tolist() == j["position"]
    assert T[:3, :3].ravel().tolist() == j["rotation"]
    assert panda.jacobian(Q).tolist() == j["jacobian"]
    assert panda.manipulability(Q) == j["manipulability"]
    assert panda.joint_limit_distance(Q) == j["joint_limit_distance_rad"]
    assert panda.self_collision_distance(Q) == j["self_collision_distance_m"]
    jt = cli("robot", "fk", "--robot", "panda", "--q", QS, "--frame", "hand")
    assert panda.fk(Q, frame="hand")[:3, 3].tolist() == jt["position"]
    assert panda.fk().tolist() == probgrasp.Robot().fk(panda.ready).tolist()
    assert panda.dof == 7 and panda.lower.shape == (7,) and (panda.lower < panda.upper).all()


def test_jacobian_is_the_derivative_of_fk(panda):
    # Independent check of eq 78: finite differences of the flange position.
    q = np.array(Q)
    J = panda.jacobian(q)
    eps = 1e-6
    for i in range(7):
        dq = np.zeros(7)
        dq[i] = eps
        dp = (panda.fk(q + dq)[:3, 3] - panda.fk(q - dq)[:3, 3]) / (2 * eps)
        assert np.allclose(J[:3, i], dp, atol=1e-6)


def test_ik_is_the_clis(panda, cli):
    T = panda.fk(Q)
    r = panda.ik(T, time_budget_s=0.5, cpu_time_budget=True)
    j = cli("robot", "ik", "--robot", "panda", "--q", QS, "--ik-time-budget-s", 0.5, "--ik-cpu-time")
    assert r["ok"] and j["ok"]
    assert r["q"].tolist() == j["solution"]["q_rad"]
    assert r["attempts"] == j["attempts"] and r["solver"] == j["solver"]
    assert np.allclose(panda.fk(r["q"]), T, atol=1e-4)
    assert r["position_error_m"] < 1e-4


def test_bad_robot_inputs_raise_the_cli_message(panda):
    with pytest.raises(probgrasp.UsageError) as e:
        panda.fk([0.0, 1.0])
    assert "q" in str(e.value)
    with pytest.raises(probgrasp.UsageError) as e:
        panda.fk(Q, frame="nonsense")
    assert str(e.value).replace("frame", "--frame", 1) == cli_error(
        "robot", "fk", "--q", QS, "--frame", "nonsense", expect=2)
    with pytest.raises(probgrasp.Error) as e:
        probgrasp.Robot("nonsense")
    code = 2 if isinstance(e.value, probgrasp.UsageError) else 1
    # The library names the parameter (`robot`), the CLI maps it to its flag (`--robot`).
    assert str(e.value).startswith("robot: ")
    assert "--" + str(e.value) == cli_error("robot", "fk", "--robot", "nonsense", expect=code)
    with pytest.raises(probgrasp.DataError, match="T"):
        panda.ik(2 * np.eye(4))


@pytest.fixture(scope="module")
def cmap(tmp, cli):
    path = tmp / "panda.pgcmap"
    cli("robot", "collision-map", "build", "--robot", "panda", "--map", path, "--step-deg", 30)
    return path


def test_collision_map_query_is_the_clis(cmap, cli):
    m = probgrasp.load_collision_map(str(cmap))
    j = cli("robot", "collision-map", "query", "--robot", "panda", "--map", cmap, "--q", QS, "--k", 20)
    idx, dist = m.knn(Q, 20)
    assert idx.dtype == np.uint32 and dist.dtype == np.float32 and len(idx) == j["k"] == 20
    assert len(m) == j["cells"]
    assert np.float32(dist[0]) == np.float32(j["nearest_distance_rad"])
    assert m.configuration(int(idx[0])).tolist() == j["nearest_q_rad"]
    assert (np.diff(dist) >= 0).all()
    # Brute force over every cell: the same nearest distance (first 6 joints).
    cells = np.array([m.configuration(i) for i in range(len(m))])
    brute = np.sort(np.linalg.norm(cells - np.array(Q[:6]), axis=1))[:20]
    assert np.allclose(dist, brute, atol=1e-5)
    with pytest.raises(IndexError):
        m.configuration(len(m))
    with pytest.raises(probgrasp.DataError, match="nonexistent"):
        probgrasp.load_collision_map("/nonexistent.pgcmap")


def test_no_leaks_over_1000_fk_calls(panda):
    base = sys.getrefcount(panda)
    before = rss_bytes()
    for _ in range(1000):
        panda.fk(Q)
        panda.jacobian(Q)
    assert sys.getrefcount(panda) == base
    assert rss_bytes() - before < 16e6
