"""Every error path of the bindings: the exception class, its attributes (parameter, joint,
inequality; input, joint, condition), and that a failed call changes nothing."""

import math

import numpy as np
import pytest

import ava_control as ava
from ava_control import errors

from conftest import CONTROLLER_DATA

GAINS = dict(k1=4.0, k2=5.0, k3=2.0, h1=[87.5, 79.3, 16.7, 4.8, 5.1, 0.34], h2=10.0, h3=2.0,
             sigma_bar=0.1, rho_bar=1.0)
G1 = {"kind": "tanh", "bound": 0.5, "gain": 1.0}
G2 = {"kind": "linear", "gain": 5.0}


def controller(robot, **over):
    g = dict(GAINS)
    g.update(over)
    return ava.UnitingController(robot, g, downstream_global=G1, upstream_global=G2)


def test_hierarchy():
    for cls in [errors.ParameterError, errors.StateError, errors.DofMismatchError,
                errors.SpecError, errors.UrdfError, errors.ModelError, errors.ScenarioError,
                errors.CampaignError]:
        assert issubclass(cls, errors.AvaError) and issubclass(cls, ValueError)
    assert issubclass(errors.NonFiniteOutputError, ArithmeticError)
    assert issubclass(errors.InternalError, RuntimeError)
    assert issubclass(errors.DesignError, errors.AvaError)
    assert ava.ParameterError is errors.ParameterError


@pytest.mark.parametrize(
    "over, parameter, joint, inequality",
    [
        (dict(k1=0.0), "k1", 0, "k1 > 0"),
        (dict(k1=[1, 1, 1, -1, 1, 1]), "k1", 3, "k1 > 0"),
        (dict(k2=2.0, k3=2.0), "k2", 0, "k2 > k3"),
        (dict(k3=-1.0), "k3", 0, "k3 > 0"),
        (dict(h1=0.0), "h1", 0, "h1 > 0"),
        (dict(h2=[10, 10, 1, 10, 10, 10]), "h2", 2, "h2 > h3"),
        (dict(h3=0.0), "h3", 0, "h3 > 0"),
        (dict(sigma_bar=[0.1, 0.1, 0.1, 0.1, 0.0, 0.1]), "sigma_bar", 4, "sigma_bar > 0"),
        (dict(rho_bar=-1.0), "rho_bar", 0, "rho_bar > 0"),
        (dict(k1=[1.0, 2.0]), "k1", None, "len(k1) in (1, 6)"),
        (dict(k2=math.nan), "k2", None, "k2 finite"),
        (dict(h1=[1, 1, math.inf, 1, 1, 1]), "h1", 2, "h1 finite"),
    ],
)
def test_gain_violations_carry_parameter_joint_inequality(ur5, over, parameter, joint,
                                                          inequality):
    with pytest.raises(ava.ParameterError) as e:
        controller(ur5, **over)
    assert e.value.parameter == parameter
    assert e.value.joint == joint
    assert e.value.inequality == inequality
    assert parameter in str(e.value)


def test_not_greater_reports_the_larger_value(ur5):
    with pytest.raises(ava.ParameterError) as e:
        controller(ur5, k2=1.5, k3=2.0)
    assert e.value.value == 1.5 and "k2 > k3" in e.value.inequality


@pytest.mark.parametrize(
    "g1, g2, parameter, joint",
    [
        ({"kind": "tanh", "bound": 0.0, "gain": 1.0}, G2, "downstream_global.bound", 0),
        ({"kind": "tanh", "bound": 0.5, "gain": [1, 1, 1, 1, 1, -1]}, G2,
         "downstream_global.gain", 5),
        (G1, {"kind": "linear", "gain": [1, 0, 1, 1, 1, 1]}, "upstream_global.gain", 1),
        (G1, {"kind": "tanh", "bound": -3.0, "gain": 1.0}, "upstream_global.bound", 0),
    ],
)
def test_global_controller_violations(ur5, g1, g2, parameter, joint):
    with pytest.raises(ava.ParameterError) as e:
        ava.UnitingController(ur5, GAINS, downstream_global=g1, upstream_global=g2)
    assert (e.value.parameter, e.value.joint) == (parameter, joint)
    assert e.value.inequality == f"{parameter} > 0"


