"""Derivatives of straight-line programs by automatic differentiation over their assignments.

A `Program` computes x_k = f_k(inputs, x_0 .. x_{k-1}). Its Jacobian with respect to some inputs
is built on a `Recorder` that already holds the primal assignments (`Merger.add`), so that the
derivative code reads the primal intermediates instead of recomputing them, and every partial,
tangent and adjoint passes through the recorder: exact zeros vanish (a tangent dx_k/dq_j of a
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

import sympy as sp

from .program import Merger, Program

__all__ = ["MODES", "partial", "forward_jacobian", "reverse_jacobian", "jacobian_program"]

MODES = ("forward", "reverse")


def partial(expr: sp.Expr, a: sp.Symbol) -> sp.Expr:
    """d expr / d a, with the derivative of sign taken as 0 (away from its switch). Sums, products,
    integer powers, sin and cos (all the recursions write) by the textbook rules, without SymPy's
    `Derivative` machinery; anything else by `sympy.diff`."""
    if expr == a:
        return sp.Integer(1)
    if a not in expr.free_symbols:
        return sp.Integer(0)
    if expr.is_Add:
        return sp.Add(*(partial(t, a) for t in expr.args if a in t.free_symbols))
    if expr.is_Mul:
        factors = expr.args
        terms = []
        for k, f in enumerate(factors):
            if a in f.free_symbols:
                terms.append(sp.Mul(*factors[:k], partial(f, a), *factors[k + 1:]))
        return sp.Add(*terms)
    if expr.is_Pow and expr.exp.is_Integer:
        n = expr.exp
        return n * expr.base ** (n - 1) * partial(expr.base, a)
    if isinstance(expr, sp.sin):
        return sp.cos(expr.args[0]) * partial(expr.args[0], a)
    if isinstance(expr, sp.cos):
        return -sp.sin(expr.args[0]) * partial(expr.args[0], a)
    if isinstance(expr, sp.sign):
        return sp.Integer(0)
    d = sp.diff(expr, a)
    if d.has(sp.DiracDelta):
        d = d.replace(lambda e: isinstance(e, sp.DiracDelta), lambda e: sp.Integer(0))
    return d


def _name(symbol: sp.Symbol) -> str:
    return symbol.name


class _Partials:
    """The recorded local partials df/da of each assignment, computed on first use."""

    def __init__(self, record):
        self.record = record
        self._cache: dict = {}

    def __call__(self, expr: sp.Expr, a: sp.Symbol) -> sp.Expr:
        key = (expr, a)
        hit = self._cache.get(key)
        if hit is None:
            hit = self._cache[key] = self.record(partial(expr, a))
        return hit


def forward_jacobian(record, assignments, outputs: Sequence[sp.Expr], wrt: Sequence[sp.Symbol]) -> sp.Matrix:
    """d outputs / d wrt (len(outputs) x len(wrt)) by forward mode over `assignments` (already on
    `record`, whose table shares them)."""
    m = len(wrt)
    partials = _Partials(record)
    tangent: dict[sp.Symbol, list] = {}
    for j, z in enumerate(wrt):
        tangent[z] = [sp.Integer(1) if k == j else sp.Integer(0) for k in range(m)]

    def push(expr):
        args = [a for a in sorted(expr.free_symbols, key=_name) if a in tangent]
        if not args:
            return None
        local = [(partials(expr, a), tangent[a]) for a in args]
        out = [record(sp.Add(*(p * t[j] for p, t in local if p != 0 and t[j] != 0))) for j in range(m)]
        return out if any(t != 0 for t in out) else None

    for symbol, expr in assignments:
        t = push(expr)
        if t is not None:
            tangent[symbol] = t
    rows = []
    for expr in outputs:
        t = push(sp.sympify(expr))
        rows.append(t if t is not None else [sp.Integer(0)] * m)
    return sp.Matrix(len(rows), m, lambda i, j: rows[i][j])


def reverse_jacobian(record, assignments, outputs: Sequence[sp.Expr], wrt: Sequence[sp.Symbol]) -> sp.Matrix:
    """d outputs / d wrt by reverse mode: one adjoint sweep per output, from the last assignment
    to the first (every reader of x_a comes after it, so bar x_a is complete when reached)."""
    partials = _Partials(record)
    order = {symbol: k for k, (symbol, _) in enumerate(assignments)}
    wanted = set(wrt)
    rows = []
    for expr in outputs:
        expr = sp.sympify(expr)
        bar: dict[sp.Symbol, list] = {}

        def pull(e, b):
            for a in sorted(e.free_symbols, key=_name):  # in a fixed order: the output is deterministic
                if a in order or a in wanted:
                    p = partials(e, a)
                    if p != 0:
                        bar.setdefault(a, []).append(p * b)

        pull(expr, sp.Integer(1))
        for k in reversed(range(len(assignments))):
            symbol, e = assignments[k]
            terms = bar.pop(symbol, None)
            if not terms:
                continue
            b = record(sp.Add(*terms))
            if b != 0:
                pull(e, b)
        rows.append([record(sp.Add(*bar.get(z, []))) for z in wrt])
    return sp.Matrix(len(rows), len(wrt), lambda i, j: rows[i][j])


def jacobian_program(program: Program, wrt: Sequence[sp.Symbol], mode: str = "forward", name: str | None = None,
                     doc: str = "") -> Program:
    """The program of d program.outputs / d wrt (outputs flattened row-major), sharing the primal
    intermediates, on the program's inputs."""
    if mode not in MODES:
        raise ValueError(f"mode must be one of {MODES}, not {mode!r}")
    merger = Merger(set(program.input_symbols()))
    outputs = list(merger.add(program))
    assignments = list(merger.record.assignments)
    sweep = forward_jacobian if mode == "forward" else reverse_jacobian
    J = sweep(merger.record, assignments, outputs, list(wrt))
    return merger.program(name or f"d_{program.name}", program.inputs, J, doc or program.doc)
