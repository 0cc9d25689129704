"""Tests of the IR (`ir.py`): construction rules, value numbering, recording, SymPy round trips,
operation counts, printing (C compiled with -Werror, NumPy/math evaluators), determinism across
PYTHONHASHSEED, and replays of symdyn's real programs (puma560, ur5, planar2r, mr3link).

symdyn is used read-only through its public API (`symdyn.load`, `symdyn.derive`, `programs`)."""

from __future__ import annotations

import ctypes
import math
import os
import random
import shutil
import subprocess
import sys
from fractions import Fraction

import numpy as np
import pytest
import sympy as sp
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

HERE = os.path.dirname(os.path.abspath(__file__))

from symdyn.programs import ir  # noqa: E402
from symdyn.programs.program import count_operations  # noqa: E402

GCC = shutil.which("gcc")
CFLAGS = ["-std=c99", "-Wall", "-Wextra", "-Werror", "-O2"]
SETTINGS = settings(max_examples=120, deadline=None, derandomize=True,
                    suppress_health_check=[HealthCheck.too_slow])


# ------------------------------------------------------------------------ random expression trees

class Trees:
    """Random expressions built twice, with IR operators and with SymPy's, from one `random.Random`:
    `tree()` returns (IR node, SymPy expression). `exact` keeps every constant exact; `record`
    names random intermediates on the IR side (SymPy's side is the closed form); `functions`
    adds sin, cos, sqrt, exp, abs, sign."""

    def __init__(self, rng: random.Random, graph: ir.Graph | None = None, n_inputs: int = 4, exact: bool = False,
                 record: float = 0.0, functions=("sin", "cos", "sqrt", "exp", "abs", "sign")):
        self.rng = rng
        self.g = graph or ir.Graph()
        self.names = [f"x{i}" for i in range(n_inputs)]
        self.xs = self.g.inputs(self.names)
        self.syms = [sp.Symbol(n, real=True) for n in self.names]
        self.exact = exact
        self.record = record
        self.functions = tuple(functions)

    def number(self):
        r = self.rng
        if self.exact or r.random() < 0.6:
            if r.random() < 0.5:
                v = r.randint(-3, 3)
                return v, sp.Integer(v)
            v = Fraction(r.randint(-5, 5), r.randint(1, 4))
            return v, sp.Rational(v.numerator, v.denominator)
        v = round(r.uniform(-2, 2), 3)
        return v, sp.Float(v)

    def leaf(self):
        r = self.rng
        if r.random() < 0.75:
            k = r.randrange(len(self.xs))
            return self.xs[k], self.syms[k]
        v, s = self.number()
        return self.g.const(v), s

    def tree(self, depth: int = 4):
        r = self.rng
        if depth <= 0 or r.random() < 0.2:
            return self.leaf()
        ops = ["add", "sub", "mul", "mul", "div", "divx", "neg", "pow", "scale", "shift", "rsub", "rdiv", "square"]
        ops += list(self.functions)
        op = r.choice(ops)
        a, sa = self.tree(depth - 1)
        if op in ("add", "sub", "mul", "div"):
            b, sb = self.tree(depth - 1)
            if op == "add":
                x, s = a + b, sa + sb
            elif op == "sub":
                x, s = a - b, sa - sb
            elif op == "mul":
                x, s = a * b, sa * sb
            else:
                x, s = a / (b * b + 1), sa / (sb ** 2 + 1)
        elif op == "divx":
            k = r.randrange(len(self.xs))
            x, s = a / self.xs[k], sa / self.syms[k]
        elif op == "neg":
            x, s = -a, -sa
        elif op == "pow":
            e = r.randint(0, 3)
            x, s = a ** e, sa ** e
        elif op == "square":
            x, s = a * a, sa * sa
        elif op in ("scale", "shift", "rsub"):
            v, sv = self.number()
            if op == "scale":
                x, s = v * a, sv * sa
            elif op == "shift":
                x, s = a + v, sa + sv
            else:
                x, s = v - a, sv - sa
        elif op == "rdiv":
            v, sv = self.number()
            k = r.randrange(len(self.xs))
            x, s = v / self.xs[k], sv / self.syms[k]
        elif op == "sin":
            x, s = ir.sin(a), sp.sin(sa)
        elif op == "cos":
            x, s = ir.cos(a), sp.cos(sa)
        elif op == "sqrt":
            x, s = ir.sqrt(a * a + 1), sp.sqrt(sa ** 2 + 1)
        elif op == "exp":
            x, s = ir.exp(ir.sin(a)), sp.exp(sp.sin(sa))
        elif op == "abs":
            x, s = ir.abs(a), sp.Abs(sa)
        else:
            x, s = ir.sign(a), sp.sign(sa)
        if self.record and r.random() < self.record:
            x = self.g.record(x)
        return x, s

    def point(self):
        """Inputs away from zero (every division is by an input or by y**2 + 1)."""
        return [self.rng.choice((-1, 1)) * self.rng.uniform(0.5, 1.5) for _ in self.xs]


def close(a, b, tol):
    return math.isclose(float(a), float(b), rel_tol=tol, abs_tol=tol)


