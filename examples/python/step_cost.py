"""What a control step costs from Python (the figures of docs/python.md, "A 1 kHz loop"):
median of 5 x 20 000 calls, and the traced memory over 10^5 `step(..., out=)` calls.

    python examples/python/step_cost.py
"""

import timeit
import tracemalloc

import numpy as np

import ava_control as ava

robot = ava.Robot.shipped("ur5")
h1 = [87.5, 79.3, 16.7, 4.8, 5.1, 0.34]
ctrl = ava.UnitingController(
    robot, k1=4.0, k2=5.0, k3=2.0, h1=h1, h2=10.0, h3=2.0, sigma_bar=0.1, rho_bar=1.0,
    downstream_global={"kind": "tanh", "bound": 0.5, "gain": 1.0},
    upstream_global={"kind": "linear", "gain": 2.0})
q, v = np.linspace(-1, 1, 6), np.zeros(6)
q_d, out = q + 0.1, np.zeros(6)
n = 20_000
for name, f in [
    ("step(q, v, q_d, dt=1e-3, out=tau)", lambda: ctrl.step(q, v, q_d, dt=1e-3, out=out)),
    ("step(q, v, q_d, dt=1e-3)", lambda: ctrl.step(q, v, q_d, dt=1e-3)),
    ("evaluate(q, v, q_d)", lambda: ctrl.evaluate(q, v, q_d)),
    ("robot.mass_matrix(q)", lambda: robot.mass_matrix(q)),
]:
    t = sorted(timeit.timeit(f, number=n) / n * 1e6 for _ in range(5))
    print(f"{name:40s} {t[2]:6.2f} us")
tracemalloc.start()
for _ in range(1000):
    ctrl.step(q, v, q_d, dt=1e-3, out=out)
before = tracemalloc.get_traced_memory()[0]
for _ in range(100_000):
    ctrl.step(q, v, q_d, dt=1e-3, out=out)
after = tracemalloc.get_traced_memory()[0]
print(f"traced memory before/after 1e5 step(out=) calls: {before} / {after} bytes")
