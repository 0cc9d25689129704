"""The URDF reader: real robots against Pinocchio, exactness, merging, and hostile files."""

from __future__ import annotations

import math
import os
import warnings

import numpy as np
import pytest
import sympy as sp

import symdyn
from symdyn.check.oracles import to_pinocchio
from symdyn.io import load_source, parse_urdf, read_urdf
from symdyn.model.robot import ModelError, ModelWarning

from conftest import evaluate
from pinocchio_urdf import relative_error, robot_terms, snap_placements, snapped_copy
from urdf_fixtures import EMPTY, GRIPPER, MASSLESS, WRIST, joint, link, robot_xml
from urdf_paths import robot_file

pin = pytest.importorskip("pinocchio")

TERMS = ("inverse_dynamics", "mass_matrix", "coriolis_vector", "gravity_vector", "friction")


def urdf_path(relative: str) -> str:
    return str(robot_file(relative))


def symdyn_terms(d: symdyn.Dynamics, q, qd, qdd) -> dict:
    """M, V, G and the friction-free tau from the derived programs."""
    F = evaluate(d.F, qd=qd).ravel()
    return {
        "M": evaluate(d.M, q=q),
        "V": evaluate(d.V, q=q, qd=qd).ravel(),
        "G": evaluate(d.G, q=q).ravel(),
        "tau": evaluate(d.tau, q=q, qd=qd, qdd=qdd).ravel() - F,  # Pinocchio's rnea has no friction
        "F": F,
    }


ROBOTS = [
    # (file, tip); Pinocchio locks the joints off the chain at zero
    ("ur_description/urdf/ur5_robot.urdf", None),
    ("ur_description/urdf/ur10_robot.urdf", None),
    ("panda_description/urdf/panda.urdf", "panda_hand_tcp"),
    ("panda_description/urdf/panda.urdf", "panda_leftfinger"),  # the other finger mimics this one
    ("kinova_description/robots/kinova.urdf", None),
    ("z1_description/urdf/z1.urdf", "link06"),
    ("xarm_description/urdf/xarm7.urdf", None),
    ("talos_data/robots/talos_left_arm.urdf", None),  # <mimic> in fixed joints, which means nothing
]


@pytest.mark.parametrize("relative, tip", ROBOTS, ids=[f"{os.path.basename(r[0])}-{r[1]}" for r in ROBOTS])
def test_real_robots_agree_with_pinocchio(relative, tip, tmp_path):
    path = urdf_path(relative)
    robot = read_urdf(path, tip=tip)
    assert robot.convention == "urdf"
    assert list(robot.gravity) == [0, 0, sp.Float(-9.81)]
    d = symdyn.derive(robot, terms=TERMS)
    copy = snapped_copy(path, tmp_path)
    rng = np.random.default_rng(7)
    ours, theirs = [], []
    for _ in range(2):
        q, qd, qdd = rng.uniform(-math.pi, math.pi, (3, robot.dof))
        ours.append(symdyn_terms(d, q, qd, qdd))
        theirs.append(robot_terms(robot, copy, q, qd, qdd))  # the joints matched by name
    for a, b in zip(ours, theirs):
        for key in ("M", "V", "G", "tau"):
            assert relative_error(a[key], b[key]) < 1e-10, key
        assert relative_error(a["tau"], b["tau"] + 1e-6 * np.ones(robot.dof)) > 1e-10  # the check can fail


def test_unsnapped_ur5_agrees_with_the_file_and_snapping_shrinks_the_programs():
    path = urdf_path("ur_description/urdf/ur5_robot.urdf")
    rng = np.random.default_rng(3)
    q, qd, qdd = rng.uniform(-math.pi, math.pi, (3, 6))
    raw = read_urdf(path, tolerance=0)
    ours, theirs = symdyn_terms(symdyn.derive(raw, terms=TERMS), q, qd, qdd), robot_terms(raw, path, q, qd, qdd)
    for key in ("M", "V", "G", "tau"):
        assert relative_error(ours[key], theirs[key]) < 1e-10, key
    # the file writes pi/2 as 1.57079632679: snapped, the rotation of shoulder_lift_joint is exact
    snapped = read_urdf(path)
    R = snapped.links[1].X_tree[:3, :3]
    assert R == sp.Matrix([[0, 0, 1], [0, 1, 0], [-1, 0, 0]])
    assert all(isinstance(x, sp.Integer) for x in R)
    assert any(isinstance(x, sp.Float) for x in raw.links[1].X_tree[:3, :3])
    count = lambda robot: symdyn.derive(robot, terms=("gravity_vector",)).G.operations()["mul"]  # noqa: E731
    assert count(snapped) < count(raw)


