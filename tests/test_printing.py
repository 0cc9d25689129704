"""The code targets' own printing of the straight-line subset (`CodePrinting.doprint`) against
SymPy's printers, which it must match byte for byte."""

from __future__ import annotations

import pytest
import sympy as sp

import symdyn
from symdyn.export.c import CPrinter
from symdyn.export.cpp import CppPrinter
from symdyn.export.matlab import MatlabPrinter
from symdyn.export.numpy_code import NumPyCodePrinter
from symdyn.export.printing import CodePrinting, _Unsupported, _analysis

PRINTERS = (CPrinter, CppPrinter, MatlabPrinter, NumPyCodePrinter)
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
    # outside the subset: SymPy's printer prints these
    x**9, x ** F(0.5), sp.sqrt(x), sp.Rational(1, 3) * x, sp.pi * x,
]


def _sympy(printer, expr) -> str:
    return super(CodePrinting, printer).doprint(expr)


@pytest.mark.parametrize("printer_class", PRINTERS, ids=lambda c: c.__name__)
def test_own_printing_is_sympys(printer_class):
    printer = printer_class(None, names={s: s.name for s in (x, y, z, w)})
    for expr in CORPUS:
        assert printer.doprint(expr) == _sympy(printer, expr), expr


def test_programs_print_without_sympys_printers():
    """Every assignment and output of a derivation is in the subset (none falls back to SymPy's
    printers, which took most of the generation time) and prints as SymPy prints it."""
    dynamics = symdyn.derive(symdyn.robots.load("planar2r"))
    for printer_class in PRINTERS:
        for program in dynamics.programs.values():
            names = {s: s.name for s in program.input_symbols()} | {s: s.name for s, _ in program.assignments}
            printer = printer_class(None, names=names)
            analysis = _analysis(program)
            for expr in analysis.decimals + analysis.outputs:
                try:
                    text = printer._text(expr)
                except _Unsupported:  # pragma: no cover - the failure below names it
                    pytest.fail(f"{printer_class.__name__} falls back to SymPy for {expr}")
                assert text == _sympy(printer, expr), expr