@pytest.mark.parametrize(
    "kwargs, what",
    [
        (dict(gains={k: v for k, v in GAINS.items() if k != "h3"}), "gains"),  # missing key
        (dict(gains={**GAINS, "k4": 1.0}), "gains"),  # unknown key
        (dict(gains={**GAINS, "k1": "fast"}), "gains"),  # wrong type
        (dict(gains=GAINS, g1={"kind": "quadratic"}), "downstream_global"),
        (dict(gains=GAINS, g2={"kind": "linear"}), "upstream_global"),
    ],
)
def test_malformed_specs(ur5, kwargs, what):
    g1 = kwargs.pop("g1", G1)
    g2 = kwargs.pop("g2", G2)
    with pytest.raises(ava.SpecError) as e:
        ava.UnitingController(ur5, kwargs["gains"], downstream_global=g1, upstream_global=g2)
    assert e.value.what == what


def test_kwargs_and_dict_are_the_same_and_conflicts_are_refused(ur5):
    a = ava.UnitingController(ur5, GAINS, downstream_global=G1, upstream_global=G2)
    b = ava.UnitingController(ur5, downstream_global=G1, upstream_global=G2, **GAINS)
    q = np.linspace(-1, 1, 6)
    np.testing.assert_array_equal(a.evaluate(q, q, 0 * q)["torque"],
                                  b.evaluate(q, q, 0 * q)["torque"])
    with pytest.raises(ava.SpecError):
        ava.UnitingController(ur5, GAINS, downstream_global=G1, upstream_global=G2, k1=3.0)
    with pytest.raises(ava.SpecError):
        ava.UnitingController(ur5, GAINS, downstream_global=G1, upstream_global=G2, kk=3.0)


def test_dof_mismatch_between_model_and_gains():
    two = ava.ConstantInertia(np.eye(2), [0.0, 0.0])
    with pytest.raises(ava.ParameterError) as e:
        ava.UnitingController(two, GAINS, downstream_global=G1, upstream_global=G2)
    assert e.value.parameter == "h1" and e.value.joint is None


def test_robot_type_is_checked():
    with pytest.raises(TypeError):
        ava.UnitingController("ur5", GAINS, downstream_global=G1, upstream_global=G2)


def snapshot(c):
    return (c.sigma.copy(), c.rho.copy(), c.sigma_ln.copy(), c.rho_ln.copy())


def assert_same(a, b):
    for x, y in zip(a, b):
        np.testing.assert_array_equal(x, y)


Q = np.array([0.1, -1.0, 1.0, -1.5, -1.5, 0.2])
STATE_CASES = [
    # (args, kwargs, input, joint)
    ((Q[:5], Q, Q), dict(dt=1e-3), "q", None),
    ((np.where(np.arange(6) == 2, np.nan, Q), Q, Q), dict(dt=1e-3), "q", 2),
    ((Q, np.where(np.arange(6) == 4, np.inf, Q), Q), dict(dt=1e-3), "v", 4),
    ((Q, Q, np.where(np.arange(6) == 1, np.nan, Q)), dict(dt=1e-3), "q_d", 1),
    ((Q, Q, Q, np.ones(7)), dict(dt=1e-3), "v_d", None),
    ((Q, Q, Q, None, np.full(6, -np.inf)), dict(dt=1e-3), "a_d", 0),
    ((Q, Q, Q), dict(dt=0.0), "dt", None),
    ((Q, Q, Q), dict(dt=-1e-3), "dt", None),
    ((Q, Q, Q), dict(dt=math.nan), "dt", None),
    ((Q, Q, Q), dict(dt=2.0), "dt", None),
    ((Q, Q, Q), dict(dt=1e-3, out=np.zeros(5)), "output", None),
]


@pytest.mark.parametrize("args, kwargs, symbol, joint", STATE_CASES)
def test_step_errors_leave_state_and_out_unchanged(ur5, args, kwargs, symbol, joint):
    c = controller(ur5)
    c.step(Q + 0.3, Q, Q, dt=1e-3)  # move the state away from its initial value
    before = snapshot(c)
    out = kwargs.get("out", np.full(6, 7.0))
    kwargs = {**kwargs, "out": out}
    out_before = out.copy()
    with pytest.raises(ava.StateError) as e:
        c.step(*args, **kwargs)
    assert_same(before, snapshot(c))
    np.testing.assert_array_equal(out, out_before)
    assert e.value.joint == joint
    if symbol is not None:
        assert e.value.input == symbol, e.value.input
    assert isinstance(e.value.condition, str) and e.value.condition


def test_evaluate_errors_and_no_state_change(ur5):
    c = controller(ur5)
    before = snapshot(c)
    with pytest.raises(ava.StateError) as e:
        c.evaluate(Q, Q, Q[:3])
    assert e.value.condition == "length 6"
    c.evaluate(Q, Q, Q)
    assert_same(before, snapshot(c))


