"""Approximate models for code (`symdyn generate --approximate 1%`): fewer operations, a certified bound.

`approximate(dynamics, tolerance)` is `dynamics` with M, V, G and F replaced by programs of their
approximate closed forms (`symdyn.closed_forms.simplify.closed_form` with `tolerance`, in the nested layout, the
fewest operations, then common sub-expressions shared), and the inverse dynamics rebuilt from them,
tau = M qdd + V + G + F (Craig 6.59), each only where it has fewer operations than the exact
program (the recursion's inverse dynamics usually stays: it is already shorter); the terms built
from those (forward dynamics, the task-space terms) follow on first use. Every other term stays
exact.

Each approximate program carries its bounds in `metadata` ("tolerance", "bounds": per entry, the
bound on |approximate - exact| over the joint limits and per unit joint velocity and acceleration,
|qd_i|, |qdd_i| <= 1; tau's is the sum of M's row times 1, V's, G's and F's) and says so in its
`doc`, which every target prints in the function's comment; the manifest lists them.
"""

from __future__ import annotations

import dataclasses

import sympy as sp

from ..dynamics import registry
from ..programs.program import Program
from .simplify import ClosedForm, closed_forms, round_up

__all__ = ["APPROXIMATED", "approximate", "bound_note"]

APPROXIMATED = registry.APPROXIMATED_TERMS


def bound_note(tolerance: float, bounds) -> str:
    """The sentence the function comments carry."""
    largest = max((b for row in bounds for b in row), default=0.0)
    return (f"Approximate: the terms below {tolerance * 100:g}% of each entry's largest left out; "
            f"|error| <= {round_up(largest, 2):.2g} per entry over the joint limits, per unit joint velocity "
            f"and acceleration (the manifest lists every entry's bound)")


def _doc(doc: str, note: str) -> str:
    return f"{doc.rstrip('.')}. {note}" if doc else note


def _program(original: Program, form: ClosedForm, tolerance: float, prefix: str) -> Program:
    """The closed form as a straight-line program: the sines and cosines it uses, then its common
    sub-expressions, then the entries."""
    rows, cols = form.shape
    taken = {s.name for s in original.input_symbols()} | {s.name for s, _ in form.definitions}
    names = (sp.Symbol(f"{prefix}{k}", real=True) for k in range(10**9) if f"{prefix}{k}" not in taken)
    shared, reduced = sp.cse(list(form.entries), symbols=names, order="none")
    assignments = tuple(form.definitions) + tuple(shared)
    bounds = [list(r) for r in form.bounds]
    outputs = sp.ImmutableMatrix(rows, cols, reduced)
    return Program(original.name, original.inputs, assignments, outputs, _doc(original.doc, bound_note(tolerance, bounds)),
                   {"tolerance": tolerance, "bounds": bounds}).pruned()


def _inverse_dynamics(dynamics, programs: dict, tolerance: float) -> Program:
    """tau = M qdd + V + G + F from the approximate programs, with the summed bounds."""
    original = dynamics.programs["inverse_dynamics"]
    n = dynamics.robot.dof
    assignments: dict = {}
    qdd = sp.Matrix(dynamics.qdd)
    tau = sp.zeros(n, 1)
    bound = [[0.0] for _ in range(n)]
    for name in APPROXIMATED:  # M qdd + V + G + F (Craig 6.59)
        if name in programs:
            assignments.update(programs[name].assignments)
            out = sp.Matrix(programs[name].outputs)
            tau += out * qdd if name == "mass_matrix" else out
            for i in range(n):
                bound[i][0] += sum(programs[name].metadata["bounds"][i])
    return Program(original.name, original.inputs, tuple(assignments.items()), sp.ImmutableMatrix(tau),
                   _doc(original.doc, bound_note(tolerance, bound)), {"tolerance": tolerance, "bounds": bound}).pruned()


def approximate(dynamics, tolerance: float):
    """`dynamics` with M, V, G, F and the inverse dynamics approximate at `tolerance` (a fraction,
    0.01 for 1 %; numeric models only, else ValueError); see the module docstring."""
    forms = closed_forms(dynamics, APPROXIMATED, layout="nested", tolerance=tolerance)
    approximated = {name: _program(dynamics.programs[name], form, tolerance, registry.term(name).approximation) for name, form in forms.items()}
    if "inverse_dynamics" in dynamics.programs and "mass_matrix" in forms:
        approximated["inverse_dynamics"] = _inverse_dynamics(dynamics, approximated, tolerance)
    programs = dict(dynamics.programs)
    for name, program in approximated.items():
        if _cost(program) < _cost(programs[name]):
            programs[name] = program
    return dataclasses.replace(dynamics, programs=programs, _built={}, _undefined={})


def _cost(program: Program) -> int:
    ops = program.operations()
    return ops["mul"] + ops["add"] + ops["fn"]