def ir_value(g: ir.Graph, node: ir.Node, names, values):
    """The node at numbers, through a one-output program's math evaluator."""
    program = g.program("value", [("x", names)], [[node]])
    return program.evaluator("math")(values)[0][0]


def sympy_value(expr, syms, values):
    return float(expr.subs(dict(zip(syms, values))).evalf(30)) if expr.free_symbols else float(expr)


# ------------------------------------------------------------------------------------ construction

@pytest.fixture
def g():
    return ir.Graph()


@pytest.fixture
def xs(g):
    return g.inputs(["a", "b", "c", "x", "y", "z"])


def test_constants_fold_exactly(g):
    two, three = g.const(2), g.const(3)
    assert (two * three).value == 6 and (two * 3).value.__class__ is int
    third = g.const(1) / 3
    assert third.value == Fraction(1, 3) and third.value.__class__ is Fraction
    assert (third + Fraction(2, 3)).value == 1
    assert (g.const(Fraction(1, 2)) ** -2).value == 4
    f = g.const(0.1) * 3
    assert f.value == 0.1 * 3 and f.value.__class__ is float
    assert g.const(2.0) is not g.const(2)  # floats stay apart from exact numbers
    assert g.const(0.0) is g.zero and g.const(Fraction(4, 2)).value.__class__ is int


def test_zeros_and_ones_fold(g, xs):
    a, b, c, x, y, z = xs
    assert x * 0 is g.zero and 0 * x is g.zero and 0.0 * x is g.zero and x * g.zero is g.zero
    assert x * 1 is x and 1 * x is x and x / 1 is x and x + 0 is x and 0 + x is x and x - 0 is x
    assert x ** 0 is g.one and x ** 1 is x and (a + b) ** 0 is g.one
    assert x - x is g.zero and (a * b + c) * 0 is g.zero
    assert (a + b) * 0 + c is c
    assert 1.0 * x is x and -1.0 * x is -x  # exact in IEEE arithmetic: no multiplication (SymPy keeps 1.0*x)


def test_flattening_like_sympy(g, xs):
    a, b, c, x, y, z = xs
    s = (a + b) + c
    assert s.kind_name == "lin" and len(s.operands()) == 3 and s is a + (b + c)
    p = (x * y) * z
    assert p.kind_name == "mono" and sorted(n.name for n in p.operands()) == ["x", "y", "z"] and p is x * (y * z)
    d = 2 * (a + b)
    assert d is 2 * a + 2 * b and d.kind_name == "lin" and dict(d.a) == {a.index: 2, b.index: 2}
    assert 0.5 * (a + b + 1) is 0.5 * a + 0.5 * b + 0.5  # floats distribute too (SymPy 1.14)
    sq = x * x
    assert sq is x ** 2 and sq.kind_name == "mono" and dict(sq.a) == {x.index: 2}
    m = (2 * x) * (3 * y)  # the coefficient lives in the linear-combination layer
    assert m.kind_name == "lin" and list(m.a.values()) == [6] and m.operands()[0] is x * y
    assert (3 * x * y) ** 2 is 9 * (x * x) * (y * y)
    t = x * (a + b)
    assert (2 * t).operands() == [t]  # no distribution over a product holding a sum
    assert ((a + b) * 2 * x) / x is 2 * a + 2 * b  # a product that reduces to k*(sum) distributes
    assert (a + b) ** 2 * (a + b) ** -2 is g.one
    assert (x / y) * y is x and x / (y * z) is x * y ** -1 * z ** -1


def test_like_terms_cancel_to_exact_zero(g, xs):
    a, b, c, x, y, z = xs
    assert (a + b) - (b + a) is g.zero
    assert 2 * a * b - a * b * 2 is g.zero
    assert x / 3 + x / 6 - x / 2 is g.zero
    assert (a + b) * c - c * (b + a) is g.zero
    assert 2.5 * x - x * 2.5 is g.zero
    assert (x * y + 1) - 1 - y * x is g.zero


def test_negation_found_by_key(g, xs):
    a, b, c, x, y, z = xs
    e = a * b + c
    before = len(g)
    assert g.find_negation(e) is None and len(g) == before  # looked up, not built
    n = -e
    assert g.find_negation(e) is n and g.find_negation(n) is e and -n is e
    assert (-a - b) is -(a + b) and (c - a * b) is -(a * b - c)
    m = x * y
    assert g.find_negation(m) is None
    nm = -m
    assert g.find_negation(m) is nm and g.find_negation(nm) is m
    assert g.find_negation(g.const(3)) is None and g.find_negation(g.const(-3)) is g.const(3)


def test_value_numbering(g, xs):
    a, b, c, x, y, z = xs
    assert a * b + 2 * c is 2 * c + b * a
    assert a + b is b + a and a * b is b * a
    assert ir.sin(a + b) is ir.sin(b + a)
    assert (x + y) ** 2 is (y + x) * (x + y)
    assert 2.0 * a is not 2 * a and 2.0 * a is a * 2.0
    assert g.input("a") is a


