"""The energy terms: T(q, qd) and U(q) against Pinocchio's computeKineticEnergy and
computePotentialEnergy on real URDFs and bundled arms, T = 1/2 qd^T M qd, and the power balance
d(T + U)/dt = qd^T (tau - F) along random motions (central differences)."""

from __future__ import annotations

import numpy as np
import pytest

import symdyn
from casadi_pinocchio_helpers import ur5_like
from conftest import random_chain
from symdyn.io import read_urdf
from symdyn.check.oracles import to_pinocchio
from pinocchio_urdf import reduced_pinocchio
from urdf_paths import robot_file

ENERGY = ("kinetic_energy", "potential_energy")
URDFS = (("ur_description/urdf/ur5_robot.urdf", None), ("panda_description/urdf/panda.urdf", "panda_hand_tcp"),
         ("xarm_description/urdf/xarm7.urdf", None), ("z1_description/urdf/z1.urdf", None))


def energies(dynamics):
    T = dynamics.program("kinetic_energy").evaluator("numpy")
    U = dynamics.program("potential_energy").evaluator("numpy")
    return (lambda q, qd: T(q, qd)[..., 0, 0]), (lambda q: U(q)[..., 0, 0])


def compare(pin, model, robot, dynamics, seed):
    T, U = energies(dynamics)
    rng = np.random.default_rng(seed)
    q, qd = rng.uniform(-np.pi, np.pi, (20, robot.dof)), rng.normal(size=(20, robot.dof))
    rotor = np.array([float(link.gear_ratio**2 * link.motor_inertia) for link in robot.links])
    data = model.createData()
    T_pin = np.array([pin.computeKineticEnergy(model, data, a, b) for a, b in zip(q, qd)])
    U_pin = np.array([pin.computePotentialEnergy(model, data, a) for a in q])
    rigid = T(q, qd) - 0.5 * np.sum(rotor * qd**2, axis=-1)  # Pinocchio leaves the armature out of T
    assert np.max(np.abs(rigid - T_pin)) <= 1e-10 * max(1.0, np.max(np.abs(T_pin)))
    assert np.max(np.abs(U(q) - U_pin)) <= 1e-10 * max(1.0, np.max(np.abs(U_pin)))


@pytest.mark.parametrize("relative, tip", URDFS)
def test_energies_equal_pinocchio_on_real_urdfs(relative, tip):
    pin = pytest.importorskip("pinocchio")
    path = robot_file(relative)
    robot = read_urdf(str(path), tip=tip)
    compare(pin, reduced_pinocchio(pin, path, robot), robot, symdyn.derive(robot, ENERGY), 1)


@pytest.mark.parametrize("name", ["puma560", "puma560_mdh", "stanford", "ur5"])
def test_energies_equal_pinocchio_on_bundled_arms(name):
    """Rotor inertia (the PUMA) and a prismatic joint (the Stanford arm) included."""
    pin = pytest.importorskip("pinocchio")
    robot = symdyn.load(name)
    compare(pin, to_pinocchio(robot), robot, symdyn.derive(robot, ENERGY), 2)


@pytest.mark.parametrize("robot", [ur5_like(3, rotor=True), random_chain(4, 5, prismatic=(1, 3))], ids=["ur5_like", "prismatic"])
def test_kinetic_energy_is_half_qd_M_qd(robot):
    dynamics = symdyn.derive(robot, ("mass_matrix",) + ENERGY)
    T, _ = energies(dynamics)
    M = dynamics.program("mass_matrix").evaluator("numpy")
    rng = np.random.default_rng(5)
    q, qd = rng.uniform(-np.pi, np.pi, (10, robot.dof)), rng.normal(size=(10, robot.dof))
    expected = 0.5 * np.einsum("ni,nij,nj->n", qd, M(q), qd)
    assert np.max(np.abs(T(q, qd) - expected)) <= 1e-12 * max(1.0, np.max(np.abs(expected)))


@pytest.mark.parametrize("robot", [ur5_like(6, friction=True, rotor=True), random_chain(7, 4, prismatic=(2,))],
                         ids=["ur5_like_friction_rotor", "prismatic"])
def test_power_balance_along_random_motions(robot):
    """d(T + U)/dt = qd^T (tau - F(qd)) on q(t) = q0 + v t + a t^2 / 2 + b sin(t), tau = inverse dynamics."""
    dynamics = symdyn.derive(robot, ("inverse_dynamics", "friction") + ENERGY)
    T, U = energies(dynamics)
    tau = dynamics.program("inverse_dynamics").evaluator("numpy")
    F = dynamics.program("friction").evaluator("numpy")
    rng = np.random.default_rng(8)
    n = robot.dof
    q0, v, a, b = rng.normal(size=(4, 8, 1, n))
    t = rng.uniform(0, 2, (8, 1, 1))
    h = 1e-5

    def state(t):
        return q0 + v * t + a * t**2 / 2 + b * np.sin(t), v + a * t + b * np.cos(t), a - b * np.sin(t)

    def energy(t):
        q, qd, _ = state(t)
        return T(q, qd) + U(q)

    q, qd, qdd = state(t)
    power = np.sum(qd * (tau(q, qd, qdd)[..., 0] - F(qd)[..., 0]), axis=-1)
    dE = (energy(t + h) - energy(t - h)) / (2 * h)
    assert np.max(np.abs(dE - power)) <= 1e-6 * max(1.0, np.max(np.abs(power)))
