"""Joints of several degrees of freedom (`symdyn.model.joints`) against Pinocchio's joint models
(`JointModelSpherical`, `SphericalZYX`, `Universal`, `Planar`, `Translation`, `HelicalUnaligned`,
a revolute-prismatic composite for the cylindrical joint, `FreeFlyer` below the root), on trees
written in the "frames" description convention: M, V, G, tau, forward dynamics, the Coriolis
matrix, the derivatives, kinematics and their structural properties."""

from __future__ import annotations

import numpy as np
import pytest

import symdyn
from symdyn.io.description import parse_description
from symdyn.model.robot import ModelError

pin = pytest.importorskip("pinocchio")

from symdyn.check.oracles import to_pinocchio  # noqa: E402


def _body(k: int) -> str:
    r = np.random.default_rng(k)
    a, b, c = r.uniform(0.01, 0.05, 3)  # second moments of the mass: a physical tensor
    Q, _ = np.linalg.qr(r.normal(size=(3, 3)))
    I = Q @ np.diag([b + c, a + c, a + b]) @ Q.T
    com = r.uniform(-0.2, 0.2, 3)
    return (f"mass = {r.uniform(0.5, 2):.6f}\ncom = [{', '.join(f'{x:.6f}' for x in com)}]\n"
            f"inertia = [{I[0, 0]:.6f}, {I[1, 1]:.6f}, {I[2, 2]:.6f}, {I[0, 1]:.6f}, {I[1, 2]:.6f}, {I[0, 2]:.6f}]\n")


EXTRA = {"universal": "axes = [[1, 0, 0], [0, 0.6, 0.8]]\n", "helical": "axis = [0, 0, 1]\npitch = 0.05\n",
         "cylindrical": "axis = [0, 1, 0]\n", "revolute": "axis = [0.6, 0, 0.8]\n", "prismatic": "axis = [0, 1, 0]\n"}


def frames_file(kinds, parents=None) -> str:
    """A tree of the joint `kinds` in the "frames" convention (link k hangs from `parents[k]`)."""
    text = 'name = "mixed"\nconvention = "frames"\n'
    for k, kind in enumerate(kinds):
        parent = "base" if k == 0 else f"l{(parents or list(range(-1, len(kinds))))[k]}"
        text += (f'\n[[joint]]\nname = "l{k}"\nparent = "{parent}"\ntype = "{kind}"\n'
                 f"xyz = [{0.1 * k:.2f}, 0.2, 0.3]\nrpy = [0.1, {0.2 * k:.2f}, 0.3]\n" + EXTRA.get(kind, "") + _body(k))
    return text


TREES = {
    "ball-universal": (["revolute", "spherical", "universal", "prismatic"], [-1, 0, 1, 1]),
    "euler-translation-helical": (["universal", "spherical_zyx", "translation", "helical"], [-1, 0, 1, 0]),
    "planar-cylindrical": (["planar", "cylindrical", "revolute", "spherical"], [-1, 0, 1, 0]),
    "free-body-inside": (["revolute", "floating", "revolute", "translation"], [-1, 0, 1, 0]),
}


@pytest.fixture(scope="module", params=list(TREES))
def tree(request):
    kinds, parents = TREES[request.param]
    robot = parse_description(frames_file(kinds, parents), filename="mixed.toml")
    terms = ["mass_matrix", "coriolis_vector", "gravity_vector", "inverse_dynamics", "forward_dynamics",
             "coriolis_matrix", "inverse_dynamics_derivatives", "jacobian", "forward_kinematics", "jacobian_dot_qd",
             "kinetic_energy", "potential_energy"]
    dynamics = symdyn.derive(robot, terms)
    return robot, dynamics.numpy(), to_pinocchio(robot)


def states(model, count=3, seed=0):
    rng = np.random.default_rng(seed)
    for _ in range(count):
        q = pin.randomConfiguration(model, -np.ones(model.nq), np.ones(model.nq))
        yield q, rng.normal(size=model.nv), rng.normal(size=model.nv)


