"""Trees from URDF files (several tips, every joint) against Pinocchio, the branch-induced sparsity
of M and its L^T D L factorization, and real files with non-physical inertias."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
import sympy as sp

import symdyn
from symdyn.algorithms import forward_dynamics as fd
from symdyn.io import parse_urdf, read_urdf
from symdyn.model.robot import ModelError, ModelWarning

from cli_helpers import run_symdyn
from conftest import evaluate
from pinocchio_urdf import pinocchio_tips, reduced_pinocchio, relative_error, snapped_copy
from urdf_fixtures import joint, link, robot_xml
from urdf_paths import robot_file

pin = pytest.importorskip("pinocchio")

HAND = "allegro_hand_description/urdf/allegro_right_hand.urdf"
HAND_LINKS = ("link_3.0", "link_7.0", "link_11.0", "link_15.0")  # principal moments outside the triangle inequality
TWO_FINGERS = ["link_3.0_tip", "link_15.0_tip"]  # the index finger and the thumb
TALOS = "talos_data/robots/talos_reduced.urdf"
TALOS_ARMS = ["arm_left_7_link", "arm_right_7_link"]  # the torso and both arms: 16 joints


def load(relative, **options) -> symdyn.Robot:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ModelWarning)
        return read_urdf(robot_file(relative), allow_nonphysical=True, **options)


def pinocchio_model(relative, robot, tmp_path):
    """Pinocchio's model of the file (its angles snapped as symdyn snaps them) with the joints off
    the tree locked, and its data."""
    path = snapped_copy(robot_file(relative), tmp_path)
    model = reduced_pinocchio(pin, path, robot)  # asserts the same joints in the same order
    return model, model.createData()


def states(n, count=2, seed=3):
    return np.random.default_rng(seed).uniform(-1.5, 1.5, (count, 3, n))


# -- non-physical inertias -------------------------------------------------------------------------
def test_the_hand_is_refused_by_default_and_the_error_names_the_flag():
    with pytest.raises(ModelError) as error:
        read_urdf(robot_file(HAND), all_joints=True)
    assert "link 'link_3.0'" in str(error.value) and "triangle inequality" in str(error.value)
    assert "--allow-nonphysical" in str(error.value) and "allow_nonphysical=True" in str(error.value)


def test_allow_nonphysical_loads_the_hand_with_one_warning_per_link():
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        robot = read_urdf(robot_file(HAND), all_joints=True, allow_nonphysical=True)
    messages = [str(w.message) for w in caught if issubclass(w.category, ModelWarning)]
    assert sorted(m.split("'")[1] for m in messages) == sorted(HAND_LINKS)  # each once
    assert all("triangle inequality: loaded as given" in m for m in messages)
    assert robot.dof == 16


BAD_ARM = (link("base"), joint("j1", "revolute", "base", "arm"), joint("j2", "revolute", "arm", "hand", "0 0 0.3"))


@pytest.mark.parametrize("arm, error", [
    (link("arm", 1, (0.1, 0.1, 0.3, 0, 0, 0)), None),  # outside the triangle inequality: loaded with a warning
    (link("arm", -1), "negative mass"),
    (link("arm", 1, (0.1, 0.1, -0.05, 0, 0, 0)), "not positive semi-definite"),
])
def test_allow_nonphysical_admits_the_triangle_inequality_only(arm, error):
    text = robot_xml(*BAD_ARM[:1], arm, link("hand"), *BAD_ARM[1:])
    with pytest.raises(ModelError, match="triangle inequality; load it as given" if error is None else error):
        parse_urdf(text, filename="bad.urdf")
    if error is not None:
        with pytest.raises(ModelError, match=error):
            parse_urdf(text, filename="bad.urdf", allow_nonphysical=True)
        return
    with pytest.warns(ModelWarning, match="bad.urdf: link 'arm': principal moments 0.1, 0.1, 0.3 violate"):
        robot = parse_urdf(text, filename="bad.urdf", allow_nonphysical=True)
    assert robot.links[0].inertia[2, 2] == sp.Float(0.3)  # as given
    with pytest.raises(ModelError, match="refused by --strict"):
        parse_urdf(text, filename="bad.urdf", allow_nonphysical=True, strict=True)


def test_the_command_line_flag(tmp_path):
    (tmp_path / "bad.urdf").write_text(robot_xml(link("base"), link("arm", 1, (0.1, 0.1, 0.3, 0, 0, 0)), link("hand"),
                                                 *BAD_ARM[1:]))
    refused = run_symdyn("generate", "bad.urdf", "--target", "numpy", "--out", "out", "--quiet", cwd=tmp_path)
    assert refused.returncode == 2 and "--allow-nonphysical" in refused.stderr and not (tmp_path / "out").exists()
    done = run_symdyn("generate", "bad.urdf", "--allow-nonphysical", "--target", "numpy", "--out", "out", "--quiet",
                      cwd=tmp_path)
    lines = done.stderr.splitlines()
    assert done.returncode == 0 and len(lines) == 1 and lines[0].startswith("symdyn: warning: bad.urdf: link 'arm'")


# -- reading trees ---------------------------------------------------------------------------------
def test_tips_keep_the_paths_in_pinocchios_order_and_lock_the_rest():
    robot = load(HAND, tips=TWO_FINGERS)
    assert [link.joint_name for link in robot.links] == [f"joint_{k}.0" for k in (0, 1, 2, 3, 12, 13, 14, 15)]
    assert robot.parents == (-1, 0, 1, 2, -1, 4, 5, 6)
    assert robot.tool_index == 3 and [(f.name, f.link) for f in robot.frames] == [("link_15.0_tip", 7)]
    every = load(HAND, all_joints=True)
    names = [link.joint_name for link in every.links]
    full = pin.buildModelFromUrdf(str(robot_file(HAND)))
    assert names == list(full.names)[1:]  # depth-first, siblings by joint name, as Pinocchio
    assert load(HAND, tip="link_3.0_tip").dof == 4


def test_the_tips_are_published_by_their_urdf_links_the_tool_frame_stays_tool():
    """A tree's tips and a chain's tip keep their URDF link names (Pinocchio's frame names) for the
    exports; inside symdyn the first is still the frame "tool"; without a tip (--all-joints) it is "tool"."""
    from symdyn.export.context import tip_identifiers

    robot = load(HAND, tips=TWO_FINGERS)
    assert robot.tip_names == tuple(TWO_FINGERS) and robot.tips[0].name == "tool" and robot.frame("tool").link == 3
    assert tip_identifiers(robot) == ["link_3_0_tip", "link_15_0_tip"]  # made identifiers, as the joints are
    assert load(HAND, tip="link_3.0_tip").tip_names == ("link_3.0_tip",)
    assert load(HAND, all_joints=True).tip_names == ("tool",)
    with pytest.raises(ModelError, match="the name is taken"):
        robot.with_frame("link_3.0_tip", 0)


def test_tree_errors_name_the_way_on():
    with pytest.raises(ModelError, match="--tip repeated.*--all-joints"):
        load(HAND)
    with pytest.raises(ModelError, match="given twice"):
        load(HAND, tips=["link_3.0_tip", "link_3.0_tip"])
    with pytest.raises(ModelError, match="'nowhere' is not defined"):
        load(HAND, tips=["link_3.0_tip", "nowhere"])


# -- every term against Pinocchio ------------------------------------------------------------------
def test_two_fingers_agree_with_pinocchio_term_by_term(tmp_path):
    """M, V, G, tau, C, qdd (aba), the energies and, per tip, the pose and the Jacobian."""
    robot = load(HAND, tips=TWO_FINGERS)
    d = symdyn.derive(robot, ["tau", "M", "V", "G", "C", "F", "kinetic_energy", "potential_energy"])
    model, data = pinocchio_model(HAND, robot, tmp_path)
    for q, qd, qdd in states(robot.dof):
        M = pin.crba(model, data, q)
        M = np.triu(M) + np.triu(M, 1).T
        G = pin.computeGeneralizedGravity(model, data, q)
        V = pin.nonLinearEffects(model, data, q, qd) - G
        tau = pin.rnea(model, data, q, qd, qdd)
        C = pin.computeCoriolisMatrix(model, data, q, qd)
        ours = {"M": evaluate(d.M, q=q), "G": evaluate(d.G, q=q).ravel(), "V": evaluate(d.V, q=q, qd=qd).ravel(),
                "tau": evaluate(d.tau, q=q, qd=qd, qdd=qdd).ravel() - evaluate(d.F, qd=qd).ravel(),
                "C": evaluate(d.C, q=q, qd=qd),
                "qdd": evaluate(d["forward_dynamics"], q=q, qd=qd, tau=tau + evaluate(d.F, qd=qd).ravel()).ravel()}
        for key, theirs in (("M", M), ("G", G), ("V", V), ("tau", tau), ("C", C)):
            assert relative_error(ours[key], theirs) < 1e-10, key
        # M ~ 1e-5 kg m^2 against friction ~ 1 N m: adding F to tau and taking it away costs digits
        assert relative_error(ours["qdd"], qdd) < 1e-8
        assert relative_error(ours["tau"], tau + 1e-6) > 1e-10  # the check can fail
        T = float(evaluate(d["kinetic_energy"], q=q, qd=qd).ravel()[0])
        U = float(evaluate(d["potential_energy"], q=q).ravel()[0])
        assert abs(T - pin.computeKineticEnergy(model, data, q, qd)) < 1e-10
        assert abs(U - pin.computePotentialEnergy(model, data, q)) < 1e-10
    # the kinematics of each tip: the tool frame on it
    for frame in robot.named_frames:
        tip = robot.replace(tool_link=frame.link, tool=frame.pose, frames=())
        k = symdyn.derive(tip, ["forward_kinematics", "jacobian"])
        name = "link_3.0_tip" if frame.name == "tool" else frame.name
        fid = model.getFrameId(name)
        for q, _, _ in states(robot.dof):
            pin.framesForwardKinematics(model, data, q)
            assert relative_error(evaluate(k["forward_kinematics"], q=q), data.oMf[fid].homogeneous) < 1e-10
            J = pin.computeFrameJacobian(model, data, q, fid, pin.LOCAL_WORLD_ALIGNED)
            assert relative_error(evaluate(k["jacobian"], q=q), J) < 1e-10


def test_the_first_six_entries_of_f_tip_act_on_the_first_tip():
    robot = load(HAND, tips=TWO_FINGERS)
    d = symdyn.derive(robot, ["tip_wrench", "tool_jacobian"])
    q = states(robot.dof)[0, 0]
    f = np.random.default_rng(1).uniform(-1, 1, 6)
    J = evaluate(d["tool_jacobian"], q=q)
    assert relative_error(evaluate(d["tip_wrench"], q=q, f_tip=np.r_[f, np.zeros(6)]).ravel(), J.T @ f) < 1e-12
    assert np.all(J[:, 4:] == 0)  # the thumb's joints do not move the index finger's tip


@pytest.mark.slow
def test_dual_arm_mass_matrix_skips_the_entries_between_the_arms_and_ltdl_does_not_fill_in(tmp_path):
    """The torso and both arms of Talos: the 2 x 7 x 7 entries of M between the arms are exact
    zeros (no operations); L^T D L keeps them zero, the LDL^T from the root would fill them in."""
    robot = load(TALOS, tips=TALOS_ARMS)
    assert robot.dof == 16 and robot.parents[9] == 1  # the right arm hangs from the torso's second joint
    d = symdyn.derive(robot, ["M", "tau"])
    zeros = [(i, j) for i in range(16) for j in range(16) if d.M.outputs[i * 16 + j] == 0]
    assert len(zeros) == 98 and all((i < 9) != (j < 9) and min(i, j) >= 2 for i, j in zeros)
    qdd = d["forward_dynamics"]
    M = sp.Matrix(16, 16, [sp.Symbol(f"m{i}_{j}") if d.M.outputs[i * 16 + j] != 0 else 0 for i in range(16) for j in range(16)])
    factor = fd.ltdl_factor(M, robot.parents, lambda e, name=None: e)
    assert set(factor.L) == {(i, j) for i in range(16) for j in range(i) if M[i, j] != 0}  # no fill-in
    model, data = pinocchio_model(TALOS, robot, tmp_path)
    F = symdyn.derive(robot, ["F"]).F
    for q, qd, tau in states(16):
        ours = evaluate(qdd, q=q, qd=qd, tau=tau + evaluate(F, qd=qd).ravel()).ravel()  # Pinocchio has no friction
        assert relative_error(ours, pin.aba(model, data, q, qd, tau)) < 1e-10
        M_p = pin.crba(model, data, q)
        assert relative_error(evaluate(d.M, q=q), np.triu(M_p) + np.triu(M_p, 1).T) < 1e-10


@pytest.mark.slow
def test_the_whole_hand_agrees_with_pinocchio_on_every_term(tmp_path):
    """All 16 joints of the Allegro hand: tau, M, V, G, C and the regressor (Pinocchio's
    computeJointTorqueRegressor, reordered); the base regressor times the base values is tau."""
    from casadi_pinocchio_helpers import pinocchio_regressor

    robot = load(HAND, all_joints=True)
    d = symdyn.derive(robot, ["tau", "M", "V", "G", "C", "F", "regressor"])
    model, data = pinocchio_model(HAND, robot, tmp_path)
    assert sum(1 for x in d.M.outputs if x == 0) == 16 * 16 - 4 * 16  # four fingers on a fixed palm
    for q, qd, qdd in states(16):
        M = pin.crba(model, data, q)
        assert relative_error(evaluate(d.M, q=q), np.triu(M) + np.triu(M, 1).T) < 1e-10
        tau = pin.rnea(model, data, q, qd, qdd)
        assert relative_error(evaluate(d.tau, q=q, qd=qd, qdd=qdd).ravel() - evaluate(d.F, qd=qd).ravel(), tau) < 1e-10
        assert relative_error(evaluate(d.C, q=q, qd=qd), pin.computeCoriolisMatrix(model, data, q, qd)) < 1e-10
        Y = evaluate(d["regressor"], q=q, qd=qd, qdd=qdd)
        assert relative_error(Y, pinocchio_regressor(pin, model, data, q, qd, qdd)) < 1e-10
        F = evaluate(d.F, qd=qd).ravel()
        assert relative_error(evaluate(d["forward_dynamics"], q=q, qd=qd, tau=tau + F).ravel(), qdd) < 1e-9
        beta = np.array([float(v) for v in d.base_parameters.values])
        assert relative_error(evaluate(d["base_regressor"], q=q, qd=qd, qdd=qdd) @ beta, tau + F) < 1e-10


# -- description files -----------------------------------------------------------------------------
Y_TREE = """
name = "ytree"
convention = "{convention}"
gravity = [0, -9.81, -3]
{joints}
"""
Y_JOINTS = [  # (name, parent, a, alpha, d, mass, com, inertia): a trunk, two branches, one of them two links long
    ("trunk", "", 0, 0, 0, 2.0, [0.5, 0, 0.1], [0.01, 0.02, 0.025, 0.001, 0, 0]),
    ("left", "trunk", 1.0, 0, 0, 1.0, [0.4, 0.02, 0], [0.011, 0.012, 0.013, 0, 0.001, 0]),
    ("right", "trunk", 1.0, "pi/2", 0.1, 1.5, [0.3, 0.05, 0], [0.02, 0.021, 0.022, 0, 0, 0.002]),
    ("left2", "left", 0.8, 0, 0, 0.5, [0.2, 0, 0], [0.003, 0.004, 0.005, 0, 0, 0]),
]


def y_tree(convention: str, parent_key=True) -> str:
    out = []
    for name, parent, a, alpha, d, m, com, inertia in Y_JOINTS:
        row = f'[[joint]]\nname = "{name}"\na = {a}\nalpha = "{alpha}"\nd = {d}\nmass = {m}\ncom = {com}\ninertia = {inertia}\n'
        out.append(row + (f'parent = "{parent}"\n' if parent and parent_key else ""))
    return Y_TREE.format(convention=convention, joints="\n".join(out))


def y_tree_urdf() -> str:
    """The modified-DH Y tree as a URDF: origin Rx(alpha) Tx(a) Tz(d) = xyz (a, -d sin alpha, d cos alpha), rpy (alpha, 0, 0)."""
    import math

    elements = [link("base")]
    for name, parent, a, alpha, d, m, com, inertia in Y_JOINTS:
        alpha = math.pi / 2 if alpha == "pi/2" else float(alpha)
        elements.append(link(name, m, inertia, xyz=" ".join(map(str, com))))
        xyz = f"{a} {-d * math.sin(alpha)!r} {d * math.cos(alpha)!r}"
        elements.append(joint(f"j_{name}", "revolute", parent or "base", name, xyz=xyz, rpy=f"{alpha!r} 0 0"))
    return robot_xml(*elements).replace('name="test"', 'name="ytree"')


def y_tree_and_pinocchio(tmp_path):
    """The modified-DH Y tree, Pinocchio's model of the same tree as a URDF, and P with
    q_pinocchio = P q (Pinocchio's order is depth-first: trunk, left, left2, right; the file's is
    parents first)."""
    robot = symdyn.io.parse_description(y_tree("mdh"), filename="ytree.toml")
    (tmp_path / "ytree.urdf").write_text(y_tree_urdf())
    model = pin.buildModelFromUrdf(str(tmp_path / "ytree.urdf"))
    model.gravity.linear = np.array([0, -9.81, -3.0])
    P = np.zeros((4, 4))
    for k, link_ in enumerate(robot.links):
        P[list(model.names).index(f"j_{link_.name}") - 1, k] = 1
    return robot, model, model.createData(), P


def test_a_description_file_tree_agrees_with_pinocchio_on_the_same_urdf(tmp_path):
    robot, model, data, P = y_tree_and_pinocchio(tmp_path)
    assert robot.parents == (-1, 0, 0, 1)
    d = symdyn.derive(robot, ["tau", "M", "F"])
    for q, qd, qdd in states(4):
        M = pin.crba(model, data, P @ q)
        assert relative_error(evaluate(d.M, q=q), P.T @ (np.triu(M) + np.triu(M, 1).T) @ P) < 1e-12
        tau = P.T @ pin.rnea(model, data, P @ q, P @ qd, P @ qdd)
        assert relative_error(evaluate(d.tau, q=q, qd=qd, qdd=qdd).ravel(), tau) < 1e-12
    chain = symdyn.io.parse_description(y_tree("mdh", parent_key=False), filename="ytree.toml")
    assert chain.is_chain() and not robot.is_chain()  # without the key, each joint hangs from the previous one


def test_standard_dh_and_screw_trees_place_each_branch_on_its_parent():
    """Standard DH: joint frame {i} is the parent's DH frame turned by q_i (the link poses against
    the hand-chained ^0T_parent Rz(q) Tz(d) Tx(a) Rx(alpha)), and Pinocchio on the same description
    (depth-first order). Screw axes: the modified-DH tree written as home poses M_{p,i} of the
    centre-of-mass frames and space screws has the same M and tau."""
    from symdyn.model import spatial
    from symdyn.check.oracles import pinocchio_terms, to_pinocchio

    robot = symdyn.io.parse_description(y_tree("dh"), filename="ytree.toml")
    poses = symdyn.derive(robot, ["link_poses"])["link_poses"]
    q = states(4)[0, 0]
    T = evaluate(poses, q=q).reshape(4, 4, 4)
    dh = []
    for i, (name, parent, a, alpha, dd, *_rest) in enumerate(Y_JOINTS):
        alpha = np.pi / 2 if alpha == "pi/2" else float(alpha)
        base = dh[[n for n, *_ in Y_JOINTS].index(parent)] if parent else np.eye(4)
        assert np.allclose(T[i], base @ np.array(spatial.transform(spatial.rot_z(q[i])), float)), name
        dh.append(T[i] @ np.array(spatial.trans(0, 0, dd) * spatial.trans(a, 0, 0) * spatial.transform(spatial.rot_x(alpha)), float))
    # Pinocchio wants each subtree contiguous: trunk, left, left2, right
    depth_first = robot.replace(links=tuple(robot.links[i].replace(parent=p) for i, p in zip((0, 1, 3, 2), (-1, 0, 1, 0))))
    d = symdyn.derive(depth_first, ["tau", "M", "F"])
    model = to_pinocchio(depth_first)
    for q, qd, qdd in states(4):
        theirs = pinocchio_terms(model, q, qd, qdd)
        assert relative_error(evaluate(d.M, q=q), theirs["M"]) < 1e-12
        assert relative_error(evaluate(d.tau, q=q, qd=qd, qdd=qdd).ravel(), theirs["tau"]) < 1e-12

    mdh = symdyn.io.parse_description(y_tree("mdh"), filename="ytree.toml")
    home = evaluate(symdyn.derive(mdh, ["link_poses"])["link_poses"], q=np.zeros(4)).reshape(4, 4, 4)
    C = [home[i] @ np.array(spatial.trans(*link_.com), float) for i, link_ in enumerate(mdh.links)]
    M_list = [np.linalg.inv(C[p]) @ C[i] if p >= 0 else C[i] for i, p in enumerate(mdh.parents)]
    M_list.append(np.linalg.inv(C[-1]) @ home[-1])  # the tool frame: the last joint frame
    G_list = [np.block([[np.array(l.inertia.evalf(), float), np.zeros((3, 3))], [np.zeros((3, 3)), float(l.mass) * np.eye(3)]])
              for l in mdh.links]
    S = np.array([np.r_[home[i][:3, 2], -np.cross(home[i][:3, 2], home[i][:3, 3])] for i in range(4)]).T
    screws = symdyn.from_poe(M_list, G_list, S, gravity=(0, -9.81, -3), parents=mdh.parents)
    ours, theirs = symdyn.derive(screws, ["tau", "M"]), symdyn.derive(mdh, ["tau", "M"])
    for q, qd, qdd in states(4):
        assert relative_error(evaluate(ours.M, q=q), evaluate(theirs.M, q=q)) < 1e-12
        assert relative_error(evaluate(ours.tau, q=q, qd=qd, qdd=qdd), evaluate(theirs.tau, q=q, qd=qd, qdd=qdd)) < 1e-12
    with pytest.raises(ModelError, match=r"ytree.toml: joint\[2\].parent: 'nowhere' is not the name of an earlier joint \(trunk\)"):
        symdyn.io.parse_description(y_tree("mdh").replace('parent = "trunk"\n', 'parent = "nowhere"\n'), filename="ytree.toml")
    with pytest.raises(ModelError, match=r"joint\[1\].name: 'base' names the base"):
        symdyn.io.parse_description(y_tree("mdh").replace('name = "trunk"', 'name = "base"'), filename="ytree.toml")


def test_the_bundled_dual_arm_is_a_tree_that_agrees_with_pinocchio():
    from symdyn.check.oracles import pinocchio_terms, to_pinocchio

    robot = symdyn.load("dual_puma560")
    assert robot.parents == (-1, 0, 1, 2, 3, 4, -1, 6, 7, 8, 9, 10) and robot.tool_index == 5
    assert [link.joint_name for link in robot.links][5:7] == ["left_joint6", "right_joint1"]
    d = symdyn.derive(robot, ["M", "tau", "F"])
    zeros = {(i, j) for i in range(12) for j in range(12) if d.M.outputs[i * 12 + j] == 0}
    assert {(i, j) for i in range(6) for j in range(6, 12)} <= zeros and len(zeros) == 80
    model = to_pinocchio(robot, armature=True)
    data = model.createData()
    for q, qd, tau in states(12):
        theirs = pinocchio_terms(model, q, qd, np.zeros(12))
        assert relative_error(evaluate(d.M, q=q), theirs["M"]) < 1e-12
        ours = evaluate(d["forward_dynamics"], q=q, qd=qd, tau=tau + evaluate(d.F, qd=qd).ravel()).ravel()
        assert relative_error(ours, pin.aba(model, data, q, qd, tau)) < 1e-10


# -- one tip wrench per tip ------------------------------------------------------------------------
DUAL_TIPS = ["tool", "right_tool"]


def dual_arm_tips():
    """The bundled dual arm derived for its tip terms, and Pinocchio's model of it (its frames)."""
    from symdyn.check.oracles import to_pinocchio

    robot = symdyn.load("dual_puma560")
    return robot, symdyn.derive(robot, ["tau", "F", "tip_jacobians", "tip_poses"]), to_pinocchio(robot, armature=True)