def test_record_names_and_shares(g, xs):
    a, b, c, x, y, z = xs
    for trivial in (a, g.const(3), -a, g.zero):
        assert g.record(trivial) is trivial
    e = a * b + c
    v = g.record(e, "t")
    assert v.kind_name == "var" and v.name == "t" and v.definition is e
    assert g.record(e, "other") is v  # the same value: the same variable
    nv = g.record(-e)
    assert nv is -v and nv.is_trivial() and len(g.variables) == 1
    assert g.record(nv) is nv
    s = v + c  # a variable is an operand, never flattened
    assert s.kind_name == "lin" and set(s.a) == {v.index, c.index}
    assert (v * x).kind_name == "mono" and set((v * x).a) == {v.index, x.index}
    w = g.record(a * b, "a")  # an input's name is taken: prefix + counter
    assert w.name == "x0"
    assert g.record(-(x * y)).kind_name == "var"  # -x*y is not trivial (like SymPy's Recorder)
    m = g.record(x * y)
    assert m is -g.record(-(x * y))
    assert g.record(5) is g.const(5)


def test_functions_fold_and_extract_signs(g, xs):
    a, b, c, x, y, z = xs
    assert ir.sin(-2 * x) is -ir.sin(2 * x) and ir.cos(-x) is ir.cos(x)
    assert ir.sign(2.5 * x) is ir.sign(x) and ir.sign(-3 * x) is -ir.sign(x)
    assert ir.abs(-2 * x) is 2 * ir.abs(x) and abs(-x) is ir.abs(x)
    assert ir.sqrt(g.const(4)).value == 2 and ir.sqrt(g.const(Fraction(9, 4))).value == Fraction(3, 2)
    r2 = ir.sqrt(g.const(2))
    assert r2.kind_name == "fn" and (r2 * r2).value == 2 and (r2 ** 3) is 2 * r2
    assert ir.sqrt(x) * ir.sqrt(x) is x and x / ir.sqrt(x) is ir.sqrt(x) and x ** Fraction(1, 2) is ir.sqrt(x)
    assert ir.cos(g.zero) is g.one and ir.sin(g.zero) is g.zero and ir.exp(g.zero) is g.one
    assert ir.sin(g.const(0.5)).value == math.sin(0.5)
    assert ir.sin(g.const(1)).kind_name == "fn"  # exact arguments stay symbolic, like SymPy's sin(1)
    assert ir.sin(0.5) == math.sin(0.5) and ir.sign(-2) == -1 and ir.abs(-3) == 3 and ir.cos(0) == 1
    assert ir.sign(g.const(-0.5)) is g.const(-1)


def test_errors(g, xs):
    a = xs[0]
    other = ir.Graph().input("a")
    with pytest.raises(ValueError):
        a + other
    with pytest.raises(ValueError):
        a * other
    with pytest.raises(ValueError):
        a ** Fraction(1, 3)
    with pytest.raises(ValueError):
        ir.sqrt(g.const(-1))
    with pytest.raises(ZeroDivisionError):
        a / 0
    with pytest.raises(ZeroDivisionError):
        a / g.zero
    with pytest.raises(ValueError):
        g.fn("gamma", a)
    with pytest.raises(TypeError):
        float(a)
    with pytest.raises(NotImplementedError):
        ir.from_sympy(sp.gamma(sp.Symbol("q")), g)


def test_operations_count_by_hand(g, xs):
    a, b, c, x, y, z = xs
    ops = ir.operations
    assert ops(a + b + c) == {"mul": 0, "add": 2, "fn": 0}
    assert ops(-a) == {"mul": 0, "add": 0, "fn": 0}
    assert ops(2 * a) == {"mul": 1, "add": 0, "fn": 0}
    assert ops(2 * a * b - c) == {"mul": 2, "add": 1, "fn": 0}
    assert ops(-(a * b * c)) == {"mul": 2, "add": 0, "fn": 0}
    assert ops(x * x) == {"mul": 1, "add": 0, "fn": 0}
    assert ops(x ** 3) == {"mul": 2, "add": 0, "fn": 0}
    assert ops(1 / x) == {"mul": 1, "add": 0, "fn": 0}
    assert ops(x / (y * z)) == {"mul": 4, "add": 0, "fn": 0}
    assert ops(ir.sin(x) * ir.cos(x) + 1) == {"mul": 1, "add": 1, "fn": 2}
    assert ops(4.9 * ir.sqrt(g.const(2)) * x) == {"mul": 2, "add": 0, "fn": 1}
    assert ops(1 / ir.sqrt(x)) == {"mul": 0, "add": 0, "fn": 1}  # SymPy's Pow(x, -1/2)
    v = g.record(a * b + c)
    assert ops(v * x + v) == {"mul": 1, "add": 1, "fn": 0}  # a variable is a leaf


@given(st.integers(0, 2**32 - 1))
@SETTINGS
def test_operations_match_count_operations(seed):
    trees = Trees(random.Random(seed), exact=True, functions=("sin", "cos", "exp"))
    node, _ = trees.tree(4)
    assert ir.operations(node) == count_operations(ir.to_sympy(node))


# ------------------------------------------------------------------------ random trees vs SymPy

