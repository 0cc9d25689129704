"""Kinematics of the tool frame: the pose, both Jacobians, Jdot qd and the task-space terms against
Pinocchio on real URDFs and a branched tree, against the Modern Robotics library on its 3-link
example and random screw models, and their defining properties (finite differences, J^T f_tip,
Khatib's task-space equation of motion)."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp

import symdyn
from casadi_pinocchio_helpers import PinocchioOracle, ur5_like
from conftest import evaluate, random_chain, random_screw_model
from symdyn.model import spatial
from symdyn.algorithms import rnea
from symdyn.algorithms.kinematics import JointTransforms
from symdyn.model.robot import Link, Robot
from symdyn.closed_forms.simplify import closed_forms

KINEMATICS = ("forward_kinematics", "link_poses", "jacobian", "tool_jacobian", "jacobian_dot_qd")
TASK = ("mass_matrix", "jacobian", "jacobian_dot_qd", "coriolis_vector", "gravity_vector", "tip_wrench")


def relative_error(a, b) -> float:
    a, b = np.asarray(a, float), np.asarray(b, float)
    assert a.shape == b.shape, (a.shape, b.shape)
    return float(np.max(np.abs(a - b)) / max(1.0, float(np.max(np.abs(b)))))


def value(d, name, p=None, **groups):
    """Term `name` of `d` on numbers (the parameter vector `p` when the model has one)."""
    return evaluate(d.program(name), **groups, **({"p": p} if p is not None else {}))


# -- Pinocchio ---------------------------------------------------------------------------------------

URDF_ARMS = [
    # (file, tip, joints off the chain that Pinocchio locks at zero), as in tests/test_urdf.py
    pytest.param("ur_description/urdf/ur5_robot.urdf", "tool0", (), id="ur5"),
    pytest.param("panda_description/urdf/panda.urdf", "panda_hand_tcp", ("panda_finger_joint1", "panda_finger_joint2"), id="panda",
                 marks=pytest.mark.slow),
    pytest.param("xarm_description/urdf/xarm7.urdf", None, (), id="xarm7", marks=pytest.mark.slow),
]


@pytest.mark.parametrize("relative, tip, locked", URDF_ARMS)
def test_real_urdf_arms_agree_with_pinocchio(relative, tip, locked, tmp_path):
    """Frame placement, both Jacobians (LOCAL_WORLD_ALIGNED, LOCAL), the classical acceleration and
    the task-space inertia and bias of the tool frame, to 1e-10, on the URDF as Pinocchio reads it."""
    pin = pytest.importorskip("pinocchio")
    from symdyn.io import read_urdf
    from urdf_paths import configuration, robot_file, snapped_copy

    path = str(robot_file(relative))
    robot = read_urdf(path, tip=tip)
    d = symdyn.derive(robot, terms=KINEMATICS + ("mass_matrix", "coriolis_vector", "gravity_vector"))
    model = pin.buildModelFromUrdf(snapped_copy(path, tmp_path))
    if locked:
        model = pin.buildReducedModel(model, [model.getJointId(name) for name in locked], pin.neutral(model))
    data = model.createData()
    assert list(model.names)[1:] == [link.joint_name for link in robot.links]
    frame = model.getFrameId(tip or robot.links[-1].name)
    n = robot.dof
    rng = np.random.default_rng(21)
    for _ in range(3):
        q, qd = rng.uniform(-np.pi, np.pi, (2, n))
        x = configuration(model, q)
        pin.forwardKinematics(model, data, x, qd, np.zeros(n))
        pin.updateFramePlacements(model, data)
        assert relative_error(value(d, "forward_kinematics", q=q), data.oMf[frame].homogeneous) < 1e-10
        poses = np.vstack([data.oMi[j].homogeneous for j in range(1, model.njoints)])
        assert relative_error(value(d, "link_poses", q=q), poses) < 1e-10
        acceleration = pin.getFrameClassicalAcceleration(model, data, frame, pin.LOCAL_WORLD_ALIGNED).vector
        assert relative_error(value(d, "jacobian_dot_qd", q=q, qd=qd).ravel(), acceleration) < 1e-10
        J = pin.computeFrameJacobian(model, data, x, frame, pin.LOCAL_WORLD_ALIGNED)
        assert relative_error(value(d, "jacobian", q=q), J) < 1e-10
        local = pin.computeFrameJacobian(model, data, x, frame, pin.LOCAL)
        assert relative_error(value(d, "tool_jacobian", q=q), local) < 1e-10
        M = pin.crba(model, data, x)
        M = np.triu(M) + np.triu(M, 1).T
        Lambda = np.linalg.inv(J @ np.linalg.solve(M, J.T))
        bias = Lambda @ (J @ np.linalg.solve(M, pin.rnea(model, data, x, qd, np.zeros(n))) - acceleration)
        tolerance = 1e-10 * max(1.0, 1e-4 * float(np.linalg.cond(Lambda)))  # round-off grows near singularities
        assert relative_error(value(d, "task_inertia", q=q), Lambda) < tolerance
        assert relative_error(value(d, "task_bias", q=q, qd=qd).ravel(), bias) < tolerance


def branched_tree() -> Robot:
    """Two branches off the first link, a prismatic joint and an odd axis on the tool's branch, a
    tool offset: the joint of the other branch has a zero Jacobian column."""
    up, down = spatial.transform(spatial.rot_x(sp.pi / 2)), spatial.transform(spatial.rot_y(-sp.pi / 2))
    inertia = (0.05, 0.04, 0.03, 0.001, -0.002, 0.0005)
    links = (
        Link("a", -1, X_tree=spatial.trans(0, 0, 0.1), mass=1, com=(0.1, 0, 0.02), inertia=inertia),
        Link("b", 0, X_tree=up * spatial.trans(0.3, 0, 0), mass=2, com=(0.1, 0.05, 0), inertia=inertia),
        Link("c", 0, "prismatic", X_tree=down * spatial.trans(-0.3, 0, 0), axis=(0, 0.6, 0.8), mass=1.5, com=(0, 0, 0.1), inertia=inertia),
        Link("d", 2, X_tree=spatial.trans(0.2, 0, 0) * spatial.transform(spatial.rot_z(0.4)), axis=(1, 0, 0), mass=0.5, com=(0.1, 0, 0), inertia=inertia),
    )
    tool = spatial.transform(spatial.rot_y(sp.Rational(3, 10)), (0.05, -0.02, 0.12))
    return Robot("tree", links, tool=tool)


ORACLE_ROBOTS = {
    "ur5_like": lambda: ur5_like(3, friction=True, rotor=True, tool=True),
    "tree": branched_tree,
    "prismatic7": lambda: random_chain(31, n=7, prismatic=(2,)),
}


# the task rows: all six for the UR5; three for the tree (three joints move the tool); the random
# 7-joint chain has a Jacobian of rank 5 everywhere (its singular values end in 1e-16), so vx..wy
EXPECTED_ROWS = {"ur5_like": (0, 1, 2, 3, 4, 5), "tree": (0, 1, 2), "prismatic7": (0, 1, 2, 3, 4)}


@pytest.mark.parametrize("name", sorted(ORACLE_ROBOTS))
def test_every_kinematic_function_agrees_with_the_oracle(name):
    """Each kinematic and task-space function by name against `PinocchioOracle`, in the task rows
    the programs chose (`EXPECTED_ROWS`)."""
    robot = ORACLE_ROBOTS[name]()
    d = symdyn.derive(robot, terms=KINEMATICS + ("mass_matrix", "coriolis_vector", "gravity_vector"))
    rows = d.program("task_inertia").metadata["task_rows"]
    assert rows == d.program("task_bias").metadata["task_rows"]
    assert rows == EXPECTED_ROWS[name]
    oracle = PinocchioOracle(robot, task_rows=rows)
    rng = np.random.default_rng(22)
    for _ in range(3):
        state = {"q": rng.uniform(-2, 2, robot.dof), "qd": rng.uniform(-2, 2, robot.dof)}
        for term in KINEMATICS + ("task_inertia", "task_bias"):
            program = d.program(term)
            expected = getattr(oracle, term)(*[state[g] for g, _ in program.inputs])
            got = evaluate(program, **state)
            assert relative_error(got.reshape(np.shape(expected)), expected) < oracle.tolerance(term, state["q"]), term
    if name == "tree":
        J = value(d, "jacobian", q=state["q"])
        assert not J[:, 1].any() and np.abs(J[:, [0, 2, 3]]).sum(axis=0).min() > 0


# -- Modern Robotics ---------------------------------------------------------------------------------


def assert_modern_robotics(d, M_home, Slist, q):
    """T = FKinSpace, J from JacobianSpace (linear rows moved to the tool origin, v = v_s + w x p),
    the tool Jacobian = JacobianBody with its halves swapped (Lynch & Park 4.1.1, 5.1)."""
    import modern_robotics as mr

    T = mr.FKinSpace(M_home, Slist, q)
    assert relative_error(value(d, "forward_kinematics", q=q), T) < 1e-10
    Js = mr.JacobianSpace(Slist, q)
    w, v_s = Js[:3], Js[3:]
    J = np.vstack([v_s + np.cross(w.T, T[:3, 3]).T, w])
    assert relative_error(value(d, "jacobian", q=q), J) < 1e-10
    Blist = mr.Adjoint(mr.TransInv(M_home)) @ Slist
    Jb = mr.JacobianBody(Blist, q)
    assert relative_error(value(d, "tool_jacobian", q=q), np.vstack([Jb[3:], Jb[:3]])) < 1e-10


def test_mr3link_matches_modern_robotics():
    """The library's 3-link example, with its screw axis of norm sqrt(2) (joint 1)."""
    pytest.importorskip("modern_robotics")
    robot = symdyn.load("mr3link")
    M_list, _, Slist = robot.table
    M_home = np.linalg.multi_dot([np.array(M, float) for M in M_list])
    d = symdyn.derive(robot, terms=KINEMATICS)
    for q in np.random.default_rng(23).uniform(-np.pi, np.pi, (3, 3)):
        assert_modern_robotics(d, M_home, np.array(Slist, float), q)


