"""Closed kinematic loops on the tree of links (its spanning tree): the loop equations phi(q) = 0,
their Jacobian and bias, and the dynamics of the closed chain (Featherstone, RBDA ch. 8; Khalil &
Dombre 7.10 for the inverse dynamic model of closed chains).

Each loop (`symdyn.model.robot.Loop`) holds frame A (on link a) to frame B (on link b or the base),
with A's and B's origins p_A, p_B and rotations R_A, R_B in the base frame:

    point      phi = p_A - p_B                                                   3 rows
    revolute   and (R_A e2).(R_B u), -(R_A e1).(R_B u)                           5 rows
    weld       and vee(R_A R_B^T - R_B R_A^T) / 2                                6 rows

(u the hinge axis in both frames, (e1, e2, u) right-handed; vee of a skew matrix its vector).
Every row is in base-frame axes. The velocity rows J_c qd are the derivatives of these: v_A - v_B
(the frames' Jacobians, `symdyn.algorithms.jacobian.frame_columns`), then (R_A e1).(w_A - w_B),
(R_A e2).(w_A - w_B) or w_A - w_B, exact derivatives of the orientation rows where the loop is
closed (off it the orientation rows are a measure of the error, and J_c is the constraint on the
velocities). gamma = Jdot_c qd is J_c qd's time derivative at qdd = 0, from the outward pass
(`rnea.outward`): a_A - a_B, then (w_A x r).dw + r.(wd_A - wd_B) for the rows r.dw.

The dynamics use the independent rows of J_c (`loop_rows`: each row kept when it raises the rank
at random configurations, as `task_space.task_rows`; a planar four-bar closed by a point loop
keeps x and y): with M = L D L^T,

    M qdd - J^T lambda = tau - b,   J qdd + gamma = 0
    lambda = -(J M^-1 J^T)^-1 (J M^-1 (tau - b) + gamma),   qdd = M^-1 (tau - b + J^T lambda)

(the KKT system [M J^T; J 0] [qdd; -lambda] = [tau - b; -gamma] by the Schur complement, no
inverse). lambda is the force (and moment, for the orientation rows) the loop applies to link a
at frame A, in base axes (minus it on b); J^T lambda is the generalized force of the loops.
"""

from __future__ import annotations

import sympy as sp

from ..model import spatial
from ..model.robot import Frame, Undefined
from ..programs.matrix import Matrix, total
from ..programs import ir
from ..programs.program import Merger, named_vector
from . import rnea
from .forward_dynamics import ZeroPivot, ldl_factor, ldl_schur, ldl_substitute, singular_joint
from .jacobian import frame_columns
from .task_space import task_rows

__all__ = ["loop_residual", "constraint_jacobian", "constraint_bias", "constrained_forward_dynamics", "stabilized_forward_dynamics",
           "constraint_forces", "constrained_inverse_dynamics", "reduced_mass_matrix", "reduced_bias",
           "actuation_margin", "actuation_determinant", "reduced_mass_numerator", "reduced_bias_numerator", "assembly_step", "loop_rows", "row_names", "hinge_basis"]


def hinge_basis(axis) -> tuple[Matrix, Matrix, Matrix]:
    """(e1, e2, u): the unit hinge axis u and two unit vectors across it, (e1, e2, u) right-handed,
    e1 along the coordinate axis least aligned with u, made orthogonal to it (SymPy)."""
    u = sp.Matrix(axis) / sp.sqrt(sum(a**2 for a in axis))
    k = min(range(3), key=lambda i: (abs(float(u[i])), i))
    e = sp.Matrix([1 if i == k else 0 for i in range(3)])
    e1 = e - u * u.dot(e)
    e1 = e1 / sp.sqrt(e1.dot(e1))
    return Matrix(e1), Matrix(u.cross(e1)), Matrix(u)


def _require_loops(d) -> None:
    if not d.robot.loops:
        raise Undefined(f"robot {d.robot.name!r}", "has no closed loops")


