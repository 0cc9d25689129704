"""LaTeX export: the dynamic equation as a person would write it, entry by entry, with line breaks.

    tau = M(q) qdd + V(q, qd) + G(q) + F(qd)                                   (Craig 6.59)

Every entry comes from its closed form (`symdyn.closed_forms.simplify`), in textbook notation: `q_i` or
`\\theta_i`, `\\dot{q}_i`, the abbreviations `s_2`, `c_{23}` defined once, parameters as `m_1`,
`I_{xx,1}`, `c_{x,1}` (symbols stay ASCII inside symdyn; `latex_name` maps them at print time),
numbers rounded to `digits` significant digits, the upper triangle of M only. A term whose closed form
is too long to read (more than `max_ops` operations) is printed as its straight-line program: a table
of intermediate variables (the "customized Newton-Euler" presentation). The derivatives dtau/dq,
dtau/dqd (and dqdd/dx) are printed only in closed form, entry by entry as \\partial\\tau_i /
\\partial q_j, where it is short (`DERIVATIVE_OPS`, decided early from M, V and G: the 2R arm's), and
left out elsewhere.

Long entries are broken by symdyn itself (LaTeX cannot: `equation` overflows, `breqn` fails on long
products): `Typesetter` prints an expression into text pieces with estimated widths and break
points before every `+` and `-` of a sum, at any depth of parentheses (products of sums break inside
their parentheses, sized with `\\bigl(`..`\\bigr)` so that a line may end between them), and fills
lines greedily, preferring the shallowest break. Lines go into `align*`. The line budget `width` is
in estimated points at 10 pt (the estimates run about 10 % wide): the default, 340, keeps every line
inside a default `article`'s 345 pt at 10, 11 and 12 pt, so the fragments fit any A4 or letter page
with normal margins.

`export` returns the files as text (it never writes): a standalone report and fragments for
`\\input{}`; the model's tables are those of `symdyn.closed_forms.tables`. `symdyn.export.pdf.compile_pdf` runs
pdflatex on a written report. Text from a robot description (robot, link and joint names) passes
through `escape`, so no name can inject TeX.
"""

from __future__ import annotations

import fractions
import functools
import re
from dataclasses import dataclass
from typing import Iterable, Sequence

import mpmath
import sympy as sp

from ..dynamics import registry
from ..closed_forms import tables
from ..model.robot import natural_sorted, to_sympy
from ..closed_forms.simplify import ClosedForm, closed_forms, round_up
from .context import floating_note
from .templating import render

__all__ = ["LATEX_TERMS", "Typesetter", "escape", "latex_name", "export"]

# the derivatives (`symdyn.algorithms.derivatives`) are printed only where their closed form fits
# `max_ops` (the 2R arm's dtau/dq, dtau/dqd); elsewhere left out (their programs run to pages)
DERIVATIVES = registry.DERIVATIVE_TERMS
DERIVATIVE_OPS = 1000  # their budget (at most `max_ops`): n x 2n entries, about a page
LATEX_TERMS = registry.CLOSED_FORM_TERMS + DERIVATIVES

# term -> (letter, what it is (plain text), how the equation writes it (math))
LETTERS = {t.name: (t.tex, t.title, t.argument) for t in registry.REGISTRY}


# -- text ---------------------------------------------------------------------------------------

_ESCAPES = {
    "\\": r"\textbackslash{}",
    "{": r"\{",
    "}": r"\}",
    "_": r"\_",
    "#": r"\#",
    "%": r"\%",
    "&": r"\&",
    "$": r"\$",
    "~": r"\textasciitilde{}",
    "^": r"\textasciicircum{}",
    "<": r"\textless{}",
    ">": r"\textgreater{}",
    "|": r"\textbar{}",
}


def escape(text: str, breaks: bool = True) -> str:
    """`text` as literal LaTeX text: the ten special characters (and `<`, `>`, `|`) escaped, control
    characters as spaces, characters pdflatex cannot typeset without packages (outside Latin-1) as
    `?`, and, with `breaks`, a break point after `_`, `-`, `.`, `/` and every 16 characters of a
    long word."""
    out = []
    run = 0
    for ch in str(text):
        if ch.isspace() or ord(ch) < 32 or ord(ch) == 127:
            out.append(" ")
            run = 0
            continue
        if ord(ch) > 255:
            ch = "?"
        out.append(_ESCAPES.get(ch, ch))
        run += 1
        if breaks and (ch in "_-./" or run >= 16):
            out.append(r"\allowbreak{}")
            run = 0
    return "".join(out).strip()