def test_the_dynamics_equal_pinocchios_joint_models(tree):
    robot, f, model = tree
    data = model.createData()
    assert (robot.nq, robot.nv) == (model.nq, model.nv)
    for q, qd, qdd in states(model):
        M = pin.crba(model, data, q)
        M = np.triu(M) + np.triu(M, 1).T
        g = pin.computeGeneralizedGravity(model, data, q)
        tau = pin.rnea(model, data, q, qd, qdd)
        np.testing.assert_allclose(f.mass_matrix(q), M, atol=1e-12)
        np.testing.assert_allclose(f.gravity_vector(q).ravel(), g, atol=1e-11)
        np.testing.assert_allclose(f.coriolis_vector(q, qd).ravel(), pin.nonLinearEffects(model, data, q, qd) - g, atol=1e-11)
        np.testing.assert_allclose(f.inverse_dynamics(q, qd, qdd).ravel(), tau, atol=1e-11)
        np.testing.assert_allclose(f.forward_dynamics(q, qd, tau).ravel(), qdd, atol=1e-10)
        np.testing.assert_allclose(f.forward_dynamics(q, qd, tau).ravel(), pin.aba(model, data, q, qd, tau), atol=1e-10)


def test_kinematics_equal_pinocchios(tree):
    robot, f, model = tree
    data = model.createData()
    tool = model.getFrameId("tool")
    for q, qd, _ in states(model, seed=1):
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        np.testing.assert_allclose(f.forward_kinematics(q), data.oMf[tool].homogeneous, atol=1e-12)
        np.testing.assert_allclose(f.jacobian(q), pin.getFrameJacobian(model, data, tool, pin.LOCAL_WORLD_ALIGNED), atol=1e-12)
        pin.forwardKinematics(model, data, q, qd, np.zeros(model.nv))
        a = pin.getFrameClassicalAcceleration(model, data, tool, pin.LOCAL_WORLD_ALIGNED)
        np.testing.assert_allclose(f.jacobian_dot_qd(q, qd).ravel(), a.vector, atol=1e-11)


def test_the_coriolis_matrix_is_christoffels(tree):
    """C qd = V and Mdot - 2C skew on every tree; equal to Pinocchio's computeCoriolisMatrix where
    S is constant (Pinocchio 3-4's C leaves out Sdot of the universal and Euler-angle joints: its
    C qd differs from its own nonLinearEffects - g there, so it is no oracle for those)."""
    robot, f, model = tree
    data = model.createData()
    varying = any(link.joint_model.varying for link in robot.links)
    for q, qd, _ in states(model, seed=2):
        C = f.coriolis_matrix(q, qd)
        np.testing.assert_allclose(C @ qd, f.coriolis_vector(q, qd).ravel(), atol=1e-11)
        h = 1e-6
        Mdot = (f.mass_matrix(pin.integrate(model, q, h * qd)) - f.mass_matrix(pin.integrate(model, q, -h * qd))) / (2 * h)
        S = Mdot - 2 * C
        np.testing.assert_allclose(S + S.T, 0, atol=1e-7)
        if not varying:
            np.testing.assert_allclose(C, pin.computeCoriolisMatrix(model, data, q, qd), atol=1e-11)


def test_the_derivatives_are_in_the_tangent_space(tree):
    """[dtau/dq dtau/dqd] against central differences of Pinocchio's rnea along its `integrate`."""
    robot, f, model = tree
    data = model.createData()
    h, E = 1e-6, np.eye(model.nv)
    for q, qd, qdd in states(model, count=2, seed=3):
        dq = np.array([pin.rnea(model, data, pin.integrate(model, q, h * e), qd, qdd)
                       - pin.rnea(model, data, pin.integrate(model, q, -h * e), qd, qdd) for e in E]).T / (2 * h)
        dv = np.array([pin.rnea(model, data, q, qd + h * e, qdd) - pin.rnea(model, data, q, qd - h * e, qdd) for e in E]).T / (2 * h)
        D = f.inverse_dynamics_derivatives(q, qd, qdd)
        np.testing.assert_allclose(D[:, :model.nv], dq, atol=1e-6)
        np.testing.assert_allclose(D[:, model.nv:], dv, atol=1e-6)


def test_the_energies_are_pinocchios(tree):
    robot, f, model = tree
    data = model.createData()
    for q, qd, _ in states(model, seed=4):
        np.testing.assert_allclose(f.kinetic_energy(q, qd).ravel()[0], pin.computeKineticEnergy(model, data, q, qd), atol=1e-12)
        np.testing.assert_allclose(f.potential_energy(q).ravel()[0], pin.computePotentialEnergy(model, data, q), atol=1e-11)