def check_tips(module, model, frames, q, qd, qdd, f, config=None):
    """tip_wrench, the tip Jacobians and poses, and inverse dynamics with f_tip of `module` (the
    NumPy module or the compiled C) against Pinocchio at `config` (q unless given)."""
    config = q if config is None else config
    theirs = pinocchio_tips(pin, model, config, frames, f)
    assert relative_error(module.tip_wrench(q, f), theirs["tau_tip"]) < 1e-10
    assert relative_error(module.tip_wrench(q, f), theirs["tau_tip"] + 1e-6) > 1e-10  # the check can fail
    assert relative_error(module.tip_jacobians(q), theirs["J"]) < 1e-10
    assert relative_error(module.tip_poses(q), theirs["T"]) < 1e-10
    ours = module.inverse_dynamics(q, qd, qdd, f) - module.friction(qd)
    rnea = pin.rnea(model, model.createData(), config, qd, qdd, theirs["fext"])
    assert relative_error(ours, rnea) < 1e-10
    assert relative_error(ours - module.tip_wrench(q, f), pin.rnea(model, model.createData(), config, qd, qdd)) < 1e-10


def test_the_dual_arm_takes_one_tip_wrench_per_arm_and_agrees_with_pinocchio():
    """f_tip = (f_left, f_right), each in its arm's tool frame: tip_wrench = J_l^T f_l + J_r^T f_r
    (getFrameJacobian LOCAL), inverse dynamics with f_tip = rnea with the external forces, and the
    tip Jacobians and poses, in the NumPy module."""
    robot, d, model = dual_arm_tips()
    assert [f.name for f in robot.tips] == DUAL_TIPS and len(d.f_tip) == 12
    assert d["tip_wrench"].shape == (12, 1) and d["tip_jacobians"].shape == (12, 12) and d["tip_poses"].shape == (8, 4)
    module = d.numpy()
    for q, qd, qdd in states(12):
        f = np.random.default_rng(int(q[0] * 1e6) % 1000).uniform(-5, 5, 12)
        check_tips(module, model, DUAL_TIPS, q, qd, qdd, f)
        left = np.r_[f[:6], np.zeros(6)]
        assert np.all(module.tip_wrench(q, left)[6:] == 0)  # the left tool's wrench does not reach the right arm
    with pytest.raises(ValueError, match=r"f_tip must have shape \(\.\.\., 12\)"):
        module.tip_wrench(q, f[:6])


