"""Shared helpers of the code exporters: safe identifiers, exact numbers, and programs as statements.

A name taken from a robot description (robot, link, joint, parameter) never reaches generated code
as it is: `identifier` turns it into a valid identifier and `Namer` makes the identifiers of one
scope unique and keeps them off a target's reserved words. `CodePrinting` is mixed into a SymPy code
printer so that floats print repr-exact (shortest text that reads back to the same double), integer
powers print as products (x*x, not pow(x, 2)), and every symbol prints under its given identifier.
`code` turns a `Program` into the pieces a template needs: input loads, statements and outputs.
"""

from __future__ import annotations

import keyword
import re
import unicodedata
import weakref
from dataclasses import dataclass
from typing import Iterable, Mapping

import sympy as sp
from sympy.printing.precedence import PRECEDENCE

from ..program import Program

__all__ = [
    "C_RESERVED",
    "PYTHON_RESERVED",
    "CPP_RESERVED",
    "MATLAB_RESERVED",
    "identifier",
    "Namer",
    "float_text",
    "CodePrinting",
    "Load",
    "Code",
    "code",
    "comment_text",
]

C_RESERVED = frozenset(
    """auto break case char const continue default do double else enum extern float for goto if inline
    int long register restrict return short signed sizeof static struct switch typedef union unsigned
    void volatile while _Bool _Complex _Imaginary bool true false NULL main errno
    sin cos tan asin acos atan atan2 sinh cosh tanh exp log log10 pow sqrt cbrt fabs floor ceil fmod
    hypot fma fmin fmax copysign round trunc""".split()
)

PYTHON_RESERVED = frozenset(keyword.kwlist) | frozenset(keyword.softkwlist) | frozenset(
    "numpy abs min max sum len range float int None True False self print object type".split()
)


# C++17 keywords and alternative tokens, the names the C++ target's code relies on (std, Eigen, the
# template parameter, the math functions it calls unqualified) on top of C's
CPP_RESERVED = C_RESERVED | frozenset(
    """alignas alignof and and_eq asm bitand bitor catch char16_t char32_t class compl concept
    const_cast constexpr decltype delete dynamic_cast explicit export friend mutable namespace new
    noexcept not not_eq nullptr operator or or_eq private protected public reinterpret_cast requires
    static_assert static_cast template this thread_local throw try typeid typename using virtual
    wchar_t xor xor_eq final override std Eigen Scalar detail abs""".split()
)

# MATLAB/Octave keywords and the functions and constants the generated files call or might shadow
MATLAB_RESERVED = frozenset(
    """break case catch classdef continue else elseif end for function global if otherwise parfor
    persistent return spmd switch try while do until unwind_protect unwind_protect_cleanup
    end_try_catch endfunction endif endfor endwhile endswitch
    ans pi eps e i j inf Inf nan NaN NA true false
    sin cos tan asin acos atan atan2 sinh cosh tanh exp log log10 sqrt abs sign power mod rem floor
    ceil round fix min max sum prod zeros ones size numel reshape isempty error nargin nargout
    varargin varargout isrow iscolumn columns rows double single""".split()
)


def identifier(text: str, fallback: str = "x") -> str:
    """`text` as a valid C and Python identifier: ASCII letters, digits and single underscores, not
    starting with a digit or an underscore (C reserves `_X` and `__`). Empty results give `fallback`."""
    ascii_text = unicodedata.normalize("NFKD", str(text)).encode("ascii", "ignore").decode("ascii")
    name = re.sub(r"[^A-Za-z0-9]+", "_", ascii_text).strip("_")
    if not name:
        name = fallback
    if name[0].isdigit():
        name = f"{fallback}_{name}"
    return name


class Namer:
    """Unique identifiers for one scope: each requested name is sanitized; a reserved word gets a
    trailing `_` (`double` -> `double_`), a name already given `_2`, `_3`, ..."""

    def __init__(self, reserved: Iterable[str] = (), fold_case: bool = False):
        self._fold = (lambda s: s.upper()) if fold_case else (lambda s: s)
        self._reserved = {self._fold(r) for r in reserved}
        self._taken: set[str] = set()
        self._given: dict[object, str] = {}

    def __call__(self, key, text: str | None = None, fallback: str = "x") -> str:
        """The identifier of `key` (asked again, the same one); `text` defaults to str(key)."""
        if key in self._given:
            return self._given[key]
        name = identifier(str(key) if text is None else text, fallback)
        if self._fold(name) in self._reserved:
            name += "_"
        base, k = name, 2
        while self._fold(name) in self._taken or self._fold(name) in self._reserved:
            name = f"{base.rstrip('_')}_{k}"
            k += 1
        self._taken.add(self._fold(name))
        self._given[key] = name
        return name


def float_text(value) -> str:
    """The shortest decimal text that reads back as the same IEEE double (repr)."""
    number = float(value)
    if number != number or number in (float("inf"), float("-inf")):
        raise ValueError(f"cannot print the non-finite number {value}")
    return repr(number)


