"""Floating bases (Pinocchio's free-flyer): q = (p, quaternion x y z w, joints), v = (linear, angular
velocity in the base frame, joints), against Pinocchio on a synthesized biped and on legged robots of
example-robot-data (joints matched by name), in Python, NumPy and compiled C; what is left out."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from cli_helpers import run_symdyn
from conftest import evaluate
from pinocchio_urdf import pinocchio_tips, relative_error
from urdf_fixtures import joint, link, robot_xml
from urdf_paths import robot_file

import symdyn
from symdyn.io import parse_description, parse_urdf, read_urdf
from symdyn.model import ModelError, ModelWarning

pin = pytest.importorskip("pinocchio")

# a small biped: a base with a fixed battery (merged into the floating body), two legs of a revolute
# hip and a prismatic knee, and a revolute hip-knee on the other side, in name order (Pinocchio's)
BIPED = robot_xml(
    link("base", 3.0, (0.1, 0.12, 0.15, 0.01, -0.003, 0.002), xyz="0.01 0.02 -0.03", rpy="0.1 0.2 0.3"),
    link("battery", 0.5, (0.01, 0.01, 0.02, 0, 0, 0), xyz="0 0 0.05"),
    link("l_thigh", 1.0, (0.01, 0.02, 0.025, 0.001, 0, 0), xyz="0.1 0 0.02"),
    link("l_shin", 0.7, (0.011, 0.012, 0.013, 0, 0, 0.001), xyz="0 0.15 0"),
    link("r_thigh", 0.9, (0.02, 0.02, 0.01, 0, 0.001, 0), xyz="0 0 -0.1"),
    link("r_shin", 0.6, (0.01, 0.011, 0.012, 0, 0, 0), xyz="0 0 -0.12"),
    joint("battery_mount", "fixed", "base", "battery", xyz="0 0.1 0", rpy="0 0 0.5"),
    joint("l_hip", "revolute", "base", "l_thigh", xyz="0.2 0.1 -0.1", rpy="0 0.3 0", axis="0 1 0"),
    joint("l_knee", "prismatic", "l_thigh", "l_shin", xyz="0.3 0.05 0", rpy="0.2 0 0", axis="1 0 0"),
    joint("r_hip", "revolute", "base", "r_thigh", xyz="0.2 -0.1 -0.1", axis="1 0 0"),
    joint("r_knee", "revolute", "r_thigh", "r_shin", xyz="0 0 -0.3", axis="0 1 0"),
)
SOLO = "solo_description/robots/solo12.urdf"
ANYMAL = "anymal_b_simple_description/robots/anymal.urdf"
TALOS = "talos_data/robots/talos_reduced.urdf"


def pinocchio_free_flyer(path):
    model = pin.buildModelFromUrdf(str(path), pin.JointModelFreeFlyer())
    return model, model.createData()


def random_state(model, seed=7):
    """q with a normalized random quaternion and joints in (-1.5, 1.5); v, a, tau in (-1, 1)."""
    rng = np.random.default_rng(seed)
    quaternion = rng.normal(size=4)
    q = np.concatenate([rng.uniform(-1, 1, 3), quaternion / np.linalg.norm(quaternion), rng.uniform(-1.5, 1.5, model.nq - 7)])
    v, a, tau = (rng.uniform(-1, 1, model.nv) for _ in range(3))
    return q, v, a, tau


def pinocchio_terms(model, data, q, v, a, tau) -> dict:
    M = pin.crba(model, data, q)
    G = pin.computeGeneralizedGravity(model, data, q).copy()
    return {
        "M": np.triu(M) + np.triu(M, 1).T,
        "G": G,
        "V": pin.nonLinearEffects(model, data, q, v) - G,
        "tau": pin.rnea(model, data, q, v, a).copy(),
        "qdd": pin.aba(model, data, q, v, tau).copy(),
    }


def symdyn_terms(dynamics, q, v, a, tau) -> dict:
    """symdyn's terms without the joint friction F(qd) of the URDF's <dynamics> (Pinocchio has none)."""
    F = evaluate(dynamics.F, qd=v).ravel()
    return {
        "M": evaluate(dynamics.M, q=q),
        "G": evaluate(dynamics.G, q=q).ravel(),
        "V": evaluate(dynamics.V, q=q, qd=v).ravel(),
        "tau": evaluate(dynamics.tau, q=q, qd=v, qdd=a).ravel() - F,
        "qdd": evaluate(dynamics.program("forward_dynamics"), q=q, qd=v, tau=tau + F).ravel(),
    }


def compare_with_pinocchio(robot, path, seeds=(7, 8)):
    """M, V, G, tau and forward dynamics of `robot` (read from `path` with floating=True) against
    Pinocchio's free-flyer model of the same file, joints matched by name, to 1e-10."""
    model, data = pinocchio_free_flyer(path)
    assert [model.names[i] for i in range(1, model.njoints)] == [link.joint_name for link in robot.links]
    assert (robot.nq, robot.nv) == (model.nq, model.nv)
    dynamics = symdyn.derive(robot, ["M", "V", "G", "F", "tau", "qdd"])
    for seed in seeds:
        q, v, a, tau = random_state(model, seed)
        expected = pinocchio_terms(model, data, q, v, a, tau)
        got = symdyn_terms(dynamics, q, v, a, tau)
        for name in expected:
            assert relative_error(got[name], expected[name]) < 1e-10, (name, seed)
    return dynamics


