"""Closed kinematic loops (`symdyn.algorithms.loops`): the bundled four-bar against its textbook
closed form (Freudenstein's position solution, the one-degree-of-freedom equation of motion by the
energy method), constrained forward dynamics against Pinocchio's constraintDynamics on planar and
spatial mechanisms with spherical and universal joints and point, revolute and weld loops, the
loop terms' structure (J_c the derivative of phi, gamma that of J_c qd), assembly, bad input."""

from __future__ import annotations

import numpy as np
import pytest

import symdyn
from symdyn.io.description import parse_description
from symdyn.model.robot import ModelError
from symdyn.robots import fourbar
from symdyn.simulation.assembly import AssemblyError, assemble, loop_velocities

pin = pytest.importorskip("pinocchio")

from symdyn.check.oracles import pinocchio_constraint_dynamics, to_pinocchio  # noqa: E402


@pytest.fixture(scope="module")
def four_bar():
    robot = fourbar.build()
    return robot, symdyn.derive(robot).numpy()


def freudenstein(theta2, a=fourbar.A, b=fourbar.B, c=fourbar.C, d=fourbar.D):
    """(theta3, theta4) of the open and crossed circuits (Norton 4.10, 4.13)."""
    K1, K2, K3 = d / a, d / c, (a * a - b * b + c * c + d * d) / (2 * a * c)
    K4, K5 = d / b, (c * c - d * d - a * a - b * b) / (2 * a * b)
    A = np.cos(theta2) - K1 - K2 * np.cos(theta2) + K3
    B = -2 * np.sin(theta2)
    C = K1 - (K2 + 1) * np.cos(theta2) + K3
    D = np.cos(theta2) - K1 + K4 * np.cos(theta2) + K5
    E = -2 * np.sin(theta2)
    F = K1 + (K4 - 1) * np.cos(theta2) + K5
    out = []
    for sign in (-1, 1):
        theta4 = 2 * np.arctan2(-B + sign * np.sqrt(B * B - 4 * A * C), 2 * A)
        theta3 = 2 * np.arctan2(-E + sign * np.sqrt(E * E - 4 * D * F), 2 * D)
        out.append((theta3, theta4))
    return out


def wrap(x):
    return (x + np.pi) % (2 * np.pi) - np.pi


def closed_form_q(theta2, guess):
    """symdyn's q = (crank, coupler relative to the crank, rocker) of the circuit nearest `guess`."""
    options = [np.array([theta2, theta3 - theta2, theta4]) for theta3, theta4 in freudenstein(theta2)]
    return min(options, key=lambda q: np.abs(wrap(q - guess)).max())


def test_the_four_bar_assembles_as_freudenstein_solves_it(four_bar):
    robot, f = four_bar
    assert [link.actuated for link in robot.links] == [True, False, False]
    guess = np.array([0.0, -0.3, 1.6])
    for theta2 in np.linspace(0, 2 * np.pi, 13)[:-1]:
        guess[0] = theta2
        q = assemble(robot, f, guess)
        assert np.abs(f.loop_residual(q)).max() <= 1e-12
        np.testing.assert_allclose(wrap(q - closed_form_q(theta2, q)), 0, atol=1e-10)
        guess = q  # along the circuit


def states(robot, f, count, seed, guess):
    """Assembled states with loop-consistent velocities, random torques: the actuated joints
    within 0.4 rad of an assembled `guess`."""
    rng = np.random.default_rng(seed)
    active = [k for k, link in enumerate(robot.links) if link.actuated and link.joint_model.nv == 1]
    for _ in range(count):
        q = guess.copy()
        q[active] += rng.uniform(-0.4, 0.4, len(active))
        try:
            q = assemble(robot, f, q)
        except AssemblyError:
            continue
        qd = loop_velocities(robot, f, q, rng.normal(size=robot.nv))
        yield q, qd, rng.normal(size=robot.nv)


