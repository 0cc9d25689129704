"""The kinetic and potential energy of the arm, from the link velocities and the link frames.

- `kinetic_energy`  T(q, qd) = 1/2 sum_i (m_i v_i.v_i + 2 v_i.(w_i x MS_i) + w_i.J_i w_i) + 1/2 sum_i Ia_i qd_i^2,
  with w_i, v_i the angular velocity and the velocity of joint frame i's origin in that frame
  (`rnea.velocities`) and (m, MS, J) each link's body about its joint-frame origin (Khalil &
  Dombre 9.3; equal to 1/2 qd^T M qd, rotor inertia included); the frames are the recursion's
  (`Derivation.dynamic`: slid along the joint axes, which changes neither energy).
- `potential_energy` U(q) = -sum_i g.(m_i p_i + R_i MS_i), zero at the base origin (Pinocchio's
  computePotentialEnergy), chained through the joint transforms without forming the poses: the
  gravity in frame i is g_i = ^{i}_{p}R g_p and its height term h_i = g.p_i = h_p + g_p.P_i, so
  U = -sum_i (m_i h_i + g_i.MS_i).

The kinetic energy uses the regrouped bodies (`symdyn.model.inertia.origin_inertias`): the part a
revolute joint cannot move lies on its axis with no inertia about it, so it keeps its kinetic and
potential energy wherever it is attached. The first link's part, however, goes into the base, which
shifts U by a constant: the potential energy therefore takes the links' own bodies (unless the
derivation is written in base parameters, where U is defined up to that constant).
"""

from __future__ import annotations

import sympy as sp

from ..programs.program import named_vector
from .friction import coupled
from .rnea import velocities

__all__ = ["kinetic_energy", "potential_energy"]


def kinetic_energy(d):
    record = d.recorder()
    bodies = d.inertias(record, regroup=True)
    w, v = velocities(d.dynamic, d.q, d.qd, d.shared_kinematics(record), record)
    total = 0
    start = d.robot.v_index()  # link i's velocity coordinate (a free-flyer's six have no rotor)
    for i, (m, MS, J) in enumerate(bodies):
        Jw = named_vector(record, J * w[i])
        k = start[i]
        rotor = record.lower(d.drives[k]["Ia"] * d.qd[k] ** 2) if d.robot.links[i].joint_model.nv == 1 and d.coupling is None else 0
        link = m * v[i].dot(v[i]) + 2 * v[i].dot(w[i].cross(MS)) + w[i].dot(Jw) + rotor
        total += record(link)
    if d.coupling is not None:  # the rotors turn at u = K qd (`symdyn.algorithms.friction`)
        u = coupled(d.coupling, d.qd)
        total += record(record.lower(sp.Add(*(d.drives[k]["Ia"] * u[k] ** 2 for k in d.robot.drive_coordinates()))))
    doc = d.doc("kinetic_energy")
    if d.coupling is not None:
        doc = doc.replace("1/2 sum_i Ia_i qd_i^2", "1/2 u^T diag(Ia) u with u = K qd (a coupled transmission)")
    return d.program("kinetic_energy", record, [record(total / 2)], doc=doc)


def potential_energy(d):
    record = d.recorder()
    bodies = d.inertias(record, regroup=False)
    kin = d.shared_kinematics(record)
    g_base = kin.constant(d.robot.gravity)
    g, h = [None] * d.n, [None] * d.n
    total = 0
    for i, link in enumerate(d.dynamic.links):
        p = link.parent
        g_p, h_p = (g_base, 0) if p < 0 else (g[p], h[p])
        g[i] = kin.to_child(i, g_p)
        h[i] = record(h_p + g_p.dot(kin.origin(i)))
        m, MS, _ = bodies[i]
        total += record(m * h[i] + g[i].dot(MS))
    return d.program("potential_energy", record, [record(-total)])