def biped(tmp_path):
    path = tmp_path / "biped.urdf"
    path.write_text(BIPED)
    return path, read_urdf(path, floating=True, all_joints=True)


# -- the model -------------------------------------------------------------------------------------
def test_the_free_flyer_sizes_and_symbols(tmp_path):
    _, robot = biped(tmp_path)
    assert robot.floating and robot.links[0].name == "base" and robot.links[0].joint_name == "root_joint"
    assert (robot.dof, robot.nq, robot.nv) == (5, 11, 10)
    q, qd, qdd = robot.joint_symbols()
    assert (len(q), len(qd), len(qdd)) == (11, 10, 10)
    assert robot.v_parents == (-1, 0, 1, 2, 3, 4, 5, 6, 5, 8)  # the base's six a chain, then the two legs
    assert float(robot.links[0].mass) == pytest.approx(3.5)  # the battery is merged into the floating body
    fixed = read_urdf(tmp_path / "biped.urdf", all_joints=True)
    assert not fixed.floating and fixed.nq == fixed.nv == fixed.dof == 4


def test_only_the_root_may_float():
    robot = symdyn.load("planar2r")
    with pytest.raises(ModelError, match="already has a floating base"):
        robot.floating_base().floating_base()
    links = robot.floating_base().links
    with pytest.raises(ModelError, match="only the root link"):
        robot.replace(links=(links[1].replace(parent=-1), links[0].replace(parent=0), links[2]))


# -- against Pinocchio -----------------------------------------------------------------------------
def test_a_floating_biped_matches_pinocchio(tmp_path):
    path, robot = biped(tmp_path)
    compare_with_pinocchio(robot, path)


def test_to_pinocchio_builds_a_free_flyer_root_that_matches_the_urdf_model(tmp_path):
    """symdyn.oracles.to_pinocchio of a floating robot (what bench/bench_c.py hands to its C++
    harness): a JointModelFreeFlyer root, armature of size nv, and the URDF model's rnea and crba."""
    from symdyn.oracles import to_pinocchio

    path, robot = biped(tmp_path)
    ours, (model, data) = to_pinocchio(robot, armature=True), pinocchio_free_flyer(path)
    assert ours.joints[1].shortname() == "JointModelFreeFlyer" and (ours.nq, ours.nv) == (model.nq, model.nv)
    assert len(ours.armature) == robot.nv
    q, v, a, _ = random_state(model, 4)
    mine = ours.createData()
    assert relative_error(pin.rnea(ours, mine, q, v, a), pin.rnea(model, data, q, v, a)) < 1e-12
    assert relative_error(pin.crba(ours, mine, q), pin.crba(model, data, q)) < 1e-12


