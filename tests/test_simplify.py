"""Closed forms (symdyn.closed_forms.simplify): equal to the programs they come from, short, in textbook shape."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp
from conftest import random_chain

import symdyn
from symdyn.programs.program import Program
from symdyn.closed_forms.simplify import closed_form, closed_forms, parallel_runs

TERMS = ("mass_matrix", "coriolis_vector", "gravity_vector", "friction", "tip_wrench")


def numeric_error(dynamics, forms, values=None, samples=4, seed=1) -> float:
    """Largest relative difference between closed forms and program evaluators on random inputs
    (parameters, if any, from `values`)."""
    rng = np.random.default_rng(seed)
    worst = 0.0
    for name, form in forms.items():
        program = dynamics.programs[name]
        run = program.evaluator()
        symbols = program.input_symbols()
        f = sp.lambdify(symbols, form.expressions().tolist(), modules=[{"sign": np.sign}, "math"])
        for _ in range(samples):
            groups = []
            for group, syms in program.inputs:
                if group == "p":
                    groups.append([values[s.name] for s in syms])
                else:
                    groups.append(list(rng.uniform(-2, 2, len(syms))))
            expected = np.array(run(*groups), dtype=float)
            got = np.array(f(*[x for g in groups for x in g]), dtype=float)
            worst = max(worst, float(np.max(np.abs(expected - got)) / max(1.0, float(np.max(np.abs(expected))))))
    return worst


def test_planar2r_matches_craig_textbook_closed_form():
    dynamics = symdyn.derive(symdyn.load("planar2r"), terms=("mass_matrix", "coriolis_vector", "gravity_vector"))
    forms = closed_forms(dynamics)
    m1, m2, l1, l2, g = sp.symbols("m1 m2 l1 l2 g", real=True)
    q1, q2 = dynamics.q
    qd1, qd2 = dynamics.qd
    c2, s2, c1, c12 = sp.cos(q2), sp.sin(q2), sp.cos(q1), sp.cos(q1 + q2)
    M = sp.Matrix([[m2 * l2**2 + 2 * m2 * l1 * l2 * c2 + (m1 + m2) * l1**2, m2 * l2**2 + m2 * l1 * l2 * c2],
                   [m2 * l2**2 + m2 * l1 * l2 * c2, m2 * l2**2]])
    V = sp.Matrix([-m2 * l1 * l2 * s2 * qd2**2 - 2 * m2 * l1 * l2 * s2 * qd1 * qd2, m2 * l1 * l2 * s2 * qd1**2])
    G = sp.Matrix([m2 * l2 * g * c12 + (m1 + m2) * l1 * g * c1, m2 * l2 * g * c12])
    for name, expected in (("mass_matrix", M), ("coriolis_vector", V), ("gravity_vector", G)):
        difference = (forms[name].expressions() - expected).applyfunc(lambda e: sp.expand(sp.expand_trig(e)))
        assert difference == sp.zeros(*expected.shape), name
    # the angle sum appears as one symbol, defined once
    assert dict(forms["gravity_vector"].definitions)[sp.Symbol("c12", real=True)] == sp.cos(q1 + q2)
    assert forms["mass_matrix"].symmetric and forms["mass_matrix"].positions() == [(0, 0), (0, 1), (1, 1)]
    assert forms["mass_matrix"].total_ops == sum(forms["mass_matrix"].ops[i][j] for i, j in [(0, 0), (0, 1), (1, 1)])


def test_planar2r_random_parameters_equal_program():
    dynamics = symdyn.derive(symdyn.load("planar2r"), terms=TERMS)
    forms = closed_forms(dynamics, TERMS)
    values = {"m1": 1.3, "m2": 0.7, "l1": 0.9, "l2": 0.4, "g": 9.81}
    assert numeric_error(dynamics, forms, values) < 1e-12


def test_puma560_closed_form_short_and_equal():
    dynamics = symdyn.derive(symdyn.load("puma560"), terms=TERMS)
    forms = closed_forms(dynamics, TERMS)
    assert numeric_error(dynamics, forms) < 1e-10
    M = forms["mass_matrix"]
    assert M.total_ops < 700  # the goal; the bare polynomial has ~690
    assert M.total_ops < M.polynomial_ops
    assert forms["coriolis_vector"].total_ops < forms["coriolis_vector"].polynomial_ops
    names = {s.name for s, _ in M.definitions}
    assert {"c23", "s23"} <= names  # joints 2 and 3 are parallel
    # symmetric: entries mirrored, operation count of the upper triangle only
    assert M.entries == M.entries.T
    assert M.total_ops < sum(map(sum, M.ops))


@pytest.mark.slow
def test_random_six_joint_arm_equal_program():
    robot = random_chain(7, n=6)
    dynamics = symdyn.derive(robot, terms=TERMS)
    forms = closed_forms(dynamics, TERMS)
    assert numeric_error(dynamics, forms) < 1e-10


def test_prismatic_joint_equal_program():
    robot = random_chain(3, n=4, prismatic=(1,))
    dynamics = symdyn.derive(robot, terms=("mass_matrix", "coriolis_vector", "gravity_vector"))
    assert numeric_error(dynamics, closed_forms(dynamics)) < 1e-10


def test_planar_three_link_uses_relative_and_absolute_angles():
    l1, l2, l3, m1, m2, m3, g = sp.symbols("l1 l2 l3 m1 m2 m3 g", real=True)
    rows = [symdyn.DH(mass=m1, com=(l1, 0, 0)), symdyn.DH(a=l1, mass=m2, com=(l2, 0, 0)), symdyn.DH(a=l2, mass=m3, com=(l3, 0, 0))]
    robot = symdyn.from_mdh(rows, name="planar3r", gravity=(0, -g, 0))
    assert parallel_runs(robot) == [(0, 1, 2)]
    dynamics = symdyn.derive(robot, terms=("mass_matrix", "coriolis_vector", "gravity_vector"))
    forms = closed_forms(dynamics)
    values = {"l1": 0.5, "l2": 0.4, "l3": 0.3, "m1": 2.0, "m2": 1.5, "m3": 1.0, "g": 9.81}
    assert numeric_error(dynamics, forms, values) < 1e-12
    c, q = sp.Symbol, dynamics.q
    G = forms["gravity_vector"].entries
    assert G[2] == g * l3 * m3 * c("c123", real=True)
    M11_symbols = {s.name for s in forms["mass_matrix"].entries[0, 0].free_symbols}
    assert {"c2", "c3", "c23"} <= M11_symbols  # c3 = cos(theta3), c23 = cos(theta2 + theta3)
    assert dict(forms["mass_matrix"].definitions)[c("c23", real=True)] == sp.cos(q[1] + q[2])


def test_parallel_runs_of_bundled_arms():
    assert parallel_runs(symdyn.load("planar2r")) == [(0, 1)]
    assert parallel_runs(symdyn.load("puma560")) == [(1, 2)]
    assert parallel_runs(symdyn.load("ur5")) == [(1, 2, 3)]


def test_round_off_is_chopped_and_pythagoras_reduced():
    dynamics = symdyn.derive(symdyn.load("planar2r"), terms=("gravity_vector",))
    q1, q2 = dynamics.q
    c1, s1, c2, s2 = (sp.Symbol(n, real=True) for n in ("c1", "s1", "c2", "s2"))
    x = sp.Symbol("x0", real=True)
    noise = sp.Float(0.1) + sp.Float(0.2) - sp.Float(0.3)  # 5.6e-17, not zero
    assert noise != 0
    program = Program(
        "test",
        (("q", (q1, q2)),),
        ((c1, sp.cos(q1)), (s1, sp.sin(q1)), (c2, sp.cos(q2)), (s2, sp.sin(q2)), (x, 2.5 * c2 + noise * s1 * c1)),
        sp.ImmutableMatrix([3 * s1**2 + 3 * c1**2, x * (s2**2 + c2**2), c1 * c2 - s1 * s2]),
    )
    form = closed_form(program, dynamics)
    assert form.entries[0] == sp.Float(3)  # floats in the program: coefficients in RR
    assert form.entries[1] == sp.Float(2.5) * c2
    assert form.entries[2] == sp.Symbol("c12", real=True)
    assert form.ops == ((0,), (1,), (0,))


def test_a_budget_stops_the_expansion_early():
    """Over the budget the closed form is not finished (None: LaTeX prints the program); under it,
    the same form as without one; the nested layout keeps today's operation-minimising form."""
    import pytest

    from symdyn.closed_forms.simplify import TooLong

    dynamics = symdyn.derive(symdyn.load("puma560"), terms=TERMS[:4])
    free = closed_forms(dynamics, TERMS[:4])
    tight = closed_forms(dynamics, TERMS[:4], budget=400)
    assert tight["coriolis_vector"] is None and free["coriolis_vector"].total_ops > 400
    assert tight["mass_matrix"].entries == free["mass_matrix"].entries
    with pytest.raises(TooLong):
        closed_form(dynamics.programs["coriolis_vector"], dynamics, budget=400)
    nested = closed_forms(dynamics, TERMS[:4], layout="nested")
    assert nested["mass_matrix"].total_ops == nested["mass_matrix"].nested_ops < free["mass_matrix"].total_ops
    assert numeric_error(dynamics, nested) < 1e-10
    with pytest.raises(ValueError, match="layout"):
        closed_forms(dynamics, TERMS[:1], layout="flat")