def test_four_bar_dynamics_equal_pinocchios_constraint_dynamics(four_bar):
    robot, f = four_bar
    model = to_pinocchio(robot)
    data = model.createData()
    n = 0
    for q, qd, tau in states(robot, f, 6, 0, np.array([0.0, -0.3, 1.6])):
        qdd = f.constrained_forward_dynamics(q, qd, tau).ravel()
        lam = f.constraint_forces(q, qd, tau).ravel()
        J = f.constraint_jacobian(q)
        assert lam.shape == (2,)  # the point loop's z row is dependent: x and y kept
        np.testing.assert_allclose(J @ qdd + f.constraint_bias(q, qd).ravel(), 0, atol=1e-12)
        np.testing.assert_allclose(qdd, pinocchio_constraint_dynamics(robot, model, q, qd, tau), atol=1e-9)
        M = f.mass_matrix(q)
        pin_force = M @ qdd + pin.nonLinearEffects(model, data, q, qd) - tau  # J^T lambda, in any frame
        np.testing.assert_allclose(J[:2].T @ lam, pin_force, atol=1e-9)
        n += 1
    assert n >= 4


def reduced_equation(theta, theta_d, theta_dd, h=1e-4):
    """tau of the crank by the energy method on the closed-form positions (Norton 11.12; Lagrange
    in the one coordinate theta): T = 1/2 M_red(theta) theta_d^2, M_red = sum m |dr_G/dtheta|^2 +
    I (dphi/dtheta)^2, tau = M_red theta_dd + 1/2 M_red' theta_d^2 + dU/dtheta."""
    a, b, c, d = fourbar.A, fourbar.B, fourbar.C, fourbar.D
    m = fourbar.MASSES
    inertia = [mass * length**2 / 12 for mass, length in zip(m, (a, b, c))]

    def bodies(t):
        theta3, theta4 = freudenstein(t)[0]
        A = a * np.array([np.cos(t), np.sin(t)])
        centres = [A / 2, A + b / 2 * np.array([np.cos(theta3), np.sin(theta3)]),
                   np.array([d, 0]) + c / 2 * np.array([np.cos(theta4), np.sin(theta4)])]
        return centres, [t, theta3, theta4]

    def mass(t):
        (c1, a1), (c2, a2) = bodies(t + h), bodies(t - h)
        return sum(mi * np.sum(((p - r) / (2 * h)) ** 2) + Ii * ((x - y) / (2 * h)) ** 2
                   for mi, Ii, p, r, x, y in zip(m, inertia, c1, c2, a1, a2))

    def potential(t):
        return sum(mi * 9.81 * p[1] for mi, p in zip(m, bodies(t)[0]))

    M = mass(theta)
    dM = (mass(theta + h) - mass(theta - h)) / (2 * h)
    dU = (potential(theta + h) - potential(theta - h)) / (2 * h)
    return M * theta_dd + dM * theta_d**2 / 2 + dU


def test_the_crank_torque_is_the_textbook_one_degree_of_freedom_equation(four_bar):
    robot, f = four_bar
    rng = np.random.default_rng(3)
    for theta in rng.uniform(-np.pi, np.pi, 4):
        theta_d, theta_dd = rng.normal(size=2)
        h = 1e-5  # the state (q, qd, qdd) of the open circuit along theta(t)
        qs = [closed_form_q(t, assemble(robot, f, np.array([t, -0.3, 1.6]))) for t in (theta - h, theta, theta + h)]
        W = (qs[2] - qs[0]) / (2 * h)
        dW = (qs[2] - 2 * qs[1] + qs[0]) / h**2
        q, qd, qdd = qs[1], W * theta_d, W * theta_dd + dW * theta_d**2
        tau_a = f.constrained_inverse_dynamics(q, qd, qdd).ravel()
        assert tau_a.shape == (1,)
        branch = freudenstein(theta)[0]
        if np.abs(wrap(q[1] + q[0] - branch[0])) > 1e-6:
            continue  # the crossed circuit: the reduced equation below is of the open one
        np.testing.assert_allclose(tau_a[0], reduced_equation(theta, theta_d, theta_dd), rtol=1e-5, atol=1e-6)
        tau = np.array([tau_a[0], 0, 0])
        np.testing.assert_allclose(f.constrained_forward_dynamics(q, qd, tau).ravel(), qdd, atol=1e-6)