def test_every_target_takes_six_entries_of_f_tip_per_tip():
    """The dual arm's f_tip has 12 entries in C, C++, MATLAB, NumPy and CasADi (the CasADi
    tip_wrench equal to the NumPy one), the headers say the tip order; a wrong size is refused."""
    from symdyn.algorithms import rnea
    from symdyn.export import c, casadi_export, cpp, matlab

    robot = symdyn.load("dual_puma560")
    d = symdyn.derive(robot, ["tip_wrench"])
    header = c.export(d)["dual_puma560_dynamics.h"]
    assert "f_tip[12]: tip wrenches, 6 per tip in the order tool, right_tool" in header
    assert "the first six the tool's, on left_link6; then" in " ".join(header.replace(" * ", " ").split())
    assert "Eigen::Matrix<Scalar, 12, 1>& f_tip" in cpp.export(d)["dual_puma560_dynamics.hpp"]
    assert "symdyn_samples(f_tip, 12, 'f_tip')" in matlab.export(d)["dual_puma560_tip_wrench.m"]
    f = casadi_export.to_casadi(d)["tip_wrench"]
    assert f.size_in(1) == (12, 1)
    q, w = states(12)[0, 0], np.random.default_rng(2).uniform(-1, 1, 12)
    assert relative_error(np.array(f(q, w)).ravel(), d.numpy().tip_wrench(q, w)) < 1e-12
    with pytest.raises(ValueError, match=r"f_tip takes 6 entries per tip \(2 tips\), got 6"):
        rnea.tip_wrenches(robot, w[:6])