_INDEXED = [
    (re.compile(r"^I(xx|yy|zz|xy|yz|xz)(\d+)$"), lambda m: (f"I_{{{m[1]},{m[2]}}}", 6 + 4.2 * (len(m[2]) + 3))),
    (re.compile(r"^c([xyz])(\d+)$"), lambda m: (f"c_{{{m[1]},{m[2]}}}", 5 + 4.2 * (len(m[2]) + 2))),
    (re.compile(r"^p([xyz])(\d+)$"), lambda m: (f"p_{{{m[1]},{m[2]}}}", 5 + 4.2 * (len(m[2]) + 2))),
    (re.compile(r"^f([vc])(\d+)$"), lambda m: (f"f_{{{m[1]},{m[2]}}}", 6 + 4.2 * (len(m[2]) + 2))),
    (re.compile(r"^Jm(\d+)$"), lambda m: (f"J_{{m,{m[1]}}}", 7 + 4.2 * (len(m[1]) + 2))),
    (re.compile(r"^f_tip(\d+)$"), lambda m: (f"f_{{\\mathrm{{tip}},{m[1]}}}", 6 + 4.2 * (len(m[1]) + 4))),
    (re.compile(r"^([sc])(\d)(\d+)$"), lambda m: (f"{m[1]}_{{{m[2]}{m[3]}}}", 5 + 4.2 * (1 + len(m[3])))),
    (re.compile(r"^([sc])(\d+(?:_\d+)+)$"), lambda m: (f"{m[1]}_{{{m[2].replace('_', ',')}}}", 5 + 4.2 * len(m[2]))),
]


_LETTER_WIDTH = {"c": 5.0, "p": 5.0, "J": 7.0}  # estimated glyph widths (pt); others 6


def _printed_width(latex: str) -> float:
    """The estimated width of a parameter's printed name `x_{sub}` or `\\mathrm{xy}_{sub}`: the
    letters, then 4.2 pt per subscript character."""
    m = re.match(r"^(?:\\mathrm\{(\w+)\}|(\w))_\{(.*)\}$", latex)
    if not m:
        return 5.5 * len(latex)
    base = 5.5 * len(m[1]) if m[1] else _LETTER_WIDTH.get(m[2], 6.0)
    return base + 4.2 * len(re.sub(r"\\mathrm\{(\w+)\}", r"\1", m[3]))


def latex_name(name: str, angle: str = "q") -> tuple[str, float]:
    """The LaTeX of a symdyn symbol name and its estimated width in points (10 pt): a parameter's
    printed name from its metadata (`symdyn.model.parameters`), else by the name:
    q1 -> q_{1} (or \\theta_{1}), qd1 -> \\dot{q}_{1}, qdd1 -> \\ddot{q}_{1}, theta2 -> \\theta_{m,2} (an
    elastic joint's motor angle; thetad2, thetadd2 dotted), m1 -> m_{1},
    cx1 -> c_{x,1}, Ixx1 -> I_{xx,1}, fv1 -> f_{v,1}, Jm1 -> J_{m,1}, f_tip1 -> f_{\\mathrm{tip},1},
    c23 -> c_{23}, s10_11 -> s_{10,11}, x12 -> x_{12}; other names upright and escaped."""
    from ..model.parameters import metadata

    meta = metadata(name)
    if meta is not None and meta.latex is not None:
        return meta.latex, _printed_width(meta.latex)
    base = "q" if angle == "q" else "\\theta"
    m = re.match(r"^(q|qd|qdd)(\d+)$", name)
    if m:
        kind, index = m.groups()
        accent = {"q": "{}", "qd": "\\dot{{{}}}", "qdd": "\\ddot{{{}}}"}[kind].format(base)
        return f"{accent}_{{{index}}}", 6 + 4.2 * len(index)
    m = re.match(r"^(theta|thetad|thetadd)(\d+)$", name)  # an elastic joint's motor angle (`symdyn.algorithms.elastic`)
    if m:
        kind, index = m.groups()
        accent = {"theta": "\\theta", "thetad": "\\dot{\\theta}", "thetadd": "\\ddot{\\theta}"}[kind]
        return f"{accent}_{{m,{index}}}", 8 + 4.2 * len(index)
    for pattern, make in _INDEXED:
        m = pattern.match(name)
        if m:
            return make(m)
    m = re.match(r"^([A-Za-z])(\d+)$", name)
    if m:
        return f"{m[1]}_{{{m[2]}}}", 6 + 4.2 * len(m[2])
    if re.match(r"^[A-Za-z]$", name):
        return name, 6.0
    m = re.match(r"^([A-Za-z][A-Za-z_]*?)_?(\d+)$", name)
    if m:
        return f"\\mathrm{{{escape(m[1], breaks=False)}}}_{{{m[2]}}}", 5.5 * len(m[1]) + 4.2 * len(m[2])
    return f"\\mathrm{{{escape(name, breaks=False)}}}", 5.5 * len(name)


# -- the typesetter -----------------------------------------------------------------------------


@dataclass(frozen=True)
class _Text:
    text: str
    width: float


@dataclass(frozen=True)
class _Break:
    """A place where a line may end, `depth` parentheses deep: `op` starts the next line when it
    does; otherwise `inline` stays (the same operator, or nothing for a product)."""

    depth: int
    op: str
    inline: str | None = None

    @property
    def text(self) -> str:
        return self.op if self.inline is None else self.inline


