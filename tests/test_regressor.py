"""The linear-in-parameters form: the regressor Y (tau = Y pi), the base parameters beta and the
base regressor Y_b (tau = Y_b beta), against Pinocchio's joint torque regressor on real URDFs, the
textbook two-link arm, and the structural facts (counts equal numeric ranks, spans agree)."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp

import symdyn
from casadi_pinocchio_helpers import pinocchio_regressor
from codegen_helpers import load_module
from pinocchio_urdf import reduced_pinocchio
from symdyn.model.builders import DH
from symdyn.export import numpy_code
from symdyn.io import read_urdf
from urdf_paths import robot_file

BUNDLED = ("planar2r", "puma560", "puma560_mdh", "stanford", "ur5", "panda", "mr3link")
URDFS = (("ur_description/urdf/ur5_robot.urdf", None), ("panda_description/urdf/panda.urdf", "panda_hand_tcp"),
         pytest.param("xarm_description/urdf/xarm7.urdf", None, marks=pytest.mark.slow), ("z1_description/urdf/z1.urdf", None))
REGRESSOR_TERMS = ("regressor", "inverse_dynamics")


def random_states(rng, n, count=6):
    return rng.uniform(-np.pi, np.pi, (count, n)), rng.normal(size=(count, n)), rng.normal(size=(count, n))


def numeric_values(robot) -> dict:
    """Random values for a model's free symbols (for the symbolic planar2r)."""
    rng = np.random.default_rng(3)
    return {s: float(rng.uniform(0.5, 1.5)) for s in robot.parameters()}


def rank(W: np.ndarray) -> int:
    s = np.linalg.svd(W, compute_uv=False)
    return int(np.sum(s > 1e-9 * s[0]))


@pytest.fixture(scope="module", params=BUNDLED)
def bundled(request):
    robot = symdyn.load(request.param)
    robot = robot.substitute(numeric_values(robot)) if robot.parameters() else robot
    dynamics = symdyn.derive(robot, REGRESSOR_TERMS)
    return robot, dynamics


def test_regressor_times_standard_values_is_inverse_dynamics(bundled):
    robot, dynamics = bundled
    pi = np.array([float(v) for v in dynamics.base_parameters.standard_values])
    Y = dynamics.program("regressor").evaluator("numpy")
    tau = dynamics.program("inverse_dynamics").evaluator("numpy")
    q, qd, qdd = random_states(np.random.default_rng(1), robot.dof)
    expected = tau(q, qd, qdd)[..., 0]
    assert np.max(np.abs(Y(q, qd, qdd) @ pi - expected)) <= 1e-11 * max(1.0, np.max(np.abs(expected)))


def test_base_regressor_times_base_values_is_inverse_dynamics(bundled):
    robot, dynamics = bundled
    base = dynamics.base_parameters
    beta = np.array([float(v) for v in base.values])
    Yb = dynamics.program("base_regressor").evaluator("numpy")
    tau = dynamics.program("inverse_dynamics").evaluator("numpy")
    q, qd, qdd = random_states(np.random.default_rng(2), robot.dof)
    expected = tau(q, qd, qdd)[..., 0]
    assert np.max(np.abs(Yb(q, qd, qdd) @ beta - expected)) <= 1e-10 * max(1.0, np.max(np.abs(expected)))


def test_base_count_is_the_numeric_rank_and_the_spans_agree(bundled):
    """Gautier 1991: the rank of Y stacked at random states is the number of base parameters, and
    Y_b spans the same space (rank [Y_b Y] = rank Y_b)."""
    robot, dynamics = bundled
    base = dynamics.base_parameters
    q, qd, qdd = random_states(np.random.default_rng(4), robot.dof, count=40)
    Y = dynamics.program("regressor").evaluator("numpy")(q, qd, qdd).reshape(-1, len(base.standard))
    Yb = dynamics.program("base_regressor").evaluator("numpy")(q, qd, qdd).reshape(-1, len(base))
    assert rank(Y) == len(base) == rank(Yb)
    assert rank(np.hstack([Yb, Y])) == len(base)


@pytest.mark.parametrize("name", ["planar2r", "stanford"])
def test_generated_module_publishes_the_parameters(name):
    robot = symdyn.load(name)
    robot = robot.substitute(numeric_values(robot)) if robot.parameters() else robot
    dynamics = symdyn.derive(robot)
    m = load_module(numpy_code.export(dynamics))
    base = dynamics.base_parameters
    assert m.STANDARD_PARAMETERS == tuple(s.name for s in base.standard)
    assert m.BASE_PARAMETERS == tuple(s.name for s in base.symbols)
    q, qd, qdd = random_states(np.random.default_rng(5), robot.dof)
    tau = m.inverse_dynamics(q, qd, qdd)
    assert np.allclose(m.base_regressor(q, qd, qdd) @ m.BASE_VALUES, tau, rtol=1e-10, atol=1e-10)
    assert np.allclose(m.regressor(q, qd, qdd) @ m.STANDARD_VALUES, tau, rtol=1e-10, atol=1e-10)