def test_an_angle_tolerance_snaps_xarms_1_5708_and_agrees_with_pinocchio_on_the_snapped_file(tmp_path):
    """xArm7 writes pi/2 as 1.5708 (3.7e-6 rad off): `angle_tolerance=1e-5` takes it as exact, which
    equals Pinocchio on the file with pi/2 written out, differs from the file as given, and gives
    shorter programs."""
    path = urdf_path("xarm_description/urdf/xarm7.urdf")
    snapped, raw = load_source(path, angle_tolerance=1e-5), load_source(path)
    assert snapped.links[1].X_tree[:3, :3] == sp.Matrix([[1, 0, 0], [0, 0, 1], [0, -1, 0]])
    angles = lambda robot: dict(robot.provenance)["angles"]  # noqa: E731  (`symdyn show` prints it)
    assert angles(raw) == ("6 within 3.7e-06 rad of a multiple of pi/2 kept as written (--angle-tolerance 1e-05 "
                           "takes them as exact)")
    assert angles(snapped) == "6 within 3.7e-06 rad of a multiple of pi/2 taken as exact"
    copy = snapped_copy(path, tmp_path, tolerance=1e-5)
    d, d_raw = symdyn.derive(snapped, terms=TERMS), symdyn.derive(raw, terms=TERMS)
    rng = np.random.default_rng(5)
    q, qd, qdd = rng.uniform(-math.pi, math.pi, (3, snapped.dof))
    ours, theirs = symdyn_terms(d, q, qd, qdd), robot_terms(snapped, copy, q, qd, qdd)
    for key in ("M", "V", "G", "tau"):
        assert relative_error(ours[key], theirs[key]) < 1e-10, key
    assert relative_error(symdyn_terms(d_raw, q, qd, qdd)["M"], theirs["M"]) > 1e-7  # the file as given differs
    for term in ("inverse_dynamics", "mass_matrix"):
        assert d.program(term).operations()["mul"] < 0.9 * d_raw.program(term).operations()["mul"], term


def test_a_rotation_tolerance_snaps_xarms_unit_entries_as_pinocchio_users_snap_their_placements():
    """xArm7's 1.5708 twists leave joint-rotation entries 6.7e-12 from +-1 (and -3.7e-6 ones):
    `rotation_tolerance=1e-6` takes the first as exact and keeps the second: the joint placements
    of Pinocchio's model of the file with its jointPlacements snapped so, to round-off. Those
    rotations are orthonormal to 1.3e-11 only, so two algorithms agree on them to about that (the
    frames symdyn slides along the axes assume R^T R = 1); multiplications are saved."""
    path = urdf_path("xarm_description/urdf/xarm7.urdf")
    snapped, raw = load_source(path, rotation_tolerance=1e-6), load_source(path)
    R, R_raw = snapped.links[1].X_tree[:3, :3], raw.links[1].X_tree[:3, :3]
    assert (R[1, 2], R[2, 1]) == (1, -1) and abs(float(R_raw[1, 2]) - 1) == pytest.approx(6.7e-12, rel=0.01)
    assert R[1, 1] == R_raw[1, 1] == R_raw[2, 2] and float(R[1, 1]) == pytest.approx(-3.67e-6, rel=1e-3)
    assert dict(snapped.provenance)["rotations"] == ("12 joint-rotation entries within 6.7e-12 of 0 or +-1 taken as exact "
                                                     "(--rotation-tolerance 1e-06)")
    assert "rotations" not in dict(raw.provenance)
    model, placements = pin.buildModelFromUrdf(path), to_pinocchio(snapped).jointPlacements
    snap_placements(model, 1e-6)
    for j in range(1, model.njoints):
        assert np.abs(model.jointPlacements[j].rotation - placements[j].rotation).max() < 1e-15, j
        assert np.abs(model.jointPlacements[j].translation - placements[j].translation).max() < 1e-15, j
    d, d_raw = symdyn.derive(snapped, terms=TERMS), symdyn.derive(raw, terms=TERMS)
    rng = np.random.default_rng(11)
    q, qd, qdd = rng.uniform(-math.pi, math.pi, (3, snapped.dof))
    ours, theirs = symdyn_terms(d, q, qd, qdd), robot_terms(snapped, path, q, qd, qdd, snap=1e-6)
    for key in ("M", "V", "G", "tau"):
        assert relative_error(ours[key], theirs[key]) < 1e-10, key  # the -3.7e-6 entries kept: 1e-6 if not
    for term in ("inverse_dynamics", "mass_matrix"):
        assert d.program(term).operations()["mul"] < 0.95 * d_raw.program(term).operations()["mul"], term


@pytest.mark.parametrize("option, value", [("angle_tolerance", v) for v in (-1e-6, 0.1, float("nan"), "x")]
                         + [("rotation_tolerance", v) for v in (-1e-6, 1e-5, float("nan"), "x")])
def test_a_tolerance_out_of_range_or_off_a_urdf_is_one_error(option, value):
    path = urdf_path("ur_description/urdf/ur5_robot.urdf")
    with pytest.raises(ModelError, match=f"ur5_robot.urdf: {option}"):
        load_source(path, **{option: value})
    with pytest.raises(ModelError, match=f"{option} applies to URDF files only"):
        load_source("planar2r", **{option: 1e-6})


def test_ur5_mapping_names_limits_and_tool():
    robot = read_urdf(urdf_path("ur_description/urdf/ur5_robot.urdf"))
    assert robot.name == "ur5"
    assert [link.name for link in robot.links] == ["shoulder_link", "upper_arm_link", "forearm_link", "wrist_1_link", "wrist_2_link", "wrist_3_link"]
    assert robot.links[2].joint_name == "elbow_joint"
    assert robot.links[2].limits == (-3.14159265359, 3.14159265359)
    assert list(robot.links[1].com) == [0, 0, sp.Float(0.28)]
    assert robot.links[0].X_tree[:3, 3] == sp.Matrix([0, 0, sp.Float(0.089159)])
    # ee_link and tool0 both hang off wrist_3_link: the tip is the last moving link
    assert robot.tool == sp.eye(4)
    tool0 = read_urdf(urdf_path("ur_description/urdf/ur5_robot.urdf"), tip="tool0")
    assert tool0.tool == sp.Matrix([[1, 0, 0, 0], [0, 0, 1, sp.Float(0.0823)], [0, -1, 0, 0], [0, 0, 0, 1]])