_OP_WIDTH = 13.0  # a binary operator with its spaces
_PARAMETER_ORDER = {"m": 0, "I": 1, "c": 2, "f": 3, "J": 4, "g": 6}  # m_2 l_1 l_2 c_2 g, as Craig writes
_OPEN = {0: ("(", ")"), 1: ("\\bigl(", "\\bigr)"), 2: ("\\Bigl(", "\\Bigr)")}


class Typesetter:
    """Prints closed forms in textbook notation and breaks long ones across lines.

    Factors of a product are ordered parameters (masses first), then the abbreviations in `trig`,
    then the velocities in `motion`; floats get `digits` significant digits; `width` is the line
    budget in estimated points."""

    def __init__(self, *, digits: int = 4, angle: str = "q", trig: Iterable[sp.Symbol] = (), motion: Iterable[sp.Symbol] = (), width: float = 340.0):
        if angle not in ("q", "theta"):
            raise ValueError("angle is 'q' or 'theta'")
        self.digits = digits
        self.angle = angle
        self.width = width
        self.trig = set(trig)
        self.motion = set(motion)
        self._names: dict[str, tuple[str, float]] = {}

    # names and numbers
    def name(self, symbol: sp.Symbol) -> tuple[str, float]:
        if symbol.name not in self._names:
            self._names[symbol.name] = latex_name(symbol.name, self.angle)
        return self._names[symbol.name]

    def number(self, value: sp.Expr) -> tuple[str, float]:
        """|value| as LaTeX: integers exact, rationals as fractions, floats to `digits` digits."""
        value = abs(value)
        if value.is_Integer:
            return str(value), 5.0 * len(str(value))
        if value.is_Rational:
            p, q = str(value.p), str(value.q)
            return f"\\frac{{{p}}}{{{q}}}", 3.6 * max(len(p), len(q)) + 2
        return self.decimal(float(value), self.digits)

    def bound(self, value: float) -> tuple[str, float]:
        """An error bound rounded up to 2 significant digits, so that it stays a bound."""
        return self.decimal(round_up(value, 2), 2)

    @staticmethod
    def decimal(value: float, digits: int) -> tuple[str, float]:
        text = f"{value:.{digits}g}"
        if "e" in text:
            mantissa, exponent = text.split("e")
            exponent = str(int(exponent))
            latex = f"{mantissa} \\cdot 10^{{{exponent}}}" if mantissa != "1" else f"10^{{{exponent}}}"
            return latex, 5.0 * len(mantissa) + 20 + 3.6 * len(exponent)
        return text, 5.0 * len(text)

    def _rank(self, factor: sp.Expr) -> tuple:
        if factor.is_Symbol:
            group = 1 if factor in self.trig else 2 if factor in self.motion else 0
            return (group, _PARAMETER_ORDER.get(factor.name.rstrip("0123456789")[:1], 5), _natural(factor.name))
        if factor.is_Pow and factor.base.is_Symbol:
            return self._rank(factor.base)
        if factor.is_Function:
            return (3, 0, ())
        return (4, 0, ())

    # pieces
    def pieces(self, expr, depth: int = 0) -> list:
        """`expr` as a list of `_Text` and `_Break` (a leading minus included). A tuple is the
        reading layout's items (`symdyn.closed_forms.simplify.ClosedForm.items`), printed in their order: terms,
        and (factor, terms) groups as factor (terms)."""
        if isinstance(expr, tuple):
            terms = expr
        else:
            expr = sp.sympify(expr)
            terms = expr.as_ordered_terms() if expr.is_Add else None
        if terms is not None:
            out: list = []
            for k, term in enumerate(terms):
                if isinstance(term, tuple):
                    factor, inner = term
                    negative = False
                    opening, closing = _OPEN[1]
                    body = self._term(factor, depth) + [_Text(opening, 5.0)] + self.pieces(inner, depth + 1) + [_Text(closing, 5.0)]
                else:
                    negative = _negative(term)
                    body = self._term(term, depth, negative)
                if k == 0:
                    out += ([_Text("-", 8.0)] if negative else []) + body
                else:
                    out += [_Break(depth, "-" if negative else "+")] + body
            return out
        if _negative(expr):
            return [_Text("-", 8.0)] + self._term(expr, depth, True)
        return self._term(expr, depth)

    def _term(self, expr: sp.Expr, depth: int, negated: bool = False) -> list:
        """A positive product (or atom): `expr`, or -`expr` when `negated` (its coefficient negated,
        no new SymPy object)."""
        if expr.is_Number:
            return [_Text(*self.number(-expr if negated else expr))]
        coeff, rest = expr.as_coeff_Mul()
        if negated:
            coeff = -coeff
        factors = sorted(sp.Mul.make_args(rest), key=self._rank) if rest != 1 else []
        out: list = []
        if not factors or abs(float(coeff)) != 1.0:  # 1.0 x reads as x
            out.append(_Text(*self.number(coeff)))
        previous_group = False
        for f in factors:
            part = self._factor(f, depth)
            grouped = isinstance(part[0], _Text) and part[0].text.endswith("(") and len(part) > 1
            if previous_group and grouped:
                out.append(_Break(depth + 1, "\\cdot", inline=""))
            out += part
            previous_group = grouped
        return out

    def _factor(self, f: sp.Expr, depth: int) -> list:
        if f.is_Symbol:
            return [_Text(*self.name(f))]
        if f is sp.pi:
            return [_Text("\\pi", 6.0)]
        if f.is_Pow and f.exp.is_Integer:
            exponent = int(f.exp)
            sup = f"^{{{exponent}}}"
            if f.base.is_Symbol:
                text, w = self.name(f.base)
                return [_Text(text + sup, w + 3.6 * len(str(exponent)))]
            inner = self._group(f.base, depth)
            return inner[:-1] + [_Text(inner[-1].text + sup, inner[-1].width + 3.6 * len(str(exponent)))]
        if f.is_Add or f.is_Mul:
            return self._group(f, depth)
        if isinstance(f, sp.sign):
            return [_Text("\\operatorname{sgn}", 17.0)] + self._group(f.args[0], depth)
        if isinstance(f, (sp.sin, sp.cos)):
            return [_Text(f"\\{type(f).__name__}", 15.0)] + self._group(f.args[0], depth)
        if isinstance(f, sp.Abs):
            inner = self.pieces(f.args[0], depth + 1)
            return [_Text("\\lvert", 3.0)] + inner + [_Text("\\rvert", 3.0)]
        text = sp.latex(f)
        return [_Text(text, 5.5 * len(text))]

    def _group(self, expr: sp.Expr, depth: int) -> list:
        """Parentheses around `expr`, sized by the nesting inside them."""
        inner = self.pieces(expr, depth + 1)
        size = max((_height(a) for a in expr.args), default=0)  # the sums nested inside
        opening, closing = _OPEN[min(size, 2)]
        return [_Text(opening, 5.0)] + inner + [_Text(closing, 5.0)]

    # lines
    def lines(self, expr, first: float, rest: float, tail: _Text | None = None) -> list[str]:
        """`expr` broken into lines of at most `first` (then `rest`) estimated points; every line
        after the first starts with the operator of its break. A line that overflows is cut at the
        shallowest break in its last 40 % (the latest on ties), or at the latest break that fits.
        A `tail` (an error bound) follows after a \\quad, on a line of its own if need be."""
        segments: list[list[_Text]] = [[]]
        breaks: list = [None]
        tail_pieces = [_Break(0, "\\quad", inline="\\quad"), tail] if tail is not None else []
        for piece in self.pieces(expr) + tail_pieces:
            if isinstance(piece, _Break):
                breaks.append(piece)
                segments.append([])
            else:
                segments[-1].append(piece)
        widths = [sum(t.width for t in seg) for seg in segments]

        def width(line: list[int]) -> float:
            return sum(widths[i] for i in line) + _OP_WIDTH * sum(1 for i in line if i > 0)

        lines: list[list[int]] = [[0]]
        for k in range(1, len(segments)):
            lines[-1].append(k)
            while len(lines[-1]) > 1 and width(lines[-1]) > (first if len(lines) == 1 else rest):
                line = lines[-1]
                budget = first if len(lines) == 1 else rest
                fitting = [p for p in range(1, len(line)) if width(line[:p]) <= budget]
                full = [p for p in fitting if width(line[:p]) >= 0.6 * budget]
                if full:
                    cut = min(full, key=lambda p: (breaks[line[p]].depth, -p))
                else:
                    cut = max(fitting, default=1)
                lines[-1], rest_of_line = line[:cut], line[cut:]
                lines.append(rest_of_line)
        out = []
        for line in lines:
            parts = []
            for n, idx in enumerate(line):
                text = " ".join(t.text for t in segments[idx])
                op = "" if idx == 0 else breaks[idx].op if n == 0 else breaks[idx].text
                parts.append(f"{op} {text}" if op else text)
            out.append(" ".join(parts))
        return out

    def entry(self, label: str, label_width: float, expr, tail: _Text | None = None) -> list[str]:
        """Lines of `label &= expr` for an `align*`: the first `label &= ...`, then `&\\quad ...`."""
        lines = self.lines(expr, self.width - label_width - _OP_WIDTH, self.width - label_width - 10.0, tail)
        return [f"{label} &= {lines[0]}"] + [f"&\\quad {line}" for line in lines[1:]]

    def inline(self, expr: sp.Expr) -> str:
        """`expr` on one line (table cells, definitions)."""
        return " ".join(p.text for p in self.pieces(expr) if p.text)


