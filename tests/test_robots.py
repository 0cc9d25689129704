"""Bundled robots against the numbers of the libraries their parameters come from."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp

import symdyn
from symdyn.robots import NAMES, describe

from conftest import evaluate

# Robotics Toolbox for Python 1.5.0 (`rne` with motor inertia and friction, `gravload`) at
# q = (0.1, ..., 0.6) (Stanford: q3 = 0.5 m), qd = (0.5, -0.4, 0.3, -0.2, 0.1, -0.7),
# qdd = (1, 2, 3, -1, -2, 0.5).
Q = np.array([0.1, 0.2, 0.3, 0.4, 0.5, 0.6])
QD = np.array([0.5, -0.4, 0.3, -0.2, 0.1, -0.7])
QDD = np.array([1, 2, 3, -1, -2, 0.5])
TOOLBOX = {
    "puma560": {
        "G": [0, 32.2926004930, -3.9964516806, 2.528833456e-3, -2.28355670e-2, 0],
        "tau": [30.313144911, 29.9555210967, 7.6004286281, -1.5573487804, 0.3490390254, -0.8592022084],
        "F": [27.632295384, -11.4536124567, 8.2833593971, -1.3673442059, 0.7087352821, -0.9562792773],
    },
    "puma560_mdh": {
        "G": [0, -40.146595890, -3.8575437161, 2.528833456e-3, -2.28355670e-2, 0],
        "tau": [4.545727107, -24.9018063405, 0.2176434265, -0.200510365, -0.3765485818, 0.1029578115],
    },
    "stanford": {
        "G": [0, 41.863446138, 62.205511742, -0.45733310137, -4.190983982, 0],
        "tau": [6.9718702729, 355.38319722, 87.741376932, 0.50110322281, -6.6387466289, 9.9017384666e-3],
    },
}


@pytest.mark.parametrize("name", sorted(TOOLBOX))
def test_bundled_robots_match_the_robotics_toolbox(name):
    d = symdyn.derive(symdyn.load(name), terms=["inverse_dynamics", "gravity_vector", "friction"])
    q = Q.copy()
    if name == "stanford":
        q[2] = 0.5
    ref = TOOLBOX[name]
    assert np.allclose(evaluate(d.G, q=q).ravel(), ref["G"], rtol=1e-9, atol=1e-9)
    assert np.allclose(evaluate(d.tau, q=q, qd=QD, qdd=QDD).ravel(), ref["tau"], rtol=1e-9, atol=1e-9)
    if "F" in ref:
        assert np.allclose(evaluate(d.F, qd=QD).ravel(), ref["F"], rtol=1e-9)


@pytest.mark.parametrize("name", NAMES)
def test_every_bundled_robot_loads_and_cites_its_source(name):
    robot = symdyn.load(name)
    assert robot.name == name
    assert len(describe(name)) > 20 and robot.source == describe(name)
    module = __import__(f"symdyn.robots.{name}", fromlist=["build"])
    assert module.__doc__ and len(module.__doc__) > 80


def test_unknown_robot_is_a_model_error():
    with pytest.raises(symdyn.ModelError, match="unknown bundled robot"):
        symdyn.load("puma561")


@pytest.mark.parametrize("about", ["com", "origin"])
def test_symbolic_inertia_substituted_equals_the_numeric_model(about):
    numeric = symdyn.load("puma560")
    symbolic = numeric.with_symbolic_inertia(about=about)
    params = symbolic.parameters()
    assert len(params) == 60
    values = {}
    for i, link in enumerate(numeric.links, start=1):
        m = float(link.mass)
        c = np.array(link.com, dtype=float).ravel()
        I = np.array(link.inertia, dtype=float)
        if about == "com":
            values.update({f"m{i}": m, f"cx{i}": c[0], f"cy{i}": c[1], f"cz{i}": c[2],
                           f"Ixx{i}": I[0, 0], f"Iyy{i}": I[1, 1], f"Izz{i}": I[2, 2], f"Ixy{i}": I[0, 1], f"Iyz{i}": I[1, 2], f"Ixz{i}": I[0, 2]})
        else:
            J = I + m * (c @ c * np.eye(3) - np.outer(c, c))
            values.update({f"m{i}": m, f"MX{i}": m * c[0], f"MY{i}": m * c[1], f"MZ{i}": m * c[2],
                           f"XX{i}": J[0, 0], f"YY{i}": J[1, 1], f"ZZ{i}": J[2, 2], f"XY{i}": J[0, 1], f"YZ{i}": J[1, 2], f"XZ{i}": J[0, 2]})
    p = [values[s.name] for s in params]
    ds = symdyn.derive(symbolic, terms=["inverse_dynamics", "mass_matrix"])
    dn = symdyn.derive(numeric, terms=["inverse_dynamics", "mass_matrix"])
    assert [name for name, _ in ds.tau.inputs] == ["q", "qd", "qdd", "p"]
    assert np.allclose(evaluate(ds.tau, q=Q, qd=QD, qdd=QDD, p=p), evaluate(dn.tau, q=Q, qd=QD, qdd=QDD), rtol=1e-11)
    assert np.allclose(evaluate(ds.M, q=Q, p=p), evaluate(dn.M, q=Q), rtol=1e-11)


def test_symbolic_lengths_keep_textbook_names():
    robot = symdyn.symbolic_lengths(symdyn.load("puma560"))
    names = {s.name for s in robot.parameters()}
    assert {"a2", "a3", "d3", "d4"} <= names
    mdh = symdyn.symbolic_lengths(symdyn.load("puma560_mdh"))
    assert {"a2", "a3", "d2", "d3", "d4"} <= {s.name for s in mdh.parameters()}  # Craig: a_{i-1} in row i
    d = symdyn.derive(robot, terms=["gravity_vector"])
    values = {"a2": 0.4318, "a3": 0.0203, "d3": 0.15005, "d4": 0.4318}
    p = [values[s.name] for s in d.parameters]
    G_numeric = evaluate(symdyn.derive(symdyn.load("puma560"), terms=["gravity_vector"]).G, q=Q)
    assert np.allclose(evaluate(d.G, q=Q, p=p), G_numeric, rtol=1e-12)


def test_panda_matches_the_franka_urdf_in_pinocchio():
    """The Gaz et al. parameters are the ones in example-robot-data's panda.urdf (hand removed)."""
    pin = pytest.importorskip("pinocchio")
    from urdf_paths import robot_file

    model = pin.buildModelFromUrdf(str(robot_file("panda_description/urdf/panda.urdf")))
    locked = [model.getJointId(n) for n in ("panda_finger_joint1", "panda_finger_joint2")]
    model = pin.buildReducedModel(model, locked, pin.neutral(model))
    robot = symdyn.load("panda").replace(gravity=(0, 0, -9.81))
    d = symdyn.derive(robot, terms=["mass_matrix", "gravity_vector", "coriolis_vector"])
    data = model.createData()
    rng = np.random.default_rng(0)
    q, qd = rng.uniform(-1, 1, (2, 7))
    # the URDF welds the hand and fingers to link 7; the published model is link 7 alone, so
    # links 1-6 and the kinematics are what this compares
    model.inertias[7] = _panda_link7_inertia(pin)
    M = pin.crba(model, data, q)
    M = np.triu(M) + np.triu(M, 1).T
    assert np.allclose(evaluate(d.M, q=q), M, rtol=1e-9, atol=1e-10)
    assert np.allclose(evaluate(d.G, q=q).ravel(), pin.computeGeneralizedGravity(model, data, q), rtol=1e-9, atol=1e-10)
    V = pin.nonLinearEffects(model, data, q, qd) - pin.computeGeneralizedGravity(model, data, q)
    assert np.allclose(evaluate(d.V, q=q, qd=qd).ravel(), V, rtol=1e-9, atol=1e-10)


