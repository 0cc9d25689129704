"""The centre of mass and the centroidal momentum of the whole robot, in base-frame axes (the world
frame of a floating base), from the joint transforms and the link velocities:

- `centre_of_mass`  c(q) = sum_i (m_i P_i + R_i MS_i) / m, with ^{0}R_i, ^{0}P_i the joint frames'
  poses (`JointTransforms.pose`) and (m_i, MS_i) each link's mass and first moment about its origin;
- `com_jacobian`    J_c(q), 3 x nv, with c' = J_c qd: column j is the linear momentum of joint j's
  subtree moving with the joint's unit twist, over m (the subtree's mass and first moment summed
  from the leaves, one cross product per column);
- `centroidal_momentum_matrix` A_G(q), 6 x nv, h_G = A_G qd (Orin & Goswami 2013): the linear
  momentum L = sum_i R_i (m_i v_i + w_i x MS_i) and the angular momentum about the centre of mass
  K_G = sum_i (R_i (J_i w_i + MS_i x v_i) + P_i x R_i l_i) - c x L, with w_i, v_i from
  `rnea.velocities` at qd = e_j (Pinocchio's ccrba: linear first, world axes).

The links' own bodies are used (no regrouping: momentum is not invariant under it).
"""

from __future__ import annotations

import sympy as sp

from ..inertia import origin_inertias
from ..model import Undefined
from ..program import named_vector
from .rnea import velocities

__all__ = ["centre_of_mass", "centroidal_momentum_matrix", "com_jacobian"]


def _first_moments(record, kin, bodies):
    """h_i = m_i P_i + R_i MS_i, each link's first moment in base-frame axes."""
    out = []
    for i, (m, MS, _) in enumerate(bodies):
        R, P = kin.pose(i)
        out.append(named_vector(record, m * P + R * MS))
    return out


def _com(d, record, kin, bodies):
    first = _first_moments(record, kin, bodies)
    mass = record(sum((m for m, _, _ in bodies), sp.Integer(0)))
    return named_vector(record, sum(first, sp.zeros(3, 1)) / mass), mass


def _momentum_columns(d, record, kin, bodies, c):
    """(L, K_G) for every unit velocity e_j."""
    columns = []
    for j in range(d.n):
        e_j = [1 if k == j else 0 for k in range(d.n)]
        w, v = velocities(d.robot, d.q, e_j, kin, record)
        L, K = sp.zeros(3, 1), sp.zeros(3, 1)
        for i, (m, MS, J) in enumerate(bodies):
            if all(x == 0 for x in list(w[i]) + list(v[i])):
                continue
            R, P = kin.pose(i)
            l_i = named_vector(record, R * (m * v[i] + w[i].cross(MS)))
            k_i = named_vector(record, R * (J * w[i] + MS.cross(v[i])))
            L += l_i
            K += k_i + P.cross(l_i)
        L = named_vector(record, L)
        columns.append((L, named_vector(record, K - c.cross(L))))
    return columns


def _setup(d):
    if d.robot.mimic:
        raise Undefined("centroidal terms", "not available yet for robots with mimic joints")
    record = d.recorder()
    kin = d.kinematics(record)
    bodies = origin_inertias(d.robot, record, regroup=False)
    c, mass = _com(d, record, kin, bodies)
    return record, kin, bodies, c, mass


def centre_of_mass(d):
    record, _, _, c, _ = _setup(d)
    return d.program("centre_of_mass", record, c)


def com_jacobian(d):
    """Column of velocity coordinate c of joint j, with the joint's twist (w; v at p_j) in base
    axes as the Jacobian's (`jacobian.frame_columns`): the subtree's linear momentum over m,
    (m_j v + w x (h_j - m_j p_j)) / m, with m_j and h_j the subtree's mass and first moment."""
    if d.robot.mimic:
        raise Undefined("centroidal terms", "not available yet for robots with mimic joints")
    record = d.recorder()
    kin = d.kinematics(record)
    bodies = origin_inertias(d.robot, record, regroup=False)
    h = _first_moments(record, kin, bodies)
    m = [body[0] for body in bodies]
    for i in reversed(range(len(bodies))):  # parents first: the subtree sums from the leaves
        parent = d.robot.links[i].parent
        h[i] = named_vector(record, h[i])
        m[i] = record(m[i])
        if parent >= 0:
            h[parent] = h[parent] + h[i]
            m[parent] = m[parent] + m[i]
    inverse = record(1 / sum((m[i] for i, link in enumerate(d.robot.links) if link.parent < 0), sp.Integer(0)))
    J = sp.zeros(3, d.n)
    first = d.robot.v_index()
    for j, link in enumerate(d.robot.links):
        R_j, p_j = kin.pose(j)
        S_w, S_v = link.joint_model.subspace(sp.Matrix(link.axis))
        arm = named_vector(record, h[j] - m[j] * p_j)
        for c in range(S_w.shape[1]):
            w = named_vector(record, R_j * S_w[:, c])
            v = named_vector(record, R_j * S_v[:, c])
            J[:, first[j] + c] = named_vector(record, (m[j] * v + w.cross(arm)) * inverse)
    return d.program("com_jacobian", record, J)


def centroidal_momentum_matrix(d):
    record, kin, bodies, c, _ = _setup(d)
    columns = _momentum_columns(d, record, kin, bodies, c)
    return d.program("centroidal_momentum_matrix", record, sp.Matrix.hstack(*[L.col_join(K) for L, K in columns]))
