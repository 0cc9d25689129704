"""`symdyn simulate` and `symdyn.simulation.integration`: energy conservation of a passive frictionless arm,
agreement with a fine-step integration of Pinocchio's aba, a damped arm coming to rest, CVODES
against RK4, and the command's output and bad input."""

from __future__ import annotations

import numpy as np
import pytest

import symdyn
from cli_helpers import run_symdyn, snapshot
from conftest import random_chain
from symdyn.model.builders import DH
from symdyn.simulation.integration import simulate

DURATION = 2.0


def pinocchio_reference(pin, model, q0, duration, dt=2.5e-4):
    """The final state of RK4 on pinocchio.aba (zero torque) at a fine step."""
    data = model.createData()
    tau = np.zeros(model.nv)

    def f(q, v):
        return pin.aba(model, data, q, v, tau)

    q, v = np.array(q0, float), np.zeros(model.nv)
    for _ in range(int(round(duration / dt))):
        a1 = f(q, v)
        a2 = f(q + dt / 2 * v, v + dt / 2 * a1)
        a3 = f(q + dt / 2 * (v + dt / 2 * a1), v + dt / 2 * a2)
        a4 = f(q + dt * (v + dt / 2 * a2), v + dt * a3)
        q, v = q + dt / 6 * (v + 2 * (v + dt / 2 * a1) + 2 * (v + dt / 2 * a2) + v + dt * a3), v + dt / 6 * (a1 + 2 * a2 + 2 * a3 + a4)
    return q, v


def check_passive_arm(robot, model, q0, state_dt=None, reference_dt=2.5e-4):
    """From rest: |E - E(0)| <= 1e-6 of the swing of U over 2 s at the default step, and the final
    state (at the default step, or at `state_dt` for an arm whose wrist whips) within 1e-6 of the
    fine-step Pinocchio reference."""
    pin = pytest.importorskip("pinocchio")
    dynamics = symdyn.derive(robot)
    trajectory = simulate(dynamics, DURATION, q0=q0)
    U = dynamics.numpy().potential_energy(trajectory.q)[:, 0]
    swing = U.max() - U.min()
    assert swing > 1.0  # the arm really falls
    assert np.max(np.abs(trajectory.energy - trajectory.energy[0])) <= 1e-6 * swing
    if state_dt is not None:
        trajectory = simulate(dynamics, DURATION, q0=q0, dt=state_dt)
    q, v = pinocchio_reference(pin, model, q0, DURATION, reference_dt)
    assert np.max(np.abs(trajectory.q[-1] - q)) <= 1e-6
    assert np.max(np.abs(trajectory.qd[-1] - v)) <= 1e-6


def test_passive_three_link_arm_conserves_energy_and_matches_pinocchio():
    from symdyn.check.oracles import to_pinocchio

    robot = random_chain(11, 3)
    check_passive_arm(robot, to_pinocchio(robot), [0.4, -0.8, 1.0])


@pytest.mark.slow
def test_passive_ur5_conserves_energy_and_matches_pinocchio():
    from symdyn.check.oracles import to_pinocchio

    robot = symdyn.load("ur5")
    check_passive_arm(robot, to_pinocchio(robot), [0.3, -1.0, 0.5, 0.2, 0.1, 0.0])


@pytest.mark.slow
def test_passive_z1_urdf_conserves_energy_and_matches_pinocchio():
    pin = pytest.importorskip("pinocchio")
    from symdyn.io import read_urdf
    from pinocchio_urdf import reduced_pinocchio
    from urdf_paths import robot_file

    path = robot_file("z1_description/urdf/z1.urdf")
    robot = read_urdf(str(path), tip="gripperStator")  # the gripper's own joint left out
    robot = robot.replace(links=tuple(link.replace(viscous=0, coulomb_pos=0, coulomb_neg=0) for link in robot.links))
    # the light wrist whips up to 60 rad/s: at the default step the final state is 1e-4 off (the
    # step's error, dt^4); the state comparison takes 1e-4 s steps against a 2.5e-5 s reference
    check_passive_arm(robot, reduced_pinocchio(pin, path, robot), [0.5, 1.0, -1.0, 0.5, 0.3, 0.2],
                      state_dt=1e-4, reference_dt=2.5e-5)


