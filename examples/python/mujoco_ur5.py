"""Drives a MuJoCo UR5 with the uniting controller at 1 kHz: the controller's model is the
crate's (from the URDF), the plant MuJoCo's (ava_control.mujoco.load_urdf), torques through
qfrc_applied, saturated at the URDF effort limits as scenarios/experiment1.toml asks.

    python examples/python/mujoco_ur5.py
"""

import pathlib

import numpy as np

import ava_control as ava
from ava_control.mujoco import load_urdf

ROOT = pathlib.Path(__file__).resolve().parents[2]
URDF = ROOT / "tests" / "data" / "reference" / "ur5_robot.urdf"

robot = ava.Robot.from_urdf(URDF)
plant = load_urdf(URDF, timestep=1e-3, joint_names=robot.joint_names)
print("MuJoCo model:", *plant.changes, sep="\n  ")

# The gains of experiment 1 (scenarios/experiment1.toml).
h1 = [87.5, 79.3, 16.7, 4.8, 5.1, 0.34]
ctrl = ava.UnitingController(
    robot, k1=4.0, k2=5.0, k3=2.0, h1=h1, h2=10.0, h3=2.0,
    sigma_bar=[0.05, 0.1, 0.15, 0.2, 0.1, 0.1], rho_bar=1.0,
    downstream_global={"kind": "tanh", "bound": 0.5, "gain": 1.0},
    upstream_global={"kind": "tanh", "bound": [60, 60, 60, 11, 11, 11], "gain": h1})
limit = np.array([l["effort"] for l in robot.joint_limits])
q_d = np.array([1.2, -1.4, 1.8, -0.1, -1.5, 0.0])
plant.set_state(np.array([0.0, -1.0, 1.0, -1.5, -1.5, 0.0]), np.zeros(6))
tau = np.zeros(6)
for k in range(8000):  # 8 s at 1 kHz
    q, v = plant.state()
    ctrl.step(q, v, q_d, dt=1e-3, out=tau)  # writes into tau: no allocation on the Rust side
    plant.step(np.clip(tau, -limit, limit))
    if k % 1000 == 0:
        print(f"t = {k / 1000:.0f} s  max|q - q_d| = {np.abs(q - q_d).max():.4f} rad  "
              f"E_sigma = {np.round(ctrl.output['e_sigma'], 3)}")
q, _ = plant.state()
print(f"t = 8 s  max|q - q_d| = {np.abs(q - q_d).max():.2e} rad")
