"""Shared helpers of the code exporters: safe identifiers, exact numbers, and programs as statements.

A name taken from a robot description (robot, link, joint, parameter) never reaches generated code
as it is: `identifier` turns it into a valid identifier and `Namer` makes the identifiers of one
scope unique and keeps them off a target's reserved words. `CodePrinting` is mixed into a SymPy code
printer so that floats print repr-exact (shortest text that reads back to the same double), integer
powers print as products (x*x, not pow(x, 2)), and every symbol prints under its given identifier;
it prints the programs' straight-line subset itself, as SymPy's printer would, byte for byte.
`code` turns a `Program` into the pieces a template needs: input loads, statements and outputs
(what does not depend on the target, `_analysis`, once per program).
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

from ..programs.program import Program

__all__ = [
    "C_RESERVED",
    "PYTHON_RESERVED",
    "CPP_RESERVED",
    "MATLAB_RESERVED",
    "identifier",
    "Namer",
    "float_text",
    "negative_number",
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


def negative_number(number) -> bool:
    """`number < 0` for a SymPy number without the assumptions system (which deduces every fact
    of each new Float the first time it is asked one)."""
    if number.is_Float:
        sign, mantissa = number._mpf_[:2]
        return sign == 1 and mantissa != 0
    if number.is_Rational:
        return number.p < 0
    return bool(number.is_extended_negative)


class _Unsupported(Exception):
    """An expression outside the straight-line subset `CodePrinting.doprint` prints itself."""


_ATOM, _FUNC, _POW, _MUL, _ADD = (PRECEDENCE[k] for k in ("Atom", "Func", "Pow", "Mul", "Add"))
_UNARY = 0.5 * (_POW + _MUL)  # SymPy's weight of a unary minus in C-like printers
# one-argument functions printed from a template (the printer's own text of f(placeholder))
_TEMPLATED = (sp.sin, sp.cos, sp.tan, sp.asin, sp.acos, sp.atan, sp.sinh, sp.cosh, sp.tanh, sp.exp, sp.log,
              sp.sign, sp.Abs)
_PLACEHOLDERS = (sp.Symbol("symdyn_placeholder_a"), sp.Symbol("symdyn_placeholder_b"))
_TEMPLATES: dict[tuple, tuple[str, ...] | None] = {}


class CodePrinting:
    """Mixin for a SymPy code printer: symbol names from a table, repr-exact floats, products for
    integer powers. The printer class must be constructed with `names=` (Symbol -> identifier).

    `doprint` prints the straight-line subset the programs hold (sums, products, integer powers,
    the elementary functions of `_TEMPLATED`, floats, integers, symbols) by itself, with the rules of
    SymPy's `StrPrinter._print_Add` and `CodePrinter._print_Mul` (the elementwise MATLAB printer:
    `OctaveCodePrinter._print_Mul`) and the precedences of `sympy.printing.precedence`, so its text
    is SymPy's byte for byte without SymPy building the intermediate expressions its printers build
    (`-c*x`, `x**k`) that took most of the printing time; anything else goes to SymPy's printer."""

    elementwise = False  # MATLAB: .* ./ between non-numbers

    def __init__(self, settings=None, names: Mapping[sp.Symbol, str] | None = None):
        # the terms of a sum in SymPy's canonical argument order (deterministic): sorting them for
        # print took a third of the printing time
        super().__init__({"order": "none", **(settings or {})})
        self._names = dict(names or {})
        self._templates_key = (type(self), repr(sorted(self._settings.items(), key=lambda item: item[0])))

    def doprint(self, expr, assign_to=None):
        if (assign_to is None and isinstance(expr, sp.Basic) and self._settings.get("human", True)
                and self._settings.get("order") == "none"):
            try:
                return self._text(expr)
            except _Unsupported:
                pass
        return super().doprint(expr, assign_to)

    def _template(self, function: type) -> tuple[str, ...] | None:
        """The printer's text of `function(a)` split around `a`, if that text holds for any `a`
        (checked on a sum, a negation and a product), else None."""
        key = (*self._templates_key, function)  # the printer's settings may name the functions
        if key not in _TEMPLATES:
            a, b = _PLACEHOLDERS
            probe = type(self)(dict(self._settings), names={a: a.name, b: b.name})
            parts = tuple(super(CodePrinting, probe).doprint(function(a)).split(a.name))
            sympy = super(CodePrinting, probe).doprint
            fits = all(sympy(function(arg, evaluate=False)) == sympy(arg).join(parts) for arg in (a + b, -a, a * b))
            _TEMPLATES[key] = parts if len(parts) > 1 and fits else None
        return _TEMPLATES[key]

    def _precedence(self, expr) -> float:
        """`sympy.printing.precedence.precedence` on the subset."""
        if expr.is_Add:
            return _ADD
        if expr.is_Mul:
            first = expr.args[0]
            return _ADD if first.is_Number and negative_number(first) else _MUL
        if expr.is_Pow:
            return _POW
        if expr.is_Number:
            if negative_number(expr):
                return _ADD
            return _MUL if expr.is_Rational and not expr.is_Integer else _ATOM
        if expr.is_Function:
            return _FUNC
        return _ATOM

    def _wrapped(self, expr, level) -> str:
        """`parenthesize(expr, level)`."""
        text = self._text(expr)
        return f"({text})" if self._precedence(expr) <= level else text

    def _text(self, expr) -> str:
        if expr.is_Symbol:
            try:
                return self._names[expr]
            except KeyError:
                raise _Unsupported from None
        if expr.is_Add:
            out = []
            for term in expr.args:
                text = self._text(term)
                if text.startswith("-"):
                    out += ["-", text[1:]]
                else:
                    out += ["+", text]
            return ("" if out[0] == "+" else "-") + " ".join(out[1:])
        if expr.is_Mul:
            return self._product(expr)
        if expr.is_Pow:
            base, exp = expr.args
            if not exp.is_Integer:
                raise _Unsupported
            return self._power(base, int(exp))
        if expr.is_Float:
            return float_text(expr)
        if expr.is_Integer:
            value = int(expr)
            return str(value) if abs(value) < 2**31 else float_text(value)
        if expr.is_Function and isinstance(expr, _TEMPLATED) and len(expr.args) == 1:
            parts = self._template(type(expr))
            if parts is not None:
                return self._text(expr.args[0]).join(parts)
        raise _Unsupported

    def _power(self, base, exp: int) -> str:
        """`_print_Pow` of base**exp, 1 <= |exp| <= 8."""
        if exp == 0 or abs(exp) > 8 or base.is_Number:
            raise _Unsupported
        times, over = (".*", "1.0./") if self.elementwise else ("*", "1.0/")
        factor = self._wrapped(base, _MUL)
        if abs(exp) == 1:
            return f"{over}{factor}"
        product = "(" + times.join([factor] * abs(exp)) + ")"
        return product if exp > 0 else f"{over}{product}"

    def _product(self, expr) -> str:
        """`CodePrinter._print_Mul` (elementwise: `OctaveCodePrinter._print_Mul`) with order none."""
        args = expr.args
        first = args[0]
        level = self._precedence(expr)
        sign = ""
        if first.is_Number and negative_number(first):
            if not (first.is_Integer or first.is_Float):
                raise _Unsupported
            # SymPy prints _keep_coeff(-c, rest): rest alone for c = -1 (not -1.0), else -c first
            sign, coefficient, rest = "-", -first, args[1:]
            args = rest if coefficient is sp.S.One else (coefficient, *rest)
        # (text, precedence, is a number) of the numerator's and the denominator's factors
        above: list[tuple[str, float, bool]] = []
        below: list[tuple[str, float, bool]] = []
        for item in args:
            if item.is_Pow and item.exp.is_Rational and item.exp.p < 0:
                base, exp = item.args
                if not exp.is_Integer or base.is_Mul:
                    raise _Unsupported
                if exp == -1:
                    below.append((self._text(base), self._precedence(base), base.is_Number))
                else:
                    below.append((self._power(base, -int(exp)), _POW, False))
            else:
                if item.is_Rational and not item.is_Integer:
                    raise _Unsupported
                above.append((self._text(item), self._precedence(item), item.is_Number))
        above = above or [("1", _ATOM, True)]

        def wrap(factor, level):
            text, precedence, _ = factor
            return f"({text})" if precedence <= level else text

        if not self.elementwise:
            if len(above) == 1 and sign == "-":
                numerator = wrap(above[0], _UNARY)
            else:
                numerator = "*".join(wrap(f, level) for f in above)
            if not below:
                return sign + numerator
            if len(below) == 1:
                return sign + numerator + "/" + wrap(below[0], level)
            return sign + numerator + "/(" + "*".join(wrap(f, level) for f in below) + ")"

        def join(factors):
            text = wrap(factors[0], level)
            for previous, factor in zip(factors, factors[1:]):
                text += ("*" if previous[2] else ".*") + wrap(factor, level)
            return text

        if not below:
            return sign + join(above)
        if len(below) == 1:
            return sign + join(above) + ("/" if below[0][2] else "./") + wrap(below[0], level)
        return sign + join(above) + ("/" if all(f[2] for f in below) else "./") + "(" + join(below) + ")"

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
            times, over = (".*", "1.0./") if self.elementwise else ("*", "1.0/")
            factor = self.parenthesize(base, PRECEDENCE["Mul"])
            if abs(int(exp)) == 1:
                return f"{over}{factor}"
            # parenthesized: the product may stand in a denominator, a/(x*x)
            product = "(" + times.join([factor] * abs(int(exp))) + ")"
            return product if exp > 0 else f"{over}{product}"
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
    return _decimal_numeric(expr)[0]


