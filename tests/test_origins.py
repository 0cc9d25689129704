"""The recursion's frames slid along the joint axes (`symdyn.model.origins`): the slides the UR5's
URDF takes (its shoulder, elbow and wrist offsets along the three parallel axes gathered into one
placement, as its DH table has them), the same torques, tip wrenches, energies and tool
acceleration as the model's own frames (numbers through the recursions, no recorder), fewer
operations, and no slide for a model with symbolic lengths."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp

import symdyn
from symdyn.algorithms import rnea
from symdyn.dynamics import terms as derivation
from symdyn.dynamics.terms import recursion_model
from symdyn.model import origins
from urdf_paths import robot_file

UR5 = "ur_description/urdf/ur5_robot.urdf"


def nonzero_placements(robot) -> int:
    return sum(1 for link in robot.links[1:] for r in range(3) if link.X_tree[r, 3] != 0)


def test_the_ur5_gathers_its_offsets_along_the_parallel_axes():
    robot = symdyn.load(robot_file(UR5))
    t = origins.slides(robot)
    assert np.allclose(t, [0, -0.13585, -0.01615, -0.01615, 0, 0], atol=1e-12)
    moved = origins.slid(robot)
    assert nonzero_placements(robot) == 6 and nonzero_placements(moved) == 4
    assert moved.links[1].X_tree[:3, 3] == sp.zeros(3, 1)  # the shoulder's origin on the base axis
    assert origins.slid(robot) is moved  # once per robot


def _state(robot, seed):
    rng = np.random.default_rng(seed)
    q = [float(x) for x in rng.uniform(-np.pi, np.pi, robot.nq)]
    if robot.floating:
        quat = rng.normal(size=4)
        q[3:7] = list(quat / np.linalg.norm(quat))
    qd, qdd = ([float(x) for x in rng.normal(size=robot.nv)] for _ in range(2))
    return q, qd, qdd


def _numbers(values) -> np.ndarray:
    return np.array([float(v) for v in values])


@pytest.mark.parametrize("source, options", [
    (UR5, {}),
    ("solo_description/robots/solo12.urdf", {"all_joints": True, "floating": True}),
    ("panda_description/urdf/panda.urdf", {"tip": "panda_hand_tcp"}),
])
def test_slid_frames_give_the_same_dynamics(source, options):
    """tau with a tip wrench at every tip, and the kinetic energy of the velocities, equal on the
    model and on its slid model at random states; every model here slides somewhere but the Panda."""
    robot = symdyn.load(robot_file(source), **options)
    moved = origins.slid(robot)
    assert (moved == robot) == source.startswith("panda")
    for seed in range(3):
        q, qd, qdd = _state(robot, seed)
        f_tip = [float(x) for x in np.random.default_rng(seed + 10).normal(size=6 * len(robot.tips))]
        want = _numbers(rnea.craig(robot, q, qd, qdd, f_tip=f_tip))
        got = _numbers(rnea.craig(moved, q, qd, qdd, f_tip=f_tip))
        assert np.allclose(got, want, rtol=1e-12, atol=1e-12 * np.abs(want).max())


@pytest.fixture(scope="module")
def ur5_both():
    """The UR5's derivation as it runs (slid frames) and on its own frames (the slide undone)."""
    robot = symdyn.load(robot_file(UR5))
    terms = ["inverse_dynamics", "mass_matrix", "kinetic_energy", "potential_energy", "jacobian_dot_qd", "tip_wrench"]
    slid = symdyn.derive(robot, terms, progress=False)
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(derivation, "recursion_model", lambda robot, method="craig": robot)
        own = symdyn.derive(robot, terms, progress=False)
    return robot, terms, slid, own


def test_the_slid_programs_are_shorter_and_equal(ur5_both):
    robot, terms, slid, own = ur5_both
    for name in ("inverse_dynamics", "mass_matrix"):
        assert slid[name].operations()["mul"] < own[name].operations()["mul"], name
    rng = np.random.default_rng(3)
    q, qd, qdd = rng.uniform(-np.pi, np.pi, (3, robot.nv))
    f = rng.normal(size=6)
    args = {"q": q, "qd": qd, "qdd": qdd, "f_tip": f}
    for name in terms:
        a, b = slid[name], own[name]
        inputs = [args[g] for g, _ in a.inputs]
        want = np.asarray(b.evaluator("numpy")(*inputs), dtype=float)
        got = np.asarray(a.evaluator("numpy")(*inputs), dtype=float)
        assert np.allclose(got, want, rtol=1e-12, atol=1e-12 * max(1.0, np.abs(want).max())), name


def test_a_slide_that_costs_operations_is_not_taken():
    """Counting placements alone slides quadruped's hips and knees by 0.1 m, which makes its inverse
    dynamics dearer (its links' bodies gain products of inertia): weighing the bodies, the count
    slides nothing, and `recursion_model` keeps the robot's own frames (it compares the
    operations)."""
    robot = symdyn.load(robot_file("quadruped_description/urdf/quadruped.urdf"), all_joints=True, floating=True,
                        allow_nonphysical=True)
    placements_only = origins.slid(robot, 0)
    assert placements_only != robot and origins.slid(robot) == robot
    assert recursion_model(robot) == robot

    def cost(model):
        with pytest.MonkeyPatch.context() as patch:
            patch.setattr(derivation, "recursion_model", lambda robot, method="craig": model)
            ops = symdyn.derive(robot, ["inverse_dynamics"], progress=False)["inverse_dynamics"].operations()
        return ops["mul"] + ops["add"]

    assert cost(placements_only) > cost(robot)


def test_symbolic_lengths_do_not_slide():
    robot = symdyn.symbolic_lengths(symdyn.load(robot_file(UR5)))
    assert origins.slides(robot) == (0.0,) * 6 and origins.slid(robot) == robot