class _Side:
    """One closing frame: its pose, Jacobian (6 x n, base axes), and at qdd = 0 its angular
    velocity, angular and linear acceleration in base axes (zero on the base)."""

    def __init__(self, d, kin, record, link: int, pose, motion=None):
        self.on_base = link < 0
        if self.on_base:
            self.R, self.p = spatial.split(kin.constant(pose))
            self.J = Matrix.zeros(6, d.n)
            zero = Matrix.zeros(3, 1)
            self.w = self.alpha = self.a = zero
            return
        self.J, self.R = frame_columns(d, kin, record, Frame("closing", link, pose))
        self.p = kin.frame_pose(link, pose)[1]
        if motion is not None:
            R_l, _ = kin.pose(link)
            p_f = kin.constant(pose[:3, 3])
            self.w = named_vector(record, R_l * motion.w[link])
            self.alpha = named_vector(record, R_l * motion.wd[link])
            self.a = named_vector(record, R_l * named_vector(record, motion.vd[link] + motion.U[link] * p_f))


def _sides(d, kin, record, loop, motion=None):
    return (_Side(d, kin, record, loop.a, loop.a_pose, motion), _Side(d, kin, record, loop.b, loop.b_pose, motion))


def _orientation_rows(kin, loop, A):
    """The rows r (base axes) with r.(w_A - w_B) the loop's orientation velocity rows."""
    if loop.type == "point":
        return []
    if loop.type == "weld":
        return [Matrix([1 if i == k else 0 for i in range(3)]) for k in range(3)]
    e1, e2, _ = hinge_basis(loop.axis)
    return [A.R * kin.constant(e1), A.R * kin.constant(e2)]


def row_names(robot) -> list[str]:
    """The names of phi's rows: loop name, then x y z (position) and rx ry rz (orientation; the
    two across the hinge of a revolute loop: r1 r2)."""
    out = []
    for loop in robot.loops:
        rot = {"point": [], "revolute": ["r1", "r2"], "weld": ["rx", "ry", "rz"]}[loop.type]
        out += [f"{loop.name}.{k}" for k in ["x", "y", "z"] + rot]
    return out


def _loops(d, accelerations: bool = False):
    """(record, kin, [(loop, A, B)]) on one recorder: each loop's two closing frames (`_Side`, with
    their velocities and accelerations at qdd = 0 from one outward pass when `accelerations`)."""
    _require_loops(d)
    record = d.recorder()
    kin = d.kinematics(record)
    motion = rnea.outward(d.robot, d.q, d.qd, d.zeros, kin, record, gravity=False) if accelerations else None
    return record, kin, [(loop, *_sides(d, kin, record, loop, motion)) for loop in d.robot.loops]


def loop_residual(d):
    """phi(q), the loops' equations stacked (see the module docstring)."""
    record, kin, loops = _loops(d)
    rows = []
    for loop, A, B in loops:
        rows += list(named_vector(record, A.p - B.p))
        if loop.type == "revolute":
            e1, e2, u = (kin.constant(v) for v in hinge_basis(loop.axis))
            uB = named_vector(record, B.R * u)
            rows += [record((A.R * e2).dot(uB)), record(-(A.R * e1).dot(uB))]
        elif loop.type == "weld":
            E = (A.R * B.R.T).applyfunc(record)
            rows += [record((E[2, 1] - E[1, 2]) / 2), record((E[0, 2] - E[2, 0]) / 2), record((E[1, 0] - E[0, 1]) / 2)]
    return d.program("loop_residual", record, Matrix([[x] for x in rows]))


def constraint_jacobian(d):
    """J_c(q), m x nv: J_c qd = dphi/dt (the module docstring)."""
    record, kin, loops = _loops(d)
    rows = []
    for loop, A, B in loops:
        dJ = (A.J - B.J).applyfunc(record)
        rows += [dJ[k, :] for k in range(3)]
        for r in _orientation_rows(kin, loop, A):
            rows.append(Matrix([[record(total([r[k] * dJ[3 + k, j] for k in range(3)])) for j in range(d.n)]]))
    return d.program("constraint_jacobian", record, Matrix.vstack(*rows))


