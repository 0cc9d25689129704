"""Tests of `symdyn.programs.matrix.Matrix`: on SymPy scalars it builds the entries `sympy.Matrix`
builds and stores them in SymPy's order (what `applyfunc(record)` names first), on IR nodes the
same values, and it converts to NumPy and SymPy."""

from __future__ import annotations

import random

import numpy as np
import pytest
import sympy as sp

from symdyn.programs import ir
from symdyn.programs.matrix import Matrix, total

SYMBOLS = sp.symbols("a0:10", real=True)


def entry(rng: random.Random):
    r = rng.random()
    if r < 0.35:
        return 0
    if r < 0.45:
        return rng.choice([1, -1, 2, sp.Rational(1, 2), sp.Float(0.5)])
    if r < 0.5:
        return -rng.choice(SYMBOLS)
    if r < 0.6:
        return rng.choice(SYMBOLS) + rng.choice(SYMBOLS)
    return rng.choice(SYMBOLS)


def pair(rng, rows, cols):
    flat = [entry(rng) for _ in range(rows * cols)]
    return sp.Matrix(rows, cols, flat), Matrix(rows, cols, flat)


def visits(M) -> list:
    """The entries `applyfunc` passes to its function, in order."""
    seen = []
    M.applyfunc(lambda v: seen.append(sp.sympify(v)) or v)
    return seen


def operations(rng):
    """(name, SymPy result, Matrix result) for one random composition of operations."""
    r, k, c = rng.randint(1, 6), rng.randint(1, 6), rng.randint(1, 6)
    (A, a), (B, b) = pair(rng, r, k), pair(rng, k, c)
    (C, cc), (D, dd) = pair(rng, r, k), pair(rng, c, r)
    s = rng.choice(SYMBOLS)
    yield "product", A * B, a * b
    yield "sum", A + C, a + cc
    yield "difference", A - C, a - cc
    yield "transpose of a product", (A * B).T, (a * b).T
    yield "scalar times a product", s * (A * B), s * (a * b)
    yield "slice", (A * B)[: max(1, r - 1), 1:], (a * b)[: max(1, r - 1), 1:]
    yield "product of products", (A * B) * D + (A * B * D).T.T, (a * b) * dd + (a * b * dd).T.T
    (E, e) = pair(rng, 2, c)
    yield "stacks", sp.Matrix.vstack(sp.Matrix.hstack(A * B, A * B), sp.Matrix.hstack(E, E)), \
        Matrix.vstack(Matrix.hstack(a * b, a * b), Matrix.hstack(e, e))
    P, p = sp.zeros(r + 2, c + 1), Matrix.zeros(r + 2, c + 1)
    P[1:r + 1, 1:c + 1], p[1:r + 1, 1:c + 1] = A * B, a * b
    P[0, 0], p[0, 0] = s, s
    yield "block assignment", P, p
    (U, u), (V, v) = pair(rng, 3, 1), pair(rng, 3, 1)
    yield "cross and dot", U.cross(V) * U.T * U.dot(V), u.cross(v) * u.T * u.dot(v)


@pytest.mark.parametrize("seed", range(40))
def test_sympy_scalars_give_sympys_entries_in_sympys_order(seed):
    rng = random.Random(seed)
    for name, S, M in operations(rng):
        assert M.shape == S.shape, name
        assert [sp.sympify(x) for x in M] == list(S), name
        assert visits(M) == visits(S), name


def test_ir_nodes_give_the_same_values():
    """The product of a rotation and a vector on IR nodes raises to SymPy's entries."""
    g = ir.Graph()
    c, s, x, y, z = (sp.Symbol(n, real=True) for n in "csxyz")
    R = [[c, -s, 0], [s, c, 0], [0, 0, 1]]
    v = [x, y + z, 2 * z]
    nodes = {e: g.input(e.name) for e in (c, s, x, y, z)}

    def low(e):
        return ir.from_sympy(sp.sympify(e), g, nodes) if e != 0 else 0

    out = Matrix([[low(e) for e in row] for row in R]) * Matrix([low(e) for e in v])
    symbols: dict = {}
    assert [sp.expand(ir.to_sympy(n, symbols)) for n in out] == [sp.expand(e) for e in sp.Matrix(R) * sp.Matrix(v)]
    assert total([g.input("x"), 2, g.input("y")]) is g.sum([g.input("x"), 2, g.input("y")])


def test_numpy_and_sympy_conversions():
    M = Matrix([[1, sp.pi / 2], [0, sp.Float(0.25)]])
    assert np.allclose(np.array(M, float), [[1, np.pi / 2], [0, 0.25]])
    assert sp.ImmutableMatrix(M) == sp.ImmutableMatrix([[1, sp.pi / 2], [0, sp.Float(0.25)]])
    assert sp.eye(2) * M == sp.Matrix([[1, sp.pi / 2], [0, sp.Float(0.25)]])
    assert M == sp.Matrix(M) and M[1] == sp.pi / 2 and M[:, 1].shape == (2, 1) and M[1:] == [sp.pi / 2, 0, sp.Float(0.25)]


def test_numpy_scalars_are_scalars():
    A = Matrix([[1, 2], [3, 4]])
    for B in (A * np.float64(2), np.float64(2) * A, A * np.array(2.0)):
        assert isinstance(B, Matrix) and B.tolist() == [[2, 4], [6, 8]]