def _height(expr: sp.Expr) -> int:
    """How many levels of parenthesized sums `expr` prints as (an atom 0, a sum of atoms 1)."""
    inner = max((_height(a) for a in expr.args), default=0)
    return inner + 1 if expr.is_Add else inner


def _natural(name: str):
    parts = re.split(r"(\d+)", name)
    return tuple((0, int(p)) if p.isdigit() else (1, p) for p in parts)


# -- the export ---------------------------------------------------------------------------------


def _parameter_entry(setter, symbol) -> str:
    """A free parameter as the report lists it: its LaTeX, with the name the code uses in
    parentheses only when the LaTeX does not read as that name already (`$L_{1}$` for L1,
    `$f_{v,1}$` for fv1), else both: `$tex$ (name)`."""
    tex = setter.name(symbol)[0]
    plain = re.sub(r"\\mathrm|[\\{}_^, ]", "", tex)
    return f"${tex}$" if plain == symbol.name.replace("_", "") else f"${tex}$ ({escape(symbol.name)})"


def _file_stem(name: str) -> str:
    stem = re.sub(r"[^A-Za-z0-9_-]+", "_", name).strip("_-")
    return stem or "robot"


def _label(letter: str, index: tuple[int, ...], n: int) -> tuple[str, float]:
    """M_{12}, V_{3}, {\\tau_{\\mathrm{tip}}}_{1} (a letter with its own subscript is braced); a
    scalar (1 x 1) is its letter."""
    if n == 1 and len(index) == 1:
        return letter, 9 + (14 if "_" in letter else 0)
    sep = "," if n >= 10 else ""
    sub = sep.join(str(i + 1) for i in index)
    base = f"{{{letter}}}" if "_" in letter else letter
    return f"{base}_{{{sub}}}", 9 + 4.2 * len(sub) + (14 if "_" in letter else 0)