@pytest.mark.parametrize("seed", [5, 6])
def test_random_screw_models_match_modern_robotics(seed):
    """Random screw-axis chains (one prismatic joint) in the library's form."""
    pytest.importorskip("modern_robotics")
    Mlist, Glist, Slist = random_screw_model(seed, 5)
    robot = symdyn.from_poe(Mlist.tolist(), Glist.tolist(), Slist.tolist())
    M_home = np.linalg.multi_dot(list(Mlist))
    d = symdyn.derive(robot, terms=KINEMATICS)
    for q in np.random.default_rng(seed).uniform(-2, 2, (3, 5)):
        assert_modern_robotics(d, M_home, Slist, q)


# -- properties ---------------------------------------------------------------------------------------

PROPERTY_ROBOTS = {
    "ur5_like": lambda: ur5_like(4, friction=True, rotor=True, tool=True),
    "prismatic6": lambda: random_chain(32, n=6, prismatic=(1, 4)),
    "mr3link": lambda: symdyn.load("mr3link"),
    "tree": branched_tree,
}

_terms: dict = {}


def terms(name: str):
    if name not in _terms:
        _terms[name] = symdyn.derive(PROPERTY_ROBOTS[name](), terms=KINEMATICS + TASK)
    return _terms[name]


@pytest.mark.parametrize("name", sorted(PROPERTY_ROBOTS))
def test_tool_jacobian_transpose_is_the_tip_wrench(name):
    """J_tool^T f_tip equals the recursion's tip-wrench term (f_tip force then moment, tool frame,
    as the rows of J_tool are linear then angular)."""
    d = terms(name)
    rng = np.random.default_rng(24)
    for q, f_tip in zip(rng.uniform(-2, 2, (3, d.robot.dof)), rng.normal(size=(3, 6))):
        assert relative_error(value(d, "tool_jacobian", q=q).T @ f_tip, value(d, "tip_wrench", q=q, f_tip=f_tip).ravel()) < 1e-12