def _decimal_numeric(expr: sp.Expr) -> tuple[sp.Expr, bool]:
    """(`_decimal` of `expr`, whether `expr` is a number): one pass from the leaves, a number's
    `is_number` not asked again at every level above it. Floats stay as they are (they print as
    the same double)."""
    if expr.is_Atom or not expr.args:
        if expr.is_Integer or (expr.is_Float and expr._prec <= 53):
            return expr, True
        if expr.is_number:
            return sp.Float(float(sp.N(expr, 30))), True
        return expr, False
    if expr.is_Pow:
        base, numeric = _decimal_numeric(expr.args[0])
        if numeric and expr.args[1].is_number:
            return sp.Float(float(sp.N(expr, 30))), True
        return (expr if base is expr.args[0] else sp.Pow(base, expr.args[1])), False
    pairs = [_decimal_numeric(a) for a in expr.args]
    if all(numeric for _, numeric in pairs) and expr.is_number:
        return sp.Float(float(sp.N(expr, 30))), True
    args = [a for a, _ in pairs]
    return (expr.func(*args) if any(a is not b for a, b in zip(args, expr.args)) else expr), False


@dataclass(frozen=True)
class _Analysis:
    """What `code` needs of a program whatever the target: the `_decimal` right-hand sides and
    outputs (row-major), the input symbols used, and per assignment the intermediates whose last
    use it is and that no output needs."""

    decimals: tuple[sp.Expr, ...]
    outputs: tuple[sp.Expr, ...]
    used: frozenset
    dead: tuple[tuple[sp.Symbol, ...], ...]