@given(st.integers(0, 2**32 - 1))
@SETTINGS
def test_ops_equal_sympy_numerically(seed):
    trees = Trees(random.Random(seed), record=0.3)
    node, expr = trees.tree(5)
    for _ in range(2):
        values = trees.point()
        assert close(ir_value(trees.g, node, trees.names, values), sympy_value(expr, trees.syms, values), 1e-9)


@given(st.integers(0, 2**32 - 1))
@SETTINGS
def test_to_sympy_of_ops_is_the_sympy_expression(seed):
    trees = Trees(random.Random(seed), exact=True)
    node, expr = trees.tree(4)
    raised = ir.to_sympy(node)
    assert raised == expr or sp.expand(raised - expr) == 0


@given(st.integers(0, 2**32 - 1))
@SETTINGS
def test_from_sympy_round_trip(seed):
    trees = Trees(random.Random(seed), exact=seed % 2 == 0)
    _, expr = trees.tree(5)
    g = ir.Graph()
    node = ir.from_sympy(expr, g, {s: g.input(s.name) for s in trees.syms})
    back = ir.to_sympy(node)
    if trees.exact:
        assert back == expr or sp.expand(back - expr) == 0
    else:
        values = trees.point()
        assert close(sympy_value(back, trees.syms, values), sympy_value(expr, trees.syms, values), 1e-10)
    assert ir.from_sympy(back, g, {s: g.input(s.name) for s in trees.syms}) is node  # a fixed point


def test_from_sympy_round_trip_is_structural():
    q, r, s = sp.symbols("q r s", real=True)
    for expr in [q + r * s, -2 * q * r ** 2 + sp.Rational(1, 3), sp.Float(0.316) * q - 9.81 * sp.sin(r),
                 sp.cos(q) * sp.sin(r) ** 2 / (s ** 2 + 1), 4.9 * sp.sqrt(2) * sp.sin(q), sp.sign(q) * 0.5 + sp.Abs(r),
                 q / 2 + sp.Rational(1, 2), (q + r) ** 3 * s ** -2, 1 / sp.sqrt(q ** 2 + 1), sp.exp(q) - sp.log(r)]:
        g = ir.Graph()
        node = ir.from_sympy(expr, g)
        assert ir.to_sympy(node) == expr, expr


def test_lower_brings_sympy_values_in_once():
    """`Graph.lower` (the recording hook's): SymPy numbers as Python numbers, expressions by
    from_sympy with symbols as the inputs of their names, each expression lowered once."""
    q, m = sp.symbols("q1 m1", real=True)
    g = ir.Graph()
    assert g.lower(sp.Integer(2)) == 2 and g.lower(sp.Rational(1, 3)) == Fraction(1, 3) and g.lower(sp.Float(0.5)) == 0.5
    assert g.lower(3) == 3 and g.lower(g.input("x")) is g.input("x")
    node = g.lower(m * sp.cos(q) + 1)
    assert g.lower(m * sp.cos(q) + 1) is node and g.variable("q1") is g.input("q1")
    size = len(g)
    assert g.lower(m * sp.cos(q) + 1) is node and len(g) == size
    assert ir.to_sympy(node) == m * sp.cos(q) + 1


def test_like_terms_cancel_in_random_sums():
    rng = random.Random(7)
    for _ in range(200):
        trees = Trees(rng, exact=True)
        e, _ = trees.tree(4)
        f, _ = trees.tree(4)
        assert e - e is trees.g.zero
        assert (e + f) - f is e
        assert (e + f) - (f + e) is trees.g.zero
        assert -(-e) is e
        assert trees.g.find_negation(-e) is e


def test_identical_constructions_are_the_same_node():
    for seed in range(100):
        g = ir.Graph()
        one, _ = Trees(random.Random(seed), g).tree(5)
        size = len(g)
        two, _ = Trees(random.Random(seed), g).tree(5)
        assert one is two and len(g) == size


@given(st.integers(0, 2**32 - 1))
@SETTINGS
def test_partial_derivatives(seed):
    trees = Trees(random.Random(seed), functions=("sin", "cos", "sqrt", "exp"))
    node, expr = trees.tree(4)
    k = seed % len(trees.xs)
    d = ir.partial(node, trees.xs[k])
    values = trees.point()
    want = sympy_value(sp.diff(expr, trees.syms[k]), trees.syms, values)
    assert close(ir_value(trees.g, d, trees.names, values), want, 1e-8)


def test_partial_holds_variables_fixed(g, xs):
    a, b, c, x, y, z = xs
    v = g.record(a * b)
    e = v * v * a + ir.sin(v)
    assert ir.partial(e, a) is v * v
    assert ir.partial(e, v) is 2 * v * a + ir.cos(v)
    assert ir.partial(ir.sign(a) * b, a) is g.zero


