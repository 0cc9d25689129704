"""Craig's B(q) and C(q) (symdyn.algorithms.configuration_space) against the polarization of the
recursion's V(q, qd): column (j, k) of B is V(e_j + e_k) - V(e_j) - V(e_k), column j of C is V(e_j).
The trees below have joints deep enough for B's passes per axis (three or more velocities
reaching the joint's parent), a prismatic joint among them and branches that do not couple, one
with joints of several velocities on two branches (their pairs are zero columns, no recursion)."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp

import symdyn
from symdyn.model import spatial
from symdyn.algorithms.configuration_space import pairs
from symdyn.model.robot import Link, Robot


def tree() -> Robot:
    """Four links a, b, c (prismatic), d, then two branches: e-f and g."""
    up, down = spatial.transform(spatial.rot_x(sp.pi / 2)), spatial.transform(spatial.rot_x(-sp.pi / 2))
    inertia = (0.01, 0.02, 0.03, 0.001, 0.002, 0.003)
    links = (
        Link("a", -1, X_tree=spatial.trans(0, 0, 0.1), mass=1, com=(0.1, 0, 0.02), inertia=inertia),
        Link("b", 0, X_tree=up * spatial.trans(0.3, 0, 0), mass=2, com=(0.1, 0.05, 0), inertia=inertia),
        Link("c", 1, "prismatic", X_tree=down * spatial.trans(0.2, 0.1, 0), mass=1.5, com=(0, 0.1, 0.1),
             inertia=inertia),
        Link("d", 2, X_tree=up * spatial.trans(0.2, 0, 0.1), mass=0.5, com=(0.1, 0, 0.03), inertia=inertia),
        Link("e", 3, X_tree=down * spatial.trans(0.25, 0, 0), mass=0.7, com=(0.05, 0.02, 0), inertia=inertia),
        Link("f", 4, X_tree=up * spatial.trans(0.1, 0.05, 0), mass=0.4, com=(0.02, 0.03, 0.04), inertia=inertia),
        Link("g", 3, X_tree=spatial.trans(0, 0.2, 0.1), mass=0.3, com=(0.0, 0.05, 0.02), inertia=inertia),
    )
    return Robot("tree", links)


def floating_chain() -> Robot:
    """Three links on a free body (nv = 9): the third joint's parent moves with 5 velocities."""
    return tree().replace(links=tree().links[:3]).floating_base(mass=2, com=(0.01, 0.02, 0.03),
                                                                inertia=sp.diag(0.1, 0.2, 0.3))


def branches() -> Robot:
    """Joints of several velocities on two branches of a revolute root: a universal joint b with
    a revolute child c, and a spherical joint d (the velocities of b, c and d never meet)."""
    inertia = (0.01, 0.02, 0.03, 0.001, 0.002, 0.003)
    links = (
        Link("a", -1, X_tree=spatial.trans(0, 0, 0.1), mass=1, com=(0.1, 0, 0.02), inertia=inertia),
        Link("b", 0, "universal", X_tree=spatial.trans(0.3, 0, 0), mass=2, com=(0.1, 0.05, 0), inertia=inertia),
        Link("c", 1, X_tree=spatial.trans(0.2, 0.1, 0), mass=0.5, com=(0.1, 0, 0.03), inertia=inertia),
        Link("d", 0, "spherical", X_tree=spatial.trans(0, 0.2, 0.1), mass=0.3, com=(0.0, 0.05, 0.02), inertia=inertia),
    )
    return Robot("branches", links)


@pytest.mark.parametrize("make", [tree, branches, pytest.param(floating_chain, marks=pytest.mark.slow)])
def test_b_and_c_are_the_polarization_of_v(make):
    robot = make()
    stages = []
    dynamics = symdyn.derive(robot, ["coriolis_b", "centrifugal_c", "coriolis_vector"], progress=stages.append)
    assert any("by axis" in s for s in stages) or robot.name == "branches"  # the passes per axis ran
    rng = np.random.default_rng(3)
    n = robot.nv
    e = np.eye(n)
    for _ in range(3):
        q = rng.uniform(-2, 2, len(dynamics.q))
        V = lambda v: dynamics["coriolis_vector"](q, v)  # noqa: E731
        B, C = dynamics["coriolis_b"](q), dynamics["centrifugal_c"](q)
        expected_B = np.column_stack([V(e[j] + e[k]) - V(e[j]) - V(e[k]) for j, k in pairs(n)])
        expected_C = np.column_stack([V(e[j]) for j in range(n)])
        scale = max(1.0, np.abs(expected_B).max())
        assert np.abs(B - expected_B).max() < 1e-12 * scale
        assert np.abs(C - expected_C).max() < 1e-12 * scale
        v = rng.uniform(-2, 2, n)
        assert np.abs(B @ np.array([v[j] * v[k] for j, k in pairs(n)]) + C @ v**2 - V(v)).max() < 1e-11 * scale
    columns = pairs(n)
    B = dynamics["coriolis_b"](rng.uniform(-2, 2, len(dynamics.q)))
    if robot.name == "tree" and not robot.floating:  # the branch e-f does not couple with g
        assert np.all(B[:, columns.index((4, 6))] == 0) and np.all(B[:, columns.index((5, 6))] == 0)
    if robot.name == "branches":  # b's and c's velocities (1-3) and d's (4-6) meet in no link: no recursion ran
        assert any("qd2 qd3)" in s for s in stages)  # the pairs within b ran
        assert not any(f"qd{j + 1} qd{k + 1})" in s for s in stages for j in range(1, 4) for k in range(4, 7))
        assert all(np.all(B[:, columns.index((j, k))] == 0) for j in range(1, 4) for k in range(4, 7))
        assert np.any(B[:, columns.index((1, 2))] != 0) and np.any(B[:, columns.index((4, 5))] != 0)