def _fits(form: ClosedForm | None, max_ops: int) -> bool:
    return form is not None and form.total_ops <= max_ops


def _short_derivative(term: str, dynamics, forms: dict, max_ops: int, options: dict) -> bool:
    """Whether derivative `term` is printed: its closed form (added to `forms`) fits
    `DERIVATIVE_OPS` (and `max_ops`). Decided early where it cannot, from M, V and G (added to
    `forms` when missing): every term of V (quadratic in qd, each term q-dependent) comes back
    differentiated in dtau/dqd and in dtau/dq, every q-dependent term of M_ij (both triangles) times
    qdd_j and of G in dtau/dq, so dtau is tried only when 2 ops(V) + 2 ops(M) + ops(G) fits;
    dqdd/dx = -M^-1 dtau/dx is a polynomial only for a constant M, so it is tried only then (and
    when dtau fits)."""
    budget = min(max_ops, DERIVATIVE_OPS)
    if term not in forms:
        needed = ["mass_matrix", "coriolis_vector", "gravity_vector"]
        if term == "forward_dynamics_derivatives":
            needed.append("inverse_dynamics_derivatives")
        for t in needed:
            if t not in forms:
                if t in DERIVATIVES:
                    _short_derivative(t, dynamics, forms, max_ops, options)
                else:
                    forms.update(closed_forms(dynamics, [t], **options))
        if not all(_fits(forms.get(t), max_ops) for t in needed):
            return False
        M = forms["mass_matrix"]
        if 2 * forms["coriolis_vector"].total_ops + 2 * M.total_ops + forms["gravity_vector"].total_ops > budget:
            return False
        if term == "forward_dynamics_derivatives" and M.entries.free_symbols & (set(dynamics.q) | {s for s, _ in M.definitions}):
            return False
        if dynamics.available(term) is None:  # not for this model (a floating base), or tau not derived
            return False
        forms.update(closed_forms(dynamics, [term], **{**options, "budget": budget}))
    return _fits(forms.get(term), budget)


def _derivative_label(term: str, setter: Typesetter):
    """The labels of a derivative's entries, (i, j) -> (LaTeX, width): the n x 2n dtau/dx as
    \\partial\\tau_i / \\partial q_j and / \\partial \\dot{q}_j, the n x 3n dqdd/dx also by tau_j; None
    for the other terms (`_label`)."""
    if term not in DERIVATIVES:
        return None
    top = "\\tau" if term == "inverse_dynamics_derivatives" else "\\ddot{q}"
    theta = "q" if setter.angle == "q" else "\\theta"
    by = (theta, f"\\dot{{{theta}}}", "\\tau")

    def label(i: int, j: int, n: int) -> tuple[str, float]:
        subscripts = f"{i + 1}{j % n + 1}"
        return f"\\partial {top}_{{{i + 1}}} / \\partial {by[j // n]}_{{{j % n + 1}}}", 40 + 4.2 * len(subscripts)

    return label


