"""MuJoCo as an independent plant (mujoco from the Python package registry): its rigid-body
dynamics against the crate's tree, and the paper's experiments run in MuJoCo against the
crate's own sampled simulation of the same scenario files (scenarios/experiment{1,2}.toml).

Figures (printed with ``pytest -s``) are in docs/python.md."""

import tomllib

import numpy as np
import pytest

import ava_control as ava

from conftest import REFERENCE_DATA, SCENARIOS

mujoco = pytest.importorskip("mujoco")
from ava_control.mujoco import load_urdf, prepare_urdf  # noqa: E402

URDF = REFERENCE_DATA / "ur5_robot.urdf"  # the URDF the crate ships as "ur5"


@pytest.fixture(scope="module")
def robot():
    return ava.Robot.shipped("ur5")


def test_prepare_urdf_says_what_it_changed():
    text, changes = prepare_urdf(URDF.read_text(), {"joint": "wrist_3_joint", "mass": 2.5,
                                                     "offset": [0, 0, 0.05]})
    assert "<visual" not in text and "<collision" not in text
    assert 'discardvisual="true"' in text
    assert any("visual" in c for c in changes)
    assert any("payload" in c for c in changes)


@pytest.mark.parametrize("name", ["ur5_robot.urdf", "panda.urdf", "double_pendulum.urdf"])
def test_mass_matrix_and_bias_match_the_crate(name):
    robot = ava.Robot.from_urdf(REFERENCE_DATA / name)
    plant = load_urdf(REFERENCE_DATA / name, joint_names=robot.joint_names)
    rng = np.random.default_rng(11)
    worst_m = worst_b = 0.0
    for _ in range(50):
        q = rng.uniform(-np.pi, np.pi, robot.nv)
        v = rng.uniform(-3, 3, robot.nv)
        M_crate = robot.mass_matrix(q)
        b_crate = robot.coriolis_matrix(q, v) @ v + robot.gravity(q)
        M_mj = plant.mass_matrix(q)
        b_mj = plant.bias(q, v)
        worst_m = max(worst_m, float(np.abs(M_mj - M_crate).max()))
        worst_b = max(worst_b, float(np.abs(b_mj - b_crate).max()))
    print(f"{name}: max |M_mj - M| = {worst_m:.2e}, max |bias_mj - (Cv + g)| = {worst_b:.2e}")
    assert worst_m <= 1e-9 and worst_b <= 1e-9


def scenario(name):
    return tomllib.loads((SCENARIOS / f"{name}.toml").read_text())


def ava_controller(robot, spec):
    return ava.UnitingController(robot, spec["gains"],
                                 downstream_global=spec["downstream_global"],
                                 upstream_global=spec["upstream_global"])


def run_in_mujoco(robot, sc, t, q_d, controller_at, payload=None):
    """The sampled loop of the crate (sim::run): at t_k the controller reads (q, v), its
    torque is saturated at the URDF effort limits and held over the period, RK4 one step."""
    dt = 1.0 / sc["simulation"].get("rate", 1000.0)
    plant = load_urdf(URDF, timestep=dt, payload=payload, joint_names=robot.joint_names)
    limit = np.array([l["effort"] for l in robot.joint_limits])
    q0 = np.array(sc["robot"]["initial_position"], dtype=float)
    plant.set_state(q0, np.zeros(robot.nv))
    qs = np.empty((len(t), robot.nv))
    tau = np.empty(robot.nv)
    zeros = np.zeros(robot.nv)
    for k in range(len(t)):
        q, v = plant.state()
        qs[k] = q
        if k == len(t) - 1:
            break
        ctrl = controller_at(t[k])
        if isinstance(ctrl, ava.UnitingController):
            ctrl.step(q, v, q_d[k], zeros, zeros, dt=dt, out=tau)
        else:
            tau[:] = ctrl(q, v, q_d[k])
        plant.step(np.clip(tau, -limit, limit))
    return qs