def test_free_fall_and_the_net_wrench_on_the_base(tmp_path):
    """G's base rows are the weight in the base frame (force m R^T g... with the sign of a joint
    force: -m R^T g), and the robot falls freely: tau(q, v, qdd(q, v, 0)) = 0."""
    path, robot = biped(tmp_path)
    dynamics = symdyn.derive(robot, ["M", "G", "tau", "qdd"])
    model, _ = pinocchio_free_flyer(path)
    q, v, _, _ = random_state(model, 3)
    R = pin.Quaternion(q[3:7]).toRotationMatrix()
    total = sum(float(link.mass) for link in robot.links)
    G = evaluate(dynamics.G, q=q).ravel()
    assert np.allclose(G[:3], -total * R.T @ np.array([0, 0, -9.81]), atol=1e-12)
    qdd = evaluate(dynamics.program("forward_dynamics"), q=q, qd=v, tau=np.zeros(robot.nv)).ravel()
    assert np.abs(evaluate(dynamics.tau, q=q, qd=v, qdd=qdd)).max() < 1e-10


def test_generated_c_and_numpy_take_q_of_size_nq(tmp_path):
    path, robot = biped(tmp_path)
    dynamics = symdyn.derive(robot)
    model, data = pinocchio_free_flyer(path)
    q, v, a, tau = random_state(model, 5)
    expected = pinocchio_terms(model, data, q, v, a, tau)
    pin.framesForwardKinematics(model, data, q)
    for module in (dynamics.numpy(), dynamics.compiled()):
        assert module.DOF == robot.nv and module.NQ == robot.nq
        assert relative_error(module.mass_matrix(q), expected["M"]) < 1e-10
        assert relative_error(module.inverse_dynamics(q, v, a), expected["tau"]) < 1e-10
        assert relative_error(module.forward_dynamics(q, v, tau), expected["qdd"]) < 1e-10
        assert abs(module.kinetic_energy(q, v) - pin.computeKineticEnergy(model, data, q, v)) < 1e-10
        assert abs(module.potential_energy(q) - pin.computePotentialEnergy(model, data, q)) < 1e-10
        with pytest.raises(ValueError):
            module.mass_matrix(q[:robot.nv])


@pytest.mark.slow
def test_solo12_on_a_free_flyer_matches_pinocchio():
    path = robot_file(SOLO)
    compare_with_pinocchio(read_urdf(path, floating=True, all_joints=True), path)


def test_the_bundled_solo12_is_the_example_robot_data_file():
    """The bundled quadruped is the URDF's numbers as they are (the file above agrees with
    Pinocchio): the same model hash as the file read with the same options; and it floats."""
    from symdyn.export.manifest import model_hash
    from symdyn.robots import solo12

    bundled = symdyn.load("solo12")
    from_file = read_urdf(robot_file(SOLO), tips=solo12.FEET, floating=True)
    assert model_hash(bundled) == model_hash(from_file.replace(name="solo12"))
    assert (bundled.nq, bundled.nv, bundled.floating) == (19, 18, True)
    assert [f.name for f in bundled.frames] == ["FR_FOOT", "HL_FOOT", "HR_FOOT"]


def load_nonphysical(path):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ModelWarning)
        return read_urdf(path, floating=True, all_joints=True, allow_nonphysical=True)


@pytest.mark.slow
def test_anymal_on_a_free_flyer_matches_pinocchio():
    """ANYmal's root link `base` carries a placeholder inertia (1e-6 in every entry, outside the
    triangle inequality): refused unless allowed, as for fixed bases."""
    path = robot_file(ANYMAL)
    with pytest.raises(ModelError, match="link 'base'.*allow_nonphysical"):
        read_urdf(path, floating=True, all_joints=True)
    compare_with_pinocchio(load_nonphysical(path), path, seeds=(7,))


