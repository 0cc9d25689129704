"""The configuration of a robot on its joints' groups (numerically, NumPy): the neutral q, q (+)
dv (Pinocchio's `integrate`) joint by joint, the inverse of the exponential's derivative that
Runge-Kutta-Munthe-Kaas needs, and where q holds unit vectors (quaternions, a planar joint's cosine
and sine). Used by `symdyn.simulation.integration` and `symdyn.simulation.assembly`.
"""

from __future__ import annotations

import numpy as np

__all__ = ["neutral", "blocks", "unit_vectors", "integrate", "dexp_inverse"]


def neutral(robot) -> np.ndarray:
    """The default q0: every joint's `JointModel.neutral` (zeros; identity quaternions; a planar
    joint's cosine 1)."""
    return np.array([x for link in robot.coordinate_links for x in link.joint_model.neutral()], dtype=float)


def blocks(robot):
    """(link, q slice, v slice) per coordinate."""
    k = j = 0
    for link in robot.coordinate_links:
        model = link.joint_model
        yield link, slice(k, k + model.nq), slice(j, j + model.nv)
        k, j = k + model.nq, j + model.nv


def unit_vectors(robot) -> list:
    """(what, q slice) of the unit vectors in q (`JointModel.unit_vectors`): quaternions (x y z w),
    a planar joint's cosine and sine."""
    out = []
    for link, q, _ in blocks(robot):
        what = "cosine and sine" if link.joint_model.name == "planar" else "quaternion"
        out += [(f"{what} of {link.name!r}", slice(q.start + a, q.start + b)) for a, b in link.joint_model.unit_vectors]
    return out


def integrate(robot, q, dv) -> np.ndarray:
    """q (+) dv (Pinocchio's `integrate`), joint by joint `JointModel.integrate`: q + dv but for
    a free-flyer (its placement times exp(dv) of se(3)), a ball joint (the quaternion's
    exponential) and a planar joint (SE(2))."""
    q, dv = np.asarray(q, float), np.asarray(dv, float)
    if not robot.multi_dof:
        return q + dv
    out = np.empty_like(q)
    for link, a, b in blocks(robot):
        out[a] = link.joint_model.integrate(q[a], dv[b])
    return out


def dexp_inverse(robot, theta, v) -> np.ndarray:
    """d theta/dt of q(t) = q0 (+) theta(t) moving at the velocity v, to third order:
    v + 1/2 [theta, v] + 1/12 [theta, [theta, v]] joint by joint (`JointModel.bracket`; the inverse
    of the exponential's derivative, Iserles et al. 2000, 2.4), v itself for the joints whose v is
    dq/dt: what keeps Runge-Kutta-Munthe-Kaas of order 4 on the joints' groups."""
    if not robot.multi_dof:
        return v
    out = np.array(v, dtype=float)
    for link, _, b in blocks(robot):
        model = link.joint_model
        if model.lie:
            t, x = theta[b], v[b]
            inner = model.bracket(t, x)
            out[b] = x + inner / 2 + model.bracket(t, inner) / 12
    return out
