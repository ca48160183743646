"""simulate() and design_gains() through the bindings, against the crate's own outputs."""

import numpy as np
import pytest

import ava_control as ava

from conftest import SCENARIOS

SHORT = """
name = "short"
[robot]
name = "ur5"
initial_position = [0.0, -1.0, 1.0, -1.5, -1.5, 0.0]
[controller]
kind = "ava"
downstream_global = { kind = "tanh", bound = 0.5, gain = 1.0 }
upstream_global = { kind = "linear", gain = 2.0 }
[controller.gains]
k1 = 4.0
k2 = 5.0
k3 = 2.0
h1 = [87.5, 79.3, 16.7, 4.8, 5.1, 0.34]
h2 = 10.0
h3 = 2.0
sigma_bar = 0.1
rho_bar = 1.0
[trajectory]
kind = "step"
initial = [0.0, -1.0, 1.0, -1.5, -1.5, 0.0]
target = [0.3, -1.2, 1.1, -1.5, -1.4, 0.1]
[simulation]
duration = 0.5
rate = 1000.0
"""


def test_simulate_returns_summary_and_trajectory():
    summary, traj = ava.simulate(SHORT)
    assert summary["controller"] and summary["samples"] == 501
    k = len(traj["t"])
    assert k == 501 and traj["q"].shape == (k, 6) and traj["storage"].shape == (k,)
    np.testing.assert_allclose(traj["t"][-1], 0.5)
    # The summary is computed from the same run.
    final = np.abs(traj["q"][-1] - traj["q_d"][-1])
    np.testing.assert_allclose(summary["final_error"], final, rtol=0, atol=0)
    np.testing.assert_allclose(summary["max_abs_torque"], np.abs(traj["commanded"]).max(axis=0))


def test_simulated_torque_is_the_bindings_controller_step():
    # The first sample's commanded torque equals UnitingController.step at the initial state.
    summary, traj = ava.simulate(SHORT)
    robot = ava.Robot.shipped("ur5")
    ctrl = ava.UnitingController(
        robot, dict(k1=4.0, k2=5.0, k3=2.0, h1=[87.5, 79.3, 16.7, 4.8, 5.1, 0.34], h2=10.0, h3=2.0, sigma_bar=0.1, rho_bar=1.0),
        downstream_global={"kind": "tanh", "bound": 0.5, "gain": 1.0},
        upstream_global={"kind": "linear", "gain": 2.0})
    tau = ctrl.step(traj["q"][0], traj["v"][0], traj["q_d"][0], dt=1e-3)
    np.testing.assert_array_equal(tau, traj["commanded"][0])
    np.testing.assert_array_equal(ctrl.sigma, traj["sigma"][1])


def test_simulate_a_scenario_file():
    summary, traj = ava.simulate(str(SCENARIOS / "experiment1.toml"), path=True)
    assert summary["converged"] and summary["lyapunov"]["checked"] > 0
    assert traj["q"].shape == (8001, 6)


def test_design_gains_drive_a_controller():
    robot = ava.Robot.shipped("ur5")
    design = ava.design_gains(robot)
    assert set(design["gains"]) == {"k1", "k2", "k3", "h1", "h2", "h3", "sigma_bar", "rho_bar"}
    ctrl = ava.UnitingController(robot, design["gains"],
                                 downstream_global=design["downstream_global"],
                                 upstream_global=design["upstream_global"])
    q = np.zeros(6)
    assert np.all(np.isfinite(ctrl.step(q, q, q + 0.1, dt=1e-3)))
    with pytest.raises(ava.DesignError):
        ava.design_gains(robot, bandwidth=-1.0)