@pytest.mark.parametrize("name", sorted(PROPERTY_ROBOTS))
def test_jacobian_gives_the_tool_twist(name):
    """J qd: the linear rows are the derivative of the tool origin along the motion (central
    differences of T), the angular rows the recursion's angular velocity of the tool's link, turned
    into base axes, and both halves match dR/dt R^T."""
    d = terms(name)
    robot = d.robot
    h = 1e-6
    rng = np.random.default_rng(25)
    for q, qd in zip(rng.uniform(-2, 2, (2, robot.dof)), rng.uniform(-1, 1, (2, robot.dof))):
        twist = value(d, "jacobian", q=q) @ qd
        T_plus, T_minus = value(d, "forward_kinematics", q=q + h * qd), value(d, "forward_kinematics", q=q - h * qd)
        dT = (T_plus - T_minus) / (2 * h)
        assert relative_error(twist[:3], dT[:3, 3]) < 1e-8
        W = dT[:3, :3] @ value(d, "forward_kinematics", q=q)[:3, :3].T
        assert relative_error(twist[3:], [W[2, 1], W[0, 2], W[1, 0]]) < 1e-8
        kin = JointTransforms(robot, [sp.Float(x, 30) for x in q])
        tool = robot.frame("tool").link
        motion = rnea.outward(robot, kin.q, list(qd), [0] * robot.dof, kin, gravity=False)
        R, _ = kin.pose(tool)
        assert relative_error(twist[3:], np.array(R * motion.w[tool], float).ravel()) < 1e-12


