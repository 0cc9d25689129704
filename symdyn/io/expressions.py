"""Safe arithmetic expressions for description files: a small recursive-descent parser.

File content is never handed to `eval`, `sympify` or `ast`. The grammar allows numbers, declared
names, `pi`, the four operations, integer powers, parentheses, unary signs and `sqrt`, `sin`, `cos`:

    expression := term (("+" | "-") term)*
    term       := factor (("*" | "/") factor)*
    factor     := ("+" | "-") factor | power
    power      := atom ["**" exponent]              exponent := ["+" | "-"] INTEGER, |n| <= 8
    atom       := NUMBER | NAME | FUNCTION "(" expression ")" | "(" expression ")"

`-x**2` is `-(x**2)` as in Python. Integer literals stay exact (SymPy Integers); decimal literals
become Floats. Text longer than `MAX_LENGTH` characters or nested deeper than `MAX_DEPTH` is rejected.

Exact arithmetic must not run away (`((9**8)**8)**8...` would otherwise compute a number with
billions of digits). Before a power is taken, |n| * log10|a| is estimated for every number `a` in
the base (numerator and denominator of a rational); after every operation every number in the result
is checked: integers, numerators and denominators of at most about `MAX_RESULT_DIGITS` digits,
Floats within about 1e-300 <= |x| <= 1e300 (or zero). Powers of powers may not exceed exponent `MAX_POWER`
(SymPy multiplies exponents: `(x**8)**8` is `x**64`). Sums and products are bounded by the text's
length as well, but are checked the same way.
"""

from __future__ import annotations

import math
import re
from typing import Mapping

import sympy as sp

from ..model.robot import ModelError

__all__ = ["parse_expression", "FUNCTIONS", "CONSTANTS", "MAX_LENGTH", "MAX_DEPTH", "MAX_EXPONENT", "MAX_RESULT_DIGITS", "MAX_POWER"]

MAX_LENGTH = 1000
MAX_DEPTH = 40
MAX_EXPONENT = 8
MAX_DIGITS = 40
MAX_RESULT_DIGITS = 300
MAX_POWER = MAX_EXPONENT**2
_LOG10_2 = math.log10(2)

FUNCTIONS = {"sqrt": sp.sqrt, "sin": sp.sin, "cos": sp.cos}
CONSTANTS = {"pi": sp.pi}

_TOKEN = re.compile(
    r"\s*(?:"
    r"(?P<number>(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?)"
    r"|(?P<name>[A-Za-z_][A-Za-z0-9_]*)"
    r"|(?P<op>\*\*|[-+*/(),])"
    r")"
)


def parse_expression(text: str, names: Mapping[str, sp.Expr] | None = None, where: str = "") -> sp.Expr:
    """The SymPy expression `text` denotes; `names` maps the declared parameter names to their
    symbols or values. Anything else raises `ModelError(where, ...)`."""
    if not isinstance(text, str):
        raise ModelError(where, f"expected an expression string, got {type(text).__name__}")
    if len(text) > MAX_LENGTH:
        raise ModelError(where, f"expression longer than {MAX_LENGTH} characters")
    tokens = _tokens(text)
    if not tokens:
        raise ModelError(where, "empty expression")
    parser = _Parser(tokens, dict(names or {}), where)
    value = parser.expression(0)
    parser.expect_end()
    if value.has(sp.zoo, sp.nan, sp.oo, -sp.oo):
        raise ModelError(where, f"{text.strip()!r} is not finite (division by zero?)")
    return value


def _tokens(text: str) -> list[tuple[str, str, int]]:
    """(kind, text, 1-based position) tokens; a character outside the grammar becomes a "bad"
    token, reported when the parser reaches it (so `__import__(...)` fails on the name first)."""
    out, position = [], 0
    stripped = text.rstrip()
    while position < len(stripped):
        match = _TOKEN.match(stripped, position)
        if match is None or match.end() == position:
            start = len(stripped) - len(stripped[position:].lstrip())
            out.append(("bad", stripped[start], start + 1))
            break
        kind = match.lastgroup
        out.append((kind, match.group(kind), match.start(kind) + 1))
        position = match.end()
    return out


