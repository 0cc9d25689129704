"""The Christoffel Coriolis matrix C(q, qd): column j is the symmetric bilinear form of the
velocity-product terms of the recursion at (e_j, qd), so that C qd = V and Mdot - 2C is
skew-symmetric (Craig 6.8; see `craig`'s `qd2`).

On a floating base the free-flyer's six velocities (linear, angular, in the base frame) are not
time derivatives of coordinates: their Christoffel symbols gain the structure constants of se(3)
(Boltzmann-Hamel), C e_j += 1/2 M (v_b x e_j) for the six base columns j, with v_b x the motion
cross product of the base twist (Featherstone 2.9). The term is one more acceleration in the same
bilinear pass (whose halved inertias give 1/2 M qdd); C then equals Pinocchio's
computeCoriolisMatrix, and C qd = V and the skew symmetry still hold."""

from __future__ import annotations

from ..model import spatial
from ..programs.matrix import Matrix

__all__ = ["coriolis_matrix"]


def coriolis_matrix(d):
    record = d.recorder()
    n = d.n
    C = Matrix.zeros(n, n)
    hamel = _structure_terms(d)
    for j in range(n):
        d.report(f"coriolis_matrix (column {j + 1}/{n})")
        e_j = [1 if k == j else 0 for k in range(n)]
        column = d.run(record, e_j, hamel.get(j, d.zeros), gravity=False, qd2=d.qd)
        for i in range(n):
            C[i, j] = column[i]
    return d.program("coriolis_matrix", record, C)


def _structure_terms(d) -> dict[int, list]:
    """Per base velocity column j, the acceleration v_b x e_j (Pinocchio's (linear; angular) order:
    (w x e_lin + v x e_ang; w x e_ang)) in the free-flyer's six coordinates, zero elsewhere."""
    out = {}
    for link, start in zip(d.robot.links, d.robot.v_index()):
        if link.joint_model.nv != 6:
            continue
        v = Matrix(d.qd[start:start + 3])
        w = Matrix(d.qd[start + 3:start + 6])
        W, V = spatial.skew(w), spatial.skew(v)
        cross = Matrix.vstack(Matrix.hstack(W, V), Matrix.hstack(Matrix.zeros(3, 3), W))
        for k in range(6):
            acceleration = [0] * d.n
            acceleration[start:start + 6] = list(cross[:, k])
            out[start + k] = acceleration
    return out