def test_the_joint_models_integrate_as_pinocchio():
    """`JointModel.integrate` and `tangent` (what simulate and the derivatives use) against
    Pinocchio's `integrate` and a finite difference of it."""
    robot = parse_description(frames_file(["planar", "spherical", "floating", "universal"], [-1, 0, 1, 2]), filename="m.toml")
    model = to_pinocchio(robot)
    rng = np.random.default_rng(5)
    for q, v, _ in states(model, seed=6):
        v = 0.7 * v
        ours, k, j = [], 0, 0
        for link in robot.links:
            jm = link.joint_model
            ours.append(jm.integrate(q[k:k + jm.nq], v[j:j + jm.nv]))
            T = np.array(jm.tangent(list(q[k:k + jm.nq])), dtype=float)
            h = 1e-7
            for c in range(jm.nv):
                e = np.zeros(model.nv)
                e[j + c] = h
                fd = (pin.integrate(model, q, e) - pin.integrate(model, q, -e))[k:k + jm.nq] / (2 * h)
                np.testing.assert_allclose(T[:, c], fd, atol=1e-7)
            k, j = k + jm.nq, j + jm.nv
        np.testing.assert_allclose(np.concatenate(ours), pin.integrate(model, q, v), atol=1e-12)
    assert rng is not None


BAD = {
    "parallel universal axes": ('type = "universal"\naxes = [[1, 0, 0], [2, 0, 0]]', "m.toml: joint[1].axes: the universal joint's two axes are parallel"),
    "a universal joint with one axis": ('type = "universal"\naxis = [1, 0, 0]', "m.toml: joint[1]: a universal joint takes axes"),
    "a pitch on a revolute joint": ('type = "revolute"\npitch = 0.1', "m.toml: joint[1].pitch: only a helical joint takes a pitch"),
    "a planar normal off the axes": ('type = "planar"\naxis = [1, 1, 0]', "m.toml: joint[1].axis: a planar joint's axis"),
    "an unknown type": ('type = "ball"', "m.toml: joint[1].type: expected 'revolute', 'prismatic', 'helical'"),
    "a spherical joint in a DH table": (None, "m.toml: joint[1].type: expected 'revolute', 'prismatic', got 'spherical'"),
}


@pytest.mark.parametrize("case", list(BAD))
def test_bad_joints_are_one_line_naming_the_key(case):
    body, message = BAD[case]
    text = ('convention = "frames"\n[[joint]]\nname = "a"\n' + body + "\nmass = 1\n") if body else \
        'convention = "dh"\n[[joint]]\ntype = "spherical"\n'
    with pytest.raises(ModelError) as info:
        parse_description(text, filename="m.toml")
    assert str(info.value).startswith(message), str(info.value)


URDF = """<robot name="slider">
  <link name="world"/>
  <joint name="free" type="floating"><parent link="world"/><child link="body"/><origin xyz="0 0 0.5"/></joint>
  <link name="body"><inertial><mass value="2"/><origin xyz="0.01 0 0.02"/><inertia ixx="0.05" iyy="0.06" izz="0.07" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="shoulder" type="revolute"><parent link="body"/><child link="arm"/><origin xyz="0.1 0 0" rpy="0.3 0 0"/>
    <axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="1" velocity="1"/></joint>
  <link name="arm"><inertial><mass value="1"/><origin xyz="0.2 0 0"/><inertia ixx="0.01" iyy="0.02" izz="0.02" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="table" type="planar"><parent link="arm"/><child link="puck"/><origin xyz="0.4 0 0" rpy="0 0.2 0"/><axis xyz="0 0 1"/></joint>
  <link name="puck"><inertial><mass value="0.5"/><origin xyz="0.02 0.01 0"/><inertia ixx="0.002" iyy="0.002" izz="0.003" ixy="0" ixz="0" iyz="0"/></inertial></link>
</robot>
"""