def _entries_block(form: ClosedForm, letter: str, setter: Typesetter, units=None, labels=None) -> dict:
    """The `align*` lines of a term's non-zero entries (the reading layout's items in their order,
    with the error bound of an approximation after each) and the labels of its zero entries;
    `labels(i, j, rows)` names the entries (default `_label`)."""
    rows, cols = form.shape
    lines, zeros = [], []
    for i, j in form.positions():
        index = (i, j) if cols > 1 else (i,)
        label, width = labels(i, j, rows) if labels else _label(letter, index, rows)
        expr = form.entries[i, j]
        if expr == 0:
            zeros.append(label)
            continue
        printed = form.items[i][j] if form.layout == "terms" else expr
        tail = None
        if form.tolerance and form.printed_bound(i, j, setter.digits):
            bound = setter.bound(form.printed_bound(i, j, setter.digits))
            unit = units(i, j) if units else ""
            tail = _Text(f"(\\lvert\\varepsilon\\rvert \\le {bound[0]}{unit})", bound[1] + 32 + (24 if unit else 0))
        lines.append(setter.entry(label, width, printed, tail))
    return {"entries": lines, "zeros": zeros}


def _units(term: str, dynamics):
    """The SI unit of entry (i, j) of a term of the equations of motion, as TeX after a number
    (`registry.entry_unit`: kg m^2 for M of two revolute joints, N m for V, G, F of a revolute
    joint, N of a prismatic one); none for the kinematics."""
    robot = dynamics.robot
    coordinates = getattr(robot, "coordinates", tuple(range(robot.dof)))
    of = registry.entry_unit(term, [robot.links[k].joint == "revolute" for k in coordinates])
    if of is None:
        return None

    def unit(i: int, j: int) -> str:
        base, metres = of(i, j)
        length = "" if metres == 0 else "\\,\\mathrm{m}" if metres == 1 else "\\,\\mathrm{m}^2"
        return f"\\ \\mathrm{{{base}}}{length}"

    return unit


def _program_block(program, letter: str, setter: Typesetter, trig: dict) -> dict:
    """The straight-line program of a term: its intermediates, then the outputs."""
    assignments = []
    for symbol, expr in program.assignments:
        if symbol in trig:
            continue
        text, width = setter.name(symbol)
        assignments.append(setter.entry(text, width, expr))
    rows, cols = program.shape
    symmetric = _symmetric(program)
    outputs, zeros = [], []
    for i in range(rows):
        for j in range(cols):
            if symmetric and j < i:
                continue
            index = (i, j) if cols > 1 else (i,)
            label, width = _label(letter, index, rows)
            expr = program.outputs[i, j]
            if expr == 0:
                zeros.append(label)
            else:
                outputs.append(setter.entry(label, width, expr))
    return {"assignments": assignments, "entries": outputs, "zeros": zeros}


def _symmetric(program) -> bool:
    rows, cols = program.shape
    return rows == cols and program.outputs == program.outputs.T


def _negative(expr: sp.Expr) -> bool:
    """`expr.could_extract_minus_sign()` for the finite expressions printed here, without building
    -expr (SymPy's test for a product compares it with its negation): a product or number with a
    negative leading coefficient; a sum as SymPy decides."""
    if expr.is_Mul:
        c = expr.args[0]
        return c.is_Number and c.is_extended_negative
    if expr.is_Number:
        return expr.is_extended_negative
    return expr.could_extract_minus_sign()


@functools.lru_cache(maxsize=None)
def _pi_ratio(value: sp.Expr) -> sp.Expr:
    """value / pi, as a rational where `nsimplify` finds one: exact multiples are rational already;
    nsimplify takes 1-40 ms, and the tables repeat their angles (once per value). A ratio that
    still holds pi (a float plus pi) is rational for nsimplify only as a fraction of at most
    1000 within its tolerance (mpmath's `identify`; otherwise it keeps pi), so one that no such
    fraction approaches is left as it is without asking."""
    ratio = value / sp.pi
    if ratio.is_Rational:
        return ratio
    if ratio.has(sp.pi):
        digits = min([15] + [mpmath.libmp.libmpf.prec_to_dps(f._prec) for f in ratio.atoms(sp.Float)])
        x = float(ratio)
        if abs(x - float(fractions.Fraction(x).limit_denominator(1000))) > 1000 * 10.0**-digits * max(1.0, abs(x)):
            return ratio
    return sp.nsimplify(ratio)


def _math(setter: Typesetter, value: sp.Expr) -> str:
    """A table value as math: rational multiples of pi as fractions, `q_2 - \\frac{\\pi}{2}` for a
    variable plus a constant."""
    if value == 0:
        return "0"
    if value.is_number and value.has(sp.pi):
        ratio = _pi_ratio(value)
        if ratio.is_Rational:
            sign = "-" if ratio < 0 else ""
            p, q = abs(ratio.p), ratio.q
            num = "\\pi" if p == 1 else f"{p}\\pi"
            return f"{sign}{num}" if q == 1 else f"{sign}\\frac{{{num}}}{{{q}}}"
    if not value.is_number and value.is_Add:
        constant, variable = value.as_independent(*natural_sorted(value.free_symbols), as_Add=True)
        if constant != 0 and variable != 0:
            sign = "-" if constant.could_extract_minus_sign() else "+"
            return f"{setter.inline(variable)} {sign} {_math(setter, -constant if sign == '-' else constant)}"
    return setter.inline(value)