def test_the_reduced_equation_is_the_textbook_one_and_its_printed_form_agrees(four_bar):
    """M_a and h_a against the energy method (M_red = tau at theta_dd = 1 less tau at 0, h = tau
    at 0); tau_a = M_a qdd_a + h_a = constrained_inverse_dynamics; the printed form N_M / Delta^2
    and N_h / Delta^2 (the LaTeX report's) equals them; the actuation margin in (0, 1]."""
    robot, f = four_bar
    d = symdyn.derive(robot)
    rng = np.random.default_rng(11)
    checked = 0
    for theta in rng.uniform(-np.pi, np.pi, 6):
        theta_d = rng.normal()
        q = closed_form_q(theta, assemble(robot, f, np.array([theta, -0.3, 1.6])))
        if np.abs(wrap(q[1] + q[0] - freudenstein(theta)[0][0])) > 1e-6:
            continue  # the crossed circuit
        qd = loop_velocities(robot, f, q, np.array([theta_d, 0, 0]))
        Ma, ha = f.reduced_mass_matrix(q).reshape(1, 1), f.reduced_bias(q, qd).ravel()
        textbook_h = reduced_equation(theta, theta_d, 0.0)
        np.testing.assert_allclose(Ma[0, 0], reduced_equation(theta, theta_d, 1.0) - textbook_h, rtol=1e-6)
        np.testing.assert_allclose(ha[0], textbook_h, rtol=1e-5, atol=1e-7)
        delta = d.program("actuation_determinant")(q)[0]
        np.testing.assert_allclose(d.program("reduced_mass_numerator")(q).reshape(1, 1) / delta**2, Ma, rtol=1e-12)
        np.testing.assert_allclose(d.program("reduced_bias_numerator")(q, qd) / delta**2, ha, rtol=1e-10)
        margin = f.actuation_margin(q).ravel()[0]
        assert 0 < margin <= 1
        checked += 1
    assert checked >= 2
    for q, qd, qdd in states(robot, f, 3, 2, np.array([0.0, -0.3, 1.6])):
        qdd = loop_velocities(robot, f, q, qdd) - np.linalg.lstsq(f.constraint_jacobian(q), f.constraint_bias(q, qd).ravel(), rcond=None)[0]
        np.testing.assert_allclose(f.constraint_jacobian(q) @ qdd + f.constraint_bias(q, qd).ravel(), 0, atol=1e-10)
        np.testing.assert_allclose(f.reduced_mass_matrix(q).reshape(1, 1) @ qdd[:1] + f.reduced_bias(q, qd).ravel(),
                                   f.constrained_inverse_dynamics(q, qd, qdd).ravel(), rtol=1e-10, atol=1e-12)


