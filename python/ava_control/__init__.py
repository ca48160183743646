"""ava_control: the smooth uniting controller of the Adaptive Variance Algorithm (AVA) for
robot arms, from the Rust crate ``ava-control``.

numpy arrays in and out, shapes (nv,) and (nv, nv), SI units, the URDF's joint order::

    import ava_control as ava
    robot = ava.Robot.from_urdf("ur5.urdf")
    design = ava.design_gains(robot)
    ctrl = ava.UnitingController(robot, design["gains"],
                                 downstream_global=design["downstream_global"],
                                 upstream_global=design["upstream_global"])
    tau = ctrl.step(q, v, q_d, dt=1e-3)

Errors are the exceptions of :mod:`ava_control.errors`. See docs/python.md.
"""

from . import errors
from ._native import (
    MAX_TIME_STEP,
    ConstantInertia,
    Robot,
    UnitingController,
    campaign_merge,
    campaign_run,
    campaign_write,
    design_gains,
    simulate,
)
from .errors import (
    AvaError,
    CampaignError,
    DesignError,
    DofMismatchError,
    InternalError,
    ModelError,
    NonFiniteOutputError,
    ParameterError,
    ScenarioError,
    SpecError,
    StateError,
    UrdfError,
)

__all__ = [
    "MAX_TIME_STEP",
    "ConstantInertia",
    "Robot",
    "UnitingController",
    "campaign_merge",
    "campaign_run",
    "campaign_write",
    "design_gains",
    "simulate",
    "errors",
    "AvaError",
    "CampaignError",
    "DesignError",
    "DofMismatchError",
    "InternalError",
    "ModelError",
    "NonFiniteOutputError",
    "ParameterError",
    "ScenarioError",
    "SpecError",
    "StateError",
    "UrdfError",
]
