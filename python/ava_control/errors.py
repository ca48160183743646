"""The exceptions of ``ava_control``: the crate's typed errors, as Python exceptions.

Every error the bindings raise is an :class:`AvaError`. The ones about a bad value are also
:class:`ValueError`, so that ``except ValueError`` keeps working::

    AvaError(Exception)
    ├── ParameterError(AvaError, ValueError)   a gain or global-controller parameter violates a
    │                                          hypothesis of Theorem 1 or 2
    │       .parameter   its key: "k1", "k2", ..., "sigma_bar", "upstream_global.bound", "sigma0"
    │       .joint       the joint's index in q, or None (a list of the wrong length)
    │       .inequality  the hypothesis that fails: "k2 > k3", "h1 > 0", "sigma0 >= 0",
    │                    "k1 finite", "len(k1) in (1, 6)"
    │       .value       the value given (for "k2 > k3": the larger one's)
    ├── StateError(AvaError, ValueError)       a state, desired trajectory, time step or output
    │                                          buffer is unusable
    │       .input       its symbol: "q", "v", "q_d", "v_d", "a_d", "dt", "output", ...
    │       .joint       the joint, or None
    │       .condition   what it must satisfy: "finite", "length 6", "dt > 0 and finite", "<= 1"
    ├── DofMismatchError(AvaError, ValueError) parts made for different numbers of joints
    │       .what, .expected, .found
    ├── SpecError(AvaError, ValueError)        a dict or keyword argument that is not a gain or
    │                                          global-controller spec (unknown/missing key, type)
    │       .what        "gains", "downstream_global", "upstream_global", "family"
    ├── NonFiniteOutputError(AvaError, ArithmeticError)  the law overflowed from finite inputs
    │       .quantity, .joint
    ├── UrdfError(AvaError, ValueError)        a URDF that cannot be read or used
    ├── ModelError(AvaError, ValueError)       a constant-inertia model that is not SPD / finite
    ├── ScenarioError(AvaError, ValueError)    a scenario that cannot be read, built or run
    ├── DesignError(AvaError)                  the gain design failed
    ├── CampaignError(AvaError, ValueError)    a campaign range, family or budget is refused
    └── InternalError(AvaError, RuntimeError)  the crate panicked (a bug: please report it)

A call that raises leaves the controller's state (σ, ρ) and any ``out`` array as they were.
"""

__all__ = [
    "AvaError",
    "ParameterError",
    "StateError",
    "DofMismatchError",
    "SpecError",
    "NonFiniteOutputError",
    "UrdfError",
    "ModelError",
    "ScenarioError",
    "DesignError",
    "CampaignError",
    "InternalError",
]


class AvaError(Exception):
    """Base class of every error ``ava_control`` raises."""


class ParameterError(AvaError, ValueError):
    """A parameter violates a hypothesis of Theorem 1 or 2 (``.parameter``, ``.joint``,
    ``.inequality``, ``.value``)."""

    parameter: str
    joint: "int | None"
    inequality: str
    value: float


class StateError(AvaError, ValueError):
    """An input state, trajectory, time step or buffer is unusable (``.input``, ``.joint``,
    ``.condition``)."""

    input: str
    joint: "int | None"
    condition: str


class DofMismatchError(AvaError, ValueError):
    """Gains, global controllers and model disagree on the degrees of freedom."""

    what: str
    expected: int
    found: int


class SpecError(AvaError, ValueError):
    """A dict or keyword argument is not a valid spec (unknown or missing key, wrong type)."""

    what: str


class NonFiniteOutputError(AvaError, ArithmeticError):
    """The control law overflowed to a non-finite value from finite inputs."""

    quantity: str
    joint: int


class UrdfError(AvaError, ValueError):
    """A URDF cannot be read, parsed or used (unsupported joint, missing link, ...)."""


class ModelError(AvaError, ValueError):
    """A constant-inertia model is not square, symmetric positive definite and finite."""


class ScenarioError(AvaError, ValueError):
    """A scenario cannot be read, built or simulated."""


class DesignError(AvaError):
    """The gain design failed."""


class CampaignError(AvaError, ValueError):
    """A campaign's range, family or budget is refused."""


class InternalError(AvaError, RuntimeError):
    """The crate panicked: a bug, never expected on any input. Please report it."""