def constraint_bias(d):
    """gamma(q, qd) = Jdot_c qd, so that J_c qdd + gamma = 0 on the closed chain."""
    record, kin, loops = _loops(d, accelerations=True)
    out = []
    for loop, A, B in loops:
        out += list(named_vector(record, A.a - B.a))
        dw = named_vector(record, A.w - B.w)
        dalpha = named_vector(record, A.alpha - B.alpha)
        for r in _orientation_rows(kin, loop, A):
            out.append(record(A.w.cross(r).dot(dw) + r.dot(dalpha)) if loop.type == "revolute" else record(r.dot(dalpha)))
    return d.program("constraint_bias", record, Matrix([[x] for x in out]))


def loop_rows(d) -> tuple[int, ...]:
    """The independent rows of J_c (`task_space.task_rows` at random configurations of the joints)."""
    return task_rows(d.programs["constraint_jacobian"], robot=d.robot)


def _kkt(d, stabilized: bool = False):
    """The merged program of M, the bias b = tau(q, qd, 0), J (the independent rows of J_c) and
    gamma; M = L D L^T, qdd0 = M^-1 (tau - b), and lambda from the Schur complement A = J M^-1 J^T;
    `stabilized`: gamma + 2 alpha J qd + beta^2 phi in place of gamma (Baumgarte)."""
    tau = d.group("tau")
    gains = d.group("baumgarte") if stabilized else ()
    merger = Merger(set(d.q) | set(d.qd) | set(d.qdd) | set(tau) | set(gains) | set(d.parameters))
    record = merger.record
    M = merger.add(d.programs["mass_matrix"])
    bias = merger.add(d.programs["inverse_dynamics"], {s: 0 for s in d.qdd})
    rows = loop_rows(d)
    Jc = merger.add(d.programs["constraint_jacobian"])
    J = Jc[list(rows), :]
    gamma = list(merger.add(d.programs["constraint_bias"]))
    if stabilized:  # Baumgarte: phi'' + 2 alpha phi' + beta^2 phi = 0
        alpha, beta = gains
        phi = merger.add(d.programs["loop_residual"])
        twice, square = merger.record(2 * alpha), merger.record(beta * beta)
        for r in rows:
            rate = merger.record(total([Jc[r, j] * d.qd[j] for j in range(d.n)]))
            gamma[r] = merger.record(gamma[r] + twice * rate + square * phi[r])
    m = len(rows)
    try:
        factor = ldl_factor(M, record)
    except ZeroPivot as exc:
        raise singular_joint(d.robot, exc.index, M[exc.index, exc.index] == 0) from None
    r = [record(tau[i] - bias[i]) for i in range(d.n)]
    qdd0 = ldl_substitute(factor, r, record)
    _, A = ldl_schur(factor, J, record)
    h = [record(total([J[k, j] * qdd0[j] for j in range(d.n)]) + gamma[rows[k]]) for k in range(m)]
    lam = [record(-x) for x in ldl_substitute(ldl_factor(A, record), h, record)]
    return merger, factor, J, rows, qdd0, lam


def _doc(d, term: str, rows) -> str:
    names = row_names(d.robot)
    doc = d.doc(term)
    if len(rows) < len(names):
        doc += f"; loop rows {' '.join(names[r] for r in rows)} (the independent ones of {len(names)})"
    return doc


def constrained_forward_dynamics(d, term: str = "constrained_forward_dynamics"):
    """qdd of the closed chain: qdd0 + M^-1 J^T lambda (the module docstring)."""
    _require_loops(d)
    merger, factor, J, rows, qdd0, lam = _kkt(d, stabilized=term == "stabilized_forward_dynamics")
    record = merger.record
    force = [record(total([J[k, j] * lam[k] for k in range(len(rows))])) for j in range(d.n)]
    dq = ldl_substitute(factor, force, record)
    qdd = [record(a + b) for a, b in zip(qdd0, dq)]
    return merger.program(term, d.inputs(term), qdd, _doc(d, term, rows), {"loop_rows": rows})


def stabilized_forward_dynamics(d):
    """qdd of the closed chain with Baumgarte's stabilization: J qdd + gamma + 2 alpha J qd +
    beta^2 phi = 0 (Baumgarte 1972; Featherstone RBDA 8.3), (alpha, beta) the input `baumgarte`."""
    return constrained_forward_dynamics(d, "stabilized_forward_dynamics")