def _cell(setter: Typesetter, cell) -> str:
    """A `symdyn.closed_forms.tables` cell as TeX: text escaped, a value in math, a vector as $(x, y, z)$."""
    if isinstance(cell, str):
        return escape(cell)
    if isinstance(cell, tuple):
        return f"$({', '.join(_math(setter, v) for v in cell)})$" if cell else "--"
    return f"${_math(setter, cell)}$"


def _tex_table(table: tables.Table, setter: Typesetter) -> dict:
    """A `symdyn.closed_forms.tables.Table` as the {title, columns, rows} of the `table` macro."""
    title = escape(table.title, breaks=False) + (f" ({escape(table.note, breaks=False)})" if table.note else "")
    return {"title": title, "columns": [c.tex for c in table.columns],
            "rows": [[_cell(setter, x) for x in row] for row in table.rows]}


def _tip_term(robot) -> str:
    """The tip wrench in the dynamic equation: J^T f_tip, or the sum over the tips of several."""
    return " + J(q)^{T} f_{\\mathrm{tip}}" if len(robot.tips) == 1 else " + \\sum_k J_k(q)^{T} f_k"


def export(
    dynamics,
    name: str | None = None,
    templates=None,
    *,
    digits: int = 4,
    angle: str = "q",
    terms: Sequence[str] = LATEX_TERMS,
    forms: dict[str, ClosedForm] | None = None,
    max_ops: int = 3000,
    width: float = 340.0,
    layout: str = "terms",
    tolerance: float = 0.0,
) -> dict[str, str]:
    """The LaTeX files of `dynamics` as {filename: text}: `<name>_report.tex` (a standalone
    document: parameter tables, abbreviations, the equations, operation counts) and the fragments it
    is made of, for `\\input{}`: `<name>_parameters.tex`, `<name>_abbreviations.tex`, one per term
    (`<name>_M.tex`, `<name>_V.tex`, `<name>_G.tex`, `<name>_F.tex`; the "Kinematics" section's
    `<name>_T.tex`, the tool pose, and `<name>_J.tex`, the Jacobian; `<name>_dtau.tex`, dtau/dq and
    dtau/dqd, only where short: `_short_derivative`) and `<name>_operations.tex`.

    `angle` is "q" or "theta"; `digits` the significant digits of floats; a term with more than
    `max_ops` operations in closed form is printed as its straight-line program (decided during the
    expansion: the closed form is not finished, `symdyn.closed_forms.simplify.TooLong`); `forms` may hold closed
    forms computed before (`symdyn.closed_forms.simplify.closed_forms`, None for one over the budget). `layout`
    is "terms" (sums of terms, the books' layout) or "nested" (fewest operations); `tolerance`
    drops the terms below that fraction of their entry's largest and prints the error bound after
    each entry (`symdyn.closed_forms.simplify.closed_form`)."""
    from .. import __version__
    from .manifest import model_hash

    robot = dynamics.robot
    stem = _file_stem(name or robot.name)
    terms = [t for t in terms if t in dynamics.programs or t in DERIVATIVES  # those built from them: if short
             or ((t in dynamics.exports or not registry.term(t).exported) and not registry.term(t).recursion
                 and dynamics.available(t) is not None)]  # the loops' phi, the closed chain's reduced equation
    forms = dict(forms or {})
    options = dict(budget=max_ops, compare=True, layout=layout, tolerance=tolerance)
    missing = [t for t in terms if t not in forms and t not in DERIVATIVES]
    if missing:
        forms.update(closed_forms(dynamics, missing, **options))
    terms = [t for t in terms if t not in DERIVATIVES or _short_derivative(t, dynamics, forms, max_ops, options)]
    definitions: dict[sp.Symbol, sp.Expr] = {}
    for t in terms:
        if forms[t] is not None:
            definitions.update(forms[t].definitions)
    motion = set(dynamics.qd) | set(dynamics.qdd) | set(dynamics.f_tip)
    setter = Typesetter(digits=digits, angle=angle, trig=set(definitions) | set(dynamics.trig), motion=motion, width=width)
    banner = {"version": __version__, "model_hash": model_hash(robot)}

    blocks = []
    files: dict[str, str] = {}
    for t in terms:
        letter, what, argument = LETTERS[t]
        form, program = forms[t], dynamics.available(t)
        as_program = form is None or form.total_ops > max_ops
        block = (_program_block(program, letter, setter, dynamics.trig) if as_program
                 else _entries_block(form, letter, setter, _units(t, dynamics), _derivative_label(t, setter)))
        if as_program:
            for symbol, expr in program.assignments:
                if symbol in dynamics.trig:
                    definitions.setdefault(symbol, expr)
        ops = program.operations()
        counts = (form.term_count(kept=False), form.term_count()) if form is not None and form.counts else None
        block.update(
            term=t, letter=letter, what=what, argument=argument, as_program=as_program,
            symmetric=(form.symmetric if form is not None else _symmetric(program)) and program.shape[0] > 1,
            braced=f"{{{letter}}}" if "_" in letter else letter,
            section=registry.term(t).section, max_ops=max_ops,
            closed_ops=form.total_ops if form is not None else None,
            terms_ops=form.terms_ops if form is not None else None,
            nested_ops=form.nested_ops if form is not None else None,
            counts=counts, bound=setter.bound(form.printed_bound_max(setter.digits))[0] if form is not None and form.tolerance else None,
            program_ops=ops, file=f"{stem}_{_fragment_name(t)}.tex",
        )
        blocks.append(block)
        files[block["file"]] = render("latex/term.tex.jinja", templates, template_name="latex/term.tex.jinja", term=block, **banner)
        block["text"] = files[block["file"]]

    abbreviations = [f"{setter.name(s)[0]} = {_definition(setter, e)}" for s, e in ((s, definitions[s]) for s in natural_sorted(definitions))]
    parameters = [p for p in natural_sorted(set(robot.parameters()))]
    context = dict(
        robot=escape(robot.name),
        source=escape(robot.source) if robot.source else "",
        dof=robot.nv,  # the size of qd, qdd, tau (and of q without a floating base)
        floating=floating_note(robot),
        nq=robot.nq,
        angle=angle,
        theta="q" if angle == "q" else "\\theta",
        digits=digits,
        layout=layout,
        tolerance=f"{tolerance * 100:g}\\%" if tolerance else "",
        kinematics=_tex_table(tables.kinematics(robot), setter),
        dynamics_tables=[_tex_table(t, setter) for t in tables.model_tables(robot)[1:] if not t.trivial],
        gravity=_cell(setter, tuple(to_sympy(g) for g in robot.gravity)),
        parameters=[_parameter_entry(setter, p) for p in parameters],
        abbreviations=abbreviations,
        terms=blocks,
        equation="M(q)\\ddot{q} + V(q, \\dot{q}) + G(q) + F(\\dot{q})" + (_tip_term(robot) if "tip_wrench" in terms else ""),
        reduced="reduced_mass_numerator" in terms and "reduced_bias_numerator" in terms and "actuation_determinant" in terms,
        actuated=", ".join(escape(link.joint_name or link.name) for link in robot.coordinate_links if link.actuated) if robot.loops else "",
        elastic=", ".join(escape(link.joint_name or link.name) for link in robot.coordinate_links if link.elastic),
        coupled=", ".join(escape(link.joint_name or link.name) for link in robot.coordinate_links if link.rotor_coupling),
        **banner,
    )
    fragments = ["parameters", "abbreviations", "operations"]
    base = _base_block(dynamics, setter)
    if base is not None:
        context["base"] = base
        fragments.append("base_parameters")
    for fragment in fragments:
        template = f"latex/{fragment}.tex.jinja"
        files[f"{stem}_{fragment}.tex"] = render(template, templates, template_name=template, **context)
    report = render(
        "latex/report.tex.jinja",
        templates,
        template_name="latex/report.tex.jinja",
        fragments={k: files[f"{stem}_{k}.tex"] for k in fragments},
        term_fragments=[files[b["file"]] for b in blocks],
        **context,
    )
    files = {f"{stem}_report.tex": report, **files}
    return dict(sorted(files.items()))