@pytest.mark.slow
def test_talos_on_a_free_flyer_matches_pinocchio():
    path = robot_file(TALOS)
    compare_with_pinocchio(load_nonphysical(path), path, seeds=(7,))


# -- what is left out, the other readers, the command line ------------------------------------------
def test_terms_not_yet_on_a_free_flyer_are_left_out_not_crashed(tmp_path):
    _, robot = biped(tmp_path)
    dynamics = symdyn.derive(robot)
    missing = dynamics.undefined()
    assert {"regressor", "coriolis_matrix", "task_inertia"} <= set(missing)
    assert all("floating base" in str(exc) for exc in missing.values())
    assert {"inverse_dynamics", "mass_matrix", "forward_dynamics", "forward_kinematics",
            "jacobian", "jacobian_dot_qd"} <= set(dynamics.defined())
    with pytest.raises(ModelError, match="floating base"):
        symdyn.derive(robot, ["M"], parameters="base")


def test_description_files_and_bundled_robots_float():
    text = 'convention = "mdh"\nbase = "floating"\n[[joint]]\nmass = 1\ncom = [0.1, 0, 0]\n[[joint]]\na = 0.5\nmass = 1\n'
    robot = parse_description(text, filename="arm.toml")
    assert robot.floating and (robot.nq, robot.nv) == (9, 8)
    with pytest.raises(ModelError, match=r"arm.toml: base: expected 'fixed' or 'floating'"):
        parse_description(text.replace('"floating"', '"free"'), filename="arm.toml")
    assert symdyn.load("planar2r", floating=True).nv == 8
    assert not parse_urdf(BIPED, all_joints=True).floating