def constraint_forces(d):
    """lambda of the closed chain, one entry per independent loop row (the module docstring)."""
    _require_loops(d)
    merger, _, _, rows, _, lam = _kkt(d)
    return merger.program("constraint_forces", d.inputs("constraint_forces"), lam, _doc(d, "constraint_forces", rows),
                          {"loop_rows": rows})


class _Actuation:
    """The closed chain in its actuated coordinates q_a (Khalil & Dombre 7.10): the passive and
    actuated velocities, the independent loop rows J = [J_a J_p] (J_p square), and the normal
    equations' factor N = J_p J_p^T = L D L^T, so that W = dq/dq_a = [1; -J_p^-1 J_a] and
    W^T x = x_a - J_a^T mu with N mu = J_p x_p (`project`). Defined where the actuated joints
    parameterise the mechanism: as many independent loop rows as passive velocities."""

    def __init__(self, d, merger):
        _require_loops(d)
        robot = d.robot
        self.d, self.record = d, merger.record
        self.passive = robot.passive_velocities()
        self.active = [k for k in range(d.n) if k not in self.passive]
        self.rows = loop_rows(d)
        if len(self.rows) != len(self.passive) or not self.active:
            raise Undefined(f"robot {robot.name!r}", f"{len(self.rows)} independent loop equations and {len(self.passive)} "
                            "passive velocities: the actuated joints do not parameterise the mechanism (mark the passive "
                            "joints actuated = false)")
        J = merger.add(d.programs["constraint_jacobian"])[list(self.rows), :]
        self.Jp, self.Ja = J[:, self.passive], J[:, self.active]
        m, record = len(self.rows), self.record
        self.N = N = Matrix.zeros(m, m)
        for i in range(m):
            for k in range(i + 1):
                N[i, k] = N[k, i] = record(total([self.Jp[i, j] * self.Jp[k, j] for j in range(m)]))
        try:
            self.factor = ldl_factor(N, record)
        except ZeroPivot:
            raise Undefined(f"robot {robot.name!r}", "the passive joints' loop Jacobian is singular at every configuration") from None

    def passive_solve(self, r) -> list:
        """x_p = -J_p^-1 r = -J_p^T N^-1 r (r: one entry per loop row)."""
        y = ldl_substitute(self.factor, r, self.record)
        m = len(self.rows)
        return [self.record(-total([self.Jp[k, j] * y[k] for k in range(m)])) for j in range(m)]

    def joint_vector(self, active, passive) -> list:
        """The nv-vector with these actuated and passive entries."""
        out = [0] * self.d.n
        for k, x in zip(self.active, active):
            out[k] = x
        for k, x in zip(self.passive, passive):
            out[k] = x
        return out

    def project(self, x) -> list:
        """W^T x: the actuated coordinates' share of the joint-space force x."""
        m, record = len(self.rows), self.record
        mu = ldl_substitute(self.factor, [record(total([self.Jp[i, j] * x[self.passive[j]] for j in range(m)]))
                                          for i in range(m)], record)
        return [record(x[a] - total([self.Ja[k, c] * mu[k] for k in range(m)])) for c, a in enumerate(self.active)]


def _actuated_program(d, term: str, merger, actuation, out):
    return merger.program(term, d.inputs(term), out, _doc(d, term, actuation.rows),
                          {"loop_rows": actuation.rows, "actuated": tuple(actuation.active)})


def _merger(d, *groups):
    return Merger(set(d.parameters).union(*groups))


def constrained_inverse_dynamics(d):
    """tau_a = W^T tau_tree = tau_a,tree - J_a^T mu, J_p^T mu = tau_p,tree: the actuated joints'
    forces that move the closed chain at (q, qd, qdd) (Khalil & Dombre 7.10: the tree's inverse
    dynamics projected on the actuated coordinates, `_Actuation`)."""
    merger = _merger(d, d.q, d.qd, d.qdd)
    actuation = _Actuation(d, merger)
    tau = merger.add(d.programs["inverse_dynamics"])
    return _actuated_program(d, "constrained_inverse_dynamics", merger, actuation, actuation.project(tau))


