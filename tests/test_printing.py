"""The code targets' printing of programs from the IR (`ir.Printer` in each target's `ir.Language`):
the text of every target means what the SymPy expression means, and each target writes its own
operators and functions."""

from __future__ import annotations

import math
import random

import numpy
import pytest
import sympy as sp

from symdyn.export import c, cpp, matlab, numpy_code
from symdyn.export.printing import code
from symdyn.programs import ir
from symdyn.programs.program import Program

x, y, z, w = sp.symbols("x y z w", real=True)
F = sp.Float
CORPUS = [
    x + y, x - y, -x - y, 2 * x, -2 * x, F(-2.5) * x * y, F(-1.0) * x, F(-1.0) * (x + y), F(2.5) * (x - y),
    -(x + y) * z, x**2, x**-1, x**-2, 2 / x, -2 / x, x * y / z, x / (y * z), -x / (y * z**2), F(0.5) * x / (y + z),
    sp.sin(x) ** 2, sp.sin(x + y) * sp.cos(x), sp.sign(x - y), sp.Abs(x * y), -sp.sin(x), F(-3.25), F(3.25) + x,
    x - F(2.5) * y * sp.cos(z), (x + y) ** 3, -((x + y) ** 2), 1 / (x + y), -1 / (x + y), z / (x + y) ** 2,
    sp.Mul(2, x + y, evaluate=False), sp.Mul(-2, x + y, evaluate=False), sp.Integer(0), sp.Integer(-7),
    sp.Integer(2**40) * x, sp.exp(x) * sp.log(y), sp.tanh(x - y), F(1e-300) * x, sp.sign(x) * F(-0.25),
    x * y * z * w - x * y + F(1.5) * z**2 / w**3 - sp.sin(x) * sp.cos(y) / (z + w),
    x**9, x**-9, sp.sqrt(y), 1 / sp.sqrt(y), sp.Rational(1, 3) * x, sp.pi * x, sp.sqrt(2) * x, sp.atan(x) + sp.asin(x / 4),
]
VALUES = {x: 0.7, y: 1.9, z: -0.45, w: 1.3}


def _printed(language, expr) -> str:
    g = ir.Graph()
    nodes = {s: g.input(s.name) for s in VALUES}
    node = g.node(ir.from_sympy(expr, g, nodes))
    return ir.Printer(g, {n.index: n.a for n in nodes.values()}, language).expr(node)


@pytest.mark.parametrize("module", ["numpy", "math"])
def test_python_text_evaluates_as_sympy(module):
    """NumPy's and math's text of every corpus expression evaluates to SymPy's value (1e-14)."""
    namespace = {"numpy": numpy, "math": math, "_sign": lambda v: float((v > 0) - (v < 0)),
                 **{s.name: v for s, v in VALUES.items()}}
    for expr in CORPUS:
        text = _printed(ir.LANGUAGES[module], expr)
        got = eval(text, namespace)  # noqa: S307 - our own printed code
        assert got == pytest.approx(float(expr.xreplace(VALUES).evalf(30)), rel=1e-14, abs=1e-300), (expr, text)


def test_matlab_text_evaluates_as_sympy_elementwise():
    """MATLAB's text, with `.*`, `./` and `.^` read as NumPy's element-wise operators, on arrays of
    samples: every product and quotient is element-wise (a matrix product would fail or differ)."""
    samples = {s: numpy.array([v, v + 0.25, v - 0.125]) for s, v in VALUES.items()}
    namespace = {f: getattr(numpy, f) for f in ("sin", "cos", "tan", "exp", "log", "sqrt", "sign", "abs", "sinh", "cosh", "tanh")}
    namespace.update(asin=numpy.arcsin, acos=numpy.arccos, atan=numpy.arctan, **{s.name: v for s, v in samples.items()})
    for expr in CORPUS:
        text = _printed(matlab.LANGUAGE, expr)
        python = text.replace(".^", "**").replace(".*", "*").replace("./", "/")
        got = numpy.broadcast_to(eval(python, namespace), (3,))  # noqa: S307 - our own printed code
        want = [float(expr.xreplace({s: v[k] for s, v in samples.items()}).evalf(30)) for k in range(3)]
        assert got == pytest.approx(want, rel=1e-14, abs=1e-300), (expr, text)