def test_the_command_line_floats_and_documents_the_sizes(tmp_path):
    (tmp_path / "biped.urdf").write_text(BIPED)
    result = run_symdyn("generate", "biped.urdf", "--all-joints", "--floating", "--target", "c", "-o", "out", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    header = (tmp_path / "out" / "test_dynamics.h").read_text()
    assert "TEST_NQ = 11" in header and "TEST_DOF = 10" in header and "q[11]: configuration" in header
    assert "floating base: not available yet" in result.stderr and result.stderr.count("\n") == 1


def test_check_compares_with_pinocchio_and_simulate_refuses(tmp_path):
    (tmp_path / "biped.urdf").write_text(BIPED)
    result = run_symdyn("check", "biped.urdf", "--all-joints", "--floating", "--samples", "5", cwd=tmp_path)
    assert result.returncode == 0, result.stdout + result.stderr
    assert "PASS  Pinocchio tau (free-flyer, on the URDF)" in result.stdout and "FAIL" not in result.stdout
    result = run_symdyn("simulate", "biped.urdf", "--all-joints", "--floating", "--duration", "0.1", cwd=tmp_path)
    assert result.returncode == 2 and result.stderr.count("\n") == 1
    assert "biped.urdf: symdyn simulate does not handle a floating base yet" in result.stderr


def test_symbolic_parameters_on_a_floating_base():
    """--symbolic-inertia and --symbolic-lengths on a floating base (the free body is link 1): the
    model stays floating and tau = M qdd + V + G + F holds on random parameter values."""
    from symdyn.builders import symbolic_lengths

    robot = symbolic_lengths(symdyn.load("planar2r", floating=True).with_symbolic_inertia())
    assert robot.floating and {"l1", "MX1", "ZZ1", "m3"} <= {s.name for s in robot.parameters()}
    dynamics = symdyn.derive(robot, ["M", "V", "G", "F", "tau"])
    rng = np.random.default_rng(2)
    p = rng.uniform(0.5, 1.5, len(dynamics.parameters))
    model_q = np.concatenate([rng.uniform(-1, 1, 3), [0.5, 0.5, 0.5, 0.5], rng.uniform(-1, 1, 2)])
    v, a = rng.uniform(-1, 1, (2, robot.nv))
    M = evaluate(dynamics.M, q=model_q, p=p)
    rest = sum(evaluate(dynamics[t], q=model_q, qd=v, p=p).ravel() for t in ("V",)) + evaluate(dynamics.G, q=model_q, p=p).ravel()
    rest += evaluate(dynamics.F, qd=v, p=p).ravel()
    assert np.allclose(M @ a + rest, evaluate(dynamics.tau, q=model_q, qd=v, qdd=a, p=p).ravel(), atol=1e-12)


@pytest.mark.parametrize("floating", [True, False])
def test_centre_of_mass_its_jacobian_and_the_centroidal_momentum_matrix(tmp_path, floating):
    """c(q), J_c(q) and A_G(q) (Orin & Goswami 2013) against Pinocchio's centerOfMass,
    jacobianCenterOfMass and ccrba, on the biped floating and fixed (built on request, not exported)."""
    path = tmp_path / "biped.urdf"
    path.write_text(BIPED)
    robot = read_urdf(path, floating=floating, all_joints=True)
    dynamics = symdyn.derive(robot, ["M"])
    model = pin.buildModelFromUrdf(str(path), pin.JointModelFreeFlyer()) if floating else pin.buildModelFromUrdf(str(path))
    data = model.createData()
    for seed in (1, 2):
        rng = np.random.default_rng(seed)
        q = random_state(model, seed)[0] if floating else rng.uniform(-1.5, 1.5, model.nq)
        v = rng.uniform(-1, 1, model.nv)
        assert relative_error(evaluate(dynamics.program("centre_of_mass"), q=q).ravel(), pin.centerOfMass(model, data, q)) < 1e-12
        assert relative_error(evaluate(dynamics.program("com_jacobian"), q=q), pin.jacobianCenterOfMass(model, data, q)) < 1e-12
        assert relative_error(evaluate(dynamics.program("centroidal_momentum_matrix"), q=q), pin.ccrba(model, data, q, v)) < 1e-12
    assert "centre_of_mass" not in dynamics.defined()  # not a function of the code targets (yet)


def test_casadi_functions_take_q_of_size_nq(tmp_path):
    import importlib.util

    from symdyn.export.casadi_export import export

    path, robot = biped(tmp_path)
    dynamics = symdyn.derive(robot, ["tau", "M"])
    files = export(dynamics)
    module_name = next(name for name in files if name.endswith(".py"))
    (tmp_path / module_name).write_text(files[module_name])
    spec = importlib.util.spec_from_file_location(module_name[:-3], tmp_path / module_name)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    functions = module.functions()
    assert module.NQ == robot.nq and functions["inverse_dynamics"].size_in(0) == (robot.nq, 1)
    model, data = pinocchio_free_flyer(path)
    q, v, a, _ = random_state(model, 4)
    tau = np.array(functions["inverse_dynamics"](q, v, a, np.zeros(6))).ravel()  # the biped has no friction
    assert relative_error(tau, pin.rnea(model, data, q, v, a)) < 1e-10


def test_the_tool_jacobians_of_a_floating_foot_match_pinocchio(tmp_path):
    """J (LOCAL_WORLD_ALIGNED), J_tool (LOCAL) and Jdot qd (the classical acceleration at a = 0) of
    a foot of the floating biped: six base columns, then the joints (the contact Jacobian)."""
    path = tmp_path / "biped.urdf"
    path.write_text(BIPED)
    robot = read_urdf(path, floating=True, tips=["l_shin", "r_shin"])
    model, data = pinocchio_free_flyer(path)
    assert [model.names[i] for i in range(1, model.njoints)] == [link.joint_name for link in robot.links]
    d = symdyn.derive(robot, ["jacobian", "tool_jacobian", "jacobian_dot_qd", "forward_kinematics"])
    frame = model.getFrameId("l_shin")
    for seed in (3, 4):
        q, v, _, _ = random_state(model, seed)
        pin.forwardKinematics(model, data, q, v, np.zeros(model.nv))
        pin.updateFramePlacements(model, data)
        assert relative_error(evaluate(d["forward_kinematics"], q=q), data.oMf[frame].homogeneous) < 1e-10
        J = pin.computeFrameJacobian(model, data, q, frame, pin.LOCAL_WORLD_ALIGNED)
        assert relative_error(evaluate(d["jacobian"], q=q), J) < 1e-10
        assert relative_error(evaluate(d["jacobian"], q=q), J + 1e-6) > 1e-10  # the check can fail
        J_local = pin.computeFrameJacobian(model, data, q, frame, pin.LOCAL)
        assert relative_error(evaluate(d["tool_jacobian"], q=q), J_local) < 1e-10
        pin.forwardKinematics(model, data, q, v, np.zeros(model.nv))
        a = pin.getFrameClassicalAcceleration(model, data, frame, pin.LOCAL_WORLD_ALIGNED)
        assert relative_error(evaluate(d["jacobian_dot_qd"], q=q, qd=v).ravel(), a.vector) < 1e-10


# -- the feet: one wrench per foot, the contact Jacobians -------------------------------------------
def solo_feet():
    """The bundled Solo-12 derived for its tip terms, and Pinocchio's free-flyer model of the file."""
    from symdyn.robots import solo12

    robot = symdyn.load("solo12")
    assert [f.name for f in robot.tips][1:] == list(solo12.FEET[1:]) and robot.tips[0].name == "tool"
    return robot, symdyn.derive(robot, ["tau", "F", "tip_jacobians", "tip_poses"]), solo12.FEET


def check_feet(module, model, feet, seed):
    """tip_wrench = sum_k J_k^T f_k over the four feet (getFrameJacobian LOCAL: six base columns,
    then the joints), the contact Jacobians and the feet's poses, and inverse dynamics with one
    wrench per foot = rnea with the external forces, at a random state."""
    q, v, a, _ = random_state(model, seed)
    f = np.random.default_rng(seed).uniform(-5, 5, 24)
    theirs = pinocchio_tips(pin, model, q, feet, f)
    assert relative_error(module.tip_wrench(q, f), theirs["tau_tip"]) < 1e-10
    assert relative_error(module.tip_wrench(q, f), theirs["tau_tip"] + 1e-6) > 1e-10  # the check can fail
    assert relative_error(module.tip_jacobians(q), theirs["J"]) < 1e-10
    assert relative_error(module.tip_poses(q), theirs["T"]) < 1e-10
    ours = module.inverse_dynamics(q, v, a, f) - module.friction(v)
    assert relative_error(ours, pin.rnea(model, model.createData(), q, v, a, theirs["fext"])) < 1e-10


def test_solo12_takes_one_wrench_per_foot_and_its_contact_jacobians_match_pinocchio():
    robot, d, feet = solo_feet()
    assert len(d.f_tip) == 24 and d["tip_jacobians"].shape == (24, 18) and d["tip_poses"].shape == (16, 4)
    model, _ = pinocchio_free_flyer(robot_file(SOLO))
    module = d.numpy()
    for seed in (1, 2):
        check_feet(module, model, feet, seed)


@pytest.mark.slow
def test_solo12_feet_in_compiled_c_and_forward_dynamics_with_the_contact_wrenches():
    robot, d, feet = solo_feet()
    model, data = pinocchio_free_flyer(robot_file(SOLO))
    check_feet(d.compiled(), model, feet, 3)
    full = symdyn.derive(robot, ["forward_dynamics", "F"]).numpy()
    q, v, _, tau = random_state(model, 4)
    f = np.random.default_rng(4).uniform(-5, 5, 24)
    fext = pinocchio_tips(pin, model, q, feet, f)["fext"]
    ours = full.forward_dynamics(q, v, tau + full.friction(v), f)
    assert relative_error(ours, pin.aba(model, data, q, v, tau, fext)) < 1e-10