def damped_arm() -> symdyn.Robot:
    rows = [DH(a=0.5, mass=2.0, com=(-0.25, 0, 0), inertia=(0.01, 0.05, 0.05, 0, 0, 0), viscous=0.8),
            DH(a=0.4, mass=1.0, com=(-0.2, 0, 0), inertia=(0.005, 0.02, 0.02, 0, 0, 0), viscous=0.5)]
    return symdyn.from_dh(rows, name="damped", gravity=(0, -9.81, 0), tool=None)


def test_damped_arm_comes_to_rest_hanging_down():
    dynamics = symdyn.derive(damped_arm())
    trajectory = simulate(dynamics, 30.0, dt=5e-3, q0=[0.3, 0.5], prefer="numpy")
    assert np.max(np.abs(trajectory.qd[-1])) < 1e-3
    assert np.allclose(trajectory.q[-1], [-np.pi / 2, 0], atol=1e-3)
    assert np.all(np.diff(trajectory.energy) <= 1e-9)  # friction only takes energy out


def test_cvodes_agrees_with_rk4_and_computed_torque_reaches_the_set_point():
    pytest.importorskip("casadi")
    dynamics = symdyn.derive(damped_arm())
    rk4 = simulate(dynamics, 1.0, q0=[0.3, 0.5], qd0=[1.0, -1.0], prefer="numpy", integrator="rk4")
    cvodes = simulate(dynamics, 1.0, q0=[0.3, 0.5], qd0=[1.0, -1.0], integrator="cvodes", prefer="numpy")
    assert np.max(np.abs(rk4.q - cvodes.q)) <= 1e-7
    controlled = simulate(dynamics, 2.0, q0=[0.3, 0.5], controller=([1.0, -0.5], 100.0, 20.0), prefer="numpy")
    assert np.allclose(controlled.q[-1], [1.0, -0.5], atol=1e-5)


@pytest.mark.parametrize("bad", [["--duration", "-1"], ["--duration", "1", "--q0", "1,2"], ["--duration", "x"],
                                 ["--duration", "1", "--q0", "a,0,0"], ["--duration", "0.1", "--dt", "1"]])
def test_bad_input_is_one_line_exit_2_and_nothing_written(tmp_path, bad):
    result = run_symdyn("simulate", "mr3link", *bad, cwd=tmp_path)
    assert result.returncode == 2 and len(result.stderr.strip().splitlines()) == 1, result.stderr
    assert snapshot(tmp_path) == {}