def test_each_target_writes_its_own_operators_and_functions():
    cases = {
        c.LANGUAGE: {sp.Abs(x * y): "fabs(x*y)", sp.sign(x - y): "symdyn_sign(x - y)", x**9: "pow(x, 9.0)",
                     x / (y * z): "x/(y*z)", x**-2: "1.0/(x*x)"},
        cpp.LANGUAGE: {sp.Abs(x * y): "abs(x*y)", sp.sign(x): "detail::sign(x)", x**9: "pow(x, 9)",
                       sp.sin(x): "sin(x)"},
        numpy_code.LANGUAGE: {sp.Abs(x): "numpy.abs(x)", sp.atan(x): "numpy.arctan(x)", x**9: "x**9",
                              x**3: "x*x*x"},
        matlab.LANGUAGE: {x * y: "x.*y", x / (y * z): "x./(y.*z)", x**9: "x.^9", x**2: "x.*x", 2 * x: "2.0*x",
                          1 / x: "1.0./x"},
    }
    for language, expected in cases.items():
        for expr, text in expected.items():
            assert _printed(language, expr) == text, (language.name, expr)


def test_constants_print_as_c99_doubles():
    """Rationals and irrational constants become the nearest double (no 1/3, no M_SQRT2, no M_PI),
    integer powers become products, sign becomes the helper."""
    program = Program("f", (("q", (x,)),), ((y, sp.sqrt(2) * x + sp.pi / 2),),
                      sp.ImmutableMatrix([[sp.Rational(1, 3) * y**3], [sp.sign(x) * x**-2]]))
    printed = code(program, c.LANGUAGE, c.LOCAL_NAMES)
    assert printed.statements == (("y", "1.4142135623730951*x + 1.5707963267948966", ()),)
    assert [value for *_, value in printed.outputs] == ["0.3333333333333333*y*y*y", "symdyn_sign(x)/(x*x)"]


def test_random_programs_print_the_same_values_in_every_python_target():
    """A random straight-line program printed as a NumPy module function and evaluated matches its
    SymPy form (the statements, loads and outputs of `code` in order)."""
    rng = random.Random(7)
    symbols = list(VALUES)
    assignments, pool = [], list(symbols)
    for k in range(30):
        a, b = rng.sample(pool, 2)
        expr = rng.choice([a * b, a + F(0.5) * b, a - b * b, sp.sin(a) * b, a / (1 + b * b)])
        s = sp.Symbol(f"v{k}", real=True)
        assignments.append((s, expr))
        pool.append(s)
    program = Program("f", (("q", tuple(symbols)),), tuple(assignments), sp.ImmutableMatrix([pool[-1], pool[-2] * pool[-3]]))
    printed = code(program, numpy_code.LANGUAGE, numpy_code.LOCAL_NAMES)
    namespace = {"numpy": numpy}
    for group in printed.inputs:
        for name, index in group.loads:
            namespace[name] = VALUES[symbols[index]]
    for name, value, _ in printed.statements:
        namespace[name] = eval(value, namespace)  # noqa: S307 - our own printed code
    got = [eval(value, namespace) for *_, value in printed.outputs]  # noqa: S307
    table = dict(VALUES)
    for s, e in assignments:
        table[s] = float(e.xreplace(table))
    want = [float(e.xreplace(table)) for e in program.outputs]
    assert got == pytest.approx(want, rel=1e-12)


def test_once_per_object_is_by_identity_and_forgets():
    """printing.once_per_object: one call per live object (equal objects are not shared), the
    value dropped with the object, and objects without weak references computed each time."""
    import gc

    from symdyn.export.printing import once_per_object

    calls = []

    class Box:
        def __init__(self, v):
            self.v = v

        def __eq__(self, other):
            return True

        __hash__ = object.__hash__

    @once_per_object
    def f(obj):
        calls.append(obj)
        return len(calls)

    a, b = Box(1), Box(1.0)
    assert f(a) == 1 and f(a) == 1 and f(b) == 2 and len(calls) == 2
    del a
    gc.collect()
    assert f(Box(2)) == 3  # a new object, whatever address it is given
    assert f(1) == 4 and f(1) == 5  # an int takes no weak reference