@pytest.mark.parametrize("name", sorted(PROPERTY_ROBOTS))
def test_jdot_qd_is_the_derivative_of_J_qd(name):
    """Jdot qd = d/dt (J(q + t qd) qd) at t = 0, by central differences."""
    d = terms(name)
    h = 1e-5
    rng = np.random.default_rng(26)
    for q, qd in zip(rng.uniform(-2, 2, (3, d.robot.dof)), rng.uniform(-1, 1, (3, d.robot.dof))):
        fd = (value(d, "jacobian", q=q + h * qd) - value(d, "jacobian", q=q - h * qd)) @ qd / (2 * h)
        assert relative_error(value(d, "jacobian_dot_qd", q=q, qd=qd).ravel(), fd) < 1e-8


@pytest.mark.parametrize("name", sorted(PROPERTY_ROBOTS))
def test_task_inertia_is_spd_and_the_inverse_of_J_Minv_JT(name):
    d = terms(name)
    rows = list(d.program("task_inertia").metadata["task_rows"])
    rng = np.random.default_rng(27)
    for q in rng.uniform(-2, 2, (3, d.robot.dof)):
        Lambda = value(d, "task_inertia", q=q)
        assert np.array_equal(Lambda, Lambda.T)
        assert np.all(np.linalg.eigvalsh(Lambda) > 0)
        J = value(d, "jacobian", q=q)[rows]
        expected = np.linalg.inv(J @ np.linalg.solve(value(d, "mass_matrix", q=q), J.T))
        assert relative_error(Lambda, expected) < 1e-15 * np.linalg.cond(expected) + 1e-12


