"""Forward dynamics qdd = M^-1 (tau - b), b = tau(q, qd, 0) (Craig 6.59 solved for qdd), as one
program: the mass matrix and the bias merged (shared sines, cosines and sub-expressions computed
once), then an unrolled LDL^T factorization of M (Golub & Van Loan 4.1.2) and the two triangular
solves. No matrix inverse. On a tree (links with branches, no mimic joints) M's entries between
branches are zero, and the factorization is Featherstone's M = L^T D L from the leaves (RBDA 6.5,
`ltdl_factor`), which keeps that sparsity (no fill-in); LDL^T from the root would fill it in. A floating base's six coordinates are a chain at the
root of that tree (`Robot.v_parents`; the floating-base factorization of RBDA 9.3).

A pivot D_j that is exactly zero in the program (joint j moves no mass and no inertia about its
axis, or moves exactly what an earlier joint moves) makes M(q) singular at every configuration:
`ldl_solve` raises `ZeroPivot` and `forward_dynamics` turns it into `symdyn.model.robot.Undefined`, naming
the joint and the links it moves, so the exporters leave forward dynamics out. A pivot that is
only numerically small at some configurations is divided by, as in every LDL^T factorization: the
accelerations grow without bound near such configurations."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Iterable, Sequence

import sympy as sp

from ..model.robot import Robot, Undefined
from ..programs.matrix import Matrix, total
from ..programs.program import Merger

__all__ = ["LDL", "LTDL", "ZeroPivot", "ldl_factor", "ldl_forward", "ldl_substitute", "ldl_schur", "ldl_solve", "ltdl_factor",
           "ltdl_substitute", "ltdl_solve", "tau_symbols", "factored_bias", "forward_dynamics", "singular_joint"]


class ZeroPivot(ZeroDivisionError):
    """`ldl_solve` met a pivot D_j that is exactly zero (`index` = j, 0-based): M is singular."""

    def __init__(self, index: int):
        self.index = index
        super().__init__(f"pivot D{index + 1} of M is exactly zero")


@dataclass(frozen=True)
class LDL:
    """The unrolled factorization M = L D L^T: L's entries below the diagonal by (i, j), the
    reciprocals of D (and D, for det M = prod D)."""

    L: dict
    D_inv: tuple
    D: tuple = ()

    @property
    def n(self) -> int:
        return len(self.D_inv)

    def substitute(self, r: Sequence[sp.Expr], record) -> list[sp.Expr]:
        return ldl_substitute(self, r, record)


def ldl_factor(M: sp.MatrixBase, record) -> LDL:
    """M = L D L^T unrolled for M symmetric positive definite (no square roots, Golub & Van Loan 4.1.2):

        D_j = M_jj - sum_k<j L_jk^2 D_k,   L_ij = (M_ij - sum_k<j L_ik L_jk D_k) / D_j

    Every intermediate passes through `record`; exact zeros of M stay zeros (no work). A pivot
    that is exactly zero raises `ZeroPivot`."""
    n = M.shape[0]
    L: dict[tuple[int, int], sp.Expr] = {}
    LD: dict[tuple[int, int], sp.Expr] = {}  # L_ik D_k
    D_inv: list[sp.Expr] = []
    pivots: list[sp.Expr] = []
    for j in range(n):
        for i in range(j, n):
            s = M[i, j] - total([LD[i, k] * L[j, k] for k in range(j)])
            if i == j:
                if s == 0:
                    raise ZeroPivot(j)
                pivots.append(record(s, name=f"D{j + 1}"))
                D_inv.append(record(1 / pivots[-1], name=f"D_inv{j + 1}"))
            else:
                LD[i, j] = record(s)
                L[i, j] = record(LD[i, j] * D_inv[j], name=f"L{i + 1}_{j + 1}")
    return LDL(L, tuple(D_inv), tuple(pivots))


def ldl_forward(factor: LDL, r: Sequence[sp.Expr], record) -> list[sp.Expr]:
    """z with L z = r (forward substitution, L unit lower triangular)."""
    L = factor.L
    z: list[sp.Expr] = []
    for i in range(factor.n):
        z.append(record(r[i] - total([L[i, k] * z[k] for k in range(i)])))
    return z


def ldl_substitute(factor: LDL, r: Sequence[sp.Expr], record) -> list[sp.Expr]:
    """x with L D L^T x = r: L z = r, y = D^-1 z, L^T x = y (every intermediate through `record`)."""
    n, L, D_inv = factor.n, factor.L, factor.D_inv
    z = ldl_forward(factor, r, record)
    x: list[sp.Expr] = [0] * n
    for i in reversed(range(n)):
        x[i] = record(z[i] * D_inv[i] - total([L[k, i] * x[k] for k in range(i + 1, n)]))
    return x


def ldl_schur(factor: LDL, J, record) -> tuple[list, Matrix]:
    """(D^-1 Z, A) for the rows of J and M = L D L^T: Z = L^-1 J^T by forward substitution, so that
    A = J M^-1 J^T = Z^T D^-1 Z (symmetric, the lower triangle computed): the Schur complement of
    the task space (Khatib) and of the closed chains' KKT system."""
    m, n = J.shape
    Z = [ldl_forward(factor, list(J[k, :]), record) for k in range(m)]  # the columns of L^-1 J^T
    DZ = [[record(Z[k][j] * factor.D_inv[j]) for j in range(n)] for k in range(m)]
    A = Matrix.zeros(m, m)
    for k in range(m):
        for i in range(k, m):
            A[i, k] = A[k, i] = record(total([Z[i][j] * DZ[k][j] for j in range(n)]))
    return DZ, A