def test_every_target_publishes_the_tip_order(tmp_path):
    """The dual arm's tips, tool then right_tool, in the order of f_tip: NumPy and CasADi `TIPS`,
    the C tip enum and `<PREFIX>_TIP_NAMES` (compiled and run), C++ `tip::` and `tip_names`,
    MATLAB's tip order line and the manifest's "tips"; one tip is published too (planar2r)."""
    import json

    from codegen_helpers import c_tip_names, load_module

    from symdyn.export import c, casadi_export, cpp, matlab, numpy_code
    from symdyn.export.manifest import manifest

    d = symdyn.derive(symdyn.load("dual_puma560"), ["tip_wrench"])
    assert load_module(numpy_code.export(d)).TIPS == tuple(DUAL_TIPS)
    casadi_module = {}
    exec(casadi_export.export(d)["dual_puma560_casadi.py"], casadi_module)
    assert casadi_module["TIPS"] == tuple(DUAL_TIPS)
    files = c.export(d)
    assert c_tip_names(files, "dual_puma560", ["DUAL_PUMA560_TIP_RIGHT_TOOL", "DUAL_PUMA560_TIP_TOOL"], tmp_path) == ["right_tool", "tool"]
    header = cpp.export(d)["dual_puma560_dynamics.hpp"]
    assert 'tip_names{{"tool", "right_tool"}}' in header and "inline constexpr int right_tool = 1;" in header
    assert "%   Tip order (f_tip, 6 entries each; the stacked tip poses and Jacobians): tool, right_tool." in matlab.export(d)["dual_puma560_tip_wrench.m"]
    assert json.loads(manifest(d))["tips"] == DUAL_TIPS
    one = symdyn.derive(symdyn.load("planar2r"), ["tip_wrench"])
    assert load_module(numpy_code.export(one)).TIPS == ("tool",)
    assert '#define PLANAR2R_TIP_NAMES { "tool" }' in c.export(one)["planar2r_dynamics.h"]