@pytest.mark.parametrize(
    "sigma, rho, parameter, joint, inequality",
    [
        ([0.1] * 5, [1.0] * 6, "sigma0", None, "len(sigma0) in (1, 6)"),
        ([0.1, 0.1, -0.1, 0.1, 0.1, 0.1], [1.0] * 6, "sigma0", 2, "sigma0 >= 0"),
        ([0.1] * 6, [1.0, 1.0, 1.0, 1.0, 1.0, math.nan], "rho0", 5, "rho0 finite"),
    ],
)
def test_set_state_errors(ur5, sigma, rho, parameter, joint, inequality):
    c = controller(ur5)
    before = snapshot(c)
    with pytest.raises(ava.ParameterError) as e:
        c.set_state(sigma, rho)
    assert (e.value.parameter, e.value.joint, e.value.inequality) == (parameter, joint,
                                                                       inequality)
    assert_same(before, snapshot(c))


def test_ln_state_round_trip_and_errors(ur5):
    c = controller(ur5)
    c.set_ln_state([-800.0] * 6, [0.0] * 6)  # sigma far below the smallest double
    np.testing.assert_array_equal(c.sigma, 0.0)
    np.testing.assert_array_equal(c.sigma_ln, -800.0)
    np.testing.assert_array_equal(c.rho, 1.0)
    before = snapshot(c)
    with pytest.raises(ava.ParameterError) as e:
        c.set_ln_state([0.0] * 6, [0.0, 0.0, 0.0, 1000.0, 0.0, 0.0])
    assert (e.value.parameter, e.value.joint) == ("rho0", 3)
    with pytest.raises(ava.ParameterError):
        c.set_ln_state([math.nan] + [0.0] * 5, [0.0] * 6)
    assert_same(before, snapshot(c))
    c.set_ln_state([-math.inf] * 6, [0.0] * 6)
    np.testing.assert_array_equal(c.sigma, 0.0)


def test_non_finite_output_is_typed(ur5):
    # A global controller of slope 1e300 at an error of 1e300 overflows v_r (7).
    steep = {"kind": "linear", "gain": 1e300}
    c = ava.UnitingController(ur5, GAINS, downstream_global=steep, upstream_global=steep)
    c.set_state(np.full(6, 0.3), np.full(6, 0.7))
    before = snapshot(c)
    with pytest.raises(ava.NonFiniteOutputError) as e:
        c.step(Q + 1e300, Q, Q, dt=1e-3)
    assert (e.value.quantity, e.value.joint) == ("v_r", 0)
    assert_same(before, snapshot(c))


def test_robot_dynamics_errors(ur5):
    with pytest.raises(ava.StateError) as e:
        ur5.mass_matrix(np.zeros(5))
    assert e.value.input == "q"
    with pytest.raises(ava.StateError) as e:
        ur5.rnea(Q, Q, np.where(np.arange(6) == 3, np.nan, Q))
    assert e.value.joint == 3
    for f, args in [(ur5.coriolis_matrix, (Q, Q[:2])), (ur5.gravity, (Q[:1],)),
                    (ur5.aba, (Q, Q, Q[:4])), (ur5.passivity_torque, (Q, Q, Q, Q[:3]))]:
        with pytest.raises(ava.StateError):
            f(*args)


def test_urdf_errors(tmp_path):
    with pytest.raises(ava.UrdfError):
        ava.Robot.from_urdf(tmp_path / "missing.urdf")
    with pytest.raises(ava.UrdfError):
        ava.Robot.from_urdf_string("<robot name='x'><link name='a'/>")
    with pytest.raises(ava.UrdfError):
        ava.Robot.from_urdf_string(
            "<robot name='x'><link name='a'/><link name='b'/>"
            "<joint name='j' type='floating'><parent link='a'/><child link='b'/></joint>"
            "</robot>")
    with pytest.raises(ava.UrdfError):
        ava.Robot.shipped("no_such_robot")


def test_constant_inertia_errors():
    with pytest.raises(ava.ModelError):
        ava.ConstantInertia([[1.0, 0.0], [0.0, -1.0]], [0.0, 0.0])
    with pytest.raises(ava.ModelError):
        ava.ConstantInertia([[1.0, 0.0], [0.0, 1.0]], [0.0])


def test_scenario_errors(tmp_path):
    with pytest.raises(ava.ScenarioError):
        ava.simulate("this is = not [ a scenario")
    with pytest.raises(ava.ScenarioError):
        ava.simulate(str(tmp_path / "nothing.toml"), path=True)