@pytest.mark.parametrize("name", sorted(PROPERTY_ROBOTS))
def test_task_space_equation_of_motion(name):
    """Khatib's F = Lambda xdd + mu + p: a task force F applied as tau = J^T F moves the arm by
    M qdd = tau - V - G, and the tool accelerates by xdd = J qdd + Jdot qd."""
    d = terms(name)
    rows = list(d.program("task_bias").metadata["task_rows"])
    rng = np.random.default_rng(28)
    for q, qd, F in zip(rng.uniform(-2, 2, (3, d.robot.dof)), rng.uniform(-1, 1, (3, d.robot.dof)), rng.normal(size=(3, len(rows)))):
        J = value(d, "jacobian", q=q)[rows]
        b = value(d, "coriolis_vector", q=q, qd=qd).ravel() + value(d, "gravity_vector", q=q).ravel()
        qdd = np.linalg.solve(value(d, "mass_matrix", q=q), J.T @ F - b)
        xdd = J @ qdd + value(d, "jacobian_dot_qd", q=q, qd=qd).ravel()[rows]
        back = value(d, "task_inertia", q=q) @ xdd + value(d, "task_bias", q=q, qd=qd).ravel()
        assert relative_error(back, F) < 1e-14 * np.linalg.cond(value(d, "task_inertia", q=q)) + 1e-11


def test_planar_arm_has_the_textbook_kinematics_and_two_task_rows():
    """Craig's two-link arm (symbolic lengths): T and J in closed form, with c12 = cos(q1 + q2);
    the task-space terms keep the rows vx, vy, the ones two joints control."""
    d = symdyn.derive(symdyn.load("planar2r"))
    forms = closed_forms(d, ["forward_kinematics", "jacobian"])
    l1, l2, q1, q2 = sp.symbols("l1 l2 q1 q2", real=True)
    T = forms["forward_kinematics"].expressions()
    J = forms["jacobian"].expressions()
    c1, s1, c12, s12 = sp.cos(q1), sp.sin(q1), sp.cos(q1 + q2), sp.sin(q1 + q2)
    expected_T = sp.Matrix([[c12, -s12, 0, l1 * c1 + l2 * c12], [s12, c12, 0, l1 * s1 + l2 * s12], [0, 0, 1, 0], [0, 0, 0, 1]])
    expected_J = sp.Matrix([[-l1 * s1 - l2 * s12, -l2 * s12], [l1 * c1 + l2 * c12, l2 * c12], [0, 0], [0, 0], [0, 0], [1, 1]])
    assert sp.simplify(T - expected_T) == sp.zeros(4, 4)
    assert sp.simplify(J - expected_J) == sp.zeros(6, 2)
    assert d.program("task_inertia").shape == (2, 2) and d.program("task_bias").shape == (2, 1)
    assert "task rows vx vy" in d.program("task_inertia").doc
    names = [s.name for s in d.parameters]
    p = np.array([{"g": 9.81, "l1": 0.9, "l2": 0.6, "m1": 1.3, "m2": 0.7}[k] for k in names])
    q = np.array([0.4, -1.1])
    Jv = value(d, "jacobian", p, q=q)[:2]
    expected = np.linalg.inv(Jv @ np.linalg.solve(value(d, "mass_matrix", p, q=q), Jv.T))
    assert relative_error(value(d, "task_inertia", p, q=q), expected) < 1e-12


def test_kinematics_reuse_the_joint_transforms():
    """The pose chain is the recursion's: every sine and cosine a kinematic program computes is one
    of the named s_i, c_i of the shared table (`Dynamics.trig`) that M, V and G use, and forward
    kinematics of the PUMA costs at most 12 multiplications per joint."""
    d = symdyn.derive(symdyn.load("puma560"))
    for term in KINEMATICS + ("mass_matrix",):
        trig = [(s, e) for s, e in d.program(term).assignments if isinstance(e, (sp.sin, sp.cos))]
        assert trig and all(d.trig.get(s) == e for s, e in trig), term
        assert {s.name for s, _ in trig} <= {f"{k}{i}" for k in "sc" for i in range(1, 7)}, term
    assert d.program("forward_kinematics").operations()["mul"] <= 12 * 6