def ldl_solve(M: sp.MatrixBase, r: Sequence[sp.Expr], record) -> list[sp.Expr]:
    """x with M x = r, M symmetric positive definite: `ldl_factor`, then `ldl_substitute`."""
    return ldl_substitute(ldl_factor(M, record), r, record)


@dataclass(frozen=True)
class LTDL:
    """The unrolled factorization M = L^T D L of a tree's mass matrix (Featherstone, RBDA 6.5):
    L unit lower triangular with L_ij != 0 only for j an ancestor of i (`parents`, each before its
    children), the reciprocals of D."""

    L: dict
    D_inv: tuple
    parents: tuple

    @property
    def n(self) -> int:
        return len(self.D_inv)

    def substitute(self, r: Sequence[sp.Expr], record) -> list[sp.Expr]:
        return ltdl_substitute(self, r, record)

    def ancestors(self, i: int) -> list[int]:
        out = []
        j = self.parents[i]
        while j >= 0:
            out.append(j)
            j = self.parents[j]
        return out


def ltdl_factor(M: sp.MatrixBase, parents: Sequence[int], record) -> LTDL:
    """M = L^T D L unrolled from the leaves to the root (Featherstone's LTDL, RBDA table 6.3): for
    k = n..1, with i, j running over the ancestors of k,

        L_ki = M'_ki / D_k,   M'_ij -= L_ki M'_kj   (j ancestor of i or i itself),   D_k = M'_kk

    No fill-in: M_ij = 0 for i, j on different branches, and L has the same pattern as M's lower
    triangle (entries between branches are neither stored nor computed). A pivot that is exactly
    zero raises `ZeroPivot`."""
    n = M.shape[0]
    parents = tuple(parents)
    H: dict[tuple[int, int], sp.Expr] = {}
    for i in range(n):
        H[i, i] = M[i, i]
        j = parents[i]
        while j >= 0:
            H[i, j] = M[i, j]
            j = parents[j]
    L: dict[tuple[int, int], sp.Expr] = {}
    D_inv: list[sp.Expr] = [0] * n
    for k in reversed(range(n)):
        if H[k, k] == 0:
            raise ZeroPivot(k)
        D = record(H[k, k], name=f"D{k + 1}")
        D_inv[k] = record(1 / D, name=f"D_inv{k + 1}")
        i = parents[k]
        while i >= 0:
            a = record(H[k, i] * D_inv[k], name=f"L{k + 1}_{i + 1}")
            j = i
            while j >= 0:
                H[i, j] = record(H[i, j] - a * H[k, j])
                j = parents[j]
            L[k, i] = a
            i = parents[i]
    return LTDL(L, tuple(D_inv), parents)


