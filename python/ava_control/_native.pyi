"""Type stubs of ``ava_control._native`` (the PyO3 extension). Equation numbers are the paper's
(*A Smooth Uniting Controller for Robotic Manipulators*); shapes are (nv,) and (nv, nv)."""

from os import PathLike
from typing import Any, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

ArrayLike = Union[npt.ArrayLike, Sequence[float]]
Vector = npt.NDArray[np.float64]
Matrix = npt.NDArray[np.float64]
PerJoint = Union[float, Sequence[float], npt.NDArray[np.float64]]
GlobalSpec = Mapping[str, Any]

MAX_TIME_STEP: float
"""The largest control period ``UnitingController.step`` accepts (s): 1.0."""

class Robot:
    """A kinematic tree from a URDF (fixed base, gravity (0, 0, -9.81)), coordinates in the
    URDF's depth-first joint order as Pinocchio's ``buildModelFromUrdf``. Every method checks
    lengths and finiteness: ``StateError`` naming the input and joint."""

    @staticmethod
    def from_urdf(path: Union[str, PathLike[str]]) -> "Robot":
        """Loads a URDF file. Raises ``UrdfError``."""
    @staticmethod
    def from_urdf_string(text: str) -> "Robot":
        """Parses URDF text. Raises ``UrdfError``."""
    @staticmethod
    def shipped(name: str) -> "Robot":
        """A robot shipped with the crate: ``"ur5"``, ``"panda"``, ``"double_pendulum"``."""
    @property
    def nv(self) -> int:
        """Degrees of freedom."""
    @property
    def name(self) -> str: ...
    @property
    def joint_names(self) -> list[str]:
        """The moving joints' names, in the order of q."""
    @property
    def joint_limits(self) -> list[dict[str, Any]]:
        """Per joint: ``{"position": (lower, upper) | None, "velocity": float | None,
        "effort": float | None}`` from the URDF."""
    def mass_matrix(self, q: ArrayLike) -> Matrix:
        """M(q) by CRBA, the full symmetric matrix (Pinocchio's ``crba`` fills only the upper
        triangle)."""
    def coriolis_matrix(self, q: ArrayLike, v: ArrayLike) -> Matrix:
        """C(q, v), Christoffel-consistent: dM/dt = C + C^T (Lemma 4's skew symmetry)."""
    def gravity(self, q: ArrayLike) -> Vector:
        """g(q)."""
    def rnea(self, q: ArrayLike, v: ArrayLike, a: ArrayLike) -> Vector:
        """Inverse dynamics M(q) a + C(q, v) v + g(q) (RNEA)."""
    def aba(self, q: ArrayLike, v: ArrayLike, tau: ArrayLike) -> Vector:
        """Forward dynamics: a with M(q) a + C(q, v) v + g(q) = tau (ABA)."""
    def passivity_torque(
        self, q: ArrayLike, v: ArrayLike, v_r: ArrayLike, a_r: ArrayLike
    ) -> Vector:
        """M(q) a_r + C(q, v) v_r + g(q), the model term of (8), fused O(n); equals ``rnea``
        when v_r = v and a_r = a."""

class ConstantInertia:
    """A plant with constant M (SPD) and constant gravity torque g, C = 0. Raises
    ``ModelError``."""

    def __init__(self, mass_matrix: npt.ArrayLike, gravity: ArrayLike) -> None: ...
    @property
    def nv(self) -> int: ...
    @property
    def mass_matrix(self) -> Matrix: ...
    @property
    def gravity(self) -> Vector: ...