def test_count_ops_is_sympys_on_random_real_expressions():
    """`simplify.count_ops` against `sympy.count_ops` on random sums, products, powers (negative,
    fractional), negations, rational and float coefficients and functions of real symbols."""
    import random

    from symdyn.closed_forms.simplify import count_ops

    x, y, z = sp.symbols("x y z", real=True)
    rng = random.Random(3)
    atoms = [x, y, z, sp.Dummy("opaque0"), sp.sign(x), sp.sqrt(y), sp.Float(0.5), sp.Float(-2.25),
             sp.Rational(1, 3), sp.Rational(-2, 5), sp.Integer(3), sp.Integer(-1), sp.Integer(-4)]

    def expression(depth=0):
        r = rng.random()
        if depth > 3 or r < 0.3:
            return rng.choice(atoms)
        if r < 0.5:
            return sp.Add(*[expression(depth + 1) for _ in range(rng.randint(2, 4))])
        if r < 0.75:
            return sp.Mul(*[expression(depth + 1) for _ in range(rng.randint(2, 3))])
        if r < 0.85:
            return expression(depth + 1) ** rng.choice([2, 3, -1, -2, sp.Rational(1, 2), sp.Rational(-1, 2)])
        if r < 0.9:
            return -expression(depth + 1)
        return rng.choice([sp.sin, sp.cos, sp.sign, sp.Abs])(expression(depth + 1))

    checked = 0
    for _ in range(3000):
        e = expression()
        if e.has(sp.I):  # real models only
            continue
        assert count_ops(e) == sp.count_ops(e), sp.srepr(e)
        checked += 1
    assert checked > 2500