def test_the_actuation_margin_is_zero_at_the_dead_centre_of_a_rocker_driven_four_bar():
    """The four-bar driven from its rocker has dead centres (Norton 4.12): crank and coupler in
    line (q2 = 0), where the rocker does not determine the crank. The actuation margin is 0 there
    and positive around it; the constrained inverse dynamics is not finite there, which is what
    the margin warns of."""
    toml = fourbar.TOML.replace('name = "coupler"\nparent = "crank"', 'name = "coupler"\nparent = "crank"')
    toml = toml.replace('parent = "base"\nmass', 'parent = "base"\nactuated = false\nmass', 1)
    toml = toml.replace('xyz = [0.3, 0, 0]\nactuated = false', 'xyz = [0.3, 0, 0]', 1)
    robot = parse_description(toml, filename="rocker_driven.toml")
    assert [link.actuated for link in robot.links] == [False, False, True]
    f = symdyn.derive(robot).numpy()
    a, b, c, d = fourbar.A, fourbar.B, fourbar.C, fourbar.D
    theta = np.arccos(((a + b) ** 2 + d * d - c * c) / (2 * (a + b) * d))  # crank and coupler in line
    pin = (a + b) * np.array([np.cos(theta), np.sin(theta)])
    q = np.array([theta, 0.0, np.arctan2(pin[1], pin[0] - d)])
    assert np.abs(f.loop_residual(q)).max() <= 1e-12
    assert abs(f.actuation_margin(q).ravel()[0]) <= 1e-12
    with np.errstate(all="ignore"):
        assert not np.isfinite(f.constrained_inverse_dynamics(q, np.zeros(3), np.zeros(3))).all()
    q[2] += 0.1  # into the rocker's range (the dead centre is one end of it)
    q = assemble(robot, f, q)
    assert f.actuation_margin(q).ravel()[0] > 1e-3
    q[2] -= 0.2  # out of it: no assembly
    with pytest.raises(AssemblyError, match="did not close"):
        assemble(robot, f, q)


def test_the_jacobian_and_bias_are_the_derivatives_of_the_loop_equations(four_bar):
    robot, f = four_bar
    h = 1e-6
    for q, qd, _ in states(robot, f, 3, 5, np.array([0.0, -0.3, 1.6])):
        dphi = (f.loop_residual(q + h * qd) - f.loop_residual(q - h * qd)).ravel() / (2 * h)
        np.testing.assert_allclose(f.constraint_jacobian(q) @ qd, dphi, atol=1e-8)
        qd_any = np.random.default_rng(1).normal(size=3)  # gamma = Jdot qd for any qd, not only closed ones
        dJ = (f.constraint_jacobian(q + h * qd_any) - f.constraint_jacobian(q - h * qd_any)) / (2 * h)
        np.testing.assert_allclose(f.constraint_bias(q, qd_any).ravel(), dJ @ qd_any, atol=1e-7)


SPATIAL = '''name = "rusr"
convention = "frames"
gravity = [0, 0, -9.81]

[[joint]]
name = "crank"
type = "revolute"
axis = [0, 0, 1]
mass = 0.4
com = [0.05, 0, 0]
inertia = [1e-4, 8e-4, 8e-4, 0, 0, 0]

[[joint]]
name = "rod"
type = "{rod}"
{axes}xyz = [0.1, 0, 0.05]
actuated = false
mass = 0.3
com = [0.15, 0, 0]
inertia = [2e-4, 2.3e-3, 2.3e-3, 0, 0, 0]

[[joint]]
name = "rocker"
parent = "base"
type = "revolute"
axis = [1, 0, 0]
xyz = [0.12, 0.25, 0.0]
actuated = false
mass = 0.5
com = [0, 0.07, 0]
inertia = [1e-3, 1e-4, 1e-3, 0, 0, 0]

[[loop]]
type = "point"
a = "rod"
a_xyz = [{length}, 0, 0]
b = "rocker"
b_xyz = [0, 0.14, 0]
'''


def spatial(rod: str):
    """A spatial four-bar (R-U-S-R or R-S-S-R: the rod's far end closes on the rocker by a ball
    joint), the rod's length chosen so that the loop closes at q1 = 0.3, rocker 0.5."""
    axes = "axes = [[0, 0, 1], [0, 1, 0]]\n" if rod == "universal" else ""
    crank_end = np.array([0.1 * np.cos(0.3), 0.1 * np.sin(0.3), 0.05])
    rocker_end = np.array([0.12, 0.25 + 0.14 * np.cos(0.5), 0.14 * np.sin(0.5)])
    length = float(np.linalg.norm(rocker_end - crank_end))
    return parse_description(SPATIAL.format(rod=rod, axes=axes, length=repr(length)), filename="rusr.toml")