def test_panda_needs_a_tip_and_merges_hand_and_fingers():
    path = urdf_path("panda_description/urdf/panda.urdf")
    with pytest.raises(ModelError) as info:
        read_urdf(path)
    message = str(info.value)
    assert message.startswith("panda.urdf: robot 'panda'")
    for name in ("panda_hand_tcp", "panda_leftfinger", "panda_rightfinger"):
        assert name in message
    robot = read_urdf(path, tip="panda_hand_tcp")
    assert robot.dof == 7
    assert float(robot.links[-1].mass) == pytest.approx(0.735522 + 0.73 + 2 * 0.015, abs=1e-12)
    assert float(robot.tool[2, 3]) == pytest.approx(0.107 + 0.1034, abs=1e-12)
    assert float(robot.tool[0, 0]) == pytest.approx(math.cos(math.pi / 4), abs=1e-12)
    # a finger as the tip: the finger joint moves, and the other finger follows it on a branch
    robot = read_urdf(path, tip="panda_leftfinger")
    assert robot.dof == 8 and len(robot.links) == 9
    assert [link.name for link in robot.links[-2:]] == ["panda_rightfinger", "panda_leftfinger"]
    assert robot.links[-2].parent == robot.links[-1].parent == 6
    assert robot.mimic == (symdyn.model.robot.Mimic(7, 8, 1, 0),)
    assert [link.joint_name for link in robot.coordinate_links][-1] == "panda_finger_joint1"


def test_xarm_friction_comes_from_dynamics_damping_and_friction():
    robot = read_urdf(urdf_path("xarm_description/urdf/xarm7.urdf"))
    assert robot.links[0].viscous == 10 and robot.links[0].coulomb_pos == 1 and robot.links[0].coulomb_neg == -1
    F = symdyn.derive(robot, terms=("friction",)).F
    qd = np.linspace(-1, 1.2, 7)
    damping = np.array([10, 10, 5, 5, 5, 2, 2])
    assert np.allclose(evaluate(F, qd=qd).ravel(), damping * qd + np.sign(qd))


# -- synthetic files ---------------------------------------------------------------------------------
ODD = robot_xml(
    link("base"),
    link("l1", 1.3, xyz="0.1 -0.05 0.2", rpy="0.3 -0.2 1.1"),
    link("l2", 0.7, (0.02, 0.03, 0.04, 0, 0, 0), xyz="0 0.1 0", rpy="1.5707963 0 0"),
    link("l3", 0.9, xyz="0.05 0 0.1"),
    link("sensor", 0.2, (0.001, 0.001, 0.001, 0, 0, 0), xyz="0.01 0.02 0.03", rpy="0.4 0.5 0.6"),
    link("finger", 0.1, (0.0001, 0.0002, 0.00025, 0, 0, 0), xyz="0 0.03 0"),
    '<link name="tip"/>',
    joint("j1", "revolute", "base", "l1", xyz="0.1 0.2 0.3", rpy="0.2 0.4 -0.3", axis="0.3 -0.5 0.8"),
    joint("j2", "prismatic", "l1", "l2", xyz="0 0 0.4", rpy="0 1.5707963 0", axis="1 1 0"),
    joint("mount", "fixed", "l2", "sensor", xyz="0.05 0 0", rpy="0 0 0.7"),
    joint("j3", "continuous", "sensor", "l3", xyz="0.2 0 0", rpy="-0.5 0 0", axis="0 -1 0"),
    joint("finger_joint", "prismatic", "l3", "finger", xyz="0 0 0.1", axis="0 1 0"),
    joint("tool", "fixed", "l3", "tip", xyz="0 0 0.15", rpy="3.14159265 0 0"),
)


def test_odd_axes_origins_prismatic_and_merges_agree_with_pinocchio(tmp_path):
    path = tmp_path / "odd.urdf"
    path.write_text(ODD, encoding="utf-8")
    robot = read_urdf(path, tip="tip")
    assert [link.joint for link in robot.links] == ["revolute", "prismatic", "revolute"]
    assert robot.links[2].axis == sp.Matrix([0, -1, 0])
    assert abs(float(robot.links[1].axis[0]) - 1 / math.sqrt(2)) < 1e-15
    assert robot.tool[:3, :3] == sp.diag(1, -1, -1)  # 3.14159265 is within 1e-6 of pi
    rng = np.random.default_rng(11)
    q, qd, qdd = rng.uniform(-2, 2, (3, 3))
    ours = symdyn_terms(symdyn.derive(robot, terms=TERMS), q, qd, qdd)
    theirs = robot_terms(robot, snapped_copy(str(path), tmp_path), q, qd, qdd)
    for key in ("M", "V", "G", "tau"):
        assert relative_error(ours[key], theirs[key]) < 1e-10, key


