"""The Christoffel Coriolis matrix C(q, qd): column j is the symmetric bilinear form of the
velocity-product terms of the recursion at (e_j, qd), so that C qd = V and Mdot - 2C is
skew-symmetric (Craig 6.8; see `craig`'s `qd2`).

The velocities of a free-flyer, a ball joint and a planar joint (the child's twist in its own
frame) are not time derivatives of coordinates: their Christoffel symbols gain the structure
constants of their group (se(3), so(3), se(2); Boltzmann-Hamel), C e_j += 1/2 M (v_J x e_j) for
their columns j, with v_J x the motion cross product of the joint's twist (Featherstone 2.9). The term is one more acceleration in the same
bilinear pass (whose halved inertias give 1/2 M qdd); C then equals Pinocchio's
computeCoriolisMatrix, and C qd = V and the skew symmetry still hold."""

from __future__ import annotations

from ..programs.matrix import Matrix
from ..programs.program import no_record
from .kinematics import JointTransforms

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
    """Per velocity column j of a `lie` joint (`symdyn.model.joints`: free-flyer, spherical, planar,
    whose S is constant with orthonormal columns), the acceleration S^T (V_J x S e_j) in the
    joint's coordinates, V_J = S qd_J its twist and x the motion cross product
    (w x e_w; w x e_v + v x e_w) (Featherstone 2.9); zero elsewhere."""
    out = {}
    kin = JointTransforms(d.robot, d.q, no_record)
    for i, (link, start) in enumerate(zip(d.robot.links, d.robot.v_index())):
        model = link.joint_model
        if not model.lie:
            continue
        Sw, Sv = kin.subspace(i)
        qd = Matrix(d.qd[start:start + model.nv])
        w, v = Sw * qd, Sv * qd
        for k in range(model.nv):
            e_w, e_v = Sw[:, k], Sv[:, k]
            a = Sw.T * w.cross(e_w) + Sv.T * (w.cross(e_v) + v.cross(e_w))
            acceleration = [0] * d.n
            acceleration[start:start + model.nv] = list(a)
            out[start + k] = acceleration
    return out