@pytest.mark.parametrize("robot", ["puma560", "stanford", "mr3link"])
def test_count_ops_is_sympys_on_the_closed_forms(robot):
    """Every entry of every closed form (reading and nested layouts) of bundled robots."""
    from symdyn.closed_forms.simplify import closed_forms, count_ops

    d = symdyn.derive(symdyn.robots.load(robot), progress=False)
    entries = 0
    for layout in ("terms", "nested"):
        for form in closed_forms(d, layout=layout).values():
            if form is None:
                continue
            for e in form.entries:
                assert count_ops(e) == sp.count_ops(e), e
                entries += 1
    assert entries > 40


def test_times_is_sympys_mul():
    """`simplify.times(c, m)` builds c * m without Mul's flattening: the same expression, argument
    for argument, as sympy.Mul for numbers of every kind and products of powers, and Mul's own
    result where Mul would merge or distribute (a sum, a number, a power of a number)."""
    from symdyn.closed_forms.simplify import times

    x, y, z = sp.symbols("x y z")
    numbers = [sp.Float(2.5), sp.Float(-1e-300), sp.Float(1.0), sp.Float(-1.0), sp.Float(0.0), sp.Rational(-3, 7),
               sp.Integer(-1), sp.Integer(1), sp.Integer(0), sp.Integer(4), sp.Float("inf"), sp.nan]
    products = [x, x * y, y**2 * sp.sin(x) * z, sp.sign(x + y), sp.S.One, x + y, 2 * x, (x + y)**2, sp.Integer(2)**x,
                sp.sqrt(2) * x, sp.Dummy("d")**3 * x]
    for c in numbers:
        for m in products:
            got, want = times(c, m), sp.Mul(c, m)
            assert got == want and sp.srepr(got) == sp.srepr(want), (c, m)
            assert got.args == want.args and type(got) is type(want), (c, m)
