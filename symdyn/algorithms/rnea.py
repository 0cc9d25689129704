"""The iterative Newton-Euler recursions, written once for any scalar type.

`craig` is Craig's outward/inward iteration (Introduction to Robotics, 6.5, eqs. 6.45-6.53), with
gravity as an upward base acceleration and an optional tip wrench. `modern_robotics` is the
twist/wrench form of Lynch & Park (Modern Robotics 8.3.2). Both take a `record` hook that every
intermediate quantity passes through (`symdyn.programs.program.Hook`: an `ir.Graph` in a derivation,
a SymPy `Recorder`); the inputs and the model's SymPy values enter through `record.lower`, and
with the identity hook the recursions evaluate plain numbers.

`craig` also evaluates the symmetric bilinear form of the velocity-product terms: given a second
velocity `qd2`, every product of two velocities `a(qd) x b(qd)` becomes `(a(qd) x b(qd2) +
a(qd2) x b(qd)) / 2` (computed as the doubled sum on halved inertial parameters). With `qd = e_j` and `qd2 = qd` that gives column j of the Christoffel
Coriolis matrix, `C e_j` (Craig 6.8; the polarization of V's quadratic form); an acceleration
`qdd` given with it adds 1/2 M qdd (the halved inertias; a free-flyer's Hamel terms).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

from ..model import spatial
from ..model.inertia import body_at_com, lowered, origin_inertias
from .kinematics import JointTransforms
from ..model.robot import Robot
from ..programs.matrix import Matrix
from ..programs.program import Hook, named_vector, no_record

__all__ = ["craig", "Motion", "outward", "angular_velocities", "velocities", "wrench", "tip_wrenches", "inward",
           "modern_robotics"]


def craig(
    robot: Robot,
    q: Sequence,
    qd: Sequence,
    qdd: Sequence,
    *,
    gravity: bool = True,
    f_tip: Sequence | None = None,
    record: Hook = no_record,
    qd2: Sequence | None = None,
    kinematics: JointTransforms | None = None,
    regroup: bool = True,
    bodies: Sequence | None = None,
    carry: dict | None = None,
) -> list:
    """Joint forces tau of Craig's iterative Newton-Euler method (6.5), for revolute and prismatic
    joints of a tree of links: `outward`, then each link's `wrench`, then `inward`.

    With the joint's motion subspace (S_w; S_v) (`symdyn.model.joints`: (Z; 0) revolute, (0; Z)
    prismatic), outward: w_i = R^T w_p + qd_i S_w, wd_i = R^T wd_p + (R^T w_p) x qd_i S_w + qdd_i S_w,
    vd_i = R^T (vd_p + U_p P_i) + 2 w_i x qd_i S_v + qdd_i S_v, with U = [w][w] + [wd], so that
    U P = wd x P + w x (w x P) (Craig 6.45-6.47, and 6.5's forms for a prismatic joint).
    The link's force and moment use its first moment MS = m P_C and inertia J about the frame
    origin (Khalil & Dombre 9.5, identical to Craig 6.49-6.50 plus P_C x F):
    F_i = m vd_i + U_i MS_i,  N_i = J_i wd_i + w_i x (J_i w_i) + MS_i x vd_i.
    Inward: f_i = F_i + R f_c,  n_i = N_i + R n_c + P_c x (R f_c),  tau_i = S^T (n_i; f_i).
    `f_tip` = (fx, fy, fz, nx, ny, nz) per tip (`Robot.tips`, the tool first) is the wrench each tip
    exerts on the environment, in its own frame, acting on its link (the tool's is the last link
    unless `Robot.tool_link` says otherwise). Zero entries of qd, qdd are exact zeros, so the terms
    M, V, G prune the recursion as it goes. `regroup` hands each link's immovable part to its
    parent first (see `symdyn.model.inertia.origin_inertias`); the torques are the same. `bodies`, if
    given, replaces the links' (m, MS, J) about their joint-frame origins (the regressor's unit
    bodies, the base parameters), in the hook's scalars. `carry` (see `outward`) seeds the first velocity's w at links."""
    kin = kinematics or JointTransforms(robot, q, record)
    if qd2 is not None and (gravity or f_tip is not None):
        raise ValueError("the bilinear form takes no gravity or tip wrench")
    if bodies is None:
        bodies = origin_inertias(robot, record, regroup)
    if qd2 is not None:  # every product is doubled: halve the (linear) inertial parameters instead
        bodies = [(record(m / 2), (MS / 2).applyfunc(record), (J / 2).applyfunc(record)) for m, MS, J in bodies]
    wrenches = []
    outward(robot, q, qd, qdd, kin, record, gravity=gravity, qd2=qd2, carry=carry,
            each=lambda motion, i: wrenches.append(wrench(motion, i, bodies[i], record)))
    return inward(robot, kin, [F for F, _ in wrenches], [N for _, N in wrenches], record, f_tip)


@dataclass
class Motion:
    """The outward pass: per link w, wd, vd and U = [w][w] + [wd] in its joint frame (with the
    second velocity's w2 and the doubled bilinear U for the Coriolis matrix)."""

    w: list
    w2: list
    wd: list
    vd: list
    U: list
    bilinear: bool


def outward(robot: Robot, q, qd, qdd, kin: JointTransforms, record: Hook = no_record, *, gravity: bool = True,
            qd2: Sequence | None = None, each=None, carry: dict | None = None) -> Motion:
    """Craig 6.45-6.47 from the base to the tips (see `craig`); `each(motion, i)` runs once link
    i's motion is known (the link's wrench, recorded in the same order as the motion). `carry`
    maps a link to the angular velocity (first velocity, in its parent's frame) its parent hands
    it in place of the parent's own w: the passes of Craig's B that start inside the tree."""
    n = len(robot.links)
    bilinear = qd2 is not None
    qd2 = qd if qd2 is None else qd2
    zero = Matrix.zeros(3, 1)
    if bilinear and gravity:
        raise ValueError("the bilinear form takes no gravity")
    qd, qdd, qd2 = (robot.per_link(_lowered(record, v)) for v in (qd, qdd, qd2))

    def sym(f, a_u, b_u, a_v, b_v):
        """The product f(a, b), or twice its symmetric bilinear form (halved through the masses)."""
        if not bilinear:
            return f(a_u, b_u)
        return f(a_u, b_v) + f(a_v, b_u)

    def U_matrix(w_u, w_v, wd):
        """[w][w] + [wd] (twice its symmetric bilinear form in w for two velocities)."""
        if not bilinear:
            x, y, z = w_u
            WW = Matrix([[-(y**2 + z**2), x * y, x * z], [x * y, -(x**2 + z**2), y * z], [x * z, y * z, -(x**2 + y**2)]])
        else:
            (x, y, z), (a, b, c) = w_u, w_v
            # the diagonal's sums named before doubling (SymPy would distribute the 2 over them)
            xx, yy, zz = (record(y * b + z * c), record(x * a + z * c), record(x * a + y * b))
            WW = Matrix([[-2 * xx, x * b + a * y, x * c + a * z], [x * b + a * y, -2 * yy, y * c + b * z], [x * c + a * z, y * c + b * z, -2 * zz]])
        return (WW + spatial.skew(wd)).applyfunc(record)

    vd_base = -kin.constant(robot.gravity) if gravity else zero
    w, w2, wd, vd, U = [None] * n, [None] * n, [None] * n, [None] * n, [None] * n
    motion = Motion(w, w2, wd, vd, U, bilinear)
    for i, link in enumerate(robot.links):
        p = link.parent
        P = kin.origin(i)
        if p < 0:
            w_p = w2_p = wd_p = zero
            lin = vd_base
        else:
            w_p, w2_p, wd_p = w[p], w2[p], wd[p]
            lin = named_vector(record, vd[p] + U[p] * P)
        if carry and i in carry:
            w_p = Matrix(carry[i])
        Rw = kin.to_child(i, w_p)
        Rw2 = Rw if not bilinear else kin.to_child(i, w2_p)
        Rwd = kin.to_child(i, wd_p)
        vd_i = kin.to_child(i, lin)
        Sw, Sv = kin.subspace(i)
        if link.joint_model.nv > 1:
            bias = _bias(link.joint_model, kin.joint(i), (qd[i], qd2[i]), sym)
            _free_motion(motion, i, (Rw, Rw2, Rwd, vd_i), (Sw, Sv), (qd[i], qd2[i], qdd[i]), sym, record, bias)
            U[i] = U_matrix(w[i], w2[i], wd[i])
            if each is not None:
                each(motion, i)
            continue
        w[i] = named_vector(record, Rw + qd[i] * Sw)
        w2[i] = w[i] if not bilinear else named_vector(record, Rw2 + qd2[i] * Sw)
        wd[i] = named_vector(record, Rwd + sym(lambda a, b: a.cross(b * Sw), Rw, qd[i], Rw2, qd2[i]) + qdd[i] * Sw)
        vd[i] = named_vector(record, vd_i + 2 * sym(lambda a, b: a.cross(b * Sv), w[i], qd[i], w2[i], qd2[i]) + qdd[i] * Sv)
        U[i] = U_matrix(w[i], w2[i], wd[i])
        if each is not None:
            each(motion, i)
    return motion


def _bias(model, joint, rates, sym):
    """The joint's bias acceleration Sdot qd as (angular, linear), in `sym`'s form (zero where S
    does not depend on q)."""
    (qd, qd2), zero = rates, Matrix.zeros(3, 1)
    if not model.varying:
        return zero, zero
    c = sym(lambda x, y: Matrix.vstack(*model.bias(joint, x, y)), qd, qd, qd2, qd2)  # (angular; linear), once
    return c[:3, :], c[3:, :]


def _free_motion(motion: Motion, i: int, carried, S, rates, sym, record: Hook, bias) -> None:
    """Link i's w, w2, wd, vd for a joint of several velocities (v = S(q) qd, the child's velocity
    relative to the parent in its own frame, `symdyn.model.joints`): w = Rw + S_w qd,
    wd = Rwd + Rw x S_w qd + S_w qdd + c_w, vd = Rvd + (Rw + w) x S_v qd + S_v qdd + c_v (the
    relative linear velocity seen from the parent, its Coriolis term and the rotation of its own
    frame; Featherstone 2.9's classical acceleration, with the joint's bias c = Sdot qd)."""
    (Rw, Rw2, Rwd, vd_in), (Sw, Sv), (qd, qd2, qdd), (cw, cv) = carried, S, rates, bias
    qd, qd2, qdd = Matrix(qd), Matrix(qd2), Matrix(qdd)
    motion.w[i] = named_vector(record, Rw + Sw * qd)
    motion.w2[i] = motion.w[i] if not motion.bilinear else named_vector(record, Rw2 + Sw * qd2)
    motion.wd[i] = named_vector(record, Rwd + sym(lambda a, b: a.cross(Sw * b), Rw, qd, Rw2, qd2) + Sw * qdd + cw)
    motion.vd[i] = named_vector(record, vd_in + sym(lambda a, b: a.cross(Sv * b), Rw + motion.w[i], qd,
                                                    Rw2 + motion.w2[i], qd2) + Sv * qdd + cv)


def angular_velocities(robot: Robot, qd, kin: JointTransforms, record: Hook = no_record) -> list:
    """Per link the angular velocity w_i = R^T w_p + S_w qd_i of `outward` (Craig 6.45) in its joint
    frame, alone: the same recorded expressions without the accelerations."""
    qd = robot.per_link(_lowered(record, qd))
    w = [None] * len(robot.links)
    for i, link in enumerate(robot.links):
        p = link.parent
        Rw = kin.to_child(i, Matrix.zeros(3, 1) if p < 0 else w[p])
        Sw, _ = kin.subspace(i)
        w[i] = named_vector(record, Rw + (Sw * Matrix(qd[i]) if link.joint_model.nv > 1 else qd[i] * Sw))
    return w


def velocities(robot: Robot, q, qd, kin: JointTransforms, record: Hook = no_record) -> tuple[list, list]:
    """Per link the angular velocity w_i and the linear velocity v_i of its joint-frame origin, both
    in its joint frame: the velocity-only `outward` pass (qdd = 0, gravity off) for w_i, and
    v_i = ^{i}_{p}R (v_p + w_p x P_i) + qd_i S_v (Craig 5.7 and 5.13; S_v = 0 revolute, Z prismatic)."""
    n = len(robot.links)
    w = outward(robot, q, qd, [0] * robot.nv, kin, record, gravity=False).w
    qd = robot.per_link(_lowered(record, qd))
    v = [None] * n
    for i, link in enumerate(robot.links):
        p = link.parent
        _, Sv = kin.subspace(i)
        if p < 0:
            v_i = Matrix.zeros(3, 1)
        else:
            v_i = kin.to_child(i, named_vector(record, v[p] + w[p].cross(kin.origin(i))))
        v[i] = named_vector(record, v_i + (Sv * Matrix(qd[i]) if link.joint_model.nv > 1 else qd[i] * Sv))
    return w, v


def wrench(motion: Motion, i: int, body, record: Hook = no_record) -> tuple[Matrix, Matrix]:
    """F_i = m vd_i + U_i MS_i and N_i = J_i wd_i + w_i x (J_i w_i) + MS_i x vd_i (Craig 6.49-6.50
    about the joint-frame origin; doubled bilinear form in the Coriolis matrix's pass).

    In the bilinear pass a body with products of inertia takes its moment from U, which the pass
    has formed anyway: a point r of the link accelerates by U r relative to the origin, so
    J wd + w x (J w) = int r x (U r) dm = vee(U K - K U^T) with K = int r r^T dm = tr(J)/2 1 - J:
    two products per entry of K in place of J w, J w2, two cross products and J wd (solo12's
    Coriolis matrix: 4773 -> 4473 mul + add; a diagonal J keeps the first form, shorter there)."""
    m, MS, J = body
    w, wd, vd = motion.w[i], motion.wd[i], motion.vd[i]
    U = motion.U[i]
    F = named_vector(record, m * vd + U * MS)
    if motion.bilinear and any(J[a, b] != 0 for a, b in ((0, 1), (0, 2), (1, 2))):
        half_trace = (J[0, 0] + J[1, 1] + J[2, 2]) / 2
        K = Matrix(3, 3, lambda a, b: record((half_trace if a == b else 0) - J[a, b]))
        UK = U * K
        moment = named_vector(record, [UK[2, 1] - UK[1, 2], UK[0, 2] - UK[2, 0], UK[1, 0] - UK[0, 1]])
        return F, named_vector(record, moment + MS.cross(vd))
    Jw = named_vector(record, J * w)
    if motion.bilinear:
        w2 = motion.w2[i]
        Jw2 = named_vector(record, J * w2)
        gyro = w.cross(Jw2) + w2.cross(Jw)
    else:
        gyro = w.cross(Jw)
    N = named_vector(record, J * wd + gyro + MS.cross(vd))
    return F, N


def _lowered(record: Hook, v: Sequence) -> list:
    """The entries of a flat input vector (velocities, accelerations, tip wrenches) in the hook's scalars."""
    return [record.lower(x) for x in v]


def tip_wrenches(robot: Robot, f_tip: Sequence | None) -> list:
    """(frame, its six entries of f_tip) per tip (`Robot.tips`) whose wrench is not exactly zero."""
    if f_tip is None:
        return []
    if len(f_tip) != 6 * len(robot.tips):
        raise ValueError(f"f_tip takes 6 entries per tip ({len(robot.tips)} tips), got {len(f_tip)}")
    pairs = [(frame, list(f_tip[6 * k:6 * k + 6])) for k, frame in enumerate(robot.tips)]
    return [(frame, w) for frame, w in pairs if any(x != 0 for x in w)]


def inward(robot: Robot, kin: JointTransforms, F: Sequence, N: Sequence, record: Hook = no_record,
           f_tip: Sequence | None = None) -> list:
    """Craig 6.51-6.53 from the tips to the base: f_i = F_i + R f_c, n_i = N_i + R n_c + P_c x (R f_c),
    tau_i = S^T (n_i; f_i), with tip k's wrench f_tip[6k:6k+6] (in its frame) added to its link's
    (`Robot.tips`: the tool's on `Robot.tool_index` first), so that tau gains sum_k J_k^T f_k."""
    n = len(robot.links)
    f = list(F)
    nm = list(N)
    for frame, wrench in tip_wrenches(robot, None if f_tip is None else _lowered(record, f_tip)):
        R_t, p_t = spatial.split(kin.constant(frame.pose))
        force = named_vector(record, R_t * Matrix(wrench[:3]))
        moment = named_vector(record, R_t * Matrix(wrench[3:]) + p_t.cross(force))
        f[frame.link] = f[frame.link] + force
        nm[frame.link] = nm[frame.link] + moment
    tau = [None] * n
    for i in reversed(range(n)):
        link = robot.links[i]
        f[i] = named_vector(record, f[i])
        nm[i] = named_vector(record, nm[i])
        tau[i] = link.joint_model.project(kin.joint(i), nm[i], f[i])
        tau[i] = [record(x) for x in tau[i]] if isinstance(tau[i], list) else record(tau[i])
        p = link.parent
        if p >= 0:
            Rf = kin.to_parent(i, f[i])
            Rn = kin.to_parent(i, nm[i])
            f[p] = f[p] + Rf
            nm[p] = nm[p] + Rn + kin.origin(i).cross(Rf)
    return [x for t in tau for x in (t if isinstance(t, list) else [t])]  # per velocity coordinate


def modern_robotics(
    robot: Robot,
    q: Sequence,
    qd: Sequence,
    qdd: Sequence,
    *,
    gravity: bool = True,
    f_tip: Sequence | None = None,
    record: Hook = no_record,
) -> list:
    """Joint forces of the twist/wrench recursion (Modern Robotics 8.3.2, eqs. 8.50-8.54) for a
    serial chain: frames at the centres of mass, A_i the screw axis in {i}, G_i = diag(I_b, m 1).
    `f_tip` = (fx, fy, fz, nx, ny, nz) per tip in its frame, as in `craig`."""
    n = len(robot.links)
    if not robot.is_chain():
        raise ValueError("the Modern Robotics recursion is written for serial chains")
    kin = JointTransforms(robot, q, record)
    qd, qdd = _lowered(record, qd), _lowered(record, qdd)
    coms, G, A = [], [], []
    for i, link in enumerate(robot.links):
        m, c, I = lowered(body_at_com(robot, i), record)
        coms.append(c)
        Gi = Matrix.zeros(6, 6)
        Gi[:3, :3] = I
        Gi[3:, 3:] = m * Matrix.eye(3)
        G.append(Gi)
        A.append(link.joint_model.screw(kin.joint(i), c))

    def T_parent_child(i):
        """^{i-1}T_{i}(theta): CoM frame {i} in CoM frame {i-1} (the base frame for i = 0)."""
        T = kin.constant(robot.links[i].X_tree) * kin.joint_motion(i) * spatial.trans(*coms[i])
        if i > 0:
            T = spatial.trans(*(-coms[i - 1])) * T
        return T.applyfunc(record)

    T_child_parent = [spatial.inverse(T_parent_child(i)).applyfunc(record) for i in range(n)]
    V_prev = Matrix.zeros(6, 1)
    Vd_prev = Matrix([0, 0, 0] + list(-kin.constant(robot.gravity))) if gravity else Matrix.zeros(6, 1)
    V, Vd = [], []
    for i in range(n):
        AdT = spatial.adjoint(T_child_parent[i])
        Vi = (AdT * V_prev + A[i] * qd[i]).applyfunc(record)
        Vdi = (AdT * Vd_prev + spatial.ad(Vi) * A[i] * qd[i] + A[i] * qdd[i]).applyfunc(record)
        V.append(Vi)
        Vd.append(Vdi)
        V_prev, Vd_prev = Vi, Vdi
    # each tip's wrench (m, f) in its frame, moved to its link's CoM frame
    tips = [Matrix.zeros(6, 1) for _ in range(n)]
    for frame, wrench in tip_wrenches(robot, None if f_tip is None else _lowered(record, f_tip)):
        m_f = list(wrench[3:]) + list(wrench[:3])
        T_tip = spatial.trans(*(-coms[frame.link])) * kin.constant(frame.pose)
        tips[frame.link] = tips[frame.link] + spatial.adjoint(spatial.inverse(T_tip)).T * Matrix(m_f)
    wrench = Matrix.zeros(6, 1)
    tau = [None] * n
    for i in reversed(range(n)):
        Fi = (G[i] * Vd[i] - spatial.ad(V[i]).T * G[i] * V[i] + wrench + tips[i]).applyfunc(record)
        tau[i] = record((Fi.T * A[i])[0])
        if i > 0:
            wrench = spatial.adjoint(T_child_parent[i]).T * Fi
    return tau