_ANALYSES: "weakref.WeakKeyDictionary[Program, _Analysis]" = weakref.WeakKeyDictionary()


def _analysis(program: Program) -> _Analysis:
    """`_Analysis` of `program`, once per program for all the code targets."""
    hit = _ANALYSES.get(program)
    if hit is not None:
        return hit
    used: set[sp.Symbol] = set()
    last_use: dict[sp.Symbol, int] = {}
    for k, (_, e) in enumerate(program.assignments):
        symbols = e.free_symbols
        used |= symbols
        for s in symbols:
            last_use[s] = k
    in_outputs = set().union(*(e.free_symbols for e in program.outputs))
    used |= in_outputs
    dead: list[list[sp.Symbol]] = [[] for _ in program.assignments]
    for s, _ in program.assignments:
        if s in last_use and s not in in_outputs:
            dead[last_use[s]].append(s)
    hit = _Analysis(tuple(_decimal(e) for _, e in program.assignments), tuple(_decimal(e) for e in program.outputs),
                    frozenset(used), tuple(tuple(d) for d in dead))
    _ANALYSES[program] = hit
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
    analysis = _analysis(program)
    loads = tuple(
        Load(group, len(symbols), tuple((names[s], i) for i, s in enumerate(symbols) if s in analysis.used))
        for group, symbols in program.inputs
    )
    statements = tuple((names[s], printer.doprint(e), tuple(names[x] for x in d))
                       for (s, _), e, d in zip(program.assignments, analysis.decimals, analysis.dead))
    rows, cols = program.shape
    outputs = tuple(
        (r * cols + c, r, c, printer.doprint(analysis.outputs[r * cols + c])) for r in range(rows) for c in range(cols)
    )
    return Code(program.name, program.doc, loads, statements, outputs, rows, cols, program.operations())


def comment_text(text: str) -> str:
    """`text` safe inside a C block comment and a Python docstring: one line, no comment delimiter,
    no triple quote, no backslash."""
    text = " ".join(str(text).split())
    return text.replace("*/", "* /").replace("/*", "/ *").replace('"""', "'''").replace("\\", "/")
