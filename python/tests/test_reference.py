"""The bindings against the crate's reference vectors (tests/data/controller/*.json): the same
files tests/controller_reference.rs checks, every file in the folder, every sample.

Tolerance: |got - expected| <= 1e-12 * max(1, |expected|) per entry (the files' values come
from an independent numpy implementation; the Rust test allows 1e-9)."""

import numpy as np
import pytest

import ava_control as ava

from conftest import CONTROLLER_DATA, load_reference

TOL = 1e-12
FILES = sorted(p.name for p in CONTROLLER_DATA.glob("*.json"))
KEYS = ["e_sigma", "e_rho", "s", "v_r", "a_r", "torque", "sigma_dot", "rho_dot"]


def test_every_reference_file_is_found():
    assert len(FILES) >= 4, FILES


def make(data):
    robot = data["robot"]
    if robot["kind"] == "urdf":
        model = ava.Robot.from_urdf(CONTROLLER_DATA / robot["urdf"])
    else:
        model = ava.ConstantInertia(robot["mass_matrix"], robot["gravity"])
    c = dict(data["controller"])
    g1 = c.pop("downstream_global")
    g2 = c.pop("upstream_global")
    return ava.UnitingController(model, c, downstream_global=g1, upstream_global=g2)


def close(got, expected):
    expected = np.asarray(expected, dtype=float)
    err = np.abs(np.asarray(got) - expected) / np.maximum(1.0, np.abs(expected))
    return float(err.max())


@pytest.mark.parametrize("name", FILES)
def test_evaluate_matches_reference(name):
    data = load_reference(name)
    ctrl = make(data)
    worst = 0.0
    for i, s in enumerate(data["samples"]):
        ctrl.set_state(s["sigma"], s["rho"])
        out = ctrl.evaluate(s["q"], s["v"], s["q_d"], s["v_d"], s["a_d"])
        for k in KEYS:
            e = close(out[k], s["expected"][k])
            assert e <= TOL, f"{name} sample {i}: {k} off by {e:.3e} (relative)"
            worst = max(worst, e)
        # evaluate does not change the state.
        np.testing.assert_array_equal(ctrl.sigma, s["sigma"])
        np.testing.assert_array_equal(ctrl.rho, s["rho"])
    print(f"{name}: worst relative error {worst:.3e}")


@pytest.mark.parametrize("name", FILES)
def test_step_returns_the_evaluated_torque_and_advances_the_state(name):
    data = load_reference(name)
    ctrl = make(data)
    s = data["samples"][-1]
    ctrl.set_state(s["sigma"], s["rho"])
    out = np.full(ctrl.nv, np.nan)
    ret = ctrl.step(s["q"], s["v"], s["q_d"], s["v_d"], s["a_d"], dt=1e-3, out=out)
    assert ret is out
    assert close(out, s["expected"]["torque"]) <= TOL
    assert close(ctrl.output["torque"], s["expected"]["torque"]) <= TOL
    # The exact update of ln sigma over dt with the window frozen (W.update):
    # d ln sigma / dt = sigma_dot / sigma where sigma > 0.
    sigma0 = np.asarray(s["sigma"])
    pos = sigma0 > 0
    if pos.any():
        rate = np.asarray(s["expected"]["sigma_dot"])[pos] / sigma0[pos]
        np.testing.assert_allclose(
            ctrl.sigma_ln[pos], np.log(sigma0[pos]) + rate * 1e-3, rtol=1e-12, atol=1e-12
        )
    # A zero state stays zero (an equilibrium of the adaptation).
    np.testing.assert_array_equal(ctrl.sigma[~pos], 0.0)


def test_step_without_out_allocates_a_new_array():
    data = load_reference("ur5.json")
    ctrl = make(data)
    s = data["samples"][0]
    ctrl.set_state(s["sigma"], s["rho"])
    tau = ctrl.step(s["q"], s["v"], s["q_d"], s["v_d"], s["a_d"], dt=1e-3)
    assert isinstance(tau, np.ndarray) and tau.shape == (6,) and tau.dtype == np.float64
    assert close(tau, s["expected"]["torque"]) <= TOL