@pytest.mark.parametrize("rod", ["universal", "spherical"])
def test_spatial_loops_with_universal_and_ball_joints_equal_pinocchio(rod):
    robot = spatial(rod)
    f = symdyn.derive(robot).numpy()
    model = to_pinocchio(robot)
    guess = np.array([0.3, 0.5, 0.2, 0.5]) if rod == "universal" else np.array([0.3, 0, 0, 0, 1, 0.5])
    checked = 0
    for q, qd, tau in states(robot, f, 5, 7, assemble(robot, f, guess)):
        qdd = f.constrained_forward_dynamics(q, qd, tau).ravel()
        np.testing.assert_allclose(qdd, pinocchio_constraint_dynamics(robot, model, q, qd, tau), atol=1e-9)
        if rod == "universal":  # one degree of freedom: the crank's torque moves it
            tau_a = f.constrained_inverse_dynamics(q, qd, qdd).ravel()
            tau_tree = f.inverse_dynamics(q, qd, qdd).ravel()
            J = f.constraint_jacobian(q)
            mu = np.linalg.solve(J[:, 1:].T, tau_tree[1:])
            np.testing.assert_allclose(tau_a, tau_tree[:1] - J[:, :1].T @ mu, atol=1e-10)
            np.testing.assert_allclose(tau_a, tau[:1] - J[:, :1].T @ np.linalg.solve(J[:, 1:].T, tau[1:]), atol=1e-9)
        checked += 1
    assert checked >= 3
    if rod == "spherical":  # the rod spins about itself: 2 degrees of freedom, one actuated joint
        assert "constrained_inverse_dynamics" in symdyn.derive(robot).undefined()


FIVE_BAR = '''name = "five_{kind}"
convention = "frames"
gravity = [0, -9.81, 0]
{joints}
[[loop]]
type = "{kind}"
a = "{a}"
a_xyz = [0.3, 0, 0]
b = "{b}"
{b_pose}
{axis}'''

BAR = '''
[[joint]]
name = "{name}"
parent = "{parent}"
xyz = [{x}, 0, 0]
actuated = {actuated}
mass = {mass}
com = [{half}, 0, 0]
inertia = [1e-3, {I}, {I}, 0, 0, 0]
'''


def bars(specs) -> str:
    """[[joint]] tables of slender bars: (name, parent, offset along the parent, length, actuated)."""
    return "".join(BAR.format(name=n, parent=p, x=x, actuated=str(a).lower(), mass=length * 2, half=length / 2,
                              I=length * 2 * length**2 / 12) for n, p, x, length, a in specs)


def five_bar(kind: str):
    """A planar five-bar (two actuated cranks at (0, 0) and (0.5, 0), two distal bars) closed by a
    point or a revolute loop; for "weld", a 4R chain whose last bar is welded to the base at the
    pose it has at q = (1.2, -1.5, 1.9, 1.5) (one degree of freedom, two actuated joints' worth of
    rows: the weld's three planar rows are kept, its out-of-plane three dropped)."""
    if kind == "weld":
        q = [1.2, -1.5, 1.9, 1.5]
        lengths = [0.4, 0.3, 0.4, 0.3]
        angle, point = np.cumsum(q), np.zeros(2)
        for k in range(4):
            point = point + lengths[k] * np.array([np.cos(angle[k]), np.sin(angle[k])])
        joints = bars([("l1", "base", 0, 0.4, True), ("l2", "l1", 0.4, 0.3, False), ("l3", "l2", 0.3, 0.4, False),
                       ("l4", "l3", 0.4, 0.3, False)])
        pose = f"b_xyz = [{float(point[0])!r}, {float(point[1])!r}, 0]\nb_rpy = [0, 0, {float(angle[-1])!r}]"
        return FIVE_BAR.format(kind=kind, joints=joints, a="l4", b="base", b_pose=pose, axis=""), np.array(q)
    joints = bars([("l1", "base", 0, 0.4, True), ("l2", "l1", 0.4, 0.3, False), ("l3", "base", 0.5, 0.4, True),
                   ("l4", "l3", 0.4, 0.3, False)])
    return (FIVE_BAR.format(kind=kind, joints=joints, a="l2", b="l4", b_pose="b_xyz = [0.3, 0, 0]",
                            axis='axis = [0, 0, 1]' if kind == "revolute" else ""), np.array([1.2, -1.5, 1.9, 1.5]))