def _finish_times(statements, latency=ir.LATENCY, call=ir.CALL, division=ir.DIVISION) -> dict:
    """The cycle each printed statement's value is ready, read from the text alone (Python syntax,
    evaluated left to right as written): a name when its statement is, a number at 0, one `latency`
    per addition or multiplication, `division` per quotient, `call` per function."""
    import ast

    ready: dict = {}

    def at(node):
        if isinstance(node, ast.Name):
            return ready.get(node.id, 0)
        if isinstance(node, ast.Constant):
            return 0
        if isinstance(node, ast.UnaryOp):
            return at(node.operand)
        if isinstance(node, ast.BinOp):
            step = division if isinstance(node.op, ast.Div) else latency
            return max(at(node.left), at(node.right)) + step
        if isinstance(node, ast.Call):
            return max(at(a) for a in node.args) + call
        if isinstance(node, ast.Attribute):
            return 0
        raise TypeError(ast.dump(node))

    for name, value in statements:
        ready[name] = at(ast.parse(value, mode="eval").body)
    return ready


def test_scheduled_sums_put_the_late_term_last():
    """Printer(schedule=True): a sum whose canonical order starts with the latest term is printed
    with that term last, where it finishes earlier; a sum it cannot shorten keeps its order."""
    g = ir.Graph()
    a, b, c = (g.input(n) for n in "abc")
    late = g.record(g.node(a * b * c * a), name="late")  # ready after 3 multiplications
    early = g.record(g.node(a * b), name="early")
    d, e = g.input("d"), g.input("e")  # after the variables: the canonical order has them last
    names = {n.index: n.a for n in (a, b, c, d, e, late, early)}
    sums = [g.node(late + d + e), g.node(early + d + e), g.node(late + early)]
    plain = ir.Printer(g, names, "numpy")
    scheduled = ir.Printer(g, names, "numpy", schedule=True)
    for var in (late, early):  # the definitions first, as a program prints them
        plain.assignment(var), scheduled.assignment(var)
    texts = [(plain.expr(s), scheduled.expr(s)) for s in sums]
    assert texts[0][0].startswith("late") and texts[0][1].endswith("late")
    assert texts[2][1] == texts[2][0]  # two terms: either order finishes at the same time
    values = {"a": 0.3, "b": -1.7, "c": 2.9, "d": 0.8, "e": -2.2, "late": 0.3 * -1.7 * 2.9 * 0.3, "early": 0.3 * -1.7}
    for before, after in texts:
        assert eval(after, dict(values)) == pytest.approx(eval(before, dict(values)), rel=1e-15)  # noqa: S307


def test_scheduling_shortens_the_critical_path_of_a_derivative_program():
    """The UR5's dtau/dx printed with and without scheduling: read back from the text, no statement
    finishes later, the program finishes earlier, and the values agree."""
    from symdyn import robots
    from symdyn.dynamics.terms import derive

    p = derive(robots.load("ur5"), ["inverse_dynamics"], progress=False).program("inverse_dynamics_derivatives").ir
    names = {s.index: s.a for _, group in p.inputs for s in group}
    names.update({v.index: v.a for v in p.assignments})
    printed = {}
    for schedule in (False, True):
        printer = ir.Printer(p.graph, names, "math", schedule=schedule)
        printed[schedule] = [(names[v.index], printer.assignment(v)) for v in p.assignments]
    before, after = (_finish_times(printed[s]) for s in (False, True))
    assert all(after[name] <= before[name] for name in before)
    assert max(after.values()) < max(before.values())
    assert sum(a != b for a, b in zip(printed[False], printed[True])) > 10
    rng = random.Random(3)
    values = {s.a: rng.uniform(-1, 1) for _, group in p.inputs for s in group}
    results = []
    for schedule in (False, True):
        namespace = {"math": math, **values}
        for name, value in printed[schedule]:
            namespace[name] = eval(value, namespace)  # noqa: S307 - our own printed code
        results.append([namespace[name] for name, _ in printed[schedule]])
    assert results[1] == pytest.approx(results[0], rel=1e-9, abs=1e-12)