def reduced_mass_matrix(d):
    """M_a(q) = W^T M W, the closed chain's mass matrix in its actuated coordinates (Khalil &
    Dombre 7.10), so that tau_a = M_a qdd_a + h_a (`reduced_bias`)."""
    merger = _merger(d, d.q)
    actuation = _Actuation(d, merger)
    record = merger.record
    M = merger.add(d.programs["mass_matrix"])
    na = len(actuation.active)
    columns = []
    for c in range(na):  # W's column c: e_c on the actuated joints, -J_p^-1 J_a e_c on the passive
        W = actuation.joint_vector([1 if k == c else 0 for k in range(na)], actuation.passive_solve(list(actuation.Ja[:, c])))
        columns.append(actuation.project([record(total([M[i, j] * W[j] for j in range(d.n)])) for i in range(d.n)]))
    out = Matrix.zeros(na, na)
    for c in range(na):
        for i in range(c, na):
            out[i, c] = out[c, i] = columns[c][i]
    return _actuated_program(d, "reduced_mass_matrix", merger, actuation, out)


def reduced_bias(d):
    """h_a(q, qd) = W^T (M w + b), w = [0; -J_p^-1 gamma] the joint accelerations at qdd_a = 0 and
    b = tau(q, qd, 0): the closed chain's Coriolis, centrifugal, gravity and friction forces in its
    actuated coordinates, tau_a = M_a qdd_a + h_a (Khalil & Dombre 7.10)."""
    merger = _merger(d, d.q, d.qd)
    actuation = _Actuation(d, merger)
    gamma = merger.add(d.programs["constraint_bias"])
    w = actuation.joint_vector([0] * len(actuation.active), actuation.passive_solve([gamma[r] for r in actuation.rows]))
    tau = merger.add(d.programs["inverse_dynamics"], {s: x for s, x in zip(d.qdd, w)})
    return _actuated_program(d, "reduced_bias", merger, actuation, actuation.project(tau))


def actuation_margin(d):
    """rho(q) = det(N) / prod N_ii, N = J_p J_p^T (the Hadamard ratio of the passive joints' loop
    Jacobian): 1 where the loop rows of the passive joints are orthogonal, 0 at a parallel
    (type II) singularity, where the actuated joints do not determine the passive ones
    (Gosselin & Angeles 1990) and constrained_inverse_dynamics, reduced_mass_matrix and
    reduced_bias divide by zero: the status to check before trusting them."""
    merger = _merger(d, d.q)
    actuation = _Actuation(d, merger)
    record = merger.record
    det, diagonal = 1, 1
    for i, D in enumerate(actuation.factor.D):  # det N = prod D_i (the last pivot never divides)
        det, diagonal = record(det * D), record(diagonal * actuation.N[i, i])
    return _actuated_program(d, "actuation_margin", merger, actuation, Matrix([[record(det / diagonal)]]))


# -- the equation of motion in the actuated coordinates, for reading ------------------------------
# W = [1; -J_p^-1 J_a] = w / Delta with Delta = det J_p and w = [Delta 1; -adj(J_p) J_a] polynomial
# in the joints' sines and cosines, so that tau_a = (N_M qdd_a + N_h) / Delta^2 with
# N_M = w^T M w and N_h = w^T (Delta b - M [0; adj(J_p) gamma]): trigonometric polynomials, printed
# in closed form by the LaTeX report where J_p is small (READABLE_PASSIVE); the code targets use
# the factorized form above (reduced_mass_matrix, reduced_bias).

READABLE_PASSIVE = 3  # the largest J_p whose adjugate is written out


def _minor(A, i: int, j: int):
    return A[[r for r in range(A.shape[0]) if r != i], [c for c in range(A.shape[1]) if c != j]]


def _determinant(A, record):
    """det A by Laplace expansion along the first row (A small: `READABLE_PASSIVE`)."""
    if A.shape[0] == 1:
        return A[0, 0]
    return record(total([(-1) ** j * A[0, j] * _determinant(_minor(A, 0, j), record) for j in range(A.shape[1])]))


def _adjugate(A, record) -> Matrix:
    m = A.shape[0]
    if m == 1:
        return Matrix([[1]])
    return Matrix([[record((-1) ** (i + j) * _determinant(_minor(A, j, i), record)) for j in range(m)] for i in range(m)])


