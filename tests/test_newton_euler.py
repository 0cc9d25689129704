"""The recursion and its terms against textbook closed forms, Pinocchio and modern-robotics."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp
from hypothesis import given, settings
from hypothesis import strategies as st

import symdyn
from symdyn.algorithms import crba, rnea
from symdyn.algorithms.kinematics import JointTransforms
from symdyn.check.oracles import pinocchio_terms, to_pinocchio

from conftest import evaluate, random_chain, random_screw_model


def relative_error(a, b) -> float:
    a, b = np.asarray(a, float), np.asarray(b, float)
    return float(np.max(np.abs(a - b)) / max(1.0, float(np.max(np.abs(b)))))


def terms_at(d, q, qd, qdd):
    return {
        "M": evaluate(d.M, q=q),
        "V": evaluate(d.V, q=q, qd=qd).ravel(),
        "G": evaluate(d.G, q=q).ravel(),
        "C": evaluate(d.C, q=q, qd=qd),
        "F": evaluate(d.F, qd=qd).ravel(),
        "tau": evaluate(d.tau, q=q, qd=qd, qdd=qdd).ravel(),
    }


def test_planar_two_link_equals_the_textbook_closed_form():
    d = symdyn.derive(symdyn.load("planar2r"))
    m1, m2, l1, l2, g = sp.symbols("m1 m2 l1 l2 g", real=True)
    q1, q2, qd1, qd2, qdd1, qdd2 = sp.symbols("q1 q2 qd1 qd2 qdd1 qdd2", real=True)
    c1, c2, s2, c12 = sp.cos(q1), sp.cos(q2), sp.sin(q2), sp.cos(q1 + q2)
    tau1 = (m2 * l2**2 * (qdd1 + qdd2) + m2 * l1 * l2 * c2 * (2 * qdd1 + qdd2) + (m1 + m2) * l1**2 * qdd1
            - m2 * l1 * l2 * s2 * qd2**2 - 2 * m2 * l1 * l2 * s2 * qd1 * qd2 + m2 * l2 * g * c12 + (m1 + m2) * l1 * g * c1)
    tau2 = m2 * l1 * l2 * c2 * qdd1 + m2 * l1 * l2 * s2 * qd1**2 + m2 * l2 * g * c12 + m2 * l2**2 * (qdd1 + qdd2)
    tau = d.tau.inlined().xreplace(d.trig)
    assert sp.trigsimp(sp.expand(sp.expand_trig(tau[0] - tau1))) == 0
    assert sp.trigsimp(sp.expand(sp.expand_trig(tau[1] - tau2))) == 0
    assert sp.trigsimp(sp.expand(sp.expand_trig(tau[1] - tau2 + 1e-3 * qdd1))) != 0
    # the Christoffel Coriolis matrix of the textbook: h = m2 l1 l2 s2
    h = m2 * l1 * l2 * s2
    C = d.C.inlined().xreplace(d.trig)
    expected = sp.Matrix([[-h * qd2, -h * (qd1 + qd2)], [h * qd1, 0]])
    assert (C - expected).applyfunc(lambda e: sp.trigsimp(sp.expand(e))) == sp.zeros(2, 2)


CHAINS = [  # two in the default run, two more in the slow one
    ("dh", ()),
    pytest.param(("mdh", ()), marks=pytest.mark.slow),
    pytest.param(("dh", (2,)), marks=pytest.mark.slow),
    ("mdh", (0, 4)),
]


@pytest.fixture(scope="module", params=CHAINS, ids=lambda c: f"{c[0]}-prismatic{list(c[1])}")
def random_robot(request):
    convention, prismatic = request.param
    robot = random_chain(7, 6, convention, prismatic)
    return robot, symdyn.derive(robot)


def test_random_chains_agree_with_pinocchio(random_robot):
    robot, d = random_robot
    model = to_pinocchio(robot)
    rng = np.random.default_rng(1)
    for _ in range(5):
        q, qd, qdd = rng.normal(size=(3, robot.dof))
        ours = terms_at(d, q, qd, qdd)
        ref = pinocchio_terms(model, q, qd, qdd)
        for key in ("M", "V", "G", "C"):
            assert relative_error(ours[key], ref[key]) < 1e-10, key
        assert relative_error(ours["tau"] - ours["F"], ref["tau"]) < 1e-10


def test_terms_are_consistent_and_have_the_textbook_properties(random_robot):
    robot, d = random_robot
    rng = np.random.default_rng(2)
    q, qd, qdd = rng.normal(size=(3, robot.dof))
    t = terms_at(d, q, qd, qdd)
    M = t["M"]
    assert np.allclose(M, M.T, atol=0) and np.all(np.linalg.eigvalsh(M) > 0)
    assert relative_error(M @ qdd + t["V"] + t["G"] + t["F"], t["tau"]) < 1e-12
    assert relative_error(t["C"] @ qd, t["V"]) < 1e-12
    assert relative_error(evaluate(d.V, q=q, qd=3 * qd).ravel(), 9 * t["V"]) < 1e-12
    assert np.all(evaluate(d.V, q=q, qd=0 * qd) == 0)
    # Mdot - 2C skew-symmetric, Mdot by central differences along qd
    h = 1e-6
    Mdot = (evaluate(d.M, q=q + h * qd) - evaluate(d.M, q=q - h * qd)) / (2 * h)
    S = Mdot - 2 * t["C"]
    assert np.max(np.abs(S + S.T)) < 1e-6 * max(1, np.max(np.abs(Mdot)))
    assert np.max(np.abs(S)) > 1e-6  # the check is not vacuous


def test_both_formulations_agree(random_robot):
    robot, d = random_robot
    mr = symdyn.derive(robot, terms=("inverse_dynamics", "mass_matrix", "gravity_vector", "tip_wrench"), method="modern_robotics")
    rng = np.random.default_rng(3)
    for _ in range(3):
        q, qd, qdd = rng.normal(size=(3, robot.dof))
        f = rng.normal(size=6)
        assert relative_error(evaluate(mr.tau, q=q, qd=qd, qdd=qdd), evaluate(d.tau, q=q, qd=qd, qdd=qdd)) < 1e-12
        assert relative_error(evaluate(mr.M, q=q), evaluate(d.M, q=q)) < 1e-12
        assert relative_error(evaluate(mr.G, q=q), evaluate(d.G, q=q)) < 1e-12
        ours = evaluate(d["tip_wrench"], q=q, f_tip=f)
        assert relative_error(evaluate(mr["tip_wrench"], q=q, f_tip=f), ours) < 1e-12
        assert np.max(np.abs(ours)) > 1e-3


def test_tip_wrench_is_the_jacobian_transpose(random_robot):
    """J^T F from the recursion equals the work done by the wrench on a small joint motion."""
    robot, d = random_robot
    rng = np.random.default_rng(4)
    q = rng.normal(size=robot.dof)
    f = rng.normal(size=6)
    # tool pose from the description, numerically
    def tool_pose(q):
        T = np.eye(4)
        for i, link in enumerate(robot.links):
            kin = JointTransforms(robot, list(q))
            R = np.array(kin.joint_rotation(i), float)
            p = np.zeros(3)
            if link.joint == "prismatic":
                p = np.array((sp.Matrix(link.axis) * (q[i] + link.offset)).evalf(), float).ravel()
            motion = np.eye(4)
            motion[:3, :3], motion[:3, 3] = R, p
            T = T @ np.array(link.X_tree.evalf(), float) @ motion
        return T @ np.array(robot.tool.evalf(), float)

    T0 = tool_pose(q)
    tau = evaluate(d["tip_wrench"], q=q, f_tip=f).ravel()
    h = 1e-6
    for j in range(robot.dof):
        dq = np.zeros(robot.dof)
        dq[j] = h
        Tp, Tm = tool_pose(q + dq), tool_pose(q - dq)
        v = (Tp[:3, 3] - Tm[:3, 3]) / (2 * h)  # tool origin velocity in base frame
        dR = (Tp[:3, :3] - Tm[:3, :3]) / (2 * h)
        W = dR @ T0[:3, :3].T
        w = np.array([W[2, 1], W[0, 2], W[1, 0]])
        R = T0[:3, :3]
        power = (R @ f[:3]) @ v + (R @ f[3:]) @ w
        assert abs(power - tau[j]) < 1e-6 * max(1, abs(tau[j]))


def test_modern_robotics_library_example():
    import modern_robotics as mr

    robot = symdyn.load("mr3link")
    d = symdyn.derive(robot)
    Mlist, Glist, Slist = (np.array(x, dtype=float) for x in robot.table)
    g = np.array([0, 0, -9.8])
    theta, dtheta, ddtheta = np.array([0.1, 0.1, 0.1]), np.array([0.1, 0.2, 0.3]), np.array([2, 1.5, 1])
    Ftip = np.array([1.0, 2.0, 3.0, 4.0, 5.0, 6.0])  # (m, f) in the library
    f_tip = np.r_[Ftip[3:], Ftip[:3]]  # symdyn: force, then moment
    tau = evaluate(d.tau, q=theta, qd=dtheta, qdd=ddtheta).ravel() + evaluate(d["tip_wrench"], q=theta, f_tip=f_tip).ravel()
    assert relative_error(tau, mr.InverseDynamics(theta, dtheta, ddtheta, g, Ftip, Mlist, Glist, Slist)) < 1e-12
    assert relative_error(evaluate(d.M, q=theta), mr.MassMatrix(theta, Mlist, Glist, Slist)) < 1e-12
    assert relative_error(evaluate(d.V, q=theta, qd=dtheta).ravel(), mr.VelQuadraticForces(theta, dtheta, Mlist, Glist, Slist)) < 1e-12
    assert relative_error(evaluate(d.G, q=theta).ravel(), mr.GravityForces(theta, g, Mlist, Glist, Slist)) < 1e-12
    assert relative_error(evaluate(d["tip_wrench"], q=theta, f_tip=f_tip).ravel(), mr.EndEffectorForces(theta, Ftip, Mlist, Glist, Slist)) < 1e-12
    # the documented outputs of the library's docstring
    assert np.allclose(mr.InverseDynamics(theta, dtheta, ddtheta, g, np.ones(6), Mlist, Glist, Slist), [74.69616155, -33.06766016, -3.23057314])
    # forward dynamics through M
    t = np.array([0.5, 0.6, 0.7])
    rhs = t - evaluate(d.V, q=theta, qd=dtheta).ravel() - evaluate(d.G, q=theta).ravel() - evaluate(d["tip_wrench"], q=theta, f_tip=f_tip).ravel()
    qdd = np.linalg.solve(evaluate(d.M, q=theta), rhs)
    assert relative_error(qdd, mr.ForwardDynamics(theta, dtheta, t, g, Ftip, Mlist, Glist, Slist)) < 1e-10


def test_random_screw_models_agree_with_modern_robotics():
    import modern_robotics as mr

    Mlist, Glist, Slist = random_screw_model(5, 4)
    g = np.array([0.3, -1.0, -9.81])
    robot = symdyn.from_poe(Mlist.tolist(), Glist.tolist(), Slist.tolist(), gravity=g.tolist())
    d = symdyn.derive(robot)
    rng = np.random.default_rng(6)
    q, qd, qdd = rng.normal(size=(3, 4))
    Ftip = rng.normal(size=6)
    ours = evaluate(d.tau, q=q, qd=qd, qdd=qdd).ravel() + evaluate(d["tip_wrench"], q=q, f_tip=np.r_[Ftip[3:], Ftip[:3]]).ravel()
    assert relative_error(ours, mr.InverseDynamics(q, qd, qdd, g, Ftip, Mlist, Glist, Slist)) < 1e-10
    assert relative_error(evaluate(d.M, q=q), mr.MassMatrix(q, Mlist, Glist, Slist)) < 1e-10


@pytest.mark.slow
@settings(max_examples=25, deadline=None)
@given(st.lists(st.floats(-3, 3), min_size=18, max_size=18))
def test_ur5_inverse_dynamics_equals_its_terms(values):
    d = _ur5()
    q, qd, qdd = np.array(values).reshape(3, 6)
    t = terms_at(d, q, qd, qdd)
    assert relative_error(t["M"] @ qdd + t["C"] @ qd + t["G"] + t["F"], t["tau"]) < 1e-12


_cache: dict = {}


def _ur5():
    if "ur5" not in _cache:
        _cache["ur5"] = symdyn.derive(symdyn.load("ur5"))
    return _cache["ur5"]


def test_rotor_inertia_adds_to_the_diagonal_only():
    robot = symdyn.load("puma560")
    bare = robot.replace(links=tuple(l.replace(motor_inertia=0) for l in robot.links))
    q = np.linspace(0.1, 0.6, 6)
    difference = evaluate(symdyn.derive(robot, terms=["mass_matrix"]).M, q=q) - evaluate(symdyn.derive(bare, terms=["mass_matrix"]).M, q=q)
    expected = [float(l.gear_ratio**2 * l.motor_inertia) for l in robot.links]
    assert np.allclose(difference, np.diag(expected), rtol=1e-12, atol=1e-15)


def test_asymmetric_coulomb_friction():
    d = symdyn.derive(symdyn.load("puma560"), terms=["friction"])
    G1 = 62.6111
    F_pos = evaluate(d.F, qd=[1, 0, 0, 0, 0, 0]).ravel()
    F_neg = evaluate(d.F, qd=[-1, 0, 0, 0, 0, 0]).ravel()
    assert F_pos[0] == pytest.approx(G1**2 * 1.48e-3 + G1 * 0.395, rel=1e-12)
    assert F_neg[0] == pytest.approx(-(G1**2) * 1.48e-3 + G1 * -0.435, rel=1e-12)
    assert np.all(evaluate(d.F, qd=np.zeros(6)) == 0)


@pytest.mark.parametrize("robot", [
    random_chain(11, 6, "dh", (1,)),
    random_chain(12, 7, "mdh", (3,)),
    random_chain(13, 5, "dh").replace(name="tree", links=tuple(
        l.replace(parent=p) for l, p in zip(random_chain(13, 5, "dh").links, (-1, 0, 1, 1, 3)))),
], ids=["dh-prismatic", "mdh-7-prismatic", "tree"])
def test_composite_rigid_body_mass_matrix_equals_the_recursion_columns(robot):
    """Both ways to M (the shorter is exported) agree, on chains, prismatic joints and a tree."""
    from symdyn.programs.program import Recorder

    q, _, _ = robot.joint_symbols()
    record = Recorder("x", set(q))
    program = record.program("M", [("q", q)], crba.mass_matrix(robot, q, record))
    n = robot.dof
    rng = np.random.default_rng(8)
    for _ in range(3):
        qv = rng.normal(size=n)
        expected = np.array([[float(x) for x in rnea.craig(robot, list(qv), [0] * n, [float(i == j) for i in range(n)], gravity=False)]
                             for j in range(n)]).T
        assert relative_error(evaluate(program, q=qv), expected) < 1e-12
    assert np.all(np.linalg.eigvalsh(expected) > 0)


@pytest.mark.parametrize("name", ["puma560", "stanford", "solo12"])
def test_the_recursion_records_the_same_program_on_sympy_and_on_ir_nodes(name):
    """One recursion for any scalar type: Craig's inverse dynamics and the CRBA on a SymPy
    `Recorder` and on an `ir.Graph` give the same assignments and outputs, raised to SymPy."""
    from symdyn.programs import ir
    from symdyn.programs.matrix import Matrix
    from symdyn.programs.program import Recorder

    robot = symdyn.load(name)
    q, qd, qdd = robot.joint_symbols()
    inputs = [("q", q), ("qd", qd), ("qdd", qdd)]
    symbols = {s.name: s for _, group in inputs for s in group}
    for algorithm in (lambda record: rnea.craig(robot, q, qd, qdd, record=record),
                      lambda record: crba.mass_matrix(robot, q, record)):
        record, graph = Recorder("x", set(symbols.values())), ir.Graph("x", set(symbols))
        expected = record.program("p", inputs, algorithm(record))
        _, assignments, outputs = graph.program("p", [(g, [s.name for s in group]) for g, group in inputs],
                                                Matrix(algorithm(graph)).tolist()).to_sympy(dict(symbols))
        assert assignments == expected.assignments and outputs == expected.outputs


def test_a_tree_agrees_with_pinocchio():
    base = random_chain(21, 6, "dh", (4,))
    tree = base.replace(name="tree", links=tuple(l.replace(parent=p) for l, p in zip(base.links, (-1, 0, 1, 1, 3, 0))))
    d = symdyn.derive(tree)
    model = to_pinocchio(tree)
    rng = np.random.default_rng(9)
    q, qd, qdd = rng.normal(size=(3, 6))
    ours, ref = terms_at(d, q, qd, qdd), pinocchio_terms(model, q, qd, qdd)
    for key in ("M", "V", "G", "C"):
        assert relative_error(ours[key], ref[key]) < 1e-10, key
    assert relative_error(ours["tau"] - ours["F"], ref["tau"]) < 1e-10
    shuffled = base.replace(links=tuple(l.replace(parent=p) for l, p in zip(base.links, (-1, 0, 0, 1, 2, 3))))
    with pytest.raises(ValueError, match="depth-first"):
        to_pinocchio(shuffled)


def test_composite_inertias_turned_about_coordinate_axes_by_generic_angles_agree_with_pinocchio():
    """Joint axes x, y, z and origins rotated about x, y, z by angles off the multiples of pi/2
    (xArm's rpy 1.5708): the CRBA's turned inertias (`crba._turn_symmetric`, joint and constant
    parts) against the recursion columns and Pinocchio's crba on the same URDF, to 1e-12."""
    pin = pytest.importorskip("pinocchio")
    from symdyn.io import parse_urdf
    from symdyn.programs.program import Recorder
    from urdf_fixtures import joint, link, robot_xml

    xml = robot_xml(
        link("base"), link("l1", 1.2, xyz="0.05 0.1 -0.02"), link("l2", 0.9, xyz="-0.03 0.02 0.1"),
        link("l3", 0.7, xyz="0.1 -0.04 0.03"), link("l4", 0.5, xyz="0.02 0.03 0.05"),
        joint("j1", "revolute", "base", "l1", axis="1 0 0"),
        joint("j2", "revolute", "l1", "l2", xyz="0 0.1 0.3", rpy="1.5708 0 0", axis="0 1 0"),
        joint("j3", "revolute", "l2", "l3", xyz="0.2 0 0", rpy="0 -0.7 0", axis="0 0 1"),
        joint("j4", "revolute", "l3", "l4", xyz="0 0 0.15", rpy="0 0 2.1", axis="0 0 -1"))
    robot = parse_urdf(xml)
    q, _, _ = robot.joint_symbols()
    record = Recorder("x", set(q))
    program = record.program("M", [("q", q)], crba.mass_matrix(robot, q, record))
    turns = [crba._coordinate_rotation(sp.Matrix(link.X_tree[:3, :3])) for link in robot.links[1:]]
    assert [t[0] for t in turns] == [0, 1, 2]  # the constant parts turn about x, y, z
    model = pin.buildModelFromXML(xml)
    data = model.createData()
    rng = np.random.default_rng(5)
    for _ in range(3):
        qv = rng.uniform(-np.pi, np.pi, 4)
        columns = np.array([[float(x) for x in rnea.craig(robot, list(qv), [0] * 4, [float(i == j) for i in range(4)],
                                                          gravity=False)] for j in range(4)]).T
        M = pin.crba(model, data, qv)
        M = np.triu(M) + np.triu(M, 1).T
        assert relative_error(evaluate(program, q=qv), columns) < 1e-12
        assert relative_error(evaluate(program, q=qv), M) < 1e-12
        assert relative_error(evaluate(program, q=qv), M + 1e-9) > 1e-12  # the check can fail


def test_scaled_copies_fold_into_readers_only_when_that_saves_operations():
    """x0 = -2 a read only by numbers times it folds (0.5 x0 + b -> -1.0 a + b); x2 = 3 a, read by a
    product with b and c twice, stays (folding would add a multiplication per reader)."""
    from symdyn.programs.program import Program

    a, b, c = sp.symbols("a b c", real=True)
    x0, x1, x2, x3, x4 = sp.symbols("x0:5", real=True)
    program = Program("f", (("u", (a, b, c)),), ((x0, -2 * a), (x1, sp.Rational(1, 2) * x0 + b), (x2, 3 * a),
                                                (x3, x2 * b), (x4, x2 * c)), sp.ImmutableMatrix([x1 + x3 + x4]))
    folded = program.folded()
    assert [s for s, _ in folded.assignments] == [x1, x2, x3, x4]
    assert folded.assignments[0][1] == -a + b
    ops = lambda p: sum(p.operations()[k] for k in ("mul", "add"))  # noqa: E731
    assert ops(folded) == ops(program) - 2
    u = (0.3, -1.2, 2.5)
    assert evaluate(folded, u=u) == pytest.approx(evaluate(program, u=u), rel=1e-15)
