"""`symdyn simulate` and `symdyn.simulation.integration`: energy conservation of a passive frictionless arm,
agreement with a fine-step integration of Pinocchio's aba, a damped arm coming to rest, CVODES
against RK4, and the command's output and bad input."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp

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
    rk4 = simulate(dynamics, 1.0, q0=[0.3, 0.5], qd0=[1.0, -1.0], prefer="numpy")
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
    assert rows[0] == "t,q1,q2,q3,qd1,qd2,qd3,qdd1,qdd2,qdd3,tau1,tau2,tau3,energy"
    assert len(rows) == 402
    energy = np.array([float(r.split(",")[-1]) for r in rows[1:]])
    assert np.max(np.abs(energy - energy[0])) < 1e-6
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        assert "pip install 'symdyn[plot]'" in result.stdout
    else:
        assert (tmp_path / "sim" / "trajectory.png").stat().st_size > 0