def test_fixed_children_merge_by_the_parallel_axis_theorem():
    text = robot_xml(
        link("base"),
        link("arm", 1, (0, 0, 0, 0, 0, 0)),
        link("weight", 1, (0, 0, 0, 0, 0, 0), xyz="0.5 0 0"),
        joint("j1", "revolute", "base", "arm"),
        joint("bolt", "fixed", "arm", "weight", xyz="0.5 0 0", rpy="0 0 1.5707963267948966"),
    )
    robot = parse_urdf(text, filename="merge.urdf")
    (arm,) = robot.links
    assert arm.mass == 2
    # the weight's com is at (0.5, 0, 0) + Rz(pi/2) (0.5, 0, 0) = (0.5, 0.5, 0) in arm's frame
    assert arm.com == sp.Matrix([0.25, 0.25, 0])
    # two unit point masses at +-(0.25, 0.25, 0) from the com: I = sum m (|d|^2 1 - d d^T)
    expected = sum(np.dot(v, v) * np.eye(3) - np.outer(v, v) for v in ([0.25, 0.25, 0], [-0.25, -0.25, 0]))
    assert np.allclose(np.array(arm.inertia, float), expected, atol=1e-15)
    assert float(arm.inertia[0, 1]) == pytest.approx(-0.125)
    # the single leaf below the last moving link is the tip
    assert robot.tool == sp.Matrix([[0, -1, 0, sp.Float(0.5)], [1, 0, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]])


def test_inertial_origin_rotation_is_applied_exactly():
    text = robot_xml(link("base"), link("arm", 2, (1, 2, 3, 0, 0, 0), rpy="0 0 1.5707963"), joint("j1", "revolute", "base", "arm"))
    (arm,) = parse_urdf(text, filename="inertia.urdf").links
    assert arm.inertia == sp.diag(2, 1, 3)
    assert all(isinstance(x, sp.Integer) for x in arm.inertia)


@pytest.mark.parametrize(
    "angle, tolerance, exact",
    [("1.5707963", 1e-6, True), ("1.57079632679", 1e-6, True), ("1.5708", 1e-6, False), ("1.5708", 1e-5, True), ("1.5707963", 1e-9, False), ("-4.71238898", 1e-6, True)],
)
def test_snapping_stays_within_the_tolerance(angle, tolerance, exact):
    text = robot_xml(link("base"), link("arm"), joint("j1", "revolute", "base", "arm", rpy=f"{angle} 0 0"))
    R = parse_urdf(text, filename="snap.urdf", tolerance=tolerance).links[0].X_tree[:3, :3]
    assert all(isinstance(x, sp.Integer) for x in R) == exact
    if exact:
        assert R == sp.Matrix([[1, 0, 0], [0, 0, -1], [0, 1, 0]])


def test_cad_noise_snaps_to_exact_zero_but_small_data_stays():
    text = robot_xml(
        link("base"),
        link("arm", 1, (2e-7, 3e-7, 4e-7, -1e-16, 0, 0), xyz="2.6e-13 1e-9 0"),
        joint("j1", "revolute", "base", "arm", axis="0 0.9999999999 1e-10"),
    )
    (arm,) = parse_urdf(text, filename="noise.urdf").links
    assert arm.com[0] == 0 and isinstance(arm.com[0], sp.Integer)
    assert arm.com[1] == sp.Float(1e-9)
    assert arm.inertia[0, 1] == 0 and arm.inertia[0, 0] == sp.Float(2e-7)
    assert arm.axis == sp.Matrix([0, 1, 0])


def test_load_source_dispatches_on_the_suffix(tmp_path):
    path = tmp_path / "odd.urdf"
    path.write_text(ODD, encoding="utf-8")
    assert load_source(str(path), tip="tip").dof == 3
    assert load_source("planar2r").dof == 2
    with pytest.raises(ModelError, match="tip applies to URDF files only"):
        load_source("planar2r", tip="x")
    with pytest.raises(ModelError, match="unknown file type"):
        load_source(str(tmp_path / "arm.sdf"))
    with pytest.raises(ModelError, match="missing.urdf: cannot read"):
        load_source(str(tmp_path / "missing.urdf"))