class UnitingController:
    """The uniting controller (6)-(9) with its state (sigma, rho), initially (sigma_bar,
    rho_bar). sigma = 0 or rho = 0 is an equilibrium of (10d), (10b): valid but not adaptive.

    ``gains`` (or keyword arguments) hold k1 k2 k3 h1 h2 h3 sigma_bar rho_bar, each a number or
    one per joint, checked against Theorem 2's hypotheses (k1 > 0, k2 > k3 > 0, h1 > 0,
    h2 > h3 > 0, sigma_bar, rho_bar > 0, finite): ``ParameterError``. The global controllers are
    ``{"kind": "tanh", "bound": b, "gain": k}`` (v(x) = -b tanh(k x / b)),
    ``{"kind": "linear", "gain": k}`` or ``{"kind": "none"}``."""

    def __init__(
        self,
        robot: Union[Robot, ConstantInertia],
        gains: Optional[Mapping[str, PerJoint]] = None,
        *,
        downstream_global: GlobalSpec,
        upstream_global: GlobalSpec,
        **kwargs: PerJoint,
    ) -> None: ...
    @property
    def nv(self) -> int: ...
    @property
    def sigma(self) -> Vector:
        """sigma (10d) as values, 0 where exp(ln sigma) underflows."""
    @property
    def rho(self) -> Vector:
        """rho (10b) as values."""
    @property
    def sigma_ln(self) -> Vector:
        """ln sigma, the state itself (-inf for 0)."""
    @property
    def rho_ln(self) -> Vector:
        """ln rho."""
    def set_state(self, sigma: ArrayLike, rho: ArrayLike) -> None:
        """Sets (sigma, rho), each finite and >= 0; ``ParameterError`` (sigma0/rho0) leaves the
        state unchanged."""
    def set_ln_state(self, sigma_ln: ArrayLike, rho_ln: ArrayLike) -> None:
        """Sets (ln sigma, ln rho); none NaN or above ln(f64::MAX)."""
    @property
    def output(self) -> dict[str, Vector]:
        """The last evaluation's terms: xi_tilde, e_sigma (3), e_rho (5), v_g1, v_g2, s (6),
        v_r (7), a_r, model_torque, feedback (9), torque (8), sigma_dot (10d), rho_dot (10b)."""
    def evaluate(
        self,
        q: ArrayLike,
        v: ArrayLike,
        q_d: ArrayLike,
        v_d: Optional[ArrayLike] = None,
        a_d: Optional[ArrayLike] = None,
    ) -> dict[str, Vector]:
        """The law (6)-(9) without changing (sigma, rho); v_d, a_d default to 0."""
    def step(
        self,
        q: ArrayLike,
        v: ArrayLike,
        q_d: ArrayLike,
        v_d: Optional[ArrayLike] = None,
        a_d: Optional[ArrayLike] = None,
        *,
        dt: float,
        out: Optional[Vector] = None,
    ) -> Vector:
        """One control period: the law, then ln sigma, ln rho advanced over dt (0 < dt <= 1)
        with the windows frozen (exact update). Returns u (8), written into ``out`` if given.
        On error (sigma, rho) and ``out`` are unchanged."""

    def upstream_report(self, q: ArrayLike, rel_tol: Optional[float] = None) -> dict[str, Any]:
        """Lemma 4's (17) on the last output at q: value U = 1/2 s^T M s (16), rate s^T v,
        bound -s^T E_rho H1 s, margin = bound - rate, tolerance, scale, holds."""

def design_gains(
    robot: Robot,
    *,
    bandwidth: float = 3.0,
    torque_limit: Optional[Sequence[float]] = None,
    control_rate: float = 1000.0,
) -> dict[str, Any]:
    """The crate's gain design: keys include ``gains``, ``downstream_global``,
    ``upstream_global``, ``figures``, ``joints``. Raises ``DesignError``."""

def simulate(
    scenario: str,
    *,
    base_dir: Optional[Union[str, PathLike[str]]] = None,
    path: bool = False,
) -> Tuple[dict[str, Any], dict[str, npt.NDArray[np.float64]]]:
    """Simulates a scenario (TOML text, or a file with ``path=True``); returns the summary
    (the keys of summary.json) and the trajectory arrays t, q, v, q_d, sigma, rho, e_sigma,
    e_rho, commanded, applied, storage. Raises ``ScenarioError``."""

def campaign_run(
    family: Mapping[str, Any],
    *,
    seed: int,
    first: int = 0,
    cases: int,
    budget: Optional[float] = None,
) -> dict[str, Any]:
    """The campaign cases first..first+cases (the crate's CampaignReport as a dict)."""

def campaign_merge(reports: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """The report of the whole campaign from its shards' reports, in any order (the crate's
    ``CampaignReport::merge``): equal, case for case, to one run over the whole range;
    ``elapsed`` is the sum of the shards'. Raises ``CampaignError`` for shards of different
    campaigns (family, seed, budget), a gap or an overlap."""

def campaign_write(
    report: Mapping[str, Any],
    family: Mapping[str, Any],
    out: Union[str, PathLike[str]],
    *,
    force: bool = False,
) -> None:
    """Writes report.json, report.md, convergence.svg and cases/case-INDEX.toml into ``out``,
    as ``ava campaign`` does (the crate's output contract: staged, then put in place whole).
    Raises ``CampaignError`` if ``family`` is not the report's, ``OSError`` naming the path."""
