"""Derivatives of straight-line programs by automatic differentiation over their assignments.

A `Program` computes x_k = f_k(inputs, x_0 .. x_{k-1}). Its Jacobian with respect to some inputs
is built on the IR graph that already holds the primal assignments (`Merger.add`), so that the
derivative code reads the primal intermediates instead of recomputing them, and every partial,
tangent and adjoint is recorded there (`ir.Graph.record`; the local partial of an assignment is
`ir.partial`): exact zeros vanish (a tangent dx_k/dq_j of a
quantity outward of joint j, an adjoint of a quantity the output does not read), equal
sub-expressions are computed once, d sin(q_i)/dq_i is the recorded cos(q_i). The local partials
df_k/da of every assignment are recorded once and shared by all directions (Griewank & Walther,
"Evaluating Derivatives", 2008, ch. 3):

- forward mode (`forward_jacobian`), one tangent per input direction j:
  dx_k/dz_j = sum_a (df_k/da) (da/dz_j), swept in program order;
- reverse mode (`reverse_jacobian`), one adjoint per output i:
  bar x_a = sum_{k reads a} bar x_k (df_k/da), swept in reverse order.

The Coulomb switch sign(qd) is differentiated as 0: its derivative away from qd = 0 (the Dirac
delta at qd = 0 is dropped), so friction contributes its viscous coefficient Fv only.
"""

from __future__ import annotations

from typing import Sequence

from . import ir
from .matrix import Matrix
from .program import Merger, Program

__all__ = ["MODES", "forward_jacobian", "reverse_jacobian", "jacobian_program"]

MODES = ("forward", "reverse")


class _Partials:
    """The recorded local partials df/da of each assignment, computed on first use."""

    def __init__(self, record: ir.Graph):
        self.record = record
        self._cache: dict = {}

    def __call__(self, expr: ir.Node, a: ir.Node) -> ir.Node:
        key = (expr.index, a.index)
        hit = self._cache.get(key)
        if hit is None:
            hit = self._cache[key] = self.record(ir.partial(expr, a))
        return hit


def forward_jacobian(record: ir.Graph, assignments: Sequence[ir.Node], outputs: Sequence[ir.Node],
                     wrt: Sequence[ir.Node]) -> Matrix:
    """d outputs / d wrt (len(outputs) x len(wrt)) by forward mode over `assignments` (variables
    of `record`) with respect to the inputs `wrt`."""
    m = len(wrt)
    partials = _Partials(record)
    tangent: dict[int, list] = {z.index: [1 if k == j else 0 for k in range(m)] for j, z in enumerate(wrt)}
    zero = record.zero

    def push(expr):
        local = [(partials(expr, a), tangent[a.index]) for a in ir.leaves(expr) if a.index in tangent]
        local = [(p, t) for p, t in local if p is not zero]
        if not local:
            return None
        out = [record(record.linear([(p * t[j], 1) for p, t in local if t[j] is not zero and t[j] != 0]))
               for j in range(m)]
        return out if any(t != 0 for t in out) else None

    for v in assignments:
        t = push(v.b)
        if t is not None:
            tangent[v.index] = t
    rows = []
    for expr in outputs:
        t = push(record.node(expr))
        rows.append(t if t is not None else [0] * m)
    return Matrix(rows)


def reverse_jacobian(record: ir.Graph, assignments: Sequence[ir.Node], outputs: Sequence[ir.Node],
                     wrt: Sequence[ir.Node]) -> Matrix:
    """d outputs / d wrt by reverse mode: one adjoint sweep per output, from the last assignment
    to the first (every reader of x_a comes after it, so bar x_a is complete when reached)."""
    partials = _Partials(record)
    order = {v.index for v in assignments}
    wanted = {z.index for z in wrt}
    zero = record.zero
    rows = []
    for expr in outputs:
        expr = record.node(expr)
        bar: dict[int, list] = {}

        def pull(e, b):
            for a in ir.leaves(e):  # by index: the output is deterministic
                if a.index in order or a.index in wanted:
                    p = partials(e, a)
                    if p is not zero:
                        bar.setdefault(a.index, []).append((p, b))

        pull(expr, 1)
        for v in reversed(assignments):
            terms = bar.pop(v.index, None)
            if not terms:
                continue
            b = record(_factored(record, terms))
            if b != 0:
                pull(v.b, b)
        rows.append([record(_factored(record, bar.get(z.index, []))) for z in wrt])
    return Matrix(rows)


def _factored(record: ir.Graph, pairs) -> ir.Node:
    """sum p * b over the (partial, adjoint) `pairs`, the adjoints of an equal partial summed first:
    p (b1 + b2), one multiplication instead of two."""
    groups: dict = {}
    for p, b in pairs:
        groups.setdefault(p.index if p.__class__ is ir.Node else None, []).append((p, b))
    terms = []
    for key, group in groups.items():
        if key is None or len(group) == 1:
            terms.extend(p * b for p, b in group)
        else:
            terms.append(group[0][0] * record.sum(b for _, b in group))
    return record.sum(terms)


def jacobian_program(program: Program, wrt, mode: str = "forward", name: str | None = None,
                     doc: str = "") -> Program:
    """The program of d program.outputs / d wrt (input Symbols; the outputs flattened row-major),
    sharing the primal intermediates, on the program's inputs."""
    if mode not in MODES:
        raise ValueError(f"mode must be one of {MODES}, not {mode!r}")
    merger = Merger(set(program.input_symbols()))
    outputs = list(merger.add(program))
    record = merger.record
    assignments = list(record.variables)
    sweep = forward_jacobian if mode == "forward" else reverse_jacobian
    J = sweep(record, assignments, outputs, [record.input(s.name) for s in wrt])
    return merger.program(name or f"d_{program.name}", program.inputs, J, doc or program.doc)