def test_simulate_writes_the_trajectory(tmp_path):
    result = run_symdyn("simulate", "mr3link", "--duration", "0.2", "--q0", "0.5,0.2,0", "--out", "sim", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    rows = (tmp_path / "sim" / "trajectory.csv").read_text().splitlines()
    assert rows[0] == "t,q1,q2,q3,qd1,qd2,qd3,qdd1,qdd2,qdd3,tau1,tau2,tau3,energy,work,dissipated,balance"
    assert len(rows) == 402
    table = np.array([[float(x) for x in r.split(",")] for r in rows[1:]])
    energy, work, dissipated, balance = table[:, -4:].T
    assert np.max(np.abs(energy - energy[0])) < 1e-6
    np.testing.assert_allclose(balance, energy - energy[0] - work + dissipated, atol=1e-12)
    assert "energy balance" in result.stdout and "drift" not in result.stdout
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        assert "pip install 'symdyn[plot]'" in result.stdout
    else:
        assert (tmp_path / "sim" / "trajectory.png").stat().st_size > 0


# -- error control, honest energy, friction that sticks, limits, stiffness (issue: simulation you can trust)


def pendulum(coulomb: float, viscous: float = 0.0, limits=()) -> symdyn.Robot:
    """One link of 1 kg at 0.5 m under gravity along -y, I = 0.02 kg m^2 about its centre."""
    row = DH(a=0.5, mass=1.0, com=(-0.25, 0, 0), inertia=(0.001, 0.02, 0.02, 0, 0, 0), viscous=viscous,
             coulomb=coulomb, limits=limits)
    return symdyn.from_dh([row], name="pendulum", gravity=(0, -9.81, 0), tool=None)


def test_the_energy_balance_closes_with_friction_and_under_computed_torque():
    """E - E(0) - W + D = 0 to the integration's accuracy: the damped arm (D the friction's share,
    W = 0), and computed torque (W the controller's work) with viscous friction."""
    dynamics = symdyn.derive(damped_arm())
    passive = simulate(dynamics, 3.0, q0=[0.3, 0.5], qd0=[1.0, -1.0], prefer="numpy")
    assert passive.dissipated[-1] > 1.0 and np.all(passive.work == 0)  # friction took out joules
    assert np.abs(passive.balance).max() <= 1e-8
    controlled = simulate(dynamics, 2.0, q0=[0.3, 0.5], controller=([1.0, -0.5], 100.0, 20.0), prefer="numpy")
    assert abs(controlled.work[-1]) > 0.1
    assert np.abs(controlled.balance).max() <= 1e-8
    cvodes = simulate(dynamics, 3.0, q0=[0.3, 0.5], qd0=[1.0, -1.0], prefer="numpy", integrator="cvodes")
    assert np.abs(cvodes.balance).max() <= 1e-5  # W and D by the trapezoidal rule on the samples


def test_coulomb_friction_holds_a_pendulum_at_rest_and_lets_a_heavier_torque_slip_it():
    """Karnopp's stick: gravity's 4.905 sin(q) N m below the 2 N m Coulomb level holds the
    pendulum exactly (and in a few steps, not picosecond chatter); above it, it slides as
    I_O qdd = -m g r cos q - Fc sign(qd) until it stops, its energy balance closed."""
    from symdyn.simulation.integration import STICK_SPEED

    dynamics = symdyn.derive(pendulum(coulomb=2.0))
    held = simulate(dynamics, 1.0, q0=[-np.pi / 2 + 0.3], prefer="numpy")  # 4.905 sin(0.3) = 1.45 < 2
    assert np.all(held.q == held.q[0]) and np.all(held.qd == 0) and held.steps < 50
    assert np.all(held.qdd == 0)  # the CSV's qdd is the one integrated, friction holding it
    falls = simulate(dynamics, 3.0, q0=[0.5], prefer="numpy")
    inertia = 0.02 + 1.0 * 0.25**2
    start = falls.qdd[1][0]
    np.testing.assert_allclose(start, (-9.81 * 0.25 * np.cos(falls.q[1][0]) + 2.0) / inertia, rtol=1e-9)  # qd < 0: +Fc
    assert np.abs(falls.qd[-1]).max() <= STICK_SPEED  # it comes to rest where friction holds it
    assert abs(9.81 * 0.25 * np.cos(falls.q[-1][0])) <= 2.0
    assert np.abs(falls.balance).max() <= 1e-8 and falls.steps < 3000


def test_joint_limits_warn_once_each_or_stop_the_run():
    dynamics = symdyn.derive(pendulum(coulomb=0.0, limits=(-1.0, 1.0)))
    warned = simulate(dynamics, 2.0, q0=[0.5], prefer="numpy")
    # it swings from 0.5 rad through -pi/2 to -pi - 0.5 and back, past -1 rad four times: said once
    assert len(warned.warnings) == 1 and "lower limit -1" in warned.warnings[0], warned.warnings
    assert warned.t[-1] == 2.0 and warned.stopped is None
    when = float(warned.warnings[0].split("t = ")[1].split(" s")[0])
    stopped = simulate(dynamics, 2.0, q0=[0.5], limits="stop", prefer="numpy")
    assert stopped.stopped and abs(stopped.t[-1] - when) < 1e-3 and abs(stopped.q[-1][0] + 1.0) < 1e-4
    assert simulate(dynamics, 2.0, q0=[0.5], limits="ignore", prefer="numpy").warnings == []


def test_a_stiff_arm_is_reported_with_the_advice():
    """A 1 g, heavily damped second link on a 2 kg arm: c / I = 1e5 1/s, the steps held at
    stability's 3e-5 s whatever the tolerance: said once, with CVODES as the way out."""
    rows = [DH(a=0.5, mass=2.0, com=(-0.25, 0, 0), inertia=(0.01, 0.05, 0.05, 0, 0, 0)),
            DH(a=0.05, mass=0.001, com=(-0.025, 0, 0), inertia=(1e-7, 1e-6, 1e-6, 0, 0, 0), viscous=0.1)]
    dynamics = symdyn.derive(symdyn.from_dh(rows, name="whip", gravity=(0, -9.81, 0), tool=None))
    trajectory = simulate(dynamics, 0.05, q0=[0.3, 0.5], rtol=1e-6, atol=1e-6, prefer="numpy")
    assert any("stiff" in w and "cvodes" in w for w in trajectory.warnings), trajectory.warnings


@pytest.mark.parametrize("bad, message", [
    (["--step", "0.001"], "--step is the fixed step of --integrator rk4"),
    (["--integrator", "rk4", "--rtol", "1e-6"], "--rtol and --atol are for dopri5 and cvodes"),
    (["--dt", "0.01", "--sample-rate", "100"], "--dt and --sample-rate exclude each other"),
    (["--rtol", "-1"], "--rtol: expected a positive number"),
    (["--limits", "maybe"], "invalid choice"),
    (["--integrator", "cvodes", "--rtol", "1e-20", "--atol", "1e-20"], "CVODES could not meet the tolerance"),
])
def test_bad_simulation_options_are_one_line_exit_2_and_nothing_written(tmp_path, bad, message):
    result = run_symdyn("simulate", "mr3link", "--duration", "0.1", "--q0", "0.5,0.2,0", *bad, cwd=tmp_path)
    assert result.returncode == 2 and len(result.stderr.strip().splitlines()) == 1, result.stderr
    assert message in result.stderr, result.stderr
    assert snapshot(tmp_path) == {}


def test_simulate_says_where_a_limit_is_crossed_and_samples_at_the_rate_asked(tmp_path):
    robot = tmp_path / "pendulum.toml"
    robot.write_text('name = "pendulum"\nconvention = "dh"\ngravity = [0, -9.81, 0]\n\n[[joint]]\na = 0.5\nmass = 1.0\n'
                     'com = [-0.25, 0, 0]\ninertia = [0.001, 0.02, 0.02, 0, 0, 0]\nlimits = [-1.0, 1.0]\n')
    result = run_symdyn("simulate", "pendulum.toml", "--duration", "1", "--q0", "0.5", "--sample-rate", "50",
                        "--limits", "stop", "--out", "sim", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert result.stderr.strip().startswith("symdyn simulate: warning: joint") and "lower limit -1" in result.stderr
    assert "stopped at a joint limit" in result.stdout
    rows = (tmp_path / "sim" / "trajectory.csv").read_text().splitlines()[1:]
    t = np.array([float(r.split(",")[0]) for r in rows])
    assert np.allclose(np.diff(t[:-1]), 0.02) and t[-1] < 1.0


def reference(dynamics, duration, q0, qd0=None):
    """The same integrator far tighter: the converged trajectory the defaults are held to."""
    return simulate(dynamics, duration, q0=q0, qd0=qd0, rtol=1e-13, atol=1e-13)


@pytest.mark.slow
def test_the_z1_with_its_gripper_at_the_defaults_matches_a_converged_run():
    """example-robot-data's Unitree Z1, gripper and friction included, released at the issue's
    state: at the defaults within 1e-6 rad of the converged run at 0.2 s and 2 s, in a few
    thousand steps; the gripper held by its friction, the limits crossed said."""
    from symdyn.io import read_urdf
    from urdf_paths import robot_file

    robot = read_urdf(str(robot_file("z1_description/urdf/z1.urdf")))
    dynamics = symdyn.derive(robot)
    q0 = [0, 1.0, -1.0, 0, 0, 0, -0.5]
    run, converged = simulate(dynamics, 2.0, q0=q0), reference(dynamics, 2.0, q0)
    for t in (0.2, 2.0):
        k = int(np.argmin(np.abs(run.t - t)))
        assert np.abs(run.q[k] - converged.q[k]).max() <= 1e-6
    assert run.steps < 5000 and np.abs(run.balance).max() <= 1e-6
    assert any("limit" in w for w in run.warnings)


@pytest.mark.slow
@pytest.mark.parametrize("relative, tip, q0", [
    ("ur_description/urdf/ur5_robot.urdf", None, [0.3, -1.0, 0.5, 0.2, 0.1, 0.0]),
    ("xarm_description/urdf/xarm7.urdf", None, [0.2, 0.4, -0.3, 0.8, 0.1, -0.5, 0.3]),
])
def test_passive_arms_from_urdf_at_the_defaults_match_pinocchio(relative, tip, q0):
    """1 s from rest at the defaults against RK4 on Pinocchio's aba at 2.5e-5 s: 1e-6 rad."""
    pin = pytest.importorskip("pinocchio")
    from symdyn.io import read_urdf
    from pinocchio_urdf import reduced_pinocchio
    from urdf_paths import robot_file

    path = robot_file(relative)
    robot = read_urdf(str(path), tip=tip) if tip else read_urdf(str(path))
    robot = robot.replace(links=tuple(link.replace(viscous=0, coulomb_pos=0, coulomb_neg=0) for link in robot.links))
    dynamics = symdyn.derive(robot)
    run = simulate(dynamics, 1.0, q0=q0)
    q, v = pinocchio_reference(pin, reduced_pinocchio(pin, path, robot), q0, 1.0, 2.5e-5)
    assert np.abs(run.q[-1] - q).max() <= 1e-6 and np.abs(run.qd[-1] - v).max() <= 1e-5


def test_friction_holds_at_any_step_and_does_not_limit_it():
    """The hold's relaxation is never stiffer than the step: RK4 at 10 ms keeps the held pendulum
    where it was (an explicit 1 ms relaxation would make it unstable above 2.8 ms), dopri5 holds it
    10 s in a handful of steps, with no stiffness reported."""
    dynamics = symdyn.derive(pendulum(coulomb=2.0))
    q0 = [-np.pi / 2 + 0.3]
    rk4 = simulate(dynamics, 2.0, q0=q0, qd0=[5e-5], integrator="rk4", step=0.01, dt=0.01, prefer="numpy")
    assert np.abs(rk4.q - q0[0]).max() < 1e-6 and np.abs(rk4.balance).max() < 1e-9
    dopri5 = simulate(dynamics, 10.0, q0=q0, qd0=[5e-5], dt=0.01, prefer="numpy")
    assert dopri5.steps < 100 and dopri5.warnings == [] and np.abs(dopri5.qd[-1]).max() < 1e-9


def test_cvodes_stops_at_a_limit_too_and_the_grid_ends_at_the_duration():
    dynamics = symdyn.derive(pendulum(coulomb=0.0, limits=(-1.0, 1.0)))
    stopped = simulate(dynamics, 2.0, q0=[0.5], limits="stop", integrator="cvodes", prefer="numpy")
    assert stopped.stopped and stopped.t[-1] < 0.5 and len(stopped.q) == len(stopped.t) == len(stopped.balance)
    odd = simulate(dynamics, 1.0, q0=[0.5], dt=0.3333333334, limits="ignore", prefer="numpy")
    assert odd.t[-1] == 1.0 and len(odd.t) == 4


def test_the_figures_are_the_same_bytes_each_time():
    pytest.importorskip("matplotlib")
    from symdyn.commands.simulate import figures

    robot = pendulum(coulomb=0.0)
    trajectory = simulate(symdyn.derive(robot), 0.2, q0=[0.5], prefer="numpy")
    assert figures(trajectory, robot) == figures(trajectory, robot)
