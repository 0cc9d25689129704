"""Floating bases (Pinocchio's free-flyer): q = (p, quaternion x y z w, joints), v = (linear, angular
velocity in the base frame, joints), against Pinocchio on a synthesized biped and on legged robots of
example-robot-data (joints matched by name), in Python, NumPy and compiled C; what is left out."""

from __future__ import annotations

import dataclasses
import warnings

import numpy as np
import pytest
import sympy as sp
from cli_helpers import run_symdyn
from conftest import evaluate
from pinocchio_urdf import pinocchio_tips, relative_error
from urdf_fixtures import joint, link, robot_xml
from urdf_paths import robot_file

import symdyn
from symdyn.io import parse_description, parse_urdf, read_urdf
from symdyn.model.robot import ModelError, ModelWarning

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


def pinocchio_free_flyer(path, mimic=False):
    model = pin.buildModelFromUrdf(str(path), pin.JointModelFreeFlyer(), mimic=mimic)
    return model, model.createData()


def random_state(model, seed=7):
    """q with a normalized random quaternion and joints in (-1.5, 1.5); v, a, tau in (-1, 1)."""
    rng = np.random.default_rng(seed)
    quaternion = rng.normal(size=4)
    q = np.concatenate([rng.uniform(-1, 1, 3), quaternion / np.linalg.norm(quaternion), rng.uniform(-1.5, 1.5, model.nq - 7)])
    v, a, tau = (rng.uniform(-1, 1, model.nv) for _ in range(3))
    return q, v, a, tau


