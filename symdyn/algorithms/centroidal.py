"""The centre of mass and the centroidal momentum of the whole robot, in base-frame axes (the world
frame of a floating base), from the joint transforms and the link velocities:

- `centre_of_mass`  c(q) = sum_i (m_i P_i + R_i MS_i) / m, with ^{0}R_i, ^{0}P_i the joint frames'
  poses (`JointTransforms.pose`) and (m_i, MS_i) each link's mass and first moment about its origin;
- `com_jacobian`    J_c(q), 3 x nv, with c' = J_c qd, and
- `centroidal_momentum_matrix` A_G(q), 6 x nv, h_G = A_G qd (Orin & Goswami 2013; Pinocchio's ccrba:
  linear first, world axes): column by column, the momentum of joint j's subtree moving rigidly
  with the joint's unit twist, from the subtree's mass, first moment and inertia about the base
  origin summed from the leaves (the composite-body form: no velocity pass per column).

The links' own bodies are used (no regrouping: momentum is not invariant under it). A robot with
mimic joints gets them on its unconstrained robot, carried to its coordinates (`Dynamics.program`:
c unchanged, J_c G and A_G G, since qd_links = G qd).
"""

from __future__ import annotations

from ..model.inertia import origin_inertias
from ..programs.matrix import Matrix
from ..programs.program import named_vector

__all__ = ["centre_of_mass", "centroidal_momentum_matrix", "com_jacobian"]


def _first_moments(record, kin, bodies):
    """h_i = m_i P_i + R_i MS_i, each link's first moment about the base origin, base axes."""
    out = []
    for i, (m, MS, _) in enumerate(bodies):
        R, P = kin.pose(i)
        out.append(named_vector(record, m * P + R * MS))
    return out


def _com(d, record, kin, bodies):
    first = Matrix.zeros(3, 1)
    for i, (m, MS, _) in enumerate(bodies):
        R, P = kin.pose(i)
        first += m * P + R * MS
    mass = record(sum(m for m, _, _ in bodies))
    return named_vector(record, first / mass), mass


def _origin_inertia(record, kin, i, body) -> Matrix:
    """Link i's rotational inertia about the base origin in base axes: R J R^T moved from P by
    the parallel-axis rule with the first moment H = R MS, m (|P|^2 1 - P P^T) - (P H^T + H P^T)
    + 2 (P.H) 1 (Featherstone RBDA 2.62 in world coordinates)."""
    m, MS, J = body
    R, P = kin.pose(i)
    H = named_vector(record, R * MS)
    A = (R * J).applyfunc(record)
    out = Matrix.zeros(3, 3)
    PP, PH = record(P.dot(P)), record(P.dot(H))
    for a in range(3):
        for b in range(a, 3):
            e = A[a, :].dot(R[b, :]) - m * P[a] * P[b] - P[a] * H[b] - H[a] * P[b]
            if a == b:
                e += m * PP + 2 * PH
            out[a, b] = out[b, a] = record(e)
    return out


def _subtrees(d, record, kin, bodies, rotational: bool):
    """Per link j, the mass, first moment and (with `rotational`) inertia about the base origin of
    its subtree (j and its descendants), summed from the leaves (parents come first); and 1/m."""
    mass = [body[0] for body in bodies]
    first = _first_moments(record, kin, bodies)
    inertia = [_origin_inertia(record, kin, i, body) for i, body in enumerate(bodies)] if rotational else None
    for i in reversed(range(len(bodies))):
        parent = d.robot.links[i].parent
        mass[i], first[i] = record(mass[i]), named_vector(record, first[i])
        if rotational:
            inertia[i] = inertia[i].applyfunc(record)
        if parent >= 0:
            mass[parent] += mass[i]
            first[parent] += first[i]
            if rotational:
                inertia[parent] += inertia[i]
    roots = [i for i, link in enumerate(d.robot.links) if link.parent < 0]
    inverse = record(1 / sum(mass[i] for i in roots))
    return mass, first, inertia, sum((first[i] for i in roots), Matrix.zeros(3, 1)), inverse


def _momentum_columns(d, angular: bool):
    """(L, K_G) of every velocity coordinate (K_G only with `angular`): joint j's unit twist
    (w; v at p_j) in base axes as the Jacobian's (`jacobian.frame_columns`) moves j's subtree
    rigidly, with v0 = v + p_j x w at the base origin, L = m_j v0 + w x h_j and
    K_G = I_j w + h_j x v0 - c x L (the subtree's mass m_j, first moment h_j, inertia I_j about the
    origin; Orin & Goswami 2013, the composite form of Pinocchio's ccrba)."""
    record = d.recorder()
    kin = d.kinematics(record)
    bodies = origin_inertias(d.robot, record, regroup=False)
    mass, first, inertia, total, inverse = _subtrees(d, record, kin, bodies, angular)
    c = named_vector(record, total * inverse) if angular else None
    columns = [None] * d.n
    index = d.robot.v_index()
    for j, link in enumerate(d.robot.links):
        R_j, p_j = kin.pose(j)
        S_w, S_v = kin.subspace(j)
        arm = None if angular else named_vector(record, first[j] - mass[j] * p_j)  # L = m_j v + w x arm
        for k in range(S_w.shape[1]):
            w = named_vector(record, R_j * S_w[:, k])
            v = named_vector(record, R_j * S_v[:, k])
            if not angular:
                columns[index[j] + k] = (named_vector(record, mass[j] * v + w.cross(arm)), None)
                continue
            v0 = named_vector(record, v + p_j.cross(w))
            L = named_vector(record, mass[j] * v0 + w.cross(first[j]))
            columns[index[j] + k] = (L, named_vector(record, inertia[j] * w + first[j].cross(v0) - c.cross(L)))
    return record, columns, inverse


def centre_of_mass(d):
    record = d.recorder()
    kin = d.kinematics(record)
    c, _ = _com(d, record, kin, origin_inertias(d.robot, record, regroup=False))
    return d.program("centre_of_mass", record, c)


def com_jacobian(d):
    """J_c = L / m per column (`_momentum_columns`)."""
    record, columns, inverse = _momentum_columns(d, angular=False)
    return d.program("com_jacobian", record, Matrix.hstack(*[(L * inverse).applyfunc(record) for L, _ in columns]))


def centroidal_momentum_matrix(d):
    """A_G = (L; K_G) per column (`_momentum_columns`)."""
    record, columns, _ = _momentum_columns(d, angular=True)
    return d.program("centroidal_momentum_matrix", record, Matrix.hstack(*[L.col_join(K) for L, K in columns]))