# -- hostile and unsupported files -----------------------------------------------------------------
ARM = (link("base"), link("arm"), link("hand"))
TWO = (joint("j1", "revolute", "base", "arm"), joint("j2", "revolute", "arm", "hand"))
BOMB = (
    '<?xml version="1.0"?><!DOCTYPE robot [<!ENTITY a "aaaaaaaaaa">'
    + "".join(f'<!ENTITY {chr(98 + i)} "{("&" + chr(97 + i) + ";") * 10}">' for i in range(9))
    + ']><robot name="&j;"/>'
)
HOSTILE = {
    "entity bomb": (BOMB, "bad.urdf", "DOCTYPE"),
    "external entity": ('<?xml version="1.0"?><!DOCTYPE r [<!ENTITY x SYSTEM "file:///etc/hostname">]><robot name="&x;"/>', "bad.urdf", "DOCTYPE"),
    "parameter entity": ('<!DOCTYPE r [<!ENTITY % p SYSTEM "http://localhost/x.dtd"> %p;]><robot/>', "bad.urdf", "DOCTYPE"),
    "undefined entity": ('<robot name="&x;"/>', "bad.urdf", "undefined entity"),
    "deep nesting": ("<robot>" + "<a>" * 100_000 + "</a>" * 100_000 + "</robot>", "bad.urdf", "nested deeper"),
    "huge number": (robot_xml(*ARM, joint("j1", "revolute", "base", "arm", xyz="1e999 0 0"), TWO[1]), "bad.urdf: joint 'j1'", "too large"),
    "implausible origin": (robot_xml(*ARM, joint("j1", "revolute", "base", "arm", xyz="1e200 0 0.1"), TWO[1]), "bad.urdf: joint 'j1'", "origin xyz: 1e+200 is too large (|x| <= 1e6 in SI units)"),
    "implausible rpy": (robot_xml(*ARM, joint("j1", "revolute", "base", "arm", rpy="0 -2e6 0"), TWO[1]), "bad.urdf: joint 'j1'", "origin rpy: -2e+06 is too large"),
    "implausible axis": (robot_xml(*ARM, joint("j1", "revolute", "base", "arm", axis="0 0 1e7"), TWO[1]), "bad.urdf: joint 'j1'", "axis xyz: 1e+07 is too large"),
    "implausible mass": (robot_xml(link("base"), link("arm", 2e6), link("hand"), *TWO), "bad.urdf: link 'arm'", "inertial mass: 2e+06 is too large"),
    "implausible inertia": (robot_xml(link("base"), link("arm", 1, (1e7, 1e7, 1e7, 0, 0, 0)), link("hand"), *TWO), "bad.urdf: link 'arm'", "inertia ixx: 1e+07 is too large"),
    "implausible inertial origin": (robot_xml(link("base"), link("arm", xyz="0 3e6 0"), link("hand"), *TWO), "bad.urdf: link 'arm'", "inertial origin xyz: 3e+06 is too large"),
    "implausible damping": (robot_xml(*ARM, TWO[0], joint("j2", "revolute", "arm", "hand", extra='<dynamics damping="1e9"/>')), "bad.urdf: joint 'j2'", "dynamics damping: 1e+09 is too large"),
    "long number": (robot_xml(*ARM, joint("j1", "revolute", "base", "arm", xyz="9" * 10_000 + " 0 0"), TWO[1]), "bad.urdf: joint 'j1'", "longer than"),
    "not a number": (robot_xml(*ARM, joint("j1", "revolute", "base", "arm", xyz="0 0 nan"), TWO[1]), "bad.urdf: joint 'j1'", "not a number"),
    "too many links": ("<robot>" + '<link name="x"/>' * 1001 + "</robot>", "bad.urdf", "more than 1000 links"),
    "malformed": ('<robot name="x"><link name="a"></robot>', "bad.urdf", "malformed XML"),
    "not a robot": ("<html/>", "bad.urdf", "expected <robot>"),
    "unknown joint type": (robot_xml(*ARM, joint("j1", "ball", "base", "arm"), TWO[1]), "bad.urdf: joint 'j1'", "unknown joint type 'ball'"),
    "mimic loop": (robot_xml(*ARM, joint("j1", "revolute", "base", "arm", extra='<mimic joint="j2"/>'), joint("j2", "revolute", "arm", "hand", extra='<mimic joint="j1"/>')), "bad.urdf: joint", "loop"),
    "mimic of a fixed joint": (robot_xml(*ARM, joint("j1", "fixed", "base", "arm"), joint("j2", "revolute", "arm", "hand", extra='<mimic joint="j1"/>')), "bad.urdf: joint 'j2'", "which is fixed"),
    "mimic without a leader": (robot_xml(*ARM, TWO[0], joint("j2", "revolute", "arm", "hand", extra='<mimic multiplier="2"/>')), "bad.urdf: joint 'j2'", "no joint attribute"),
    "empty robot": (EMPTY, "bad.urdf: robot 'bad'", "has no links"),
    "closed loop": (robot_xml(*ARM, *TWO, joint("j3", "revolute", "base", "hand")), "bad.urdf: joint 'j3'", "closed kinematic loop"),
    "negative inertia": (robot_xml(link("base"), link("arm", 1, (-0.1, 0.2, 0.2, 0, 0, 0)), link("hand"), *TWO), "bad.urdf: link 'arm'", "positive semi-definite"),
    "triangle inequality": (robot_xml(link("base"), link("arm", 1, (0.1, 0.1, 0.3, 0, 0, 0)), link("hand"), *TWO), "bad.urdf: link 'arm'", "triangle inequality"),
    "negative mass": (robot_xml(link("base"), link("arm", -1), link("hand"), *TWO), "bad.urdf: link 'arm'", "negative mass"),
    "several leaves": (robot_xml(*ARM, TWO[0], joint("j2", "revolute", "base", "hand")), "bad.urdf: robot 'test'", "several leaves (arm, hand); choose one with --tip LINK, several with --tip repeated (a tree), or keep every joint with --all-joints"),
    "undefined link": (robot_xml(*ARM, TWO[0], joint("j2", "revolute", "arm", "gripper")), "bad.urdf: joint 'j2'", "'gripper' is not defined"),
    "zero axis": (robot_xml(*ARM, TWO[0], joint("j2", "revolute", "arm", "hand", axis="0 0 0")), "bad.urdf: joint 'j2'", "zero vector"),
    "negative damping": (robot_xml(*ARM, TWO[0], joint("j2", "revolute", "arm", "hand", extra='<dynamics damping="-1"/>')), "bad.urdf: joint 'j2'", "negative"),
    "xacro": ('<robot xmlns:xacro="x"><xacro:include filename="arm.xacro"/></robot>', "bad.urdf", "xacro"),
}


@pytest.mark.parametrize("case", sorted(HOSTILE))
def test_hostile_and_unsupported_files_fail_with_one_clear_error(case, tmp_path):
    text, where, problem = HOSTILE[case]
    path = tmp_path / "bad.urdf"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(ModelError) as info:
        read_urdf(path)
    assert info.value.where.startswith(where) and str(info.value).startswith("bad.urdf")
    assert problem in info.value.problem