def test_experiment1_in_mujoco_matches_the_crate(robot):
    sc = scenario("experiment1")
    summary, traj = ava.simulate(str(SCENARIOS / "experiment1.toml"), path=True)
    t, q_ref = traj["t"], traj["q"]
    assert len(t) == 8001 and np.all(np.diff(t) > 0)
    ctrl = ava_controller(robot, sc["controller"])
    q_mj = run_in_mujoco(robot, sc, t, traj["q_d"], lambda _t: ctrl)
    gap = float(np.abs(q_mj - q_ref).max())
    err_mj = float(np.abs(q_mj[-1] - traj["q_d"][-1]).max())
    print(f"experiment 1: max |q_mujoco - q_crate| over 8 s = {gap:.3e} rad; final max error "
          f"crate {summary['final_error_max']:.3e}, MuJoCo {err_mj:.3e} rad")
    assert gap <= 1e-3
    # The same claims: converged within the scenario's tolerance in both plants.
    assert summary["converged"]
    assert err_mj < summary["convergence_tolerance"]


def saturated_pd(robot, spec):
    kp, kd, lim = (np.asarray(spec[k], dtype=float) for k in ("kp", "kd", "stiffness_limit"))

    def torque(q, v, q_d):  # u = g(q) + clamp(-Kp (q - q_d), ±limit) - Kd v
        return robot.gravity(q) + np.clip(-kp * (q - q_d), -lim, lim) - kd * v

    return torque


def test_experiment2_payload_deflection_in_mujoco_matches_the_crate(robot):
    sc = scenario("experiment2")
    summary, traj = ava.simulate(str(SCENARIOS / "experiment2.toml"), path=True)
    t = traj["t"]
    pd = saturated_pd(robot, sc["controller"])
    switch = sc["switch"]
    uniting = ava_controller(robot, switch["controller"])
    q_mj = run_in_mujoco(robot, sc, t, traj["q_d"],
                         lambda tk: uniting if tk >= switch["at"] else pd,
                         payload=sc["plant"]["payload"])
    k_switch = int(np.searchsorted(t, switch["at"]))
    dq_crate = traj["q"] - traj["q_d"]
    dq_mj = q_mj - traj["q_d"]
    pd_gap = float(np.abs(dq_mj[k_switch - 1] - dq_crate[k_switch - 1]).max())
    end_gap = float(np.abs(dq_mj[-1] - dq_crate[-1]).max())
    run_gap = float(np.abs(dq_mj - dq_crate).max())
    print(f"experiment 2: deflection before the switch: crate {np.abs(dq_crate[k_switch-1]).max():.4f}, "
          f"MuJoCo {np.abs(dq_mj[k_switch-1]).max():.4f} rad (gap {pd_gap:.2e}); at 14 s: crate "
          f"{np.abs(dq_crate[-1]).max():.2e}, MuJoCo {np.abs(dq_mj[-1]).max():.2e} rad "
          f"(gap {end_gap:.2e}); max gap over the run {run_gap:.2e} rad")
    assert pd_gap <= 1e-2 and end_gap <= 1e-2
    # The claim of experiment 2 in both plants: AVA reduces the PD's steady deflection.
    assert np.abs(dq_mj[-1]).max() < np.abs(dq_mj[k_switch - 1]).max()
    assert np.abs(dq_crate[-1]).max() < np.abs(dq_crate[k_switch - 1]).max()


def test_mujocos_default_euler_is_why_the_integrator_is_set(robot, monkeypatch):
    # With MuJoCo's default (semi-implicit) Euler at the same timestep the runs part by
    # ~1e-3 rad (9.4e-4 measured), twelve orders above RK4's 1e-15: the integrator, not the
    # dynamics, is what separates the plants when MuJoCo is left at its default.
    import ava_control.mujoco as helper

    def euler(*a, **k):
        p = helper.load_urdf(*a, **k)
        p.model.opt.integrator = mujoco.mjtIntegrator.mjINT_EULER
        return p

    monkeypatch.setitem(globals(), "load_urdf", euler)
    sc = scenario("experiment1")
    _, traj = ava.simulate(str(SCENARIOS / "experiment1.toml"), path=True)
    ctrl = ava_controller(robot, sc["controller"])
    q = run_in_mujoco(robot, sc, traj["t"], traj["q_d"], lambda _t: ctrl)
    gap = float(np.abs(q - traj["q"]).max())
    print(f"experiment 1 with MuJoCo's Euler: max gap {gap:.3e} rad")
    assert 1e-5 < gap < 1e-2