def _panda_link7_inertia(pin):
    """Link 7 of Gaz et al. in the URDF's link-7 frame (equal to modified-DH frame 7)."""
    link = symdyn.load("panda").links[6]
    c = np.array(link.com, dtype=float).ravel()
    return pin.Inertia(float(link.mass), c, np.array(link.inertia, dtype=float))


def test_symbolic_lengths_keep_the_tool_offset():
    from symdyn.model.builders import DH, from_dh

    tool = sp.Matrix([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, sp.Rational(1, 5)], [0, 0, 0, 1]])
    rows = [DH(a=0.3, alpha=0, mass=1, com=(0.1, 0, 0), inertia=(0.01, 0.01, 0.01, 0, 0, 0)),
            DH(a=0.25, d=0.05, alpha=sp.pi / 2, mass=1, com=(0.1, 0, 0), inertia=(0.01, 0.01, 0.01, 0, 0, 0))]
    robot = from_dh(rows, tool=tool)
    symbolic = symdyn.symbolic_lengths(robot)
    values = {sp.Symbol("a1", real=True): 0.3, sp.Symbol("a2", real=True): 0.25, sp.Symbol("d2", real=True): 0.05}
    difference = np.array((symbolic.tool.xreplace(values) - robot.tool).evalf(), dtype=float)
    assert np.max(np.abs(difference)) < 1e-15
    d_num = symdyn.derive(robot, terms=["tip_wrench"])
    d_sym = symdyn.derive(symbolic, terms=["tip_wrench"])
    q, f = [0.3, -0.4], [1.0, -2.0, 0.5, 0.2, 0.1, -0.3]
    p = [values[s] for s in d_sym.parameters]
    assert np.allclose(evaluate(d_sym["tip_wrench"], q=q, f_tip=f, p=p), evaluate(d_num["tip_wrench"], q=q, f_tip=f), rtol=1e-12)