def test_the_same_robot_parses_from_its_elements():
    robot = parse_urdf(robot_xml(*ARM, *TWO), filename="good.urdf")
    assert robot.dof == 2 and robot.tool == sp.eye(4)
    with pytest.raises(ModelError, match="is not below the base link"):
        parse_urdf(robot_xml(*ARM, *TWO), filename="good.urdf", base="hand", tip="arm")
    with pytest.raises(ModelError, match="no moving joints"):
        parse_urdf(robot_xml(*ARM, *TWO), filename="good.urdf", base="hand")


def test_limits_beyond_the_bound_mean_no_limits():
    rotor = ('<joint name="j2" type="revolute"><parent link="arm"/><child link="hand"/><axis xyz="0 0 1"/>'
             '<limit lower="-1e+16" upper="1e+16" effort="0" velocity="0"/></joint>')  # sdformat's "no limit"
    text = robot_xml(*ARM, TWO[0], rotor)
    robot = parse_urdf(text, filename="rotor.urdf")
    assert robot.links[0].limits == (-3.0, 3.0) and robot.links[1].limits == ()


def test_gravity_stays_the_roots_minus_z_for_a_base_below_the_root():
    # base -> (fixed, Rx(pi/2)) -> mount -> j1 -> arm: in mount's frame the root's -Z is -Y
    text = robot_xml(link("base"), '<link name="mount"/>', link("arm"),
                     joint("bolt", "fixed", "base", "mount", xyz="0 0 1", rpy="1.5707963 0 0"), joint("j1", "revolute", "mount", "arm"))
    assert parse_urdf(text, filename="g.urdf").gravity == sp.Matrix([0, 0, sp.Float(-9.81)])
    assert parse_urdf(text, filename="g.urdf", base="mount").gravity == sp.Matrix([0, -sp.Float(9.81), 0])


def test_a_base_below_the_root_agrees_with_pinocchio_in_the_world_frame(tmp_path):
    """Joints above the base are taken at zero, like Pinocchio's joints locked at their neutral
    position; Pinocchio's gravity stays (0, 0, -9.81) in its world (the root link)."""
    path = tmp_path / "odd.urdf"
    path.write_text(ODD, encoding="utf-8")
    robot = read_urdf(path, base="l1", tip="tip")
    assert [link.joint_name for link in robot.links] == ["j2", "j3"]
    assert robot.gravity != sp.Matrix([0, 0, sp.Float(-9.81)])
    rng = np.random.default_rng(13)
    q, qd, qdd = rng.uniform(-2, 2, (3, 2))
    ours = symdyn_terms(symdyn.derive(robot, terms=TERMS), q, qd, qdd)
    theirs = robot_terms(robot, snapped_copy(str(path), tmp_path), q, qd, qdd)
    for key in ("M", "V", "G", "tau"):
        assert relative_error(ours[key], theirs[key]) < 1e-10, key


# -- what real files do: massless links, joints that move nothing, mimic joints -------------------
def write(tmp_path, name: str, text: str) -> str:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return str(path)


def agree_with_pinocchio(robot, path, terms=("M", "V", "G", "tau"), seed=5):
    d = symdyn.derive(robot, terms=TERMS)
    rng = np.random.default_rng(seed)
    for _ in range(3):
        q, qd, qdd = rng.uniform(-1.5, 1.5, (3, robot.dof))
        ours, theirs = symdyn_terms(d, q, qd, qdd), robot_terms(robot, path, q, qd, qdd)
        for key in terms:
            assert relative_error(ours[key], theirs[key]) < 1e-10, key
    return d


def test_a_massless_link_between_two_joints_is_one_warning_and_strict_refuses(tmp_path):
    path = write(tmp_path, "massless.urdf", MASSLESS)
    with pytest.warns(ModelWarning, match="massless.urdf: link 'l2': no <inertial> data: taken as massless"):
        robot = read_urdf(path, tip="tip")
    assert robot.links[1].mass == 0 and robot.links[1].inertia == sp.zeros(3)
    agree_with_pinocchio(robot, path)
    with pytest.raises(ModelError, match="link 'l2': no <inertial> data: refused in strict mode"):
        read_urdf(path, strict=True)
    # links without <inertial> that no joint of their own moves (the world, tool frames) are no
    # news: the suite turns every warning into an error
    frames = robot_xml('<link name="world"/>', *ARM, '<link name="tool0"/>', joint("j0", "fixed", "world", "base"), *TWO,
                       joint("flange", "fixed", "hand", "tool0", xyz="0 0 0.1"))
    assert parse_urdf(frames, filename="frames.urdf").dof == 2


def test_a_joint_that_moves_no_inertia_leaves_forward_dynamics_out(tmp_path):
    path = write(tmp_path, "wrist.urdf", WRIST)
    robot = read_urdf(path)
    d = agree_with_pinocchio(robot, path)
    M = evaluate(d.M, q=[0.3, -0.2, 0.5])
    assert M[2, 2] == 0 and not M[2].any()  # structurally: the pivot is an exact zero
    d = symdyn.derive(robot)
    undefined = d.undefined()  # forward dynamics and the task-space terms need M^-1
    assert set(undefined) == {"forward_dynamics", "forward_dynamics_derivatives", "task_inertia", "task_bias"}
    assert d.defined() == tuple(f for f in symdyn.dynamics.registry.TREE_FUNCTIONS if f not in undefined)
    name = "forward_dynamics"
    message = str(undefined[name])
    assert message.startswith("joint 'wrist': moves no mass or inertia about its axis (it moves hand)")
    with pytest.raises(symdyn.model.robot.Undefined):
        d.program("forward_dynamics")
    from symdyn.export import c, casadi_export, manifest, numpy_code

    (module,) = numpy_code.export(d).values()
    assert "def forward_dynamics" not in module and "def inverse_dynamics" in module
    header = c.export(d)["test_dynamics.h"]
    assert "forward_dynamics" not in header and "test_inverse_dynamics" in header
    assert not any("forward_dynamics" in f for f in casadi_export.export(d))
    data = __import__("json").loads(manifest.manifest(d))
    assert "forward_dynamics" not in data["operations"] and data["omitted"][name] == message