class _Parser:
    def __init__(self, tokens, names, where):
        self.tokens = tokens
        self.names = names
        self.where = where
        self.index = 0

    # -- token helpers -------------------------------------------------------------------------
    def peek(self):
        return self.tokens[self.index] if self.index < len(self.tokens) else (None, None, None)

    def take(self):
        token = self.peek()
        if token[0] == "bad":
            hint = " (use ** for powers)" if token[1] == "^" else ""
            self.fail(f"unexpected character {token[1]!r} at position {token[2]}{hint}")
        self.index += 1
        return token

    def fail(self, problem: str):
        raise ModelError(self.where, problem)

    def expect(self, op: str):
        kind, value, pos = self.take()
        if kind != "op" or value != op:
            found = "the end" if kind is None else repr(value)
            self.fail(f"expected {op!r} but found {found}" + (f" at position {pos}" if pos else ""))

    def expect_end(self):
        kind, value, pos = self.peek()
        if kind == "bad":
            self.take()
        if kind is not None:
            self.fail(f"unexpected {value!r} at position {pos}")

    def nest(self, depth: int) -> int:
        if depth >= MAX_DEPTH:
            self.fail(f"expression nested deeper than {MAX_DEPTH} levels")
        return depth + 1

    # -- size of results (see the module docstring) -------------------------------------------
    def check_power(self, base: sp.Expr, n: int, pos: int) -> None:
        """Refuse `base**n` before SymPy computes it if a number in it would grow too large."""
        digits = max((abs(n) * _digits(a) for a in base.atoms(sp.Number)), default=0)
        if digits > MAX_RESULT_DIGITS:
            self.fail(f"the power at position {pos} would give a number of about {digits:.0f} digits (at most {MAX_RESULT_DIGITS} allowed)")
        if any(p.exp.is_Rational and abs(p.exp * n) > MAX_POWER for p in base.atoms(sp.Pow)):
            self.fail(f"the power at position {pos} would give an exponent above {MAX_POWER}")

    def bounded(self, value: sp.Expr) -> sp.Expr:
        """`value`, if every number in it has at most `MAX_RESULT_DIGITS` digits (and Floats lie
        within 1e-300 <= |x| <= 1e300 or are zero)."""
        for a in value.atoms(sp.Number):
            if _digits(a) > MAX_RESULT_DIGITS:
                self.fail(f"a number larger than about 1e{MAX_RESULT_DIGITS} or smaller than 1e-{MAX_RESULT_DIGITS} (refused)")
        return value

    # -- grammar ---------------------------------------------------------------------------------
    def expression(self, depth):
        depth = self.nest(depth)
        value = self.term(depth)
        while self.peek()[:2] in (("op", "+"), ("op", "-")):
            op = self.take()[1]
            rhs = self.term(depth)
            value = self.bounded(value + rhs if op == "+" else value - rhs)
        return value

    def term(self, depth):
        value = self.factor(depth)
        while self.peek()[:2] in (("op", "*"), ("op", "/")):
            op = self.take()[1]
            rhs = self.factor(depth)
            if op == "/" and rhs == 0:
                self.fail("division by zero")
            value = self.bounded(value * rhs if op == "*" else value / rhs)
        return value

    def factor(self, depth):
        if self.peek()[:2] in (("op", "+"), ("op", "-")):
            op = self.take()[1]
            value = self.factor(self.nest(depth))
            return -value if op == "-" else value
        return self.power(depth)

    def power(self, depth):
        base = self.atom(depth)
        if self.peek()[:2] == ("op", "**"):
            self.take()
            sign = 1
            if self.peek()[:2] in (("op", "+"), ("op", "-")):
                sign = -1 if self.take()[1] == "-" else 1
            kind, value, pos = self.take()
            if kind != "number" or not value.isdigit() or int(value) > MAX_EXPONENT:
                self.fail(f"exponents must be integers from -{MAX_EXPONENT} to {MAX_EXPONENT}" + (f" (position {pos})" if pos else ""))
            if base == 0 and sign < 0:
                self.fail("division by zero")
            n = sign * int(value)
            self.check_power(base, n, pos)
            return self.bounded(base**n)
        return base

    def atom(self, depth):
        kind, value, pos = self.take()
        if kind == "number":
            return _number(value, self)
        if kind == "name":
            if value in FUNCTIONS:
                self.expect("(")
                argument = self.expression(depth)
                self.expect(")")
                return self.bounded(FUNCTIONS[value](argument))
            if value in CONSTANTS:
                return CONSTANTS[value]
            if value in self.names:
                return self.names[value]
            self.fail(f"unknown name {value!r}" + (f" (declared: {', '.join(sorted(self.names))})" if self.names else " (no parameters declared)"))
        if kind == "op" and value == "(":
            inner = self.expression(depth)
            self.expect(")")
            return inner
        self.fail("unexpected end of expression" if kind is None else f"unexpected {value!r} at position {pos}")


def _digits(a: sp.Number) -> float:
    """Decimal digits of a SymPy number: of the larger of numerator and denominator for a rational,
    |log10 |x|| for a Float (so tiny and huge Floats both count as long); 0 for zero."""
    if isinstance(a, sp.Float):
        _, mantissa, exponent, bits = a._mpf_
        return abs(exponent + bits) * _LOG10_2 if mantissa else 0.0
    if isinstance(a, sp.Rational):
        return max(abs(a.p).bit_length(), a.q.bit_length()) * _LOG10_2
    return 0.0


def _number(text: str, parser: _Parser) -> sp.Expr:
    digits = len(text.replace(".", ""))
    if digits > MAX_DIGITS:
        parser.fail(f"number {text[:20]}... has more than {MAX_DIGITS} digits")
    if text.isdigit():
        return sp.Integer(int(text))
    value = float(text)
    if not math.isfinite(value):
        parser.fail(f"number {text!r} is not finite")
    return parser.bounded(sp.Float(value))