def test_reverse_mode_sums_the_adjoints_of_an_equal_partial_first(g, xs):
    """d (k1 k2) / d a with k1 = a t + x and k2 = a t + y: both adjoints reach a through the partial
    t, so bar a is t (k1 + k2) (one multiplication), not t k1 + t k2 (two); and it is right."""
    from symdyn.programs.differentiation import reverse_jacobian

    a, t, x, y = xs[0], xs[1], xs[3], xs[4]
    k1, k2 = g.record(a * t + x), g.record(a * t + y)
    before = len(g.variables)
    J = reverse_jacobian(g, list(g.variables), [k1 * k2], [a])
    (bar_a,) = g.variables[before:]
    assert J[0, 0] is bar_a and bar_a.b is t * (k1 + k2)
    assert ir.operations(bar_a.b) == {"mul": 1, "add": 1, "fn": 0}
    a, t, c, x, y, z = 0.3, -1.7, 0.0, 0.9, 2.1, 0.0
    assert math.isclose(ir_value(g, bar_a, "abcxyz", [a, t, c, x, y, z]), t * (a * t + x) + t * (a * t + y))


def test_generic_code_runs_on_nodes_and_floats():
    """Code written for numbers (a planar chain's forward kinematics, lib = math or ir) gives the
    same numbers on nodes as on floats."""
    def tip(q, lengths, lib):
        x = y = 0
        angle = 0
        for qi, li in zip(q, lengths):
            angle = angle + qi
            x = x + li * lib.cos(angle)
            y = y + li * lib.sin(angle)
        return x, y

    g = ir.Graph()
    q = g.inputs(["q1", "q2", "q3"])
    lengths = [0.5, Fraction(1, 3), 0.25]
    program = g.program("tip", [("q", q)], [list(tip(q, lengths, ir))])
    values = [0.3, -1.1, 0.7]
    got = program.evaluator("math")(values)[0]
    want = tip(values, [float(v) for v in lengths], math)
    assert all(close(u, v, 1e-14) for u, v in zip(got, want))


# ------------------------------------------------------------------------------ programs, printing

def random_program(seed: int, outputs: int = 6, exact: bool = False):
    """A random program (recorded intermediates) and the SymPy expressions of its outputs."""
    trees = Trees(random.Random(seed), record=0.35, exact=exact)
    pairs = [trees.tree(5) for _ in range(outputs)]
    program = trees.g.program(f"rand{seed}", [("x", trees.xs)], [[n for n, _ in pairs]])
    return trees, program, [s for _, s in pairs]


def test_pruned_drops_dead_assignments(g, xs):
    a, b, c, x, y, z = xs
    live = g.record(a * b + c)
    dead = g.record(x * y + z)
    g.record(dead * dead + 1)
    out = g.record(live * x + 1)
    program = g.program("p", [("in", xs)], [[out, live]])
    assert [v.name for v in program.assignments] == [live.name, out.name]
    assert dead not in program.assignments
    assert program.operations() == {"mul": 2, "add": 2, "fn": 0}
    assert program.with_outputs([live]).assignments == (live,)


def test_inlined_closed_forms(g, xs):
    a, b, c, x, y, z = xs
    v = g.record(a + b)
    w = g.record(v * v - 1)
    program = g.program("p", [("in", xs)], [[w * c, v]])
    (first, second), = program.inlined()
    assert first is ((a + b) ** 2 - 1) * c and second is a + b
    (kept, _), = program.inlined(keep=lambda var: var is v)
    assert kept is (v * v - 1) * c
    A, B, C = sp.symbols("a b c", real=True)
    assert sp.expand(ir.to_sympy(first) - ((A + B) ** 2 - 1) * C) == 0
    assert ir.to_sympy(w, inline=True) == (A + B) ** 2 - 1


def test_program_to_sympy(g, xs):
    a, b, c, x, y, z = xs
    v = g.record(a * b + c, "v")
    program = g.program("p", [("in", [a, b, c])], [[v * v, -v]])
    inputs, assignments, outputs = program.to_sympy()
    A, B, C, V = sp.symbols("a b c v", real=True)
    assert inputs == (("in", (A, B, C)),) and assignments == ((V, A * B + C),)
    assert outputs == sp.ImmutableMatrix([[V ** 2, -V]])


@pytest.mark.parametrize("seed", range(8))
def test_numpy_and_math_evaluators(seed):
    trees, program, exprs = random_program(seed)
    batch = np.array([trees.point() for _ in range(5)])
    out = program.evaluator("numpy")(batch)
    assert out.shape == (5, 1, len(exprs))
    f = sp.lambdify(trees.syms, exprs, "numpy")
    want = np.array([f(*row) for row in batch], dtype=float)
    np.testing.assert_allclose(out[:, 0, :], want, rtol=1e-12, atol=1e-12)
    scalar = program.evaluator("math")(list(batch[0]))
    np.testing.assert_allclose(np.array(scalar[0]), want[0], rtol=1e-12, atol=1e-12)
    assert program.evaluator("numpy")(batch[0]).shape == (1, len(exprs))  # no batch axis