def test_default_desired_velocity_and_acceleration_are_zero():
    data = load_reference("ur5.json")
    ctrl = make(data)
    s = data["samples"][0]
    a = ctrl.evaluate(s["q"], s["v"], s["q_d"])
    b = ctrl.evaluate(s["q"], s["v"], s["q_d"], np.zeros(6), np.zeros(6))
    for k in a:
        np.testing.assert_array_equal(a[k], b[k])


def test_output_terms_compose_as_the_law_says():
    # (8): u = model_torque + feedback; (7): v_r = v - s; model_torque is the robot's
    # passivity torque at (q, v, v_r, a_r).
    data = load_reference("ur5.json")
    ctrl = make(data)
    robot = ava.Robot.from_urdf(CONTROLLER_DATA / "ur5_robot.urdf")
    s = data["samples"][5]
    ctrl.set_state(s["sigma"], s["rho"])
    o = ctrl.evaluate(s["q"], s["v"], s["q_d"], s["v_d"], s["a_d"])
    np.testing.assert_array_equal(o["torque"], o["model_torque"] + o["feedback"])
    np.testing.assert_allclose(o["v_r"], np.asarray(s["v"]) - o["s"], rtol=0, atol=1e-15)
    np.testing.assert_array_equal(
        o["model_torque"], robot.passivity_torque(s["q"], s["v"], o["v_r"], o["a_r"])
    )
    np.testing.assert_array_equal(o["xi_tilde"], np.asarray(s["q"]) - np.asarray(s["q_d"]))


def test_non_contiguous_and_list_inputs_give_the_same_numbers():
    data = load_reference("ur5.json")
    ctrl = make(data)
    s = data["samples"][3]
    ctrl.set_state(s["sigma"], s["rho"])
    a = ctrl.evaluate(s["q"], s["v"], s["q_d"], s["v_d"], s["a_d"])["torque"]
    wide = np.zeros((6, 2))
    wide[:, 0] = s["q"]
    b = ctrl.evaluate(wide[:, 0], np.asfortranarray(np.array([s["v"], s["v"]]).T)[:, 1],
                      tuple(s["q_d"]), s["v_d"], s["a_d"])["torque"]
    np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize("name", FILES)
def test_upstream_report_is_lemma4_on_the_output(name):
    # (16) U = ½ sᵀ M s; (17) U̇ = sᵀ v ≤ −sᵀ E_ρ H1 s, with v the feedback (9).
    data = load_reference(name)
    ctrl = make(data)
    robot = data["robot"]
    model = (ava.Robot.from_urdf(CONTROLLER_DATA / robot["urdf"]) if robot["kind"] == "urdf"
             else ava.ConstantInertia(robot["mass_matrix"], robot["gravity"]))
    h1 = np.broadcast_to(np.asarray(data["controller"]["h1"], dtype=float), (ctrl.nv,))
    for s in data["samples"]:
        ctrl.set_state(s["sigma"], s["rho"])
        o = ctrl.evaluate(s["q"], s["v"], s["q_d"], s["v_d"], s["a_d"])
        r = ctrl.upstream_report(s["q"])
        M = model.mass_matrix(s["q"]) if callable(model.mass_matrix) else model.mass_matrix
        sv = o["s"]
        np.testing.assert_allclose(r["value"], 0.5 * sv @ M @ sv, rtol=1e-12, atol=1e-15)
        np.testing.assert_allclose(r["rate"], sv @ o["feedback"], rtol=1e-12, atol=1e-15)
        np.testing.assert_allclose(r["bound"], -np.sum(o["e_rho"] * h1 * sv**2), rtol=1e-12,
                                   atol=1e-15)
        assert r["margin"] == r["bound"] - r["rate"]
        # The files' global controllers satisfy the sector condition: (17) holds.
        assert r["holds"] and r["margin"] >= -r["tolerance"]
    with pytest.raises(ava.StateError):
        ctrl.upstream_report(np.zeros(ctrl.nv + 1))
