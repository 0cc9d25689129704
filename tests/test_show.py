"""`symdyn show` and the LaTeX report print the same tables (`symdyn.closed_forms.tables`)."""

from __future__ import annotations

import re

import numpy as np
import pytest
import sympy as sp

import symdyn
from symdyn.closed_forms import tables
from symdyn.closed_forms.show import model_table, table_text


def test_one_row_model_for_text_and_tex():
    robot = symdyn.load("stanford")
    kinematics, inertial, drives = tables.model_tables(robot)
    q3 = robot.joint_symbols()[0][2]
    assert kinematics.rows[2][:4] == ("3", "prismatic", -sp.pi / 2, q3)  # the joint variable sits in d
    assert [c.text for c in inertial.columns][:4] == ["i", "link", "mass", "centre of mass"]
    text = model_table(robot)
    for table in (kinematics, inertial, drives):
        assert table_text(table) in text
    assert "3  prismatic  -pi/2     q3  0.0203      0" in text


def test_drive_table_is_trivial_only_for_ideal_joints():
    assert tables.drives(symdyn.load("planar2r")).trivial
    assert not tables.drives(symdyn.load("puma560")).trivial


def test_joint_table_has_origin_rpy():
    table = tables.kinematics(symdyn.load("mr3link"))
    assert [c.text for c in table.columns][-2:] == ["origin xyz", "origin rpy"]
    assert table.rows[1][-1] == (0, sp.pi / 2, 0)


def parse_text(text: str, symbols) -> sp.Expr:
    """A printed sum back to SymPy: juxtaposition is a product, ^ a power."""
    python = re.sub(r"(?<=[\w.)])\s+(?=[\w(])", "*", text).replace("^", "**")
    return sp.sympify(python, locals={s.name: s for s in symbols} | {"sign": sp.sign})


@pytest.mark.parametrize("name", ["planar2r", "puma560", "stanford"])
def test_terms_text_reads_back_to_the_programs(name):
    """`show --terms` with 17 digits, parsed back, is the programs on random states."""
    from symdyn.closed_forms.show import terms_text

    terms = ("mass_matrix", "coriolis_vector", "gravity_vector", "friction", "forward_kinematics")
    dynamics = symdyn.derive(symdyn.load(name), terms)
    text = terms_text(dynamics, terms, digits=17)
    where = next(line for line in text.split("\n") if line.startswith("where "))
    definitions = dict(re.findall(r"(\w+) = ((?:sin|cos)\([^)]*\))", where))
    inputs = {s for p in dynamics.programs.values() for s in p.input_symbols()}
    trig = {sp.Symbol(k, real=True): sp.sympify(v, locals={s.name: s for s in inputs}) for k, v in definitions.items()}
    values = {"m1": 1.3, "m2": 0.7, "l1": 0.9, "l2": 0.4, "g": 9.81}
    rng = np.random.default_rng(3)
    checked = 0
    for term in terms:
        letter = symdyn.dynamics.registry.term(term).letter
        program = dynamics.programs[term]
        evaluate = program.evaluator()
        cols = program.shape[1]
        for line in re.findall(rf"^{letter}(\d+) = (.*)$", text, re.MULTILINE):
            index, rhs = line
            i, j = (int(index[0]) - 1, int(index[1]) - 1) if cols > 1 else (int(index) - 1, 0)
            expr = parse_text(rhs, inputs | set(trig)).xreplace(trig)
            f = sp.lambdify(program.input_symbols(), expr, modules=[{"sign": np.sign}, "math"])
            for _ in range(2):
                groups = [[values[s.name] for s in syms] if g == "p" else list(rng.uniform(-2, 2, len(syms)))
                          for g, syms in program.inputs]
                expected = evaluate(*groups)[i][j]
                assert abs(f(*[x for g in groups for x in g]) - expected) <= 1e-9 * max(1.0, abs(expected)), (term, index)
            checked += 1
    assert checked > 20


def test_a_tree_shows_its_tips_in_f_tip_order_and_the_tool_on_the_first_tips_link():
    text = model_table(symdyn.load("solo12"))
    assert "tips: FL_FOOT, FR_FOOT, HL_FOOT, HR_FOOT (f_tip: 6 entries per tip, in this order)\n" in text
    assert "tool origin: (0, 0.008, -0.16), rpy (0, 0, 0) (in link FL_LOWER_LEG's frame)\n" in text
    assert "tips:" not in model_table(symdyn.load("puma560"))  # a chain's one tip is its tool frame