def test_a_chain_has_one_tip_whose_terms_are_the_tools():
    """One tip: f_tip keeps its six entries, tip_jacobians is tool_jacobian and tip_poses the tool
    pose, entry by entry, and no header speaks of several tips."""
    from symdyn.export import c

    robot = symdyn.load("planar2r")
    d = symdyn.derive(robot, ["tip_wrench", "tip_jacobians", "tip_poses", "tool_jacobian", "forward_kinematics"])
    assert len(robot.tips) == 1 and len(d.f_tip) == 6 and d["tip_wrench"].doc == symdyn.dynamics.registry.term("tip_wrench").description
    for tip, tool in (("tip_jacobians", "tool_jacobian"), ("tip_poses", "forward_kinematics")):
        assert d[tip].shape == d[tool].shape and d[tip].assignments == d[tool].assignments
        assert d[tip].outputs == d[tool].outputs
    header = c.export(d)["planar2r_dynamics.h"]
    assert "f_tip[6]" in header and "six per tip" not in header


def test_a_named_frame_on_a_chain_is_a_tip_in_both_recursions():
    """A frame added to a chain takes its own wrench: Craig's recursion and Modern Robotics' give
    the same sum_k J_k^T f_k, which the tip Jacobians give too."""
    from symdyn.model import spatial

    robot = symdyn.load("planar2r").with_frame("elbow", 0, spatial.trans(0.2, 0.1, 0) * spatial.transform(spatial.rot_z(0.4)))
    craig = symdyn.derive(robot, ["tip_wrench", "tip_jacobians"])
    mr = symdyn.derive(robot, ["tip_wrench"], method="modern_robotics")
    values = {"l1": 0.9, "l2": 0.6, "m1": 1.3, "m2": 0.7, "g": 9.81}
    p = [values[s.name] for s in craig.parameters]
    q, f = np.array([0.3, -0.7]), np.random.default_rng(3).uniform(-1, 1, 12)
    ours = evaluate(craig["tip_wrench"], q=q, f_tip=f, p=p).ravel()
    assert relative_error(evaluate(mr["tip_wrench"], q=q, f_tip=f, p=p).ravel(), ours) < 1e-12
    assert relative_error(evaluate(craig["tip_jacobians"], q=q, p=p).T @ f, ours) < 1e-12
    assert abs(ours[1] - evaluate(craig["tip_wrench"], q=q, f_tip=np.r_[f[:6], np.zeros(6)], p=p).ravel()[1]) < 1e-15


