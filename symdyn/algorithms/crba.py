"""The mass matrix by the composite rigid body algorithm (Featherstone, Rigid Body Dynamics
Algorithms, 6.2; Walker & Orin's method 3), written in Craig's frames with 3D quantities.

Each link's body is (m, MS, J): mass, first moment and inertia about its joint-frame origin (the
regrouped parameters of `symdyn.inertia.origin_inertias`; M is linear in them). From the tip
inward, the composite body of link i is its own body plus its children's composites moved into
frame i (`symdyn.inertia.add_moved`):

    m' = m,  h = R MS,  MS' = h + m P,  J' = R J R^T + m (P.P 1 - P P^T) + (2 P.h 1 - P h^T - h P^T)

A unit acceleration of joint i moves composite i rigidly, with the wrench
`JointModel.unit_wrench` (revolute, F = Z x MS^c, N = J^c Z; prismatic, F = m^c Z, N = MS^c x Z).
M_ii is that wrench projected on the joint (`JointModel.project`); carried inward (F' = R F,
N' = R N + P x F'), it gives M_ji for every ancestor j.
"""

from __future__ import annotations

from typing import Callable

import sympy as sp

from ..inertia import add_moved, origin_inertias
from ..kinematics import JointTransforms
from ..model import Robot

__all__ = ["mass_matrix"]


def _is_z(axis) -> bool:
    return list(axis) == [0, 0, 1]


def _rotate_inertia(kin: JointTransforms, i: int, J: sp.Matrix, record: Callable) -> sp.Matrix:
    """^{p}R_i J ^{p}R_i^T: the joint rotation first (about Z: through the double angle, 11
    multiplications), then the constant part."""
    link = kin.robot.links[i]
    if link.joint_model.rotates and _is_z(link.axis):
        c, s = kin.cos_sin(i)
        c2 = record(c**2 - s**2)
        s2 = record(2 * c * s)
        mean = record((J[0, 0] + J[1, 1]) / 2)
        half = record((J[0, 0] - J[1, 1]) / 2)
        xx = record(mean + half * c2 - J[0, 1] * s2)
        yy = record(J[0, 0] + J[1, 1] - xx)
        xy = record(half * s2 + J[0, 1] * c2)
        xz = record(c * J[0, 2] - s * J[1, 2])
        yz = record(s * J[0, 2] + c * J[1, 2])
        K = sp.Matrix([[xx, xy, xz], [xy, yy, yz], [xz, yz, J[2, 2]]])
    else:
        Rj = kin.joint_rotation(i)
        K = (Rj * J * Rj.T).applyfunc(record)
    R_tree = sp.Matrix(link.X_tree[:3, :3])
    return (R_tree * K * R_tree.T).applyfunc(record)


def mass_matrix(robot: Robot, q, record: Callable, kinematics: JointTransforms | None = None,
                regroup: bool = True, bodies=None) -> sp.Matrix:
    """The joint-space inertia matrix M(q) (without rotor inertia), lower triangle computed, the
    upper one mirrored; `bodies` as in `rnea.craig`."""
    n = len(robot.links)
    kin = kinematics or JointTransforms(robot, q, record)
    if bodies is None:
        bodies = origin_inertias(robot, record, regroup)
    composite = [[m, sp.Matrix(MS), sp.Matrix(J)] for m, MS, J in bodies]
    start = robot.v_index()  # a free-flyer's six columns and rows side by side
    M = sp.zeros(robot.nv, robot.nv)

    def put(p: int, i: int, value) -> None:
        """M's rows of joint p (a number, or a free-flyer's list of six) in column i."""
        rows = value if isinstance(value, list) else [value]
        for r, x in enumerate(rows):
            M[start[p] + r, i] = M[i, start[p] + r] = record(x)

    for i in reversed(range(n)):
        link = robot.links[i]
        m, MS, J = composite[i]
        Z = sp.Matrix(link.axis)
        wrenches = link.joint_model.unit_wrench(Z, m, MS, J)
        for c in range(link.joint_model.nv):
            F = wrenches[0][:, c].applyfunc(record)
            N = wrenches[1][:, c].applyfunc(record)
            put(i, start[i] + c, link.joint_model.project(Z, N, F))
            k = i
            while robot.links[k].parent >= 0:
                p = robot.links[k].parent
                F = kin.to_parent(k, F)
                N = (kin.to_parent(k, N) + kin.origin(k).cross(F)).applyfunc(record)
                put(p, start[i] + c, robot.links[p].joint_model.project(sp.Matrix(robot.links[p].axis), N, F))
                k = p
        if link.parent >= 0:
            P = kin.origin(i)  # (named in this order: P, R MS, R J R^T)
            h = kin.to_parent(i, MS)
            m_c, h_c, J_c = add_moved(composite[link.parent], m, h, _rotate_inertia(kin, i, J, record), P)
            composite[link.parent] = [record(m_c), h_c.applyfunc(record), J_c.applyfunc(record)]
    return M
