"""The mass matrix by the composite rigid body algorithm (Featherstone, Rigid Body Dynamics
Algorithms, 6.2; Walker & Orin's method 3), written in Craig's frames with 3D quantities.

Each link's body is (m, MS, J): mass, first moment and inertia about its joint-frame origin (the
regrouped parameters of `symdyn.model.inertia.origin_inertias`; M is linear in them). From the tip
inward, the composite body of link i is its own body plus its children's composites moved into
frame i (`symdyn.model.inertia.add_moved`):

    m' = m,  h = R MS,  MS' = h + m P,  J' = R J R^T + m (P.P 1 - P P^T) + (2 P.h 1 - P h^T - h P^T)

A unit acceleration of joint i moves composite i rigidly, with the wrench
`JointModel.unit_wrench` (revolute, F = Z x MS^c, N = J^c Z; prismatic, F = m^c Z, N = MS^c x Z).
M_ii is that wrench projected on the joint (`JointModel.project`); carried inward (F' = R F,
N' = R N + P x F'), it gives M_ji for every ancestor j.
"""

from __future__ import annotations

from typing import Callable

from ..model.inertia import add_moved, origin_inertias
from .kinematics import JointTransforms
from ..model.robot import Robot
from ..programs.matrix import Matrix

__all__ = ["mass_matrix"]


# the coordinate plane (a, b) a rotation about axis k turns: R [a; b] = [[c, -s], [s, c]] [a; b]
_PLANES = {0: (1, 2), 1: (2, 0), 2: (0, 1)}


def _coordinate_rotation(R: Matrix):
    """(k, c, s) when R is a rotation about coordinate axis k by an angle of cosine c and sine s
    (R[k, k] = 1, its plane's block [[c, -s], [s, c]]), else None."""
    for k, (a, b) in _PLANES.items():
        if R[k, k] == 1 and all(R[k, j] == 0 and R[j, k] == 0 for j in (a, b)) \
                and R[b, b] == R[a, a] and R[a, b] == -R[b, a]:
            return k, R[a, a], R[b, a]
    return None


def _turn_symmetric(J: Matrix, k: int, c, s, record: Callable) -> Matrix:
    """R J R^T for R the rotation about coordinate axis k with cosine c and sine s, with u = s^2 and
    d = J_aa - J_bb: J'_aa = J_aa - u d - 2cs J_ab, J'_bb = J_aa + J_bb - J'_aa (the trace),
    J'_ab = cs d + (1 - 2u) J_ab, J'_ak = c J_ak - s J_bk, J'_bk = s J_ak + c J_bk
    (11 multiplications for symbolic c, s; 8 for numbers)."""
    a, b = _PLANES[k]
    u = record(s**2)
    cs = record(c * s)
    cs2 = record(cs + cs)
    c2 = record(1 - 2 * u)
    d = record(J[a, a] - J[b, b])
    K = Matrix.zeros(3, 3)
    K[a, a] = record(J[a, a] - u * d - cs2 * J[a, b])
    K[b, b] = record(J[a, a] + J[b, b] - K[a, a])
    K[a, b] = K[b, a] = record(cs * d + c2 * J[a, b])
    K[a, k] = K[k, a] = record(c * J[a, k] - s * J[b, k])
    K[b, k] = K[k, b] = record(s * J[a, k] + c * J[b, k])
    K[k, k] = J[k, k]
    return K


def _trivial(x) -> bool:
    return x in (0, 1, -1)


def _rotate_inertia(kin: JointTransforms, i: int, J: Matrix, record: Callable) -> Matrix:
    """^{p}R_i J ^{p}R_i^T: the joint rotation first (about a coordinate axis, `_turn_symmetric`),
    then the constant part (the same for a rotation about a coordinate axis by an angle that is not
    a multiple of pi/2, such as xArm's 1.5708 rad; dense otherwise)."""
    link = kin.robot.links[i]
    Rj = kin.joint_rotation(i)
    turn = _coordinate_rotation(Rj) if link.joint_model.rotates else None
    K = _turn_symmetric(J, *turn, record) if turn else (Rj * J * Rj.T).applyfunc(record)
    R_tree = kin.rotation("tree", i)
    turn = _coordinate_rotation(R_tree)
    if turn and not (_trivial(turn[1]) or _trivial(turn[2])):
        return _turn_symmetric(K, *turn, record)
    return (R_tree * K * R_tree.T).applyfunc(record)


def mass_matrix(robot: Robot, q, record: Callable, kinematics: JointTransforms | None = None,
                regroup: bool = True, bodies=None) -> Matrix:
    """The joint-space inertia matrix M(q) (without rotor inertia), lower triangle computed, the
    upper one mirrored; `bodies` as in `rnea.craig`."""
    n = len(robot.links)
    kin = kinematics or JointTransforms(robot, q, record)
    if bodies is None:
        bodies = origin_inertias(robot, record, regroup)
    composite = [[m, Matrix(MS), Matrix(J)] for m, MS, J in bodies]
    start = robot.v_index()  # a free-flyer's six columns and rows side by side
    M = Matrix.zeros(robot.nv, robot.nv)

    def put(p: int, i: int, value) -> None:
        """M's rows of joint p (a number, or a free-flyer's list of six) in column i."""
        rows = value if isinstance(value, list) else [value]
        for r, x in enumerate(rows):
            M[start[p] + r, i] = M[i, start[p] + r] = record(x)

    for i in reversed(range(n)):
        link = robot.links[i]
        m, MS, J = composite[i]
        wrenches = link.joint_model.unit_wrench(kin.joint(i), m, MS, J)
        for c in range(link.joint_model.nv):
            F = wrenches[0][:, c].applyfunc(record)
            N = wrenches[1][:, c].applyfunc(record)
            put(i, start[i] + c, link.joint_model.project(kin.joint(i), N, F))
            k = i
            while robot.links[k].parent >= 0:
                p = robot.links[k].parent
                F = kin.to_parent(k, F)
                N = (kin.to_parent(k, N) + kin.origin(k).cross(F)).applyfunc(record)
                put(p, start[i] + c, robot.links[p].joint_model.project(kin.joint(p), N, F))
                k = p
        if link.parent >= 0:
            P = kin.origin(i)  # (named in this order: P, R MS, R J R^T)
            h = kin.to_parent(i, MS)
            m_c, h_c, J_c = add_moved(composite[link.parent], m, h, _rotate_inertia(kin, i, J, record), P)
            composite[link.parent] = [record(m_c), h_c.applyfunc(record), J_c.applyfunc(record)]
    return M