def test_a_gripper_with_mimic_joints_agrees_with_pinocchios_mimic_model(tmp_path):
    path = write(tmp_path, "gripper.urdf", GRIPPER)
    robot = read_urdf(path, tip="fingertip")
    assert [link.joint_name for link in robot.links] == ["j1", "wrist", "sister_joint", "knuckle_joint", "finger_joint"]
    assert [link.joint_name for link in robot.coordinate_links] == ["j1", "wrist", "knuckle_joint"]
    assert robot.dof == 3 and robot.links[2].parent == robot.links[3].parent == 1
    assert robot.mimic == (symdyn.model.robot.Mimic(2, 3, -3, sp.Float(0.3)),
                           symdyn.model.robot.Mimic(4, 3, sp.Float(-1.5), sp.Float(0.2)))
    d = agree_with_pinocchio(robot, path)
    # the constrained system's own identities: V = C qd, Mdot - 2C skew, forward dynamics inverts tau
    d = symdyn.derive(robot)
    rng = np.random.default_rng(2)
    q, qd, qdd = rng.uniform(-1, 1, (3, 3))
    tau = evaluate(d.tau, q=q, qd=qd, qdd=qdd).ravel()
    assert relative_error(evaluate(d["forward_dynamics"], q=q, qd=qd, tau=tau).ravel(), qdd) < 1e-10
    C = evaluate(d.C, q=q, qd=qd)
    assert relative_error(C @ qd, evaluate(d.V, q=q, qd=qd).ravel()) < 1e-12
    h = 1e-6
    Mdot = (evaluate(d.M, q=q + h * qd) - evaluate(d.M, q=q - h * qd)) / (2 * h)
    assert relative_error(Mdot - 2 * C, -(Mdot - 2 * C).T) < 1e-7
    Y, base = d["base_regressor"], d.base_parameters
    assert Y.shape == (3, len(base)) and base.numeric
    values = np.array([float(v) for v in base.values])
    assert relative_error(evaluate(Y, q=q, qd=qd, qdd=qdd) @ values, tau) < 1e-9


def test_the_centroidal_terms_of_mimic_joints_are_pinocchios_carried_by_the_mimic_map(tmp_path):
    """c, J_c and A_G of the gripper with every joint (three mimic joints, multipliers -1.5, -3, 2):
    Pinocchio's centerOfMass, jacobianCenterOfMass and ccrba of its free model at q_links = G q + b,
    the matrices times G (qd_links = G qd); and dc/dt = J_c qd by central differences."""
    path = write(tmp_path, "gripper.urdf", GRIPPER)
    robot = read_urdf(path, all_joints=True)
    assert len(robot.mimic) == 3 and robot.dof == 4
    d = symdyn.derive(robot, [])
    model = pin.buildModelFromUrdf(str(path))
    data = model.createData()
    G, b = (np.array(x.tolist(), dtype=float) for x in robot.mimic_map("q"))
    columns = [model.getJointId(link.joint_name) - 1 for link in robot.links]  # Pinocchio's index of each link's joint
    P = np.zeros((model.nv, len(robot.links)))
    P[columns, range(len(robot.links))] = 1
    rng = np.random.default_rng(4)
    for q, qd in rng.uniform(-1, 1, (3, 2, robot.dof)):
        q_links = P @ (G @ q + b.ravel())
        pin.ccrba(model, data, q_links, np.zeros(model.nv))
        c = evaluate(d["centre_of_mass"], q=q).ravel()
        assert relative_error(c, pin.centerOfMass(model, data, q_links)) < 1e-12
        assert relative_error(evaluate(d["com_jacobian"], q=q), pin.jacobianCenterOfMass(model, data, q_links) @ P @ G) < 1e-12
        assert relative_error(evaluate(d["centroidal_momentum_matrix"], q=q), data.Ag @ P @ G) < 1e-12
        h = 1e-6
        rate = (evaluate(d["centre_of_mass"], q=q + h * qd) - evaluate(d["centre_of_mass"], q=q - h * qd)).ravel() / (2 * h)
        assert relative_error(rate, evaluate(d["com_jacobian"], q=q) @ qd) < 1e-8


def test_a_mimic_joint_below_the_tip_is_refused_with_the_way_on():
    text = robot_xml(*ARM, link("pad"), *TWO, joint("j3", "prismatic", "hand", "pad", extra='<mimic joint="j2"/>'))
    with pytest.raises(ModelError, match="joint 'j3': follows chain joint 'j2' .* hangs below the tip link 'hand'.*--tip"):
        parse_urdf(text, filename="bad.urdf", tip="hand")
    robot = parse_urdf(text, filename="good.urdf")  # the default tip is below it
    assert robot.dof == 2 and robot.mimic == (symdyn.model.robot.Mimic(2, 1),)