def pinocchio_terms(model, data, q, v, a, tau, mimic=False) -> dict:
    """Pinocchio's terms; forward dynamics by aba, or, for its mimic model (which aba refuses), as
    M^-1 (tau - nle)."""
    M = pin.crba(model, data, q)
    M = np.triu(M) + np.triu(M, 1).T
    G = pin.computeGeneralizedGravity(model, data, q).copy()
    nle = pin.nonLinearEffects(model, data, q, v).copy()
    return {
        "M": M,
        "G": G,
        "V": nle - G,
        "tau": pin.rnea(model, data, q, v, a).copy(),
        "qdd": np.linalg.solve(M, tau - nle) if mimic else pin.aba(model, data, q, v, tau).copy(),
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
    Pinocchio's free-flyer model of the same file (its mimic model if `robot` has mimic joints),
    joints matched by name, to 1e-10."""
    mimic = bool(robot.mimic)
    model, data = pinocchio_free_flyer(path, mimic)
    assert [model.names[i] for i in range(1, model.njoints)] == [link.joint_name for link in robot.links]
    assert (robot.nq, robot.nv) == (model.nq, model.nv)
    dynamics = symdyn.derive(robot, ["M", "V", "G", "F", "tau", "qdd"])
    for seed in seeds:
        q, v, a, tau = random_state(model, seed)
        expected = pinocchio_terms(model, data, q, v, a, tau, mimic)
        got = symdyn_terms(dynamics, q, v, a, tau)
        for name in expected:
            assert relative_error(got[name], expected[name]) < 1e-10, (name, seed)
    return dynamics


# a floating body with a leg whose knee follows its hip (q_knee = -1.7 q_hip + 0.4), a prismatic arm,
# and a wing on another branch that follows the hip too (q_wing = 2 q_hip - 0.1); the joints in
# name order, as Pinocchio's mimic model adds a mimic joint after its leader
MIMIC = robot_xml(
    link("base", 3.0, (0.1, 0.12, 0.15, 0.01, -0.003, 0.002), xyz="0.01 0.02 -0.03", rpy="0.1 0.2 0.3"),
    link("a_thigh", 1.0, (0.01, 0.02, 0.025, 0.001, 0, 0), xyz="0.1 0 0.02"),
    link("b_shin", 0.7, (0.011, 0.012, 0.013, 0, 0, 0.001), xyz="0 0.15 0"),
    link("c_arm", 0.9, (0.02, 0.02, 0.01, 0, 0.001, 0), xyz="0 0 -0.1"),
    link("d_wing", 0.8, (0.02, 0.015, 0.025, 0, 0, 0.002), xyz="0.05 0.1 0"),
    joint("a_hip", "revolute", "base", "a_thigh", xyz="0.2 0.1 -0.1", rpy="0 0.3 0", axis="0 1 0"),
    joint("b_knee", "revolute", "a_thigh", "b_shin", xyz="0.3 0.05 0", rpy="0.2 0 0", axis="1 0 0",
          extra='<mimic joint="a_hip" multiplier="-1.7" offset="0.4"/>'),
    joint("c_shoulder", "prismatic", "base", "c_arm", xyz="0.2 -0.1 -0.1", axis="1 0 0"),
    joint("d_wing_joint", "revolute", "base", "d_wing", xyz="-0.1 0 0.2", axis="0 0 1",
          extra='<mimic joint="a_hip" multiplier="2" offset="-0.1"/>'),
)


def floating_mimic(tmp_path):
    path = tmp_path / "mimic.urdf"
    path.write_text(MIMIC)
    return path, read_urdf(path, floating=True, all_joints=True)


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


def test_a_free_body_below_the_root_is_a_joint_not_a_floating_base():
    robot = symdyn.load("planar2r")
    with pytest.raises(ModelError, match="already has a floating base"):
        robot.floating_base().floating_base()
    links = robot.floating_base().links
    moved = robot.replace(links=(links[1].replace(parent=-1), links[0].replace(parent=0), links[2]))
    assert not moved.floating and moved.multi_dof and (moved.nq, moved.nv) == (9, 8)
    assert repr(moved).startswith("<Robot 'planar2r': 3 joints RFR")


# -- against Pinocchio -----------------------------------------------------------------------------
def test_a_floating_biped_matches_pinocchio(tmp_path):
    path, robot = biped(tmp_path)
    compare_with_pinocchio(robot, path)


def test_to_pinocchio_builds_a_free_flyer_root_that_matches_the_urdf_model(tmp_path):
    """symdyn.check.oracles.to_pinocchio of a floating robot (what bench/bench_c.py hands to its C++
    harness): a JointModelFreeFlyer root, armature of size nv, and the URDF model's rnea and crba."""
    from symdyn.check.oracles import to_pinocchio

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
    dynamics = symdyn.derive(robot, ["inverse_dynamics", "mass_matrix", "forward_dynamics", "kinetic_energy",
                                     "potential_energy"])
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


def test_a_floating_base_with_mimic_joints_matches_pinocchios_mimic_model(tmp_path):
    """q = (p, quaternion, hip, arm) of size 9, v of size 8: the mimic map G acts on the velocities,
    the free-flyer's six mapped to themselves (its seven positions in q, the quaternion untouched);
    M, V, G, tau and forward dynamics match Pinocchio's free-flyer mimic model in Python, NumPy and
    compiled C."""
    path, robot = floating_mimic(tmp_path)
    assert (robot.dof, robot.nq, robot.nv, len(robot.mimic)) == (3, 9, 8, 2)
    G_q, b = robot.mimic_map("q")
    G_v, _ = robot.mimic_map("v")
    assert G_q.shape == (11, 9) and G_v.shape == (10, 8) and G_q[:7, :7] == sp.eye(7) and G_v[:6, :6] == sp.eye(6)
    assert [float(x) for x in G_v[:, 6]] == [0] * 6 + [1, -1.7, 0, 2] and [float(x) for x in b[7:]] == [0, 0.4, 0, -0.1]
    dynamics = compare_with_pinocchio(robot, path, seeds=(7,))
    model, data = pinocchio_free_flyer(path, mimic=True)
    q, v, a, tau = random_state(model, 5)
    expected = pinocchio_terms(model, data, q, v, a, tau, mimic=True)
    for module in (dynamics.numpy(), dynamics.compiled()):
        assert module.DOF == robot.nv and module.NQ == robot.nq
        F = module.friction(v)
        assert relative_error(module.mass_matrix(q), expected["M"]) < 1e-10
        assert relative_error(module.gravity_vector(q), expected["G"]) < 1e-10
        assert relative_error(module.coriolis_vector(q, v), expected["V"]) < 1e-10
        assert relative_error(module.inverse_dynamics(q, v, a) - F, expected["tau"]) < 1e-10
        assert relative_error(module.forward_dynamics(q, v, tau + F), expected["qdd"]) < 1e-10


def test_the_mimic_multiplier_on_a_floating_base_is_not_ignored(tmp_path):
    """The comparison above can fail: with the knee's multiplier taken as 1, M and tau are far from
    Pinocchio's."""
    path, robot = floating_mimic(tmp_path)
    model, data = pinocchio_free_flyer(path, mimic=True)
    q, v, a, tau = random_state(model, 6)
    expected = pinocchio_terms(model, data, q, v, a, tau, mimic=True)
    knee = robot.mimic[0]
    assert float(knee.multiplier) == -1.7
    wrong = robot.replace(mimic=(dataclasses.replace(knee, multiplier=1),) + robot.mimic[1:])
    for other in (robot, wrong):
        dynamics = symdyn.derive(other, ["M", "F", "tau"])
        tau_rigid = evaluate(dynamics.tau, q=q, qd=v, qdd=a).ravel() - evaluate(dynamics.F, qd=v).ravel()
        errors = relative_error(evaluate(dynamics.M, q=q), expected["M"]), relative_error(tau_rigid, expected["tau"])
        assert (max(errors) < 1e-10) == (other is robot) and (other is robot or min(errors) > 1e-3), errors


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
def test_a_free_flyer_derives_its_default_set_and_the_rest_on_request(tmp_path):
    """By default a floating base derives and exports `registry.FLOATING_TERMS` and
    `FLOATING_FUNCTIONS` (no B, C of Craig's form, regressors or derivatives); a term named is
    derived all the same."""
    _, robot = biped(tmp_path)
    dynamics = symdyn.derive(robot)
    assert tuple(dynamics.programs) == symdyn.dynamics.registry.FLOATING_TERMS
    assert dynamics.exports == symdyn.dynamics.registry.FLOATING_FUNCTIONS
    assert "coriolis_b" not in dynamics.exports and "mass_matrix" in dynamics.exports
    assert "forward_dynamics" in dynamics.exports and "centroidal_momentum_matrix" in dynamics.exports
    asked = symdyn.derive(robot, ["centrifugal_c"])
    assert asked.exports == ("centrifugal_c",) and asked.undefined() == {}
    assert asked.program("centrifugal_c").shape == (robot.nv, robot.nv)


@pytest.mark.slow
def test_the_derivatives_of_a_floating_biped_match_pinocchio(tmp_path):
    """[dtau/dq dtau/dv] and [dqdd/dq dqdd/dv dqdd/dtau] with the q columns in the tangent space (nv
    of them): Pinocchio's computeRNEADerivatives and computeABADerivatives, to 1e-10, in NumPy and
    compiled C; the derivative in the quaternion's own coordinates (nq columns) is not theirs."""
    path, robot = biped(tmp_path)
    dynamics = symdyn.derive(robot, ["inverse_dynamics_derivatives", "forward_dynamics_derivatives"])
    assert dynamics.undefined() == {}
    model, data = pinocchio_free_flyer(path)
    n = robot.nv
    for module in (dynamics.numpy(), dynamics.compiled()):
        for seed in (7, 8):
            q, v, a, tau = random_state(model, seed)
            dtau = module.inverse_dynamics_derivatives(q, v, a)
            assert dtau.shape == (n, 2 * n)
            assert relative_error(dtau, np.hstack(pin.computeRNEADerivatives(model, data, q, v, a)[:2])) < 1e-10
            dqdd = module.forward_dynamics_derivatives(q, v, tau)
            assert relative_error(dqdd, np.hstack(pin.computeABADerivatives(model, data, q, v, tau))) < 1e-10
    from symdyn.programs.differentiation import jacobian_program

    in_q = jacobian_program(dynamics.tau, list(dynamics.q) + list(dynamics.qd), "forward", "d", "")
    assert in_q.shape == (n, robot.nq + n)
    q, v, a, _ = random_state(model, 7)
    theirs = pin.computeRNEADerivatives(model, data, q, v, a)[0]
    assert relative_error(evaluate(in_q, q=q, qd=v, qdd=a)[:, 3:6], theirs[:, 3:6]) > 1e-3  # dquat, not dw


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
    result = run_symdyn("generate", "biped.urdf", "--all-joints", "--floating", "--target", "c", "-o", "out",
                        "--terms", "tau,M,inverse_dynamics_derivatives", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    header = (tmp_path / "out" / "test_dynamics.h").read_text()
    assert "TEST_NQ = 11" in header and "TEST_DOF = 10" in header and "q[11]: configuration" in header
    assert result.stderr == ""  # every term: nothing left out


@pytest.mark.slow
def test_check_compares_with_pinocchio_and_simulate_writes_the_base_coordinates(tmp_path):
    (tmp_path / "biped.urdf").write_text(BIPED)
    result = run_symdyn("check", "biped.urdf", "--all-joints", "--floating", "--samples", "5", cwd=tmp_path)
    assert result.returncode == 0, result.stdout + result.stderr
    assert "PASS  Pinocchio tau (free-flyer, on the URDF)" in result.stdout and "FAIL" not in result.stdout
    assert "PASS  Pinocchio C (free-flyer, on the URDF)" in result.stdout and "PASS  Mdot - 2C skew" in result.stdout
    floating = ("biped.urdf", "--all-joints", "--floating")
    result = run_symdyn("simulate", *floating, "--duration", "0.02", "--qd0", "0,0,0,1,0,0,0,0,0,0", "--out", "sim",
                        cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    rows = (tmp_path / "sim" / "trajectory.csv").read_text().splitlines()
    assert rows[0].startswith("t,q1,") and ",q11,qd1," in rows[0] and ",qd10,qdd1," in rows[0] and len(rows) == 42
    quaternion = np.array([float(x) for x in rows[-1].split(",")[4:8]])
    assert abs(np.linalg.norm(quaternion) - 1) < 1e-12 and quaternion[0] > 0.005  # it turned about x
    for bad, said in ((("--controller", "computed-torque", "--q-ref", "0"), "a floating base's six are not"),
                      (("--q0", "0"), "zero quaternion"), (("--q0", "0,0,0,0,0,0,2,0,0,0,0"), "unit quaternion"),
                      (("--qd0", "0,0,0,1"), "expected 10 comma-separated numbers (one per entry of v")):
        result = run_symdyn("simulate", *floating, "--duration", "0.01", *bad, "--out", "bad", cwd=tmp_path)
        assert result.returncode == 2 and result.stderr.count("\n") == 1 and said in result.stderr, result.stderr
        assert not (tmp_path / "bad").exists()


def test_a_floating_biped_simulates_on_se3_as_rk4_on_pinocchios_aba_and_integrate(tmp_path):
    """Runge-Kutta-Munthe-Kaas with every stage's q advanced by q (+) theta and theta's rate
    dexp^-1_theta(v) = v + [theta, v]/2 + [theta, [theta, v]]/12: equal to the same scheme on
    pin.aba, pin.integrate and Pinocchio's motion cross product to 1e-12; the quaternion stays
    unit, the energy of the falling, passive biped constant to 1e-10; CVODES agrees; a Euclidean
    update of the quaternion would not."""
    from symdyn.simulation.integration import integrate, simulate

    (tmp_path / "biped.urdf").write_text(BIPED)
    robot = read_urdf(str(tmp_path / "biped.urdf"), all_joints=True, floating=True)
    model, data = pinocchio_free_flyer(tmp_path / "biped.urdf")
    assert [model.names[i] for i in range(2, model.njoints)] == [link.joint_name for link in robot.links[1:]]
    q0, v0, _, _ = random_state(model)
    dv = np.random.default_rng(1).uniform(-1, 1, model.nv)
    for scale in (1.0, 1e-8):
        assert np.max(np.abs(integrate(robot, q0, scale * dv) - pin.integrate(model, q0, scale * dv))) < 1e-15
    dynamics = symdyn.derive(robot)
    duration, dt = 0.1, 5e-4
    trajectory = simulate(dynamics, duration, q0=q0, qd0=v0, prefer="numpy", integrator="rk4")
    q, v, tau = q0.copy(), v0.copy(), np.zeros(model.nv)
    f = lambda q, v: pin.aba(model, data, q, v, tau).copy()  # noqa: E731

    def rate(theta, v):
        """dexp^-1 on the base's six (Pinocchio's Motion: linear first), v on the joints."""
        out = v.copy()
        t, x = pin.Motion(theta[:6]), pin.Motion(v[:6])
        inner = t.cross(x)
        out[:6] = x.vector + inner.vector / 2 + t.cross(inner).vector / 12
        return out

    euclidean = q0.copy()
    for _ in range(round(duration / dt)):
        a1 = f(q, v)
        t2, v2 = dt / 2 * v, v + dt / 2 * a1
        q2 = pin.integrate(model, q, t2)
        a2, r2 = f(q2, v2), rate(t2, v2)
        t3, v3 = dt / 2 * r2, v + dt / 2 * a2
        q3 = pin.integrate(model, q, t3)
        a3, r3 = f(q3, v3), rate(t3, v3)
        t4, v4 = dt * r3, v + dt * a3
        q4 = pin.integrate(model, q, t4)
        a4, r4 = f(q4, v4), rate(t4, v4)
        step = dt / 6 * (v + 2 * r2 + 2 * r3 + r4)
        euclidean[:3] += step[:3]
        q, v = pin.integrate(model, q, step), v + dt / 6 * (a1 + 2 * a2 + 2 * a3 + a4)
    assert np.max(np.abs(trajectory.q[-1] - q)) < 1e-12 and np.max(np.abs(trajectory.qd[-1] - v)) < 1e-12
    assert np.max(np.abs(trajectory.q[-1][:3] - euclidean[:3])) > 1e-3  # the base's v is in its own frame
    assert np.max(np.abs(np.linalg.norm(trajectory.q[:, 3:7], axis=1) - 1)) < 1e-14
    assert np.max(np.abs(trajectory.energy - trajectory.energy[0])) < 1e-10
    cvodes = simulate(dynamics, duration, q0=q0, qd0=v0, prefer="numpy", integrator="cvodes")
    assert np.max(np.abs(cvodes.q - trajectory.q)) < 1e-8 and np.max(np.abs(cvodes.qd - trajectory.qd)) < 1e-8


def test_symbolic_parameters_on_a_floating_base():
    """--symbolic-inertia and --symbolic-lengths on a floating base (the free body is link 1): the
    model stays floating and tau = M qdd + V + G + F holds on random parameter values."""
    from symdyn.model.builders import symbolic_lengths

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


# -- C, the regressor, the link poses and the task-space terms on a free-flyer ------------------------
NEW_FLOATING_TERMS = ("coriolis_matrix", "regressor", "base_regressor", "link_poses", "task_inertia", "task_bias")


@pytest.fixture(scope="module")
def floating_biped(tmp_path_factory):
    """The biped with every joint, its tool frame on r_shin, and the terms above (with M, J, V, G,
    Jdot qd that the task-space terms are built from)."""
    path = tmp_path_factory.mktemp("floating") / "biped.urdf"
    path.write_text(BIPED)
    robot = read_urdf(path, floating=True, all_joints=True)
    assert robot.frame("tool").link == len(robot.links) - 1
    return path, robot, symdyn.derive(robot, NEW_FLOATING_TERMS)


def pinocchio_extras(model, data, q, v, a, tool="r_shin") -> dict:
    """Pinocchio's C, Y (symdyn's column order, `pinocchio_regressor`), rnea, the joint placements
    oMi stacked, and the tool frame's Lambda = (J M^-1 J^T)^-1 and mu + p = Lambda (J M^-1 nle -
    classical acceleration at a = 0), in LOCAL_WORLD_ALIGNED."""
    from casadi_pinocchio_helpers import pinocchio_regressor

    M = pin.crba(model, data, q)
    M = np.triu(M) + np.triu(M, 1).T
    frame = model.getFrameId(tool)
    J = pin.computeFrameJacobian(model, data, q, frame, pin.LOCAL_WORLD_ALIGNED)
    Lambda = np.linalg.inv(J @ np.linalg.solve(M, J.T))
    nle = pin.nonLinearEffects(model, data, q, v).copy()
    pin.forwardKinematics(model, data, q, v, np.zeros(model.nv))
    acceleration = pin.getFrameClassicalAcceleration(model, data, frame, pin.LOCAL_WORLD_ALIGNED).vector
    return {
        "C": pin.computeCoriolisMatrix(model, data, q, v).copy(),
        "V": nle - pin.computeGeneralizedGravity(model, data, q),
        "Y": pinocchio_regressor(pin, model, data, q, v, a),
        "tau": pin.rnea(model, data, q, v, a).copy(),
        "poses": np.vstack([data.oMi[i].homogeneous for i in range(1, model.njoints)]),
        "Lambda": Lambda,
        "mu_p": Lambda @ (J @ np.linalg.solve(M, nle) - acceleration),
    }


@pytest.mark.parametrize("target", ["numpy", "c"])
def test_c_regressor_link_poses_and_task_terms_of_a_floating_biped_match_pinocchio(floating_biped, target):
    """In the generated NumPy module and the compiled C: C = computeCoriolisMatrix (C v = nle - g),
    Y = computeJointTorqueRegressor (the base's six rows and ten columns, no drive columns for
    it) with Y pi = Y_b beta = rnea, the joint frames oMi (the base pose first), and the tool's
    task-space inertia and bias, to 1e-10."""
    path, robot, dynamics = floating_biped
    module = dynamics.numpy() if target == "numpy" else dynamics.compiled()
    model, data = pinocchio_free_flyer(path)
    assert module.STANDARD_PARAMETERS[:11] == ("XX1", "XY1", "XZ1", "YY1", "YZ1", "ZZ1", "MX1", "MY1", "MZ1", "m1", "XX2")
    assert len(module.STANDARD_PARAMETERS) == 10 + 14 * robot.dof - 14
    for seed in (7, 8):
        q, v, a, _ = random_state(model, seed)
        expected = pinocchio_extras(model, data, q, v, a)
        C = module.coriolis_matrix(q, v)
        assert relative_error(C, expected["C"]) < 1e-10
        assert relative_error(C @ v, expected["V"]) < 1e-10
        Y = module.regressor(q, v, a)
        assert relative_error(Y, expected["Y"]) < 1e-10
        assert relative_error(Y @ np.asarray(module.STANDARD_VALUES), expected["tau"]) < 1e-10
        assert relative_error(module.base_regressor(q, v, a) @ np.asarray(module.BASE_VALUES), expected["tau"]) < 1e-10
        assert relative_error(module.link_poses(q), expected["poses"]) < 1e-10
        assert relative_error(module.task_inertia(q), expected["Lambda"]) < 1e-10
        assert relative_error(module.task_bias(q, v), expected["mu_p"]) < 1e-10


def test_the_floating_coriolis_matrix_is_pinocchios_not_the_polarization(floating_biped):
    """Mdot - 2C is skew-symmetric (Mdot by central differences along pin.integrate), and the base
    columns carry the Hamel terms 1/2 M (v_b x e_j): the symmetric bilinear form of V alone (the
    fixed-base construction) satisfies C v = V but is not Pinocchio's C and fails the skew test."""
    path, _, dynamics = floating_biped
    model, data = pinocchio_free_flyer(path)
    q, v, _, _ = random_state(model, 9)
    C = evaluate(dynamics.C, q=q, qd=v)
    assert relative_error(C, pin.computeCoriolisMatrix(model, data, q, v)) < 1e-10
    h = 1e-6
    Mdot = (evaluate(dynamics.M, q=pin.integrate(model, q, h * v)) - evaluate(dynamics.M, q=pin.integrate(model, q, -h * v))) / (2 * h)
    S = Mdot - 2 * C
    assert relative_error(S, -S.T) < 1e-7
    V = lambda x: evaluate(dynamics.V, q=q, qd=x).ravel()  # noqa: E731
    polar = np.column_stack([(V(v + e) - V(v - e)) / 4 for e in np.eye(len(v))])
    assert relative_error(polar @ v, V(v)) < 1e-12
    assert relative_error(polar, C) > 1e-3
    S = Mdot - 2 * polar
    assert relative_error(S, -S.T) > 1e-3


def test_floating_base_parameters_are_the_rank_of_pinocchios_regressor(floating_biped):
    """The base parameters of a free-flyer: their count is the rank of Pinocchio's regressor (with
    the joints' drive columns) stacked at random states; the base body keeps its ten (no rotor, no
    friction), and Y_b spans Y."""
    from casadi_pinocchio_helpers import pinocchio_regressor

    path, robot, dynamics = floating_biped
    model, data = pinocchio_free_flyer(path)
    base = dynamics.base_parameters
    states = [random_state(model, seed)[:3] for seed in range(12)]
    W = np.vstack([pinocchio_regressor(pin, model, data, *x) for x in states])
    singular = np.linalg.svd(W, compute_uv=False)
    assert len(base) == int(np.sum(singular > 1e-9 * singular[0]))
    assert not {"Ia1", "Fv1", "Fc1", "Fo1"} & {s.name for s in base.standard}
    Yb = np.vstack([evaluate(dynamics.program("base_regressor"), q=q, qd=v, qdd=a) for q, v, a in states])
    assert np.linalg.matrix_rank(np.hstack([Yb, W]), tol=1e-9 * singular[0]) == len(base)


def _cpp_harness(values: dict, functions: list, state: dict) -> str:
    """A C++ program calling `functions` of the header at `state` and printing each result
    row-major, one line per function ("name v1 v2 ...")."""
    ns, lines = values["namespace"], [f'#include "{values["header"]}"', "#include <cstdio>", "", "int main()", "{"]
    for name, x in state.items():
        lines.append(f"    Eigen::Matrix<double, {len(x)}, 1> {name};")
        lines.append(f"    {name} << {', '.join(repr(float(v)) for v in x)};")
    for fn in functions:
        args = ", ".join(a["name"] for a in fn["inputs"])
        lines += ["    {", f"        const auto r = {ns}::{fn['term']}({args});", f'        std::printf("{fn["term"]}");',
                  f"        for (int i = 0; i < {fn['output']['rows']}; ++i)",
                  f"            for (int j = 0; j < {fn['output']['cols']}; ++j)",
                  '                std::printf(" %.17g", static_cast<double>(r(i, j)));', '        std::printf("\\n");', "    }"]
    return "\n".join(lines + ["    return 0;", "}", ""])


def _printed(stdout: str) -> dict:
    return {line.split()[0]: np.array(line.split()[1:], float) for line in stdout.splitlines() if line.strip()}


@pytest.mark.slow
def test_every_target_writes_the_floating_terms(tmp_path):
    """C, Y, Y_b, the link poses, Lambda, mu + p, Craig's B and C and the derivatives of the floating
    biped in C++ (compiled strict), MATLAB (Octave), CasADi and NumPy agree at one state; the LaTeX report
    carries the base parameters; B [v v] + C_c [v^2] = nle - g (Pinocchio)."""
    import importlib.util
    import shutil
    import subprocess

    from codegen_helpers import CXX_COMPILERS, CXX_STRICT, eigen_include
    from symdyn.algorithms.configuration_space import pairs
    from symdyn.export import cpp
    from symdyn.export.pipeline import generate_files

    path, robot = biped(tmp_path)
    terms = NEW_FLOATING_TERMS + ("coriolis_b", "centrifugal_c", "inverse_dynamics_derivatives", "forward_dynamics_derivatives")
    dynamics = symdyn.derive(robot, terms)
    model, data = pinocchio_free_flyer(path)
    q, v, a, tau = random_state(model, 11)
    state = {"q": q, "qd": v, "qdd": a, "tau": tau}
    module = dynamics.numpy()
    functions = [fn for fn in cpp.context(dynamics)["functions"] if fn["term"] in terms]
    expected = {fn["term"]: np.ravel(getattr(module, fn["term"])(*[state[x["name"]] for x in fn["inputs"]])) for fn in functions}
    assert set(expected) == set(terms)
    B, Cc = expected["coriolis_b"].reshape(robot.nv, -1), expected["centrifugal_c"].reshape(robot.nv, -1)
    nle = pin.nonLinearEffects(model, data, q, v) - pin.computeGeneralizedGravity(model, data, q)
    assert relative_error(B @ np.array([v[j] * v[k] for j, k in pairs(robot.nv)]) + Cc @ v**2, nle) < 1e-10
    # the four targets' folders flattened into one (their file names differ), as the harnesses expect
    files = {k.split("/", 1)[-1]: c.decode() for k, c in generate_files(dynamics, ["cpp", "matlab", "casadi", "latex"]).items()}
    (tmp_path / "out").mkdir()
    for name, text in files.items():
        (tmp_path / "out" / name).write_text(text)
    assert "test_base_parameters.tex" in files and "base_parameters" in files["test_report.tex"]
    got = {}
    spec = importlib.util.spec_from_file_location("test_casadi", tmp_path / "out" / "test_casadi.py")
    casadi_module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(casadi_module)
    got["casadi"] = {fn["term"]: np.ravel(np.array(casadi_module.functions()[fn["term"]](*[state[x["name"]] for x in fn["inputs"]])))
                     for fn in functions}
    if CXX_COMPILERS and eigen_include():
        values = cpp.context(dynamics)
        (tmp_path / "out" / "main.cpp").write_text(_cpp_harness(values, functions, state))
        build = subprocess.run([CXX_COMPILERS[0], *CXX_STRICT, "-O0", "-I", str(eigen_include()), "main.cpp", "-o", "main"],
                               cwd=tmp_path / "out", capture_output=True, text=True)
        assert build.returncode == 0 and not build.stderr, build.stderr[:4000]
        got["cpp"] = _printed(subprocess.run(["./main"], cwd=tmp_path / "out", capture_output=True, text=True, check=True).stdout)
    if shutil.which("octave-cli"):
        script = [f"{name} = [{'; '.join(repr(float(x)) for x in value)}];" for name, value in state.items()]
        for fn in functions:
            args = ", ".join(x["name"] for x in fn["inputs"])
            script.append(f"r = test_{fn['term']}({args}); printf('{fn['term']}'); printf(' %.17g', reshape(r.', 1, [])); printf('\\n');")
        (tmp_path / "out" / "run_case.m").write_text("\n".join(script) + "\n")
        run = subprocess.run(["octave-cli", "-qf", "--no-window-system", "--eval", "run_case"], cwd=tmp_path / "out",
                             capture_output=True, text=True, timeout=300)
        got["matlab"] = _printed(run.stdout)
    assert {"casadi", "cpp", "matlab"} <= set(got) or not CXX_COMPILERS
    for target, results in got.items():
        for term, value in expected.items():
            assert relative_error(results[term], value) < 1e-12, (target, term)


@pytest.mark.slow
def test_solo12_floating_terms_match_pinocchio():
    """The bundled solo12 (nv = 18, the tool frame on FL_FOOT): C, Y, Y_b beta = rnea, the link
    poses, the task-space terms and the derivatives against Pinocchio's free-flyer model of the
    URDF, to 1e-10; the base-parameter count is the rank of Pinocchio's stacked regressor."""
    from casadi_pinocchio_helpers import pinocchio_regressor

    robot = symdyn.load("solo12")
    model, data = pinocchio_free_flyer(robot_file(SOLO))
    assert [model.names[i] for i in range(1, model.njoints)] == [link.joint_name for link in robot.links]
    dynamics = symdyn.derive(robot, NEW_FLOATING_TERMS + ("forward_dynamics_derivatives", "friction"))
    base = dynamics.base_parameters
    beta = np.array([float(x) for x in base.values])
    for seed in (7, 8):
        q, v, a, _ = random_state(model, seed)
        expected = pinocchio_extras(model, data, q, v, a, tool="FL_FOOT")
        C = evaluate(dynamics.C, q=q, qd=v)
        assert relative_error(C, expected["C"]) < 1e-10 and relative_error(C @ v, expected["V"]) < 1e-10
        assert relative_error(evaluate(dynamics["regressor"], q=q, qd=v, qdd=a), expected["Y"]) < 1e-10
        assert relative_error(evaluate(dynamics["base_regressor"], q=q, qd=v, qdd=a) @ beta, expected["tau"]) < 1e-10
        assert relative_error(evaluate(dynamics["link_poses"], q=q), expected["poses"]) < 1e-10
        assert relative_error(evaluate(dynamics["task_inertia"], q=q), expected["Lambda"]) < 1e-10
        assert relative_error(evaluate(dynamics["task_bias"], q=q, qd=v).ravel(), expected["mu_p"]) < 1e-10
        F = evaluate(dynamics.F, qd=v).ravel()  # the URDF's joint friction, which Pinocchio's model has not
        dtau = evaluate(dynamics["inverse_dynamics_derivatives"], q=q, qd=v, qdd=a)
        assert relative_error(dtau, np.hstack(pin.computeRNEADerivatives(model, data, q, v, a)[:2])) < 1e-10
        tau = pin.rnea(model, data, q, v, a)
        dqdd = evaluate(dynamics["forward_dynamics_derivatives"], q=q, qd=v, tau=tau + F)
        assert relative_error(dqdd, np.hstack(pin.computeABADerivatives(model, data, q, v, tau))) < 1e-10
    W = np.vstack([pinocchio_regressor(pin, model, data, *random_state(model, seed)[:3]) for seed in range(20)])
    singular = np.linalg.svd(W, compute_uv=False)
    assert len(base) == int(np.sum(singular > 1e-9 * singular[0]))


@pytest.mark.slow
def test_a_floating_biped_in_its_base_parameters(tmp_path):
    """parameters="base" on a free-flyer: M, tau and C written in beta (the base body's ten
    inertial parameters among them, no drive), at beta's values equal to Pinocchio's."""
    path, robot = biped(tmp_path)
    dynamics = symdyn.derive(robot, ["M", "tau", "C"], parameters="base")
    beta = np.array([float(x) for x in dynamics.base.values])
    assert len(dynamics.parameters) == len(beta) and "Fv1" not in {s.name for s in dynamics.base.standard}
    model, data = pinocchio_free_flyer(path)
    for seed in (3, 4):
        q, v, a, _ = random_state(model, seed)
        M = pin.crba(model, data, q)
        assert relative_error(evaluate(dynamics.M, q=q, p=beta), np.triu(M) + np.triu(M, 1).T) < 1e-10
        assert relative_error(evaluate(dynamics.tau, q=q, qd=v, qdd=a, p=beta).ravel(), pin.rnea(model, data, q, v, a)) < 1e-10
        assert relative_error(evaluate(dynamics.C, q=q, qd=v, p=beta), pin.computeCoriolisMatrix(model, data, q, v)) < 1e-10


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


def test_solo12_publishes_its_feet_by_pinocchios_frame_names(tmp_path):
    """TIPS of the NumPy and CasADi modules and the C header's tip names (compiled) are the four
    feet as Pinocchio names its frames, FL_FOOT first (symdyn's frame "tool"): pose k of tip_poses
    is Pinocchio's frame TIPS[k]."""
    from codegen_helpers import c_tip_names, load_module

    from symdyn.export import c, casadi_export, numpy_code
    from symdyn.robots import solo12

    feet = ("FL_FOOT", "FR_FOOT", "HL_FOOT", "HR_FOOT")
    d = symdyn.derive(symdyn.load("solo12"), ["tip_poses"])
    module = load_module(numpy_code.export(d))
    assert module.TIPS == feet == solo12.FEET and d.robot.tips[0].name == "tool"
    model, data = pinocchio_free_flyer(robot_file(SOLO))
    q = random_state(model, 5)[0]
    pin.framesForwardKinematics(model, data, q)
    poses = module.tip_poses(q)
    for k, name in enumerate(module.TIPS):
        theirs = data.oMf[model.getFrameId(name)].homogeneous
        assert relative_error(poses[4 * k:4 * k + 4], theirs) < 1e-12
    assert relative_error(poses[:4], data.oMf[model.getFrameId("FR_FOOT")].homogeneous) > 1e-3  # the check can fail
    casadi_module = {}
    exec(casadi_export.export(d)["solo12_casadi.py"], casadi_module)
    assert casadi_module["TIPS"] == feet
    enums = [f"SOLO12_TIP_{name}" for name in reversed(feet)]
    assert c_tip_names(c.export(d), "solo12", enums, tmp_path) == list(reversed(feet))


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