@pytest.mark.parametrize("kind", ["point", "revolute", "weld"])
def test_planar_closed_chains_with_every_loop_type_equal_pinocchio(kind):
    """Point and revolute loops on a five-bar, a weld on a 4R chain: the out-of-plane rows of
    each loop dropped as dependent, qdd as Pinocchio's constraintDynamics."""
    text, guess = five_bar(kind)
    robot = parse_description(text, filename="five.toml")
    dynamics = symdyn.derive(robot)
    f = dynamics.numpy()
    rows = dynamics.program("constrained_forward_dynamics").metadata["loop_rows"]
    assert len(rows) == (3 if kind == "weld" else 2)
    model = to_pinocchio(robot)
    checked = 0
    for q, qd, tau in states(robot, f, 5, 11, assemble(robot, f, guess)):
        qdd = f.constrained_forward_dynamics(q, qd, tau).ravel()
        np.testing.assert_allclose(qdd, pinocchio_constraint_dynamics(robot, model, q, qd, tau), atol=1e-8)
        checked += 1
    assert checked >= 3


BAD_LOOPS = {
    "an unknown link": ('a = "l9"\nb = "base"', "m.toml: loop[1].a: 'l9' is not a link"),
    "a link and itself": ('a = "l1"\nb = "l1"', "m.toml: loop[1].b: the loop closes between link 'l1' and itself"),
    "an unknown type": ('type = "ball"\na = "l1"\nb = "base"', "m.toml: loop[1].type: expected one of 'point', 'revolute', 'weld'"),
    "a revolute loop without an axis": ('type = "revolute"\na = "l1"\nb = "base"', "m.toml: loop[1]: a revolute loop needs its hinge axis"),
    "an axis on a point loop": ('a = "l1"\nb = "base"\naxis = [0, 0, 1]', "m.toml: loop[1].axis: only a revolute loop takes an axis"),
    "an unknown key": ('a = "l1"\nb = "base"\nc = 1', "m.toml: loop[1].c: unknown key"),
    "a zero hinge axis": ('type = "revolute"\na = "l1"\nb = "base"\naxis = [0, 0, 0]', "m.toml: loop[1].axis: the hinge axis is the zero vector"),
}


@pytest.mark.parametrize("case", list(BAD_LOOPS))
def test_bad_loops_are_one_line_naming_the_key(case):
    body, message = BAD_LOOPS[case]
    text = 'convention = "frames"\n[[joint]]\nname = "l1"\nmass = 1\n[[loop]]\n' + body + "\n"
    with pytest.raises(ModelError) as info:
        parse_description(text, filename="m.toml")
    assert str(info.value).startswith(message), str(info.value)


def test_a_loopless_robot_writes_no_loop_functions():
    dynamics = symdyn.derive(symdyn.load("planar2r"))
    assert not any(name.startswith(("loop", "constrain")) for name in dynamics.exports)


def test_a_passive_four_bar_swings_on_its_loop_with_its_energy():
    """simulate: RK4 on constrained_forward_dynamics with the state projected onto the loop after
    each step, 2 s of a passive four-bar at the default step: |phi| <= 1e-8, the energy within 1e-6
    (it swings through about 4.5 rad of the crank)."""
    from symdyn.simulation.integration import simulate

    dynamics = symdyn.derive(fourbar.build())
    trajectory = simulate(dynamics, 2.0, q0=[0.5, -0.3, 1.6], prefer="numpy")
    f = dynamics.numpy()
    assert np.abs(f.loop_residual(trajectory.q)).max() <= 1e-8
    assert np.abs(np.einsum("kij,kj->ki", f.constraint_jacobian(trajectory.q), trajectory.qd)).max() <= 1e-10
    assert np.ptp(trajectory.energy) <= 1e-6
    assert np.ptp(trajectory.q[:, 0]) > 3  # it does swing