@pytest.mark.parametrize("relative, tip", URDFS)
def test_regressor_equals_pinocchio_on_real_urdfs(relative, tip):
    """Y against Pinocchio's computeJointTorqueRegressor (reordered, plus the drive columns) on
    the same URDF; the rigid-body base count against the rank of Pinocchio's stacked regressor."""
    import pinocchio as pin

    path = robot_file(relative)
    robot = read_urdf(str(path), tip=tip)
    model = reduced_pinocchio(pin, path, robot)
    data = model.createData()
    dynamics = symdyn.derive(robot, ["regressor"])
    Y = dynamics.program("regressor").evaluator("numpy")
    q, qd, qdd = random_states(np.random.default_rng(6), robot.dof, count=30)
    ours = Y(q, qd, qdd)
    theirs = np.array([pinocchio_regressor(pin, model, data, *x) for x in zip(q, qd, qdd)])
    assert np.max(np.abs(ours - theirs)) <= 1e-10 * max(1.0, np.max(np.abs(theirs)))
    base = dynamics.base_parameters
    rigid = [k for k, c in enumerate(base.columns) if c % 14 < 10]
    Yb = dynamics.program("base_regressor").evaluator("numpy")(q, qd, qdd)
    pin_rigid = np.vstack([pin.computeJointTorqueRegressor(model, data, *x) for x in zip(q, qd, qdd)])
    assert rank(pin_rigid) == len(rigid)  # 36 on the UR5, 43 on the 7-joint arms
    assert rank(np.hstack([Yb.reshape(-1, len(base)), theirs.reshape(-1, theirs.shape[-1])])) == len(base)
    assert 30 <= rank(pin_rigid) <= 50


def two_link(gravity) -> symdyn.Robot:
    """Craig's planar arm with symbolic lengths, full symbolic inertia."""
    l1, l2 = sp.symbols("l1 l2", real=True)
    robot = symdyn.from_mdh([DH(), DH(a=l1)], name="two_link", gravity=gravity, tool=None)
    return robot.with_symbolic_inertia()


def rigid(base):
    return [s.name for s, c in zip(base.symbols, base.columns) if c % 14 < 10]


def test_planar_two_link_base_parameters_are_the_textbook_ones():
    """Gravity in the plane: 6 rigid-body base parameters (Khalil & Dombre 14.5: ZZ1R = ZZ1 + Ia1 +
    l1^2 m2, MX1R = MX1 + l1 m2, MY1, ZZ2, MX2, MY2); along the joint axes: 4 (the first moments of
    link 1 never act)."""
    in_plane = symdyn.derive(two_link((0, -9.81, 0)), ["regressor"]).base_parameters
    assert rigid(in_plane) == ["ZZ1R", "MX1R", "MY1", "ZZ2", "MX2", "MY2"]
    expressions = {s.name: e for s, e in zip(in_plane.symbols, in_plane.expressions)}
    ZZ1, Ia1, MX1, m2, l1 = sp.symbols("ZZ1 Ia1 MX1 m2 l1", real=True)
    assert sp.expand(expressions["ZZ1R"] - (ZZ1 + Ia1 + l1**2 * m2)) == 0
    assert sp.expand(expressions["MX1R"] - (MX1 + l1 * m2)) == 0
    along = symdyn.derive(two_link((0, 0, -9.81)), ["regressor"]).base_parameters
    assert rigid(along) == ["ZZ1R", "ZZ2", "MX2", "MY2"]


def test_closed_forms_in_base_parameters_are_the_textbook_two_link_arm():
    """M of the two-link arm in beta: M11 = ZZ1R + ZZ2 + 2 l1 (MX2 c2 - MY2 s2), ..."""
    from symdyn.closed_forms.simplify import closed_forms

    dynamics = symdyn.derive(two_link((0, -9.81, 0)), ["mass_matrix", "gravity_vector"], parameters="base")
    M = closed_forms(dynamics)["mass_matrix"].entries
    ZZ1R, ZZ2, MX2, MY2, Ia2, l1, c2, s2 = sp.symbols("ZZ1R ZZ2 MX2 MY2 Ia2 l1 c2 s2", real=True)
    assert sp.expand(M[0, 0] - (ZZ1R + ZZ2 + 2 * l1 * (MX2 * c2 - MY2 * s2))) == 0
    assert sp.expand(M[0, 1] - (ZZ2 + l1 * (MX2 * c2 - MY2 * s2))) == 0
    assert sp.expand(M[1, 1] - (ZZ2 + Ia2)) == 0


@pytest.mark.parametrize("name", ["puma560", "stanford"])
def test_base_parameter_terms_at_the_base_values_are_the_model(name):
    """derive(parameters="base") evaluated at beta = BASE_VALUES gives the model's M, V, G, F."""
    robot = symdyn.load(name)
    terms = ["mass_matrix", "coriolis_vector", "gravity_vector", "friction"]
    model = symdyn.derive(robot, terms)
    in_beta = symdyn.derive(robot, terms, parameters="base")
    beta = np.array([float(v) for v in in_beta.base_parameters.values])
    assert tuple(in_beta.parameters) == tuple(in_beta.base_parameters.symbols)
    q, qd, _ = random_states(np.random.default_rng(7), robot.dof)
    for term in terms:
        ours = model.program(term).evaluator("numpy")
        theirs = in_beta.program(term).evaluator("numpy")
        args = {"q": q, "qd": qd, "p": np.broadcast_to(beta, (len(q), len(beta)))}
        a = ours(*[args[g] for g, _ in model.program(term).inputs])
        b = theirs(*[args[g] for g, _ in in_beta.program(term).inputs])
        assert np.allclose(a, b, rtol=1e-10, atol=1e-10), term


def test_puma_has_the_base_parameters_of_its_structure():
    """The PUMA 560 (standard DH, general inertia tensors): 36 rigid-body base parameters
    (Gautier & Khalil's count for this structure), 58 with the drive parameters (Ia1 and Ia2 fold
    into ZZ1R and ZZ2R)."""
    base = symdyn.derive(symdyn.load("puma560"), ["regressor"]).base_parameters
    assert len(rigid(base)) == 36 and len(base) == 58
    names = [s.name for s in base.symbols]
    assert "Ia1" not in names and "Ia2" not in names and "Ia3" in names