@pytest.mark.slow
def test_the_dual_arm_tip_wrenches_in_compiled_c_and_forward_dynamics():
    """The same in the compiled C, and forward dynamics with f_tip against aba with the external forces."""
    robot, d, model = dual_arm_tips()
    for q, qd, qdd in states(12):
        f = np.random.default_rng(5).uniform(-5, 5, 12)
        check_tips(d.compiled(), model, DUAL_TIPS, q, qd, qdd, f)
    full = symdyn.derive(robot, ["forward_dynamics", "F"]).numpy()
    for q, qd, tau in states(12, seed=4):
        f = np.random.default_rng(6).uniform(-5, 5, 12)
        fext = pinocchio_tips(pin, model, q, DUAL_TIPS, f)["fext"]
        ours = full.forward_dynamics(q, qd, tau + full.friction(qd), f)
        assert relative_error(ours, pin.aba(model, model.createData(), q, qd, tau, fext)) < 1e-10


@pytest.mark.slow
def test_every_example_robot_data_file_as_a_tree_has_pinocchios_joint_order():
    """--all-joints on every URDF that example-robot-data ships: it loads with exactly Pinocchio's
    joints in Pinocchio's order (mimic joints included, as Pinocchio reads them without its mimic
    model), or is refused with a ModelError (a broken mimic reference, no moving joints, an
    empty stub, a tensor that is not positive semi-definite)."""
    from urdf_paths import robots_dir

    loaded, refused = 0, []
    for path in sorted(robots_dir().rglob("*.urdf")):
        try:
            robot = load(path.relative_to(robots_dir()).as_posix(), all_joints=True)
        except ModelError as exc:
            refused.append(str(exc).split(":")[0])
            continue
        model = pin.buildModelFromUrdf(str(path))
        assert [link.joint_name for link in robot.links] == list(model.names)[1:], path.name
        loaded += 1
    assert loaded >= 60 and len(refused) <= 6, (loaded, refused)