BROKEN_MIMIC = robot_xml(*ARM, link("pad", 0.3, (1e-3, 2e-3, 2.5e-3, 0, 0, 0), xyz="0.02 0 0.01"), *TWO,
                         joint("j3", "prismatic", "arm", "pad", xyz="0 0.1 0", axis="1 0 0",
                               extra='<mimic joint="nope" multiplier="2" offset="0.1"/>'))


def loaded_with_warnings(function, *args, **kwargs):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        result = function(*args, **kwargs)
    return result, [str(w.message) for w in caught if issubclass(w.category, ModelWarning)]


@pytest.mark.parametrize("options", [{"tip": "pad"}, {"all_joints": True}])
def test_a_mimic_of_a_missing_joint_is_an_independent_joint_with_one_warning(options, tmp_path):
    """(example-robot-data's alex_psyonic_hands.urdf: the hands' mimic joints name `index_q1` for
    `Left_index_q1`.) Pinocchio's reader takes the joint as independent (its mimic-aware one
    refuses the file); so does symdyn, with one warning naming the file, the joint and the problem."""
    path = write(tmp_path, "hand.urdf", BROKEN_MIMIC)
    robot, messages = loaded_with_warnings(read_urdf, path, **options)
    assert messages == ["hand.urdf: joint 'j3': <mimic> follows joint 'nope', which is not defined: loaded as an "
                        "independent joint (as Pinocchio reads it)"]
    assert not robot.mimic and "j3" in [link.joint_name for link in robot.coordinate_links]
    assert robot.dof == (2 if "tip" in options else 3)
    agree_with_pinocchio(robot, path)
    with pytest.raises(ValueError):
        pin.buildModelFromUrdf(path, mimic=True)


def test_a_mimic_of_a_missing_joint_off_the_chain_is_locked_without_a_warning():
    robot, messages = loaded_with_warnings(parse_urdf, BROKEN_MIMIC, filename="hand.urdf", tip="hand")
    assert robot.dof == 2 and not messages


def test_a_mimic_of_a_mimic_follows_the_independent_leader():
    """Pinocchio refuses such chains; symdyn composes them: q = 2 (-1.5 q_k + 0.2) - 0.1."""
    chained = GRIPPER.replace('<mimic joint="knuckle_joint" multiplier="-3" offset="0.3"/>',
                              '<mimic joint="finger_joint" multiplier="2" offset="-0.1"/>')
    direct = parse_urdf(GRIPPER, filename="g.urdf", tip="fingertip")
    robot = parse_urdf(chained, filename="g.urdf", tip="fingertip")
    assert robot.links == direct.links and robot.mimic[1] == direct.mimic[1]
    assert robot.mimic[0].multiplier == -3 and float(robot.mimic[0].offset) == pytest.approx(0.3, abs=1e-15)


def test_mimic_joints_of_a_locked_joint_lock_with_it_at_their_offset(tmp_path):
    robot = read_urdf(write(tmp_path, "gripper.urdf", GRIPPER), tip="fingertip")
    locked = read_urdf(write(tmp_path, "locked.urdf", GRIPPER.replace('offset="0.9"', 'offset="0"')), tip="fingertip")
    assert float(robot.links[1].mass) == float(locked.links[1].mass)
    assert robot.links[1].com != locked.links[1].com  # the pad turned by 0.9 rad about its joint


def test_a_floating_base_takes_mimic_joints_and_never_mimics():
    """(pr2.urdf, romeo.urdf with --floating --all-joints; against Pinocchio in test_floating.py.)"""
    robot = parse_urdf(GRIPPER, filename="gripper.urdf", tip="fingertip", floating=True)
    fixed = parse_urdf(GRIPPER, filename="gripper.urdf", tip="fingertip")
    assert robot.floating and (robot.nq, robot.nv) == (fixed.dof + 7, fixed.dof + 6)
    shifted = tuple(symdyn.model.robot.Mimic(m.joint + 1, m.leader + 1, m.multiplier, m.offset) for m in fixed.mimic)
    assert robot.mimic == shifted
    with pytest.raises(ModelError, match="a floating joint can neither mimic nor be mimicked"):
        robot.replace(mimic=(symdyn.model.robot.Mimic(1, 0),))


def test_alex_psyonic_hands_loads_its_broken_mimic_joints_as_independent_ones():
    """The real file: eight finger joints name `index_q1` ... for `Left_index_q1` ...; each is one
    warning, an independent joint, as in Pinocchio's model (the sweep compares the dynamics)."""
    path = robot_file("alex_description/urdf/alex_psyonic_hands.urdf")
    robot, messages = loaded_with_warnings(read_urdf, path, all_joints=True, allow_nonphysical=True)
    broken = sorted(m.split("'")[1] for m in messages if "which is not defined" in m)
    assert broken == sorted(f"{side}_{finger}_q2" for side in ("Left", "Right") for finger in ("index", "middle", "ring", "pinky"))
    assert all(m.startswith("alex_psyonic_hands.urdf: joint ") for m in messages if "mimic" in m)
    model = pin.buildModelFromUrdf(str(path))
    assert not robot.mimic and robot.dof == model.nv == 39
    assert [link.joint_name for link in robot.coordinate_links] == [model.names[j] for j in range(1, model.njoints)]


def test_a_negative_mass_is_printed_as_the_file_wrote_it():
    with pytest.raises(ModelError, match=r"negative mass -0\.67332551$"):
        parse_urdf(robot_xml(link("base"), link("arm", -0.67332551), link("hand"), *TWO), filename="bad.urdf")
