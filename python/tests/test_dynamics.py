"""Robot dynamics through the bindings against Pinocchio's values (tests/data/reference/*.json,
the files tests/dynamics_reference.rs checks), joint names and limits, and the identities
between the calls. Tolerance as the Rust test: 1e-9 * max(1, |expected|)."""

import json

import numpy as np
import pytest

import ava_control as ava

from conftest import REFERENCE_DATA

TOL = 1e-9
FILES = sorted(p.name for p in REFERENCE_DATA.glob("*.json"))


def rel(got, expected):
    expected = np.asarray(expected, dtype=float)
    return float((np.abs(np.asarray(got) - expected) / np.maximum(1.0, np.abs(expected))).max())


@pytest.mark.parametrize("name", FILES)
def test_dynamics_match_pinocchio(name):
    data = json.loads((REFERENCE_DATA / name).read_text())
    robot = ava.Robot.from_urdf(REFERENCE_DATA / data["urdf"])
    assert robot.nv == data["nv"]
    assert robot.joint_names == [j["name"] for j in data["joints"]]
    for s in data["samples"]:
        q, v, a = s["q"], s["v"], s["a"]
        M = robot.mass_matrix(q)
        assert M.shape == (robot.nv, robot.nv)
        np.testing.assert_array_equal(M, M.T)  # the full symmetric matrix
        assert rel(M, s["mass_matrix"]) <= TOL
        assert rel(robot.coriolis_matrix(q, v), s["coriolis_matrix"]) <= TOL
        assert rel(robot.gravity(q), s["gravity"]) <= TOL
        assert rel(robot.rnea(q, v, a), s["rnea"]) <= TOL
        assert rel(robot.passivity_torque(q, v, s["v_r"], s["a_r"]),
                   s["passivity_torque"]) <= TOL
        # ABA inverts RNEA.
        assert rel(robot.aba(q, v, s["rnea"]), a) <= 1e-8


def test_identities_at_random_states(ur5):
    rng = np.random.default_rng(7)
    for _ in range(20):
        q, v, a = rng.uniform(-3, 3, (3, 6))
        M, C, g = ur5.mass_matrix(q), ur5.coriolis_matrix(q, v), ur5.gravity(q)
        np.testing.assert_allclose(ur5.rnea(q, v, a), M @ a + C @ v + g, rtol=1e-12, atol=1e-10)
        np.testing.assert_allclose(ur5.passivity_torque(q, v, v, a), ur5.rnea(q, v, a),
                                   rtol=1e-12, atol=1e-10)
        np.testing.assert_allclose(ur5.aba(q, v, ur5.rnea(q, v, a)), a, rtol=1e-9, atol=1e-9)
        np.testing.assert_array_equal(ur5.rnea(q, 0 * v, 0 * a), g)


def test_joint_limits_from_the_urdf(ur5):
    limits = ur5.joint_limits
    assert len(limits) == 6
    # ur5_robot.urdf: shoulder joints effort 150 N·m, wrist joints 28 N·m, positions ±2π.
    assert [l["effort"] for l in limits] == [150.0, 150.0, 150.0, 28.0, 28.0, 28.0]
    lo, hi = limits[0]["position"]
    assert lo == pytest.approx(-2 * np.pi, abs=1e-6) and hi == pytest.approx(2 * np.pi, abs=1e-6)
    assert all(l["velocity"] > 0 for l in limits)


def test_shipped_robots_and_strings():
    ur5 = ava.Robot.shipped("ur5")
    assert ur5.nv == 6 and "shoulder_pan_joint" in ur5.joint_names
    assert ava.Robot.shipped("panda").nv == 9
    text = (REFERENCE_DATA / "double_pendulum.urdf").read_text()
    dp = ava.Robot.from_urdf_string(text)
    assert dp.nv == 2
    assert "nv=2" in repr(dp)