def _base_block(dynamics, setter: Typesetter) -> dict | None:
    """The base parameters as `align*` entries, beta_k = its expression in the standard
    parameters (and its value), when the regressor was derived."""
    if dynamics.base is None and "regressor" not in dynamics.programs:
        return None
    base = dynamics.base_parameters
    numeric = all(v.is_number for v in base.values)
    entries, plain = [], []
    for symbol, expression, value in zip(base.symbols, base.expressions, base.values):
        label, width = setter.name(symbol)
        shown = f"{'-' if numeric and value < 0 else ''}{setter.number(value)[0]}" if numeric else ""
        if expression == symbol:  # a standard parameter of its own
            plain.append(f"${label}$" + (f" (${shown}$)" if numeric else ""))
            continue
        lines = setter.entry(label, width, expression)
        if numeric:
            lines[-1] += f" \\quad ({shown})"
        entries.append(lines)
    return {"count": len(base), "entries": entries, "plain": plain, "values": numeric}


def _fragment_name(term: str) -> str:
    t = registry.term(term)
    return t.fragment or t.letter


def _definition(setter: Typesetter, expr: sp.Expr) -> str:
    """sin(q2 + q3) -> \\sin(q_{2} + q_{3}); a single angle without parentheses."""
    (arg,) = expr.args
    func = "\\sin" if isinstance(expr, sp.sin) else "\\cos"
    inner = setter.inline(arg)
    return f"{func} {inner}" if arg.is_Symbol else f"{func}({inner})"