class CodePrinting:
    """Mixin for a SymPy code printer: symbol names from a table, repr-exact floats, products for
    integer powers. The printer class must be constructed with `names=` (Symbol -> identifier)."""

    def __init__(self, settings=None, names: Mapping[sp.Symbol, str] | None = None):
        # the terms of a sum in SymPy's canonical argument order (deterministic): sorting them for
        # print took a third of the printing time
        super().__init__({"order": "none", **(settings or {})})
        self._names = dict(names or {})

    def _handle_UnevaluatedExpr(self, expr):
        return expr  # programs hold none: skip SymPy's tree walk looking for them

    def _print_Symbol(self, expr):
        try:
            return self._names[expr]
        except KeyError:
            raise KeyError(f"symbol {expr} has no identifier in this scope") from None

    def _print_Float(self, expr):
        return float_text(expr)

    def _print_Rational(self, expr):
        return float_text(expr)

    def _print_Integer(self, expr):
        value = int(expr)
        return str(value) if abs(value) < 2**31 else float_text(value)  # no int overflow in C

    def _print_Pow(self, expr):
        base, exp = expr.args
        if exp.is_Integer and exp != 0 and abs(int(exp)) <= 8:
            factor = self.parenthesize(base, PRECEDENCE["Mul"])
            if abs(int(exp)) == 1:
                return f"1.0/{factor}"
            # parenthesized: the product may stand in a denominator, a/(x*x)
            product = "(" + "*".join([factor] * abs(int(exp))) + ")"
            return product if exp > 0 else f"1.0/{product}"
        return super()._print_Pow(expr)


@dataclass(frozen=True)
class Load:
    """One input group of a function: the array's name, its size, and the scalars read from it."""

    group: str
    size: int
    loads: tuple[tuple[str, int], ...]  # (identifier, index)


@dataclass(frozen=True)
class Code:
    """A program as text pieces for a template (all identifiers sanitized, all math printed)."""

    name: str
    doc: str
    inputs: tuple[Load, ...]
    # (identifier, right-hand side, intermediates whose last use this is and that no output needs)
    statements: tuple[tuple[str, str, tuple[str, ...]], ...]
    outputs: tuple[tuple[int, int, int, str], ...]  # (row-major index, row, column, value)
    rows: int
    cols: int
    operations: dict


def _decimal(expr: sp.Expr) -> sp.Expr:
    """Every non-integer constant (1/2, sqrt(2), pi/2) as the double nearest to it, except in
    exponents, so that nothing prints as an integer division or a non-C99 constant (M_SQRT2)."""
    if expr.is_number and not expr.is_Integer:
        return sp.Float(float(sp.N(expr, 30)))
    if expr.is_Atom or not expr.args:
        return expr
    if expr.is_Pow:
        return sp.Pow(_decimal(expr.args[0]), expr.args[1])
    args = [_decimal(a) for a in expr.args]
    return expr.func(*args) if any(a is not b for a, b in zip(args, expr.args)) else expr


_DECIMALS: "weakref.WeakKeyDictionary[Program, tuple]" = weakref.WeakKeyDictionary()


def _decimals(program: Program) -> tuple[tuple[sp.Expr, ...], tuple[sp.Expr, ...]]:
    """`_decimal` of the program's assignments and outputs (row-major), once per program for all
    the code targets."""
    hit = _DECIMALS.get(program)
    if hit is None:
        hit = (tuple(_decimal(e) for _, e in program.assignments), tuple(_decimal(e) for e in program.outputs))
        _DECIMALS[program] = hit
    return hit


def code(program: Program, printer_class, reserved: Iterable[str], settings=None) -> Code:
    """Print `program` with `printer_class` (a `CodePrinting` printer): every symbol gets a unique
    identifier kept off `reserved` (input groups' array names should be in it)."""
    namer = Namer(reserved)
    names: dict[sp.Symbol, str] = {}
    for _, symbols in program.inputs:
        for s in symbols:
            names[s] = namer(s, s.name)
    for s, _ in program.assignments:
        names[s] = namer(s, s.name)
    printer = printer_class(settings, names=names)
    used: set[sp.Symbol] = set()
    for _, e in program.assignments:
        used |= e.free_symbols
    for e in program.outputs:
        used |= e.free_symbols
    loads = tuple(
        Load(group, len(symbols), tuple((names[s], i) for i, s in enumerate(symbols) if s in used))
        for group, symbols in program.inputs
    )
    last_use: dict[sp.Symbol, int] = {}
    for k, (_, e) in enumerate(program.assignments):
        for s in e.free_symbols:
            last_use[s] = k
    in_outputs = set().union(*(e.free_symbols for e in program.outputs))
    dead: list[list[str]] = [[] for _ in program.assignments]
    for s, _ in program.assignments:
        if s in last_use and s not in in_outputs:
            dead[last_use[s]].append(names[s])
    decimals, decimal_outputs = _decimals(program)
    statements = tuple((names[s], printer.doprint(e), tuple(d)) for (s, _), e, d in zip(program.assignments, decimals, dead))
    rows, cols = program.shape
    outputs = tuple(
        (r * cols + c, r, c, printer.doprint(decimal_outputs[r * cols + c])) for r in range(rows) for c in range(cols)
    )
    return Code(program.name, program.doc, loads, statements, outputs, rows, cols, program.operations())


def comment_text(text: str) -> str:
    """`text` safe inside a C block comment and a Python docstring: one line, no comment delimiter,
    no triple quote, no backslash."""
    text = " ".join(str(text).split())
    return text.replace("*/", "* /").replace("/*", "/ *").replace('"""', "'''").replace("\\", "/")