def compile_c(tmp_path, source: str, name: str = "lib"):
    c_file = tmp_path / f"{name}.c"
    c_file.write_text(source)
    so = tmp_path / f"{name}.so"
    result = subprocess.run([GCC, *CFLAGS, "-shared", "-fPIC", "-o", str(so), str(c_file), "-lm"],
                            capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    return ctypes.CDLL(str(so))


def c_call(lib, function: str, groups, n_out: int):
    f = getattr(lib, function)
    f.restype = None
    arrays = [(ctypes.c_double * max(len(v), 1))(*v) for v in groups]
    out = (ctypes.c_double * max(n_out, 1))()
    f(*arrays, out)
    return list(out)[:n_out]


@pytest.mark.skipif(GCC is None, reason="no gcc")
def test_c_of_random_programs_matches_lambdify(tmp_path):
    cases = [random_program(seed) for seed in range(12)]
    source = "\n".join(program.c_code() for _, program, _ in cases)
    lib = compile_c(tmp_path, source)
    for trees, program, exprs in cases:
        f = sp.lambdify(trees.syms, exprs, "math")
        for _ in range(3):
            values = trees.point()
            got = c_call(lib, program.name, [values], len(exprs))
            want = f(*values)
            for u, v in zip(got, want):
                assert close(u, v, 1e-12), (program.name, u, v)


def test_c_text_details(g, xs):
    a, b, c, x, y, z = xs
    v = g.record(Fraction(1, 3) * a * b - 2.5 * c)
    program = g.program("double", [("q", [a, b, c]), ("unused", [x])], [[v * v, x * 0 + ir.sign(v), v ** 10, -v]])
    text = program.c_code()
    assert "void double_(const double *restrict q, const double *restrict unused, double *restrict out)" in text
    assert "(void)unused;" in text and "x0*x0" in text and "pow(x0, 10.0)" in text
    assert "= -2.5*c + 0.3333333333333333*a*b;" in text and "ir_sign(x0)" in text and "out[3] = -x0;" in text
    assert "pow(" not in program.python_code() and "x0**10" in program.python_code()


# ---------------------------------------------------------------------------- determinism (seeds)

SEED_SCRIPT = r"""
import random, sys
sys.path.insert(0, {here!r})
import test_ir
from symdyn.programs import ir
for seed in range(6):
    trees, program, _ = test_ir.random_program(seed)
    print(trees.g.dump())
    print(program.c_code())
    print(program.python_code())
import symdyn
d = symdyn.derive(symdyn.load("puma560"))
g = ir.Graph()
for name, p in d.programs.items():
    q = ir.replay(p, g)
    print(q.c_code())
print(g.dump())
"""


@pytest.mark.slow
def test_output_identical_across_hash_seeds():
    outputs = []
    for seed in ("0", "1"):
        env = dict(os.environ, PYTHONHASHSEED=seed, PYTHONDONTWRITEBYTECODE="1")
        result = subprocess.run([sys.executable, "-c", SEED_SCRIPT.format(here=HERE)], capture_output=True, text=True,
                                env=env, cwd=HERE, timeout=600)
        assert result.returncode == 0, result.stderr
        outputs.append(result.stdout)
    assert len(outputs[0]) > 10000 and outputs[0] == outputs[1]


# ------------------------------------------------------------------------------- symdyn programs

ROBOTS = ("planar2r", pytest.param("mr3link", marks=pytest.mark.slow), pytest.param("puma560", marks=pytest.mark.slow),
          pytest.param("ur5", marks=pytest.mark.slow))
_DERIVED: dict = {}


def derived(robot: str):
    if robot not in _DERIVED:
        import symdyn

        _DERIVED[robot] = symdyn.derive(symdyn.load(robot)).programs
    return _DERIVED[robot]


def random_inputs(program, rng):
    return [[rng.uniform(-1.5, 1.5) for _ in group] for _, group in program.inputs]


@pytest.mark.parametrize("robot", ROBOTS)
def test_replay_of_real_programs(robot, tmp_path):
    """Every program of derive(robot) replayed into the IR: (a) the same numbers as the SymPy
    program at random inputs, (b) no more operations, (c) C that compiles with -Werror and gives the
    same numbers, and the NumPy evaluator too."""
    programs = derived(robot)
    rng = random.Random(3)
    replays = {}
    for name, p in programs.items():
        q = ir.replay(p)
        replays[name] = q
        assert q.shape == p.shape and [g for g, _ in q.inputs] == [g for g, _ in p.inputs]
        want_ops, got_ops = p.operations(), q.operations()
        assert got_ops["mul"] + got_ops["add"] <= want_ops["mul"] + want_ops["add"], (name, got_ops, want_ops)
        assert got_ops["fn"] <= want_ops["fn"]
        f, h = p.evaluator("math"), q.evaluator("math")
        for _ in range(3):
            args = random_inputs(p, rng)
            np.testing.assert_allclose(np.array(h(*args), dtype=float), np.array(f(*args), dtype=float),
                                       rtol=1e-10, atol=1e-10, err_msg=name)
        batch = [np.array([rng.uniform(-1.5, 1.5, ) for _ in range(len(group) * 4)]).reshape(4, len(group))
                 for _, group in p.inputs]
        np.testing.assert_allclose(q.evaluator("numpy")(*batch), p.evaluator("numpy")(*batch), rtol=1e-10,
                                   atol=1e-10, err_msg=name)
    if GCC is None:
        pytest.skip("no gcc")
    source = "\n".join(q.c_code(f"{robot}_{name}") for name, q in replays.items())
    lib = compile_c(tmp_path, source, robot)
    for name, p in programs.items():
        rows, cols = p.shape
        f = p.evaluator("math")
        for _ in range(3):
            args = random_inputs(p, rng)
            got = c_call(lib, f"{robot}_{name}", args, rows * cols)
            want = [v for row in f(*args) for v in row]
            np.testing.assert_allclose(got, want, rtol=1e-10, atol=1e-10, err_msg=name)


def _functions_called(tree) -> set:
    """The functions a tree calls, by its operands (`Node.operands`: none below a variable)."""
    out, stack = set(), [tree]
    while stack:
        n = stack.pop()
        if n.kind_name == "fn":
            out.add(n.a)
        stack.extend(n.operands())
    return out


@pytest.mark.parametrize("robot", ["puma560", "stewart"])
def test_reads_is_the_per_tree_definition(robot):
    """ir.reads' one walk (outputs first, then the assignments from the last) against its
    definition tree by tree: the last assignment whose tree reads each input and variable
    (len(assignments) when an output's tree does), the inputs read, the functions called."""
    import symdyn

    d = symdyn.derive(symdyn.load(robot), ["mass_matrix", "inverse_dynamics", "coriolis_matrix"], progress=False)
    for name in ("mass_matrix", "inverse_dynamics", "coriolis_matrix", "forward_dynamics"):
        p = d.program(name).ir
        inputs, functions, last = ir.reads(p)
        want, names = {}, set()
        trees = [(k, v.b) for k, v in enumerate(p.assignments)] + [(len(p.assignments), x) for x in p.output_list()]
        for k, tree in trees:
            for leaf in ir.leaves(tree):
                want[leaf.index] = k
            names |= _functions_called(tree)
        assert last == want, name
        assert inputs == {i for i in want if p.graph.nodes[i].kind_name == "input"} == ir.used_inputs(p)
        assert functions == names and "sin" in functions, name


def test_replay_shares_one_graph_and_merges():
    """Replaying several programs into one graph (symdyn's Merger) renames clashing variables and
    computes equal expressions once."""
    programs = derived("planar2r")
    g = ir.Graph()
    mass = ir.replay(programs["mass_matrix"], g)
    tau = ir.replay(programs["inverse_dynamics"], g)
    names = [v.name for v in g.variables]
    assert len(names) == len(set(names))
    assert {v.index for v in mass.assignments} & {v.index for v in tau.assignments}  # shared trig at least
    rng = random.Random(1)
    for name, q in (("mass_matrix", mass), ("inverse_dynamics", tau)):
        p = programs[name]
        args = random_inputs(p, rng)
        np.testing.assert_allclose(np.array(q.evaluator("math")(*args)), np.array(p.evaluator("math")(*args)),
                                   rtol=1e-12, atol=1e-12)


def test_replay_substitutes_values():
    """values={qdd: 0} (symdyn's Merger) turns inverse dynamics into coriolis + gravity."""
    programs = derived("planar2r")
    tau = programs["inverse_dynamics"]
    qdd = dict(tau.inputs)["qdd"]
    q = ir.replay(tau, values={s: 0 for s in qdd})
    assert q.operations()["mul"] < tau.operations()["mul"]
    rng = random.Random(2)
    args = random_inputs(tau, rng)
    args[[g for g, _ in tau.inputs].index("qdd")] = [0.0] * len(qdd)
    np.testing.assert_allclose(np.array(q.evaluator("math")(*args)), np.array(tau.evaluator("math")(*args)),
                               rtol=1e-12, atol=1e-12)


def test_printing_checks_the_program(g, xs):
    a, b, c, x, y, z = xs
    program = g.program("p", [("in", [a])], [[a * b]])  # b is in no input group
    with pytest.raises(ValueError):
        program.c_code()
    with pytest.raises(ValueError):
        program.python_code()
    node = ir.from_sympy(sp.Symbol("u") * sp.Symbol("w") + 1, g, {sp.Symbol("u"): a, sp.Symbol("w"): 2})
    assert node is 2 * a + 1


def test_inlined_matches_symdyn_closed_forms():
    programs = derived("planar2r")
    for name in ("mass_matrix", "gravity_vector", "inverse_dynamics"):
        p = programs[name]
        q = ir.replay(p)
        symbols = {s.name: s for _, group in p.inputs for s in group}
        cache: dict = {}
        mine = sp.Matrix([[ir.to_sympy(x, symbols, cache=cache) for x in row] for row in q.inlined()])
        theirs = p.inlined()
        assert (mine - theirs).applyfunc(sp.expand) == sp.zeros(*theirs.shape), name


def test_sympy_parts_rebuild_the_program():
    """Program.to_sympy gives the parts of a SymPy program that evaluates to the same numbers."""
    p = derived("puma560")["gravity_vector"]
    q = ir.replay(p)
    inputs, assignments, outputs = q.to_sympy({s.name: s for _, group in p.inputs for s in group})
    table = {}
    for s, e in assignments:
        table[s] = e.xreplace(table)
    closed = outputs.xreplace(table)
    args = random_inputs(p, random.Random(5))
    values = dict(zip([s for _, group in inputs for s in group], [v for group in args for v in group]))
    want = p.evaluator("math")(*args)
    got = [[float(closed[r, c].xreplace(values)) for c in range(closed.shape[1])] for r in range(closed.shape[0])]
    np.testing.assert_allclose(got, want, rtol=1e-10, atol=1e-10)


def test_bench_chain_on_nodes_floats_and_sympy():
    """The bench's generic outward pass: IR nodes give the numbers floats give, and the IR program
    has as many variables as SymPy's recorder and no more operations."""
    sys.path.insert(0, os.path.join(HERE, os.pardir, "bench"))
    import bench_replay as bench

    links = 5
    alphas = [(-math.pi / 2, math.pi / 2, 0.0, 0.3)[i % 4] for i in range(links)]
    lengths = [(0.0, 0.4318, 0.0203, 0.25)[i % 4] for i in range(links)]
    g = ir.Graph()
    names = [[f"{k}{i + 1}" for i in range(links)] for k in ("q", "qd", "qdd")]
    q, qd, qdd = (g.inputs(n) for n in names)
    out = bench.chain(q, qd, qdd, ir, g.record, alphas, lengths)
    program = g.program("chain", [("q", q), ("qd", qd), ("qdd", qdd)], [out])
    rng = random.Random(4)
    values = [[rng.uniform(-1, 1) for _ in range(links)] for _ in range(3)]
    got = program.evaluator("math")(*values)[0]
    want = bench.chain(*values, math, lambda v: v, alphas, lengths)
    np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12)
    Recorder = bench.recorder_class()
    syms = [[sp.Symbol(n, real=True) for n in group] for group in names]
    record = Recorder("x", [s for group in syms for s in group])
    sympy_out = bench.chain(*syms, sp, record, alphas, lengths)
    sympy_program = record.program("chain", list(zip(("q", "qd", "qdd"), syms)), sp.Matrix([sympy_out]))
    assert len(program.assignments) == len(sympy_program.assignments)
    mine, theirs = program.operations(), sympy_program.operations()
    assert mine["mul"] + mine["add"] <= theirs["mul"] + theirs["add"]