@pytest.mark.parametrize("name", ["fivebar", "delta", "stewart"])
def test_the_bundled_delta_and_stewart_platform_equal_pinocchio(name):
    """The Delta (three arms, U-S parallelograms, 5 point loops) and the 6-UPS Gough-Stewart
    platform: closed at q = 0, assembled near it, qdd as Pinocchio's constraintDynamics, and
    constrained inverse dynamics undoing constrained forward dynamics with the actuated joints'
    torques only."""
    from symdyn.simulation.integration import neutral

    robot = symdyn.load(name)
    f = symdyn.derive(robot, ["loop_residual", "constraint_jacobian", "constrained_forward_dynamics",
                              "constrained_inverse_dynamics"]).numpy()
    assert np.abs(f.loop_residual(neutral(robot))).max() < 1e-12
    model = to_pinocchio(robot)
    active = [robot.coordinate_index("v")[i] for i in robot.coordinates if robot.links[i].actuated]
    rng = np.random.default_rng(2)
    for _ in range(2):
        q = neutral(robot)
        q[active] += rng.uniform(-0.1, 0.1, len(active))  # one coordinate each: q and v indices agree for them
        q = assemble(robot, f, q)
        qd = np.zeros(robot.nv)
        qd[active] = rng.normal(size=len(active))
        qd = loop_velocities(robot, f, q, qd)
        tau = np.zeros(robot.nv)
        tau[active] = rng.normal(size=len(active))
        qdd = f.constrained_forward_dynamics(q, qd, tau).ravel()
        np.testing.assert_allclose(qdd, pinocchio_constraint_dynamics(robot, model, q, qd, tau), atol=1e-9)
        np.testing.assert_allclose(f.constrained_inverse_dynamics(q, qd, qdd).ravel(), tau[active], atol=1e-10)


def test_baumgarte_stabilization_drives_the_loop_error_as_a_damped_oscillator(four_bar):
    """stabilized_forward_dynamics: at (alpha, beta) = (0, 0) the plain KKT solution; off the loop,
    J qdd + gamma + 2 alpha J qd + beta^2 phi = 0 (so phi'' + 2 alpha phi' + beta^2 phi = 0), the
    compiled C the same."""
    robot, f = four_bar
    c = symdyn.derive(robot, ["stabilized_forward_dynamics", "constrained_forward_dynamics"]).compiled()
    for q, qd, tau in states(robot, f, 2, 13, np.array([0.0, -0.3, 1.6])):
        np.testing.assert_allclose(f.stabilized_forward_dynamics(q, qd, tau, [0, 0]).ravel(),
                                   f.constrained_forward_dynamics(q, qd, tau).ravel(), atol=1e-12)
        q_off, qd_off = q + [0, 0.01, -0.02], qd + [0, 0.1, 0.05]  # the loop open by about a centimetre
        alpha, beta = 5.0, 10.0
        qdd = f.stabilized_forward_dynamics(q_off, qd_off, tau, [alpha, beta]).ravel()
        J, gamma, phi = f.constraint_jacobian(q_off), f.constraint_bias(q_off, qd_off).ravel(), f.loop_residual(q_off).ravel()
        np.testing.assert_allclose((J @ qdd + gamma + 2 * alpha * J @ qd_off + beta**2 * phi)[:2], 0, atol=1e-12)
        np.testing.assert_allclose(c.stabilized_forward_dynamics(q_off, qd_off, tau, [alpha, beta]).ravel(), qdd, rtol=1e-12, atol=1e-12)