def test_derivatives_on_a_tree_solve_with_its_ltdl_and_agree_with_pinocchio(tmp_path):
    """forward_dynamics_derivatives on a tree with a moving trunk (the L^T D L of M, not the
    dense LDL^T) against computeRNEADerivatives and computeABADerivatives."""
    robot, model, data, P = y_tree_and_pinocchio(tmp_path)
    d = symdyn.derive(robot, ["inverse_dynamics_derivatives", "forward_dynamics_derivatives"])
    n = robot.dof
    for q, qd, qdd in states(n):
        dq, dv, _ = pin.computeRNEADerivatives(model, data, P @ q, P @ qd, P @ qdd)
        ours = evaluate(d["inverse_dynamics_derivatives"], q=q, qd=qd, qdd=qdd)
        assert relative_error(ours, np.hstack([P.T @ dq @ P, P.T @ dv @ P])) < 1e-10
        tau = pin.rnea(model, data, P @ q, P @ qd, P @ qdd)
        aq, av, Minv = pin.computeABADerivatives(model, data, P @ q, P @ qd, tau)
        Minv = np.triu(Minv) + np.triu(Minv, 1).T
        ours = evaluate(d["forward_dynamics_derivatives"], q=q, qd=qd, tau=P.T @ tau)
        theirs = np.hstack([P.T @ aq @ P, P.T @ av @ P, P.T @ Minv @ P])
        assert relative_error(ours, theirs) < 1e-9
        assert relative_error(ours, theirs + 1e-6) > 1e-9  # the check can fail
