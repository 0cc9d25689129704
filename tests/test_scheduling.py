"""Tests of the register-pressure order of the printed statements (`symdyn.programs.scheduling`)
and of the early stores of the C bodies: a valid order of the same assignments, fewer values live
at once than the recorded order, the same values, and each bare output stored right after its
definition in the generated C."""

from __future__ import annotations

import re

import numpy as np
import pytest

import symdyn
from symdyn.export import c as c_export
from symdyn.programs import ir, scheduling


def _reads(x: ir.Node) -> set[int]:
    """The variables x's tree reads (an independent walk)."""
    out, stack, seen = set(), [x], set()
    while stack:
        n = stack.pop()
        if n.index in seen:
            continue
        seen.add(n.index)
        if n.kind == ir.VAR:
            out.add(n.index)
        elif n.kind in (ir.LIN, ir.MONO):
            stack.extend(n.g.nodes[i] for i in n.a)
        elif n.kind == ir.FN:
            stack.append(n.b)
    return out


def _live(p: ir.Program) -> tuple[int, int]:
    """The largest number of variables live at once when the assignments run in order, and the
    sum over the statements (an output that is a variable alone stored at its definition, any
    other output reading to the end)."""
    at = {v.index: k for k, v in enumerate(p.assignments)}
    end = {}
    for k, v in enumerate(p.assignments):
        for i in _reads(v.b):
            end[i] = k
    for x in p.output_list():
        if x.kind != ir.VAR:
            for i in _reads(x):
                end[i] = len(p.assignments)
    live = [0] * (len(p.assignments) + 2)
    for i, k in at.items():
        if i in end:
            live[k] += 1
            live[end[i] + 1] -= 1
    total, most, area = 0, 0, 0
    for change in live:
        total += change
        most = max(most, total)
        area += total
    return most, area


@pytest.fixture(scope="module")
def puma():
    return symdyn.derive(symdyn.load("puma560"), progress=False)


@pytest.mark.parametrize("term, ratio", [("inverse_dynamics_derivatives", 0.95), ("mass_matrix", 0.96), ("forward_dynamics", 1.0)])
def test_register_order_is_an_order_of_the_same_assignments_with_fewer_live_values(puma, term, ratio):
    """The PUMA's dtau/dx: at most 140 values live at once instead of 148, 7 % fewer summed over the
    statements; M 5 % fewer; the LDL^T forward dynamics about the same."""
    p = puma.program(term).ir
    q = scheduling.register_order(p)
    assert sorted(v.index for v in q.assignments) == sorted(v.index for v in p.assignments)
    defined = set()
    for v in q.assignments:  # every variable read is defined before
        assert _reads(v.b) <= defined, v.a
        defined.add(v.index)
    assert q.operations() == p.operations()
    before, after = _live(p), _live(q)
    assert after[0] <= before[0] and after[1] <= ratio * before[1], (before, after)
    rng = np.random.default_rng(5)
    args = [rng.uniform(-2, 2, len(nodes)) for _, nodes in p.inputs]
    np.testing.assert_array_equal(q.evaluator()(*args), p.evaluator()(*args))


def test_a_program_recorded_in_its_best_order_keeps_it():
    g = ir.Graph()
    a, b = g.input("a"), g.input("b")
    x = g.record(a * b + a, "x")
    y = g.record(x * x + b, "y")
    z = g.record(y * a + x, "z")
    p = ir.Program("f", g, (("in", (a, b)),), (x, y, z), ((z,),))
    assert scheduling.register_order(p) is p


def test_the_c_body_stores_a_bare_output_right_after_its_definition(puma):
    text = c_export.export(puma, "puma560")["puma560_dynamics.c"]
    body = text[text.index("void puma560_inverse_dynamics_derivatives("):]
    body = body[:body.index("\n}\n")]
    lines = body.split("\n")
    stores = [k for k, line in enumerate(lines) if re.match(r"\s+dtau_dx\[\d+\] = x\d+;$", line)]
    assert len(stores) > 20
    for k in stores:  # after the definition of its variable, or after a store of the same
        name = lines[k].split("= ")[1].rstrip(";")
        j = k - 1
        while re.match(r"\s+dtau_dx\[\d+\] = ", lines[j]):
            j -= 1
        assert lines[j].strip().startswith(f"const double {name} = "), (lines[j], lines[k])