def test_the_casadi_functions_of_the_loop_terms_equal_the_numpy_module(four_bar):
    import casadi as ca

    from symdyn.export.casadi_export import to_casadi

    robot, f = four_bar
    functions = to_casadi(symdyn.derive(robot))
    q = assemble(robot, f, [0.4, -0.3, 1.6])
    qd, tau, gains = loop_velocities(robot, f, q, [0.7, 0, 0]), np.array([0.1, 0, 0]), np.array([3.0, 4.0])
    args = {"q": q, "qd": qd, "qdd": f.constrained_forward_dynamics(q, qd, tau).ravel(), "tau": tau, "baumgarte": gains}
    for name in symdyn.dynamics.registry.LOOP_FUNCTIONS:
        function = functions[name]
        inputs = [ca.DM(args[function.name_in(k)]) for k in range(function.n_in())]
        expected = getattr(f, name)(*[args[function.name_in(k)] for k in range(function.n_in())])
        np.testing.assert_allclose(np.array(function(*inputs)).ravel(), np.asarray(expected).ravel(), rtol=1e-12, atol=1e-13)


@pytest.mark.parametrize("name", ["fourbar", "fivebar", "delta", "stewart"])
def test_the_generated_c_assembles_as_the_python_assembly(name, tmp_path):
    """`<prefix>_assemble` of the C target (compiled strict): from the same guesses the same
    configuration as `symdyn.simulation.assembly.assemble` on the NumPy module, |phi| <= 1e-12,
    quaternions unit; -1 for a configuration the actuated joints cannot reach."""
    import ctypes

    from codegen_helpers import compile_shared

    from symdyn.export import c
    from symdyn.simulation.configuration import unit_vectors
    from symdyn.simulation.integration import neutral

    robot = symdyn.load(name)
    dynamics = symdyn.derive(robot, ["loop_residual", "constraint_jacobian"])
    f = dynamics.numpy()
    prefix = c.context(dynamics)["prefix"]
    lib = ctypes.CDLL(str(compile_shared(c.export(dynamics), tmp_path)))
    assemble_c = getattr(lib, f"{prefix}_assemble")
    assemble_c.restype = ctypes.c_int
    assemble_c.argtypes = [np.ctypeslib.ndpointer(np.float64, flags="C_CONTIGUOUS,WRITEABLE"), ctypes.c_int, ctypes.c_double]
    active = [robot.coordinate_index("q")[i] for i in robot.coordinates if robot.links[i].actuated]
    guess = {"fourbar": np.array([0.0, -0.3, 1.6])}.get(name, neutral(robot))
    rng = np.random.default_rng(4)
    for _ in range(3):
        q0 = guess.copy()
        q0[active] += rng.uniform(-0.1, 0.1, len(active))
        expected = assemble(robot, f, q0)
        q = q0.copy()
        steps = assemble_c(q, 50, 1e-12)
        assert 0 < steps <= 50
        assert np.abs(f.loop_residual(q)).max() <= 1e-12
        np.testing.assert_allclose(q[active], q0[active], rtol=0, atol=0)  # the actuated joints untouched
        np.testing.assert_allclose(q, expected, atol=1e-8)
        for _, block in unit_vectors(robot):
            assert abs(np.linalg.norm(q[block]) - 1) <= 1e-14
    q = guess.copy()
    q[active[0]] += 10.0 if name == "stewart" else 0.0
    if name == "stewart":  # one leg ten metres longer: out of reach
        assert assemble_c(q, 50, 1e-12) == -1
    q = guess.copy()
    q[active[0]] = np.nan  # NaN is no solution
    assert assemble_c(q, 50, 1e-12) == -1


def test_show_reads_the_reduced_terms_as_numerator_over_delta_squared(tmp_path):
    from cli_helpers import run_symdyn

    result = run_symdyn("show", "fourbar", "--terms", "reduced_mass_matrix", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert "M_a = N_M / Delta^2" in result.stdout and "Delta1 = 0.075 c3 s12 - 0.075 c12 s3" in result.stdout
    assert "N_M1 = " in result.stdout and "**(-" not in result.stdout  # no nested fractions