@pytest.mark.parametrize("robot, term", [("ur5", "coriolis_b"), ("ur5", "inverse_dynamics_derivatives"),
                                         ("puma560", "forward_dynamics_derivatives"), ("solo12", "coriolis_matrix")])
def test_folding_rule_counts_as_the_substitution_does(robot, term, monkeypatch):
    """`Program.folded` judges each scaled copy x = k y by a local rule (`_fold_delta`) where it
    applies: at every judgement folding real programs makes, its change in operations equals that
    of substituting and counting."""
    import symdyn

    rule = ir._fold_delta
    judged = []

    def checked(e, v, k, y, memo, root=True):
        fast = rule(e, v, k, y, memo, root)
        if fast is not None and root:
            g = e.g
            after = ir.operations(g._substitute(e, {v: g.scale(g.nodes[y], k)}, {}))
            before = ir.operations(e)
            assert fast == after["mul"] + after["add"] - before["mul"] - before["add"], (g.nodes[v].name, g.text(e))
            judged.append(v)
        return fast

    monkeypatch.setattr(ir, "_fold_delta", checked)
    symdyn.derive(symdyn.load(robot), [term], progress=False).program(term)
    assert len(judged) > 10


def test_folding_rule_on_random_readers():
    """The local rule against substitution on random sums, products and functions of v = k y and
    its neighbours (terms that merge once v is y, y beside v, powers, negative coefficients)."""
    rng = random.Random(5)
    judged = 0
    for _ in range(400):
        g = ir.Graph()
        a, b, c = g.inputs("abc")
        y = g.record(a * b + c)
        k = rng.choice([2, -2, 0.5, -1.5, Fraction(1, 3), 3.25])
        v = g.record(k * y)

        def monomial():  # one or two factors of a few leaves: v x and y x meet often
            factors = rng.sample([a, c, y, v], rng.choice([1, 2]))
            return g.product(factors, rng.choice([1, -1, 2, 0.5, -3])) ** rng.choice([1, 1, 1, 2])

        def term(depth=0):
            r = rng.random()
            if r < 0.5 or depth > 2:
                return g.sum([monomial() for _ in range(rng.choice([1, 2, 3, 4]))])
            if r < 0.7:
                return term(depth + 1) * term(depth + 1)
            if r < 0.8:
                return ir.sin(term(depth + 1))
            return term(depth + 1) + term(depth + 1)

        e = g.node(term())
        fast = ir._fold_delta(e, v.index, k, y.index, {})
        if fast is None or v not in ir.leaves(e):
            continue
        before, after = ir.operations(e), ir.operations(g._substitute(e, {v.index: g.scale(y, k)}, {}))
        assert fast == after["mul"] + after["add"] - before["mul"] - before["add"], g.text(e)
        judged += 1
    assert judged > 50