def _readable(d, merger):
    """(actuation, Delta, adj(J_p), w): W = w / Delta, w one nv-vector per actuated coordinate (the
    comment above); Undefined where J_p is larger than READABLE_PASSIVE."""
    actuation = _Actuation(d, merger)
    if len(actuation.passive) > READABLE_PASSIVE:
        raise Undefined(f"robot {d.robot.name!r}", f"{len(actuation.passive)} passive velocities: the reduced equation is "
                        f"written out for at most {READABLE_PASSIVE}")
    record = merger.record
    Jp = Matrix(actuation.Jp)
    delta = _determinant(Jp, record)
    adj = _adjugate(Jp, record)
    na = len(actuation.active)
    w = []
    for c in range(na):
        wp = [record(-total([adj[i, k] * actuation.Ja[k, c] for k in range(adj.shape[1])])) for i in range(adj.shape[0])]
        w.append(actuation.joint_vector([delta if k == c else 0 for k in range(na)], wp))
    return actuation, delta, adj, w


def actuation_determinant(d):
    """Delta(q) = det J_p, the denominator of the reduced equation (the comment above)."""
    merger = _merger(d, d.q)
    actuation, delta, _, _ = _readable(d, merger)
    return _actuated_program(d, "actuation_determinant", merger, actuation, Matrix([[delta]]))


def reduced_mass_numerator(d):
    """N_M(q) = w^T M w = Delta^2 M_a (the comment above)."""
    merger = _merger(d, d.q)
    actuation, _, _, w = _readable(d, merger)
    record = merger.record
    M = merger.add(d.programs["mass_matrix"])
    Mw = [[record(total([M[i, j] * col[j] for j in range(d.n)])) for i in range(d.n)] for col in w]
    na = len(w)
    out = Matrix.zeros(na, na)
    for c in range(na):
        for i in range(c, na):
            out[i, c] = out[c, i] = record(total([w[i][j] * Mw[c][j] for j in range(d.n)]))
    return _actuated_program(d, "reduced_mass_numerator", merger, actuation, out)


def reduced_bias_numerator(d):
    """N_h(q, qd) = w^T (Delta b - M [0; adj(J_p) gamma]) = Delta^2 h_a (the comment above)."""
    merger = _merger(d, d.q, d.qd)
    actuation, delta, adj, w = _readable(d, merger)
    record = merger.record
    M = merger.add(d.programs["mass_matrix"])
    b = merger.add(d.programs["inverse_dynamics"], {s: 0 for s in d.qdd})
    gamma = merger.add(d.programs["constraint_bias"])
    rows = actuation.rows
    u = actuation.joint_vector([0] * len(w), [record(total([adj[i, k] * gamma[rows[k]] for k in range(len(rows))]))
                                              for i in range(len(rows))])
    f = [record(delta * b[i] - total([M[i, j] * u[j] for j in range(d.n)])) for i in range(d.n)]
    out = [record(total([col[j] * f[j] for j in range(d.n)])) for col in w]
    return _actuated_program(d, "reduced_bias_numerator", merger, actuation, Matrix([[x] for x in out]))


def assembly_step(d):
    """q (+) v to first order: q + T(q) v (T = `JointModel.tangent`, dq/dt = T(q) v), each unit
    block (a quaternion, a planar joint's cosine and sine) normalized: a retraction of the
    configuration manifold (Absil, Mahony & Sepulchre 2008, 4.1), equal to `integrate` to first
    order, so that Newton's method on phi converges with it as with the exponential. The step of
    the generated `assemble` (the C target)."""
    _require_loops(d)
    record = d.recorder()
    q, v = [record.node(s) for s in d.q], [record.node(s) for s in d.qd]
    out, k, j = [], 0, 0
    for link in d.robot.coordinate_links:
        model = link.joint_model
        block, rate = q[k:k + model.nq], v[j:j + model.nv]
        T = model.tangent(block)
        moved = [record(block[r] + total([T[r][c] * rate[c] for c in range(model.nv)])) for r in range(model.nq)]
        for a, b in model.unit_vectors:
            scale = record(1 / ir.sqrt(total([x * x for x in moved[a:b]])))
            moved[a:b] = [record(x * scale) for x in moved[a:b]]
        out += moved
        k, j = k + model.nq, j + model.nv
    return d.program("assembly_step", record, Matrix([[x] for x in out]))