def ltdl_substitute(factor: LTDL, r: Sequence[sp.Expr], record) -> list[sp.Expr]:
    """x with L^T D L x = r (RBDA table 6.4): L^T y = r from the leaves, z = D^-1 y, L x = z from
    the root; each step touches only a joint's ancestors."""
    n, L = factor.n, factor.L
    x = list(r)
    for i in reversed(range(n)):
        x[i] = record(x[i])
        for j in factor.ancestors(i):
            x[j] = x[j] - L[i, j] * x[i]
    for i in range(n):
        x[i] = record(x[i] * factor.D_inv[i])
    for i in range(n):
        x[i] = record(x[i] - total([L[i, j] * x[j] for j in factor.ancestors(i)]))
    return x


def ltdl_solve(M: sp.MatrixBase, r: Sequence[sp.Expr], parents: Sequence[int], record) -> list[sp.Expr]:
    """x with M x = r for a tree's M: `ltdl_factor`, then `ltdl_substitute`."""
    return ltdl_substitute(ltdl_factor(M, parents, record), r, record)


def tau_symbols(n: int, taken: Iterable[sp.Symbol] = ()) -> tuple[sp.Symbol, ...]:
    """tau1..taun, or tau_1.. if a model parameter already has such a name."""
    names = {s.name for s in taken}
    stem = "tau" if not any(f"tau{i}" in names for i in range(1, n + 1)) else "tau_"
    return tuple(sp.Symbol(f"{stem}{i}", real=True) for i in range(1, n + 1))


def factored_bias(d):
    """The merged program of the mass matrix and the bias b = tau(q, qd, 0), M = L D L^T and
    r = tau - b: (merger, factor, r), the factor an `LTDL` on a tree without mimic joints (no
    fill-in), else an `LDL`; `Undefined` when a pivot is exactly zero."""
    tau = d.group("tau")
    merger = Merger(set(d.q) | set(d.qd) | set(d.qdd) | set(tau) | set(d.parameters))
    M = merger.add(d.programs["mass_matrix"])
    bias = merger.add(d.programs["inverse_dynamics"], {s: 0 for s in d.qdd})
    r = [merger.record(tau[i] - bias[i]) for i in range(d.n)]
    tree = not d.robot.mimic and (not d.robot.is_chain() or d.robot.floating)
    try:
        factor = ltdl_factor(M, d.robot.v_parents, merger.record) if tree else ldl_factor(M, merger.record)
    except ZeroPivot as exc:
        raise singular_joint(d.robot, exc.index, M[exc.index, exc.index] == 0) from None
    return merger, factor, r


def forward_dynamics(d):
    """qdd(q, qd, tau[, p]) from the mass matrix and the bias, merged into one program."""
    merger, factor, r = factored_bias(d)
    qdd = factor.substitute(r, merger.record)
    return merger.program("forward_dynamics", d.inputs("forward_dynamics"), qdd, d.doc("forward_dynamics"))


def singular_joint(robot: Robot, k: int, massless: bool = True) -> Undefined:
    """Why M(q) of `robot` is singular at coordinate k: its joint, and the links it moves (its
    links and those of its mimic joints, with everything below them); `massless` when M_kk itself
    is zero, else the joint moves only as the joints before it do."""
    G, _ = robot.mimic_map("v")
    start = robot.v_index()

    def moves(i: int) -> bool:  # a velocity of link i follows coordinate k
        return any(G[start[i] + j, k] != 0 for j in range(robot.links[i].joint_model.nv))

    moved = [i for i in range(len(robot.links)) if moves(i)]
    for i, link in enumerate(robot.links):
        if link.parent in moved and i not in moved:
            moved.append(i)  # parents come first, so this collects every descendant
    column = robot.coordinate_index("v")  # the coordinate's own link: the one whose velocities hold column k
    link = next(robot.links[i] for i in robot.coordinates if column[i] <= k < column[i] + robot.links[i].joint_model.nv)
    names = ", ".join(robot.links[i].name for i in sorted(moved))
    what = "moves no mass or inertia about its axis" if massless else "moves its links only as the joints before it do"
    return Undefined(f"joint {link.joint_name or link.name!r}",
                     f"{what} (it moves {names}), so M(q) is singular and forward dynamics is undefined")