def test_urdf_floating_and_planar_joints_load_as_pinocchio_reads_them(tmp_path):
    """A floating joint from the root link is a floating base, a planar joint Pinocchio's planar:
    M and tau equal those of Pinocchio's own URDF model."""
    path = tmp_path / "slider.urdf"
    path.write_text(URDF)
    robot = symdyn.load(str(path))
    assert robot.floating and [link.joint for link in robot.links] == ["floating", "revolute", "planar"]
    f = symdyn.derive(robot, ["mass_matrix", "inverse_dynamics"]).numpy()
    model = pin.buildModelFromUrdf(str(path))
    data = model.createData()
    assert (model.nq, model.nv) == (robot.nq, robot.nv)
    for q, qd, qdd in states(model, seed=7):
        M = pin.crba(model, data, q)
        np.testing.assert_allclose(f.mass_matrix(q), np.triu(M) + np.triu(M, 1).T, atol=1e-12)
        np.testing.assert_allclose(f.inverse_dynamics(q, qd, qdd).ravel(), pin.rnea(model, data, q, qd, qdd), atol=1e-11)


def test_a_ball_pendulum_keeps_its_energy_and_its_unit_quaternion():
    """simulate on the joints' groups: a passive ball-jointed pendulum under an Euler-angle wrist,
    RK4 through `JointModel.integrate`; CVODES through `tangent`; both agree."""
    from symdyn.simulation.integration import simulate

    robot = parse_description(frames_file(["spherical", "spherical_zyx"]), filename="ball.toml")
    dynamics = symdyn.derive(robot, ["forward_dynamics", "inverse_dynamics", "kinetic_energy", "potential_energy"])
    qd0 = [0.8, -0.4, 0.3, 0.5, -0.2, 0.1]
    rk4 = simulate(dynamics, 0.5, dt=2e-4, qd0=qd0, prefer="numpy", integrator="rk4")
    assert np.ptp(rk4.energy) < 1e-10  # order 4 on the groups (order 2 without the dexp correction: 4e-8)
    np.testing.assert_allclose(np.linalg.norm(rk4.q[:, 0:4], axis=1), 1, atol=1e-12)
    dopri5 = simulate(dynamics, 0.5, dt=1e-2, qd0=qd0, prefer="numpy")  # the default: order 5 on the groups
    assert np.ptp(dopri5.energy) < 1e-10 and dopri5.steps < 500  # against rk4's 2500
    np.testing.assert_allclose(dopri5.q[-1], rk4.q[-1], atol=1e-8)
    cvodes = simulate(dynamics, 0.5, dt=1e-2, qd0=qd0, integrator="cvodes")
    np.testing.assert_allclose(cvodes.q[-1], rk4.q[-1], atol=1e-7)


def test_the_compiled_c_of_a_mixed_tree_equals_its_numpy_module(tree):
    robot, f, model = tree
    c = symdyn.derive(robot, ["mass_matrix", "inverse_dynamics", "forward_dynamics"]).compiled()
    for q, qd, qdd in states(model, seed=8):
        np.testing.assert_allclose(c.mass_matrix(q), f.mass_matrix(q), rtol=1e-13, atol=1e-14)
        np.testing.assert_allclose(c.inverse_dynamics(q, qd, qdd), f.inverse_dynamics(q, qd, qdd), rtol=1e-13, atol=1e-13)
        np.testing.assert_allclose(c.forward_dynamics(q, qd, qdd), f.forward_dynamics(q, qd, qdd), rtol=1e-12, atol=1e-12)


def test_the_regressors_are_linear_in_the_parameters_on_joints_of_several_coordinates():
    """Y(q, qd, qdd) pi = tau (Pinocchio's rnea) and Y_b beta = tau, with a ball and a universal
    joint in the tree (the base parameters found at unit quaternions)."""
    robot = parse_description(frames_file(["revolute", "spherical", "universal", "prismatic"], [-1, 0, 1, 1]), filename="m.toml")
    f = symdyn.derive(robot, ["regressor", "base_regressor"]).numpy()
    model = to_pinocchio(robot)
    data = model.createData()
    pi, beta = np.array(f.STANDARD_VALUES, dtype=float), np.array(f.BASE_VALUES, dtype=float)
    assert len(beta) < len(pi)
    for q, qd, qdd in states(model, seed=9):
        tau = pin.rnea(model, data, q, qd, qdd)
        np.testing.assert_allclose(f.regressor(q, qd, qdd) @ pi, tau, atol=1e-11)
        np.testing.assert_allclose(f.base_regressor(q, qd, qdd) @ beta, tau, atol=1e-9)
