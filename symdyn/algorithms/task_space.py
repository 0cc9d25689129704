"""Task-space (operational-space) dynamics of the tool (Khatib 1987), from the mass matrix, the
Jacobian and Jdot qd, through LDL^T factorizations only (no symbolic inverse):

    Lambda(q) = (J M^-1 J^T)^-1                         task_inertia
    mu + p   = Lambda (J M^-1 (V + G) - Jdot qd)        task_bias

so that a task-space force F (base-frame axes at the tool origin, force then moment, the rows of
`jacobian`) applied as tau = J^T F gives F = Lambda xdd + mu + p, xdd = J qdd + Jdot qd the tool's
classical acceleration (linear, then angular). mu is the Coriolis and centrifugal part
(Lambda J M^-1 V - Lambda Jdot qd), p the gravity part (Lambda J M^-1 G); M includes the rotor
inertia as every exported M does, V + G is one pass of the recursion at qdd = 0, without friction
(compensate F(qd) in joint space). The programs: M = L D L^T once, Z = L^-1 J^T by forward
substitution (`ldl_forward`), A = J M^-1 J^T = Z^T D^-1 Z (symmetric, lower triangle),
A = L' D' L'^T; Lambda's columns are A^-1 e_k, and the bias is one solve with A's factors,
A^-1 (J M^-1 b - Jdot qd) with J M^-1 b = (D^-1 Z)^T L^-1 b.

Valid away from singularities (where J loses rank, Lambda grows without bound). A redundant arm
(7 joints) has a 6 x 6 Lambda of the full task. An arm that cannot control all six task
coordinates (fewer than six joints, a planar arm) gets the rows of J it controls: the first rows,
in the order vx vy vz wx wy wz, that are independent of the earlier ones at a random configuration
(planar two-link: vx, vy); Lambda is then m x m and the bias m long, in those rows, and the
function's doc names them.
"""

from __future__ import annotations

import weakref

import numpy as np

from ..programs.matrix import Matrix, total
from ..programs.program import Merger, Program
from .forward_dynamics import ZeroPivot, ldl_factor, ldl_forward, ldl_schur, ldl_substitute, singular_joint
from .jacobian import tool_acceleration

__all__ = ["ROWS", "task_rows", "task_inertia", "task_bias"]

ROWS = ("vx", "vy", "vz", "wx", "wy", "wz")


_TASK_ROWS: "weakref.WeakKeyDictionary[Program, dict]" = weakref.WeakKeyDictionary()


def task_rows(jacobian, samples: int = 3, seed: int = 0, robot=None) -> tuple[int, ...]:
    """The rows of the Jacobian program a task-space controller can use: each row kept when it
    raises the rank of the rows kept before it, at random configurations (and parameters): q
    uniform in (-pi, pi), or each joint's `JointModel.random` configurations given the `robot`.
    Once per program (and arguments): every term of a closed chain asks for its loop's rows."""
    known = _TASK_ROWS.setdefault(jacobian, {})
    key = (samples, seed, id(robot))
    if key not in known:
        known[key] = (robot, _task_rows(jacobian, samples, seed, robot))  # the robot held: its id stays its own
    return known[key][1]


def _task_rows(jacobian, samples: int, seed: int, robot) -> tuple[int, ...]:
    rng = np.random.default_rng(seed)
    groups = dict(jacobian.inputs)
    q = rng.uniform(-np.pi, np.pi, (samples, len(groups["q"]))) if robot is None else \
        np.concatenate([link.joint_model.random(rng, samples) for link in robot.coordinate_links], axis=-1)
    args = {"q": q, "p": rng.uniform(0.5, 1.5, (samples, len(groups.get("p", ()))))}
    J = np.asarray(jacobian.evaluator("numpy")(*[args[g] for g, _ in jacobian.inputs]), dtype=float)
    kept: list[int] = []
    for r in range(J.shape[1]):
        trial = kept + [r]
        ranks = [np.linalg.matrix_rank(J[k][trial], tol=1e-9 * max(1.0, np.abs(J[k]).max())) for k in range(samples)]
        if max(ranks) == len(trial):
            kept.append(r)
    return tuple(kept)


def _program(d, merger, term: str, outputs, rows) -> Program:
    """The term's program, its doc naming the task rows when there are fewer than six, the rows
    (indices into J's) in its metadata as "task_rows"."""
    doc = d.doc(term)
    if len(rows) < 6:
        doc += f"; task rows {' '.join(ROWS[r] for r in rows)} (the rows of J this arm controls)"
    return merger.program(term, d.inputs(term), outputs, doc, {"task_rows": rows})


def _task_space(d, extra=()):
    """The merged program of M and J (and the `extra` programs' outputs), M = L D L^T, the task
    rows of J, Z = L^-1 J^T and the factorization of A = J M^-1 J^T = Z^T D^-1 Z."""
    reserved = set(d.q) | set(d.qd) | set(d.qdd) | set(d.parameters)
    merger = Merger(reserved)
    record = merger.record
    M = merger.add(d.programs["mass_matrix"])
    J_all = merger.add(d.programs["jacobian"])
    added = [merger.add(tool_acceleration(d, d.dynamic) if name == "jacobian_dot_qd" and d.dynamic is not d.robot
                        else d.programs[name]) for name in extra]  # Jdot qd in the frames V and G share
    rows = task_rows(d.programs["jacobian"])
    J = J_all[list(rows), :]
    try:
        factor = ldl_factor(M, record)
    except ZeroPivot as exc:  # M singular at every q: no task-space inertia either
        raise singular_joint(d.robot, exc.index, M[exc.index, exc.index] == 0) from None
    DZ, A = ldl_schur(factor, J, record)
    return merger, factor, rows, DZ, ldl_factor(A, record), added


def task_inertia(d):
    """Lambda(q) = (J M^-1 J^T)^-1, m x m (m = 6 unless the arm controls fewer rows): the columns
    A^-1 e_k, the lower triangle computed, the upper one mirrored."""
    merger, _, rows, _, inverse, _ = _task_space(d)
    m = len(rows)
    Lambda = Matrix.zeros(m, m)
    for k in range(m):
        e_k = [1 if i == k else 0 for i in range(m)]
        column = ldl_substitute(inverse, e_k, merger.record)
        for i in range(k, m):
            Lambda[i, k] = Lambda[k, i] = column[i]
    return _program(d, merger, "task_inertia", Lambda, rows)


def task_bias(d):
    """mu + p = A^-1 (J M^-1 b - Jdot qd), b = V + G, m long: J M^-1 b = (D^-1 Z)^T L^-1 b, then one
    solve with A's factorization (Lambda itself is not formed)."""
    merger, factor, rows, DZ, inverse, (Jdqd, V, G) = _task_space(d, ("jacobian_dot_qd", "coriolis_vector", "gravity_vector"))
    record = merger.record
    b = [record(V[i] + G[i]) for i in range(d.n)]  # V + G: the programs of the terms (no friction)
    w = ldl_forward(factor, b, record)
    h = [record(total([DZ[i][j] * w[j] for j in range(d.n)]) - Jdqd[r]) for i, r in enumerate(rows)]
    out = ldl_substitute(inverse, h, record)
    return _program(d, merger, "task_bias", out, rows)
