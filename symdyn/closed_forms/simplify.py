"""Closed forms per entry: each term as a trigonometric polynomial, for reading and LaTeX.

A `Program` is the form for code; `closed_form` gives the form a person reads, as the customized
Newton-Euler literature writes it (Armstrong, Khatib & Burdick 1986; Craig 6.8): every entry a
polynomial in `s_i = sin(theta_i)`, `c_i = cos(theta_i)`, joint velocities and parameters, with the
angle sums of parallel axes written as `c_23 = cos(theta_2 + theta_3)`. No call to `sympy.simplify`
or `trigsimp` (minutes at 5-6 joints); instead:

1. **Expand.** The program is evaluated once, assignment by assignment, in a sparse polynomial ring
   (`sympy.polys.rings`) over the trig symbols, the input symbols and any opaque function call
   (`sign(qd_i)`), with coefficients in QQ (exact models), RR (floats) or EX (other constants).
   Every product is reduced at once by `s_i^2 = 1 - c_i^2`, which keeps the intermediates small and
   the result canonical, so terms that cancel do cancel.
2. **Chop.** With float coefficients, cancellation leaves round-off: a coefficient below
   `roundoff` (default 1e-12) times the entry's largest coefficient is dropped, and the same
   tolerance decides when two coefficients are "equal" in step 4. Exact coefficients are never
   chopped.
3. **Reduce.** Per angle, keep whichever of the two normal forms (`s^2 -> 1 - c^2` or
   `c^2 -> 1 - s^2`) is shorter.
4. **Angle sums.** For runs of consecutive parallel revolute axes (joint i+1 a child of joint i, its
   axis along joint i's), the entry is also written in the cumulative angles of the run
   (`theta_2, theta_2 + theta_3, ...`), and pairs of terms are merged by the addition theorems,
   `c_a c_b - s_a s_b = c_ab`, `s_a c_b + c_a s_b = s_ab` (and the differences), which always
   shortens; the shortest variant wins.
5. **Group.** Terms are collected by their trig-and-velocity monomials; the monomials are
   factored greedily (a multivariate Horner scheme, velocities first), and each coefficient, a
   polynomial in the parameters, is `factor`ed when that is shorter.

6. **Read** (`layout="terms"`, the default: `show --terms`, the LaTeX report). Each entry is a sum
   of terms, coefficient times a monomial in the sines, cosines (angle sums included), prismatic
   coordinates and opaque factors (sign(qd1)); like monomials merged into one coefficient (a number,
   or a polynomial in the parameters, `factor`ed when shorter). The constant comes first, then the
   terms by the largest magnitude they can reach (numeric) or in parameter order (symbolic). Terms
   with velocities are grouped by their velocity product, qd1^2, qd1 qd2, ..., qd2^2 (a base-
   parameter model without velocities by base parameter): `ClosedForm.items` keeps that order for
   the printers. Step 5 (`layout="nested"`) is the form for fewest operations.
7. **Approximate** (`tolerance` > 0, numeric models). Each term's largest magnitude is |coefficient|
   times the largest |factor|: |sin| and |cos| over the joint limits (interval arithmetic on the
   angle, 1 without limits), 1 for velocities, accelerations, tip wrenches and signs (so V's and F's
   bounds are per unit velocity), |q| over the limits for a prismatic joint. Terms below
   `tolerance` times the entry's largest term are dropped; the bound is the sum of their largest
   magnitudes in exact rational arithmetic, rounded up: |approximate - exact| <= bound anywhere
   within the limits.

Operation counts are SymPy's `count_ops` per entry; a symmetric matrix (M) counts each upper-
triangle entry once. With a `budget`, the expansion stops (`TooLong`) as soon as an intermediate
polynomial or the entries so far exceed it: the LaTeX report prints such a term as its program
anyway, and the 7-joint arms' M and V cost a fraction of a second instead of seconds.
"""

from __future__ import annotations

import itertools
import math
import time
from dataclasses import dataclass
from decimal import ROUND_CEILING, Decimal
from fractions import Fraction
from typing import Iterable, Sequence

import sympy as sp
from sympy.polys.domains import EX, QQ
from sympy.polys.domains.realfield import RealField
from sympy.polys.rings import PolyRing

from ..model.robot import REVOLUTE, Robot, natural_sorted
from ..programs import ir
from ..programs.collector import paused
from ..programs.program import Program
from ..dynamics.registry import CLOSED_FORM_TERMS

__all__ = ["ClosedForm", "closed_form", "closed_forms", "parallel_runs", "CLOSED_FORM_TERMS", "LAYOUTS", "TooLong", "round_up"]

LAYOUTS = ("terms", "nested")  # the reading layout (sums of terms), the operation-minimising one


class TooLong(Exception):
    """A closed form over the operation budget of `closed_form` (it would be printed as its program)."""


@dataclass(frozen=True)
class ClosedForm:
    """One term in closed form: `entries` in the trig symbols of `definitions` (s1 -> sin(q1),
    c23 -> cos(q2 + q3), ...), the input symbols and the parameters.

    `ops[i][j]` is `sympy.count_ops` of entry (i, j); `total_ops` sums the distinct entries (the
    upper triangle when `symmetric`). `polynomial_ops` is the same count for the bare reduced
    polynomial (steps 1-3 only, no angle sums, no grouping), for comparison."""

    name: str
    entries: sp.ImmutableMatrix
    definitions: tuple[tuple[sp.Symbol, sp.Expr], ...]
    ops: tuple[tuple[int, ...], ...]
    symmetric: bool
    seconds: float
    doc: str = ""
    polynomial_ops: int = 0
    layout: str = "nested"
    # per entry (i, j), the reading layout in printed order: a term, or (factor, terms) for
    # factor * (terms[0] + terms[1] + ...), the velocity product or base parameter of a group
    items: tuple = ()
    bounds: tuple = ()  # per entry, the certified bound on |approximate - exact| (0.0 when exact)
    scales: tuple = ()  # per entry with a tolerance, its largest term at its largest
    sizes: tuple = ()  # per entry with a tolerance, (coefficient, largest |monomial|) of each kept term
    counts: tuple = ()  # per entry, (terms of the exact form, terms kept)
    tolerance: float = 0.0
    terms_ops: int = 0  # operations of the reading layout (distinct entries)
    nested_ops: int | None = None  # of the nested layout, when it was computed

    def term_count(self, kept: bool = True) -> int:
        """Terms of the distinct entries: kept by the approximation, or of the exact form."""
        return sum(self.counts[i][j][1 if kept else 0] for i, j in self.positions()) if self.counts else 0

    @property
    def bound(self) -> float:
        """The largest entry bound."""
        return max((self.bounds[i][j] for i, j in self.positions()), default=0.0) if self.bounds else 0.0

    def printed_bound(self, i: int, j: int, digits: int) -> float:
        """The bound of entry (i, j) as printed with `digits` significant digits: the terms left
        out plus the rounding of the kept coefficients, each at its term's largest (exact
        arithmetic, rounded up)."""
        total = Fraction(self.bounds[i][j]) if self.bounds else Fraction(0)
        for coefficient, size in self.sizes[i][j] if self.sizes else ():
            rounded = float(f"{float(f'{coefficient:.12g}'):.{digits}g}")  # as printed (`_Polynomials.to_sympy`)
            total += abs(Fraction(coefficient) - Fraction(rounded)) * Fraction(size)
        return _round_up(total)

    def printed_bound_max(self, digits: int) -> float:
        return max((self.printed_bound(i, j, digits) for i, j in self.positions()), default=0.0)

    @property
    def shape(self) -> tuple[int, int]:
        return self.entries.shape

    def positions(self) -> list[tuple[int, int]]:
        """The distinct entries: all of them, or the upper triangle of a symmetric matrix."""
        rows, cols = self.shape
        return [(i, j) for i in range(rows) for j in range(cols) if not self.symmetric or j >= i]

    @property
    def total_ops(self) -> int:
        return sum(self.ops[i][j] for i, j in self.positions())

    def expressions(self) -> sp.ImmutableMatrix:
        """The entries in sin and cos of the joint angles (the definitions substituted)."""
        return self.entries.xreplace(dict(self.definitions))


def parallel_runs(robot: Robot, tolerance: float = 1e-9) -> list[tuple[int, ...]]:
    """Maximal runs of consecutive revolute joints (0-based) whose axes are parallel and point the
    same way: joint i+1 is a child of joint i and ^{i}_{i+1}R_tree z_{i+1} = z_i. Along such a run the
    rotation angles add (a planar sub-chain), so c_ij = cos(theta_i + theta_j) appears."""
    runs: list[list[int]] = []
    if robot.mimic:  # the runs are of links, the ring's angles of coordinates
        return []
    for i in range(1, len(robot.links)):
        parent, child = robot.links[i - 1], robot.links[i]
        if child.parent != i - 1 or child.joint != REVOLUTE or parent.joint != REVOLUTE:
            continue
        R = sp.Matrix(child.X_tree[:3, :3])
        direction = R * sp.Matrix(child.axis) - sp.Matrix(parent.axis)
        if not all(x.is_number for x in direction) or max(abs(float(x)) for x in direction) > tolerance:
            continue
        if runs and runs[-1][-1] == i - 1:
            runs[-1].append(i)
        else:
            runs.append([i - 1, i])
    return [tuple(r) for r in runs]


# -- the polynomial ring ------------------------------------------------------------------------


class _Trig:
    """The angles of the ring: base angles theta_i (from `Dynamics.trig`) and the contiguous sums of
    parallel runs, each with a cosine and a sine generator."""

    def __init__(self, trig: dict, q: Sequence[sp.Symbol], runs: Sequence[tuple[int, ...]], taken: set[str]):
        index = {s: k for k, s in enumerate(q)}
        by_joint: dict[int, dict] = {}
        for symbol, expr in trig.items():
            if not isinstance(expr, (sp.sin, sp.cos)):
                continue
            (arg,) = expr.args
            joints = [index[s] for s in arg.free_symbols if s in index]
            if len(joints) != 1:
                continue
            kind = "c" if isinstance(expr, sp.cos) else "s"
            entry = by_joint.setdefault(joints[0], {"angle": arg})
            if entry["angle"] != arg:  # two different angles for one joint: leave that joint alone
                entry["bad"] = True
            entry[kind] = symbol
        self.angles: dict[tuple[int, ...], sp.Expr] = {}
        self.symbols: dict[tuple[int, ...], tuple[sp.Symbol, sp.Symbol]] = {}
        for j in sorted(by_joint):
            entry = by_joint[j]
            if entry.get("bad"):
                continue
            c = entry.get("c") or self._fresh(f"c{j + 1}", taken)
            s = entry.get("s") or self._fresh(f"s{j + 1}", taken)
            self.angles[(j,)] = entry["angle"]
            self.symbols[(j,)] = (c, s)
        self.runs = [tuple(j for j in run if (j,) in self.angles) for run in runs]
        self.runs = [r for r in self.runs if len(r) >= 2 and all(b == a + 1 for a, b in zip(r, r[1:]))]
        for run in self.runs:
            for a, b in itertools.combinations(range(len(run) + 1), 2):
                key = run[a:b]
                if len(key) < 2:
                    continue
                label = "".join(str(j + 1) for j in key) if all(j < 9 for j in key) else "_".join(str(j + 1) for j in key)
                self.angles[key] = sp.Add(*(self.angles[(j,)] for j in key))
                self.symbols[key] = (self._fresh(f"c{label}", taken), self._fresh(f"s{label}", taken))

    @staticmethod
    def _fresh(name: str, taken: set[str]) -> sp.Symbol:
        while name in taken:
            name += "_"
        taken.add(name)
        return sp.Symbol(name, real=True)

    def definitions(self) -> dict[sp.Symbol, sp.Expr]:
        out = {}
        for key, (c, s) in self.symbols.items():
            out[c] = sp.cos(self.angles[key])
            out[s] = sp.sin(self.angles[key])
        return out


class _Doubles(RealField):
    """SymPy's RR with Python floats for elements instead of mpmath's mpf at 53 bits: the same
    values (both round every sum and product to the nearest double), several times faster in the
    ring's inner loops; equal to RR, so the domain tests below read `domain == RR`."""

    def __init__(self):
        super().__init__()
        self._dtype = float
        self.zero, self.one = 0.0, 1.0

    def dtype(self, arg):
        return float(arg)

    def to_sympy(self, element):
        return sp.Float(element)

    def from_QQ(self, element, base):
        return float(element.numerator) / float(element.denominator)

    from_QQ_python = from_QQ


RR = _Doubles()
_FLOATS: dict[float, sp.Float] = {}  # the coefficients' Floats, shared (`_Polynomials.to_sympy`)


def _highest_exponents(p) -> list[int]:
    """Per generator, its highest exponent in the polynomial `p` (zeros for p = 0): the monomials
    transposed and maximized in C, once for the many checks of `shortest_normal_form`."""
    return [max(column) for column in zip(*p)] if p else [0] * p.ring.ngens


class _Polynomials:
    """The sparse ring and the operations of steps 1-4 on its elements."""

    def __init__(self, trig: _Trig, symbols: Sequence[sp.Symbol], domain, tolerance: float):
        self.trig = trig
        trig_symbols = [x for pair in trig.symbols.values() for x in pair]
        self.gens = list(symbols) + trig_symbols
        self.ring = PolyRing(self.gens, domain)
        self.domain = domain
        self.tolerance = tolerance if domain == RR else 0.0
        self.position = {g: k for k, g in enumerate(self.gens)}
        self.pair = {key: (self.position[c], self.position[s]) for key, (c, s) in trig.symbols.items()}
        self.base_pairs = [self.pair[(j,)] for j in sorted(j for (j, *rest) in trig.symbols if not rest)]
        self.trig_positions = {self.position[x] for x in trig_symbols}

    # step 1: the s^2 + c^2 = 1 normal forms
    def reduce(self, p, pairs):
        """Apply x_e^2 -> 1 - x_k^2 for every (e, k) in `pairs` until no x_e exponent exceeds 1
        (`p` itself when none does)."""
        exponents = [e for e, _ in pairs]
        for m in p:  # plain loops: most calls find nothing to reduce, and the test is most of their cost
            for e in exponents:
                if m[e] >= 2:
                    break
            else:
                continue
            break
        else:
            return p
        out: dict = {}
        for monom, coeff in p.items():
            expansions = []
            base = list(monom)
            for e, k in pairs:
                n = monom[e]
                if n >= 2:
                    half, base[e] = divmod(n, 2)
                    expansions.append([(k, 2 * t, (-1) ** t * math.comb(half, t)) for t in range(half + 1)])
            for choice in itertools.product(*expansions):
                m = list(base)
                factor = 1
                for k, add, c in choice:
                    m[k] += add
                    factor *= c
                key = tuple(m)
                out[key] = out.get(key, self.domain.zero) + coeff * factor
        return self.ring.from_dict({m: c for m, c in out.items() if c})

    def canonical(self, p):
        return self.reduce(p, [(s, c) for c, s in self.base_pairs])

    # step 2
    def chop(self, p):
        if not self.tolerance or not p:
            return p
        largest = max(abs(c) for c in p.values())
        limit = self.tolerance * largest
        return self.ring.from_dict({m: c for m, c in p.items() if abs(c) > limit})

    def _equal(self, a, b, scale) -> bool:
        return a == b if not self.tolerance else abs(a - b) <= self.tolerance * scale

    # step 3
    def shortest_normal_form(self, p, keys):
        """Greedily per angle: keep s^2 -> 1 - c^2 or switch to c^2 -> 1 - s^2 when shorter."""
        cost = None  # of p, once asked
        highest = _highest_exponents(p)  # of p: the angles without a square are skipped unreduced
        for key in keys:
            c, s = self.pair[key]
            if highest[s] >= 2:
                p, cost = self.reduce(p, [(s, c)]), None
                highest = _highest_exponents(p)
            if highest[c] < 2:  # no c^2 to trade
                continue
            alternative = self.reduce(p, [(c, s)])
            if cost is None:
                cost = self.cost(p)
            other = self.cost(alternative)
            if other < cost:
                p, cost = alternative, other
                highest = _highest_exponents(p)
        return p

    # step 4
    def in_cumulative_angles(self, p, partition):
        """`p` rewritten in the cumulative angles of each block of `partition` (theta_2, theta_23,
        theta_234 for the block (1, 2, 3)), via theta_j = Theta_t - Theta_{t-1}."""
        replacements = []
        for block in partition:
            for t in range(1, len(block)):
                C, S = (self.ring.gens[x] for x in self.pair[block[: t + 1]])
                Cp, Sp = (self.ring.gens[x] for x in self.pair[block[:t]])
                c, s = (self.ring.gens[x] for x in self.pair[(block[t],)])
                replacements += [(c, C * Cp + S * Sp), (s, S * Cp - C * Sp)]
        if not replacements:
            return p
        p = p.compose(replacements)
        keys = [block[: t + 1] for block in partition for t in range(len(block))]
        return self.chop(self.reduce(p, [(self.pair[k][1], self.pair[k][0]) for k in keys]))

    def rules(self):
        """(x, y, u, v, sign, target): x y + sign u v -> target, for adjacent runs A, B, C = A B."""
        out = []
        for key_c in self.pair:
            if len(key_c) < 2:
                continue
            for cut in range(1, len(key_c)):
                (cA, sA), (cB, sB), (cC, sC) = self.pair[key_c[:cut]], self.pair[key_c[cut:]], self.pair[key_c]
                out += [
                    (cA, cB, sA, sB, -1, cC),
                    (sA, cB, cA, sB, +1, sC),
                    (cC, cA, sC, sA, +1, cB),
                    (sC, cA, cC, sA, -1, sB),
                    (cC, cB, sC, sB, +1, cA),
                    (sC, cB, cC, sB, -1, sA),
                ]
        return out

    def merge_angle_sums(self, p, rules):
        """Merge term pairs by the addition theorems while any rule applies (each merge removes a term)."""
        if not rules or not p:
            return p
        terms = dict(p)
        scale = max(abs(c) for c in terms.values()) if self.tolerance else 0
        changed = True
        while changed:
            changed = False
            for x, y, u, v, sign, target in rules:
                for monom in sorted(m for m in terms if m[x] >= 1 and m[y] >= 1):  # the rule's candidates, in order
                    if monom not in terms:
                        continue
                    partner = list(monom)
                    partner[x] -= 1
                    partner[y] -= 1
                    merged = list(partner)
                    partner[u] += 1
                    partner[v] += 1
                    partner = tuple(partner)
                    if partner == monom or partner not in terms:
                        continue
                    coeff = terms[monom]
                    if not self._equal(terms[partner], sign * coeff, scale):
                        continue
                    del terms[monom], terms[partner]
                    merged[target] += 1
                    merged = tuple(merged)
                    total = terms.get(merged, self.domain.zero) + coeff
                    if total and not (self.tolerance and abs(total) <= self.tolerance * scale):
                        terms[merged] = total
                    else:
                        terms.pop(merged, None)
                    changed = True
        return self.ring.from_dict(terms)

    def cost(self, p) -> int:
        """A quick operation estimate: multiplications and additions of the flat sum."""
        total = max(len(p) - 1, 0)
        unit = self.unit
        for monom, coeff in p.items():
            degree = sum(monom)
            if degree:
                total += degree - 1 + (0 if unit(coeff) else 1)
        return total

    def unit(self, coeff) -> bool:
        """coeff is +-1."""
        return coeff == 1 or coeff == -1

    def to_sympy(self, coeff) -> sp.Expr:
        if self.domain == RR and self.unit(coeff):  # 1.0*c12 reads as c12
            return sp.Integer(1 if coeff > 0 else -1)
        if self.domain == RR:  # 12 significant digits: no round-off noise (0.000302160000000005)
            value = float(f"{float(coeff):.12g}")
            hit = _FLOATS.get(value)
            if hit is None:  # one Float per value: SymPy deduces a new Float's facts on its first question
                hit = _FLOATS[value] = sp.Float(value)
                if len(_FLOATS) > 1 << 16:
                    _FLOATS.clear()
            return hit
        return self.domain.to_sympy(coeff)


class _Program:
    """What the ring reads of a program's IR: the assignments in order (the trig table's variables
    left out: they are generators), the output nodes, the opaque sub-expressions (what the ring
    cannot represent, sign(qd1), 1/l1, sqrt(...): generators too, keyed by (node index, exponent),
    with their SymPy forms) and the coefficient domain (RR with any float, EX with an irrational
    constant such as sqrt(2), else QQ; SymPy's atoms of the same expressions)."""

    def __init__(self, program: Program, trig_names: set[str]):
        p = program.ir
        self.ir = p
        self.symbols = {s.name: s for s in program.input_symbols()}
        self.assignments = [v for v in p.assignments if v.a not in trig_names]
        self.outputs = p.outputs
        roots = [v.b for v in self.assignments] + p.output_list()
        self.opaque: dict[tuple[int, int], None] = {}  # in order of discovery (sorted later)

        def ring_view(n):  # sums and products of positive powers: the ring's; the rest opaque
            kind = n.kind_name
            if kind == "fn" and n.b.kind_name != "const":
                self.opaque.setdefault((n.index, 1))
            elif kind == "lin":
                return n.operands()
            elif kind == "mono":
                for node, e in zip(n.operands(), n.a.values()):
                    if e < 0:
                        self.opaque.setdefault((node.index, e))
                return [node for node, e in zip(n.operands(), n.a.values()) if e > 0]
            return ()

        found = {"floats": False, "irrational": False}

        def numbers(n):  # every number, inside the opaque sub-expressions too
            kind = n.kind_name
            if kind == "const":
                found["floats"] = found["floats"] or isinstance(n.a, float)
            elif kind == "lin":
                found["floats"] = found["floats"] or isinstance(n.b, float) or any(isinstance(c, float) for c in n.a.values())
            elif kind == "fn":
                found["irrational"] = found["irrational"] or n.b.kind_name == "const"
            return n.operands()

        _walk(roots, ring_view)
        _walk(roots, numbers)
        floats, irrational = found["floats"], found["irrational"]
        self.domain = RR if floats else (EX if irrational else QQ)

    def sympy(self, key, inline: bool = False) -> sp.Expr:
        """The SymPy form of an opaque key (its intermediates written out with `inline`)."""
        index, e = key
        node = self.ir.graph.nodes[index]
        return ir.to_sympy(node, dict(self.symbols), inline=inline) ** e


def _walk(roots, visit) -> None:
    """Every node below `roots` once (not into variables): `visit(node)` returns the nodes to go on to."""
    seen: set[int] = set()
    stack = list(roots)
    while stack:
        n = stack.pop()
        if n.index not in seen:
            seen.add(n.index)
            stack.extend(visit(n))


class _RingEvaluator:
    """Evaluates a program's IR nodes in the ring: `env` maps input names, variable and opaque
    keys to ring elements; every node once per call (assignments are evaluated in order, each
    once, into `env`)."""

    def __init__(self, polys: _Polynomials, env: dict, limit: int | None = None):
        self.polys = polys
        self.env = env
        self.ring = polys.ring
        self.limit = limit  # raise TooLong when a polynomial outgrows this many terms
        self._grounds: dict = {}

    def ground(self, v):
        hit = self._grounds.get(v.__class__, {}).get(v)
        if hit is None:
            domain = self.polys.domain
            if domain == RR:
                value = domain(float(v))
            elif domain == QQ:
                value = domain(v.numerator, v.denominator) if isinstance(v, Fraction) else domain(int(v))
            else:
                value = domain.from_sympy(sp.Rational(v.numerator, v.denominator) if isinstance(v, Fraction)
                                          else sp.Float(v) if isinstance(v, float) else sp.Integer(v))
            hit = self._grounds.setdefault(v.__class__, {})[v] = self.ring.ground_new(value)
        return hit

    def __call__(self, node):
        env, polys, cache = self.env, self.polys, {}
        nodes = node.g.nodes
        zero = self.ring.domain.zero

        def visit(n):
            hit = cache.get(n.index)
            if hit is not None:
                return hit
            kind = n.kind_name
            if kind == "input":
                result = env[n.a]
            elif kind == "var":
                result = env[n.index]
            elif kind == "const":
                result = self.ground(n.a)
            elif kind == "fn":
                if n.b.kind_name == "const":
                    value = ir.to_sympy(n)
                    result = self.ring.ground_new(polys.domain.from_sympy(value if polys.domain != RR else sp.Float(value.evalf())))
                else:
                    result = env[(n.index, 1)]
            elif kind == "lin":  # b + sum c t, accumulated in place term by term as `+` and `*` would
                result = self.ring.zero
                if n.b != 0:
                    result.update(self.ground(n.b))
                for i, c in n.a.items():
                    t = visit(nodes[i])
                    scale = None if (c == 1 and not isinstance(c, float)) else self.ground(c).get(self.ring.zero_monom, zero)
                    _accumulate(result, t, scale, zero)
            else:  # mono
                result = None  # 1, whose product with the first factor is that factor
                for i, e in n.a.items():
                    factor = nodes[i]
                    if e < 0:
                        t = env[(i, e)]
                    elif e == 1:
                        t = visit(factor)
                    else:
                        t = polys.canonical(visit(factor) ** e)
                    result = polys.canonical(t if result is None else result * t)
                if result is None:
                    result = self.ring.one
            if self.limit is not None and len(result) > self.limit:
                raise TooLong(f"an intermediate of {len(result)} terms")
            cache[n.index] = result
            return result

        return visit(node)


def _accumulate(result, t, scale, zero) -> None:
    """result += t (times the domain element `scale` unless None), in place, with the values that
    `result + t * scale` gives: each coefficient zero + v * scale, then added to result's, zeros
    dropped (SymPy's `PolyElement.__mul__` and `__add__`, without copying result for each term)."""
    get = result.get
    for k, v in t.items():
        if scale is not None:
            v = zero + v * scale
            if not v:
                continue
        v = get(k, zero) + v
        if v:
            result[k] = v
        else:
            result.pop(k, None)


# -- counting ------------------------------------------------------------------------------------


def count_ops(expr: sp.Expr) -> int:
    """`sympy.count_ops(expr)` (visual=False), computed without building the negations and the
    numerator and denominator products SymPy's walk builds (most of the closed forms' time went
    there). Sums, products, powers, numbers, symbols and functions follow SymPy's rules, quirks
    included (the additions of a negated sum are not counted); anything else is SymPy's."""
    if expr.is_Rational:
        return 0 if expr is sp.S.One else (expr.p < 0) + (expr.q != 1)
    if expr.is_Atom:
        return 0
    if expr.is_Mul:
        args = expr.args
        if sum(1 for a in args if a.is_Number) > 1:  # an unevaluated product: as SymPy walks it
            return sp.count_ops(expr)
        return _mul_ops(args[0], args[1:]) if args[0].is_Number else _mul_ops(sp.S.One, args)
    if expr.is_Add:
        total = 0
        negatives = 0
        for i, term in enumerate(expr.args):
            if _is_negative_term(term):
                negatives += 1
                total += _negated_ops(term) + (i > 0)
            else:
                total += count_ops(term) + (i > 0)
        return total + (negatives == len(expr.args))
    if expr.is_Pow:
        if expr.exp is sp.S.NegativeOne:
            return 1 + count_ops(expr.base)
        if expr.base is sp.S.Exp1:
            return sp.count_ops(expr)
        return 1 + count_ops(expr.base) + count_ops(expr.exp)
    if expr.is_Function and not isinstance(expr, sp.exp):
        return 1 + sum(count_ops(a) for a in expr.args)
    return sp.count_ops(expr)


def _is_negative_term(term) -> bool:
    """SymPy's `_coeff_isneg`: a negative number, or a product with a negative number first."""
    first = term.args[0] if term.is_Mul else term
    return first.is_Number and _negative(first)


def _negative(c) -> bool:
    """`bool(c.is_extended_negative)` of a SymPy number, by its value: asked of every new Float,
    the assumption system took a tenth of a millisecond (a third of the closed forms' counting)."""
    if c.is_Rational:
        return c.p < 0
    if c.is_Float:
        return float(c) < 0  # nan and -0.0 are not negative, -inf is, as SymPy says
    return bool(c.is_extended_negative)


def _negated_ops(term) -> int:
    """count_ops of -term for a term with a negative coefficient (SymPy builds -term)."""
    if term.is_Number:
        return count_ops(-term)
    c, rest = term.args[0], term.args[1:]
    if c is sp.S.NegativeOne:
        return count_ops(rest[0]) if len(rest) == 1 else _mul_ops(sp.S.One, rest)
    if len(rest) == 1 and rest[0].is_Add:  # -c (a + b): SymPy distributes it
        return count_ops(sp.Mul(-c, rest[0]))
    return _mul_ops(-c, rest)


def _mul_ops(c, factors) -> int:
    """count_ops of the product c * factors (c a SymPy number, One for none; factors not numbers),
    as SymPy walks a Mul: a negative coefficient a negation (and the negated product in its
    place), then the numerator over the denominator (`sympy.fraction`), else one multiplication
    fewer than the arguments."""
    total = 0
    if _negative(c):
        total += 1
        if c is sp.S.NegativeOne:
            if len(factors) == 1:  # SymPy goes on with the factor itself, still in its product branch
                return total + _fraction_ops(sp.S.One, factors, single=True)
            c = sp.S.One
        elif len(factors) == 1 and factors[0].is_Add:  # -(c (a + b)) is distributed: a sum, its terms' operations
            return total + sum(count_ops(t) for t in sp.Mul(-c, factors[0]).args)
        else:
            c = -c
    return total + _fraction_ops(c, factors)


def _fraction_ops(c, factors, single: bool = False) -> int:
    args = ([c] if c is not sp.S.One else []) + list(factors)
    numer, denom = [], []
    for term in args:
        if term.is_Pow:
            base, e = term.args
            if e.is_negative:
                denom.append(base if e is sp.S.NegativeOne else sp.Pow(base, -e))
            else:
                numer.append(term)
        elif term.is_Rational and not term.is_Integer:
            if term.p != 1:
                numer.append(sp.Integer(term.p))
            denom.append(sp.Integer(term.q))
        else:
            numer.append(term)
    if all(t.is_Integer for t in numer):  # n an integer: one division
        value = math.prod(int(t) for t in numer)
        return 1 + (value < 0) + count_ops(sp.Mul(*denom))
    if denom:
        d = sp.Mul(*denom)
        n = numer[0] if len(numer) == 1 else sp.Mul(*numer)
        return (0 if d.is_Integer else count_ops(d)) + 1 + count_ops(n)
    if single:  # -x of a lone factor x: SymPy counts x's own operation, then its arguments
        (a,) = args
        own = 1 if a.args and (a.is_Pow or a.is_Function) else 0
        return own + sum(count_ops(arg) for arg in a.args)
    return len(args) - 1 + sum(count_ops(t) for t in args)


# -- step 5: grouping ---------------------------------------------------------------------------


def _horner(leaves: dict[tuple, sp.Expr], gens: Sequence[sp.Symbol]) -> sp.Expr:
    """sum_k leaf_k * gens^monom_k with common powers factored out greedily: the generator in most
    terms first (ties: the higher common power, then the earlier generator), x^e pulled out at
    once (a multivariate Horner scheme)."""

    def build(items: list[tuple[tuple, sp.Expr]]) -> sp.Expr:
        best, best_key = None, None
        for v in range(len(gens)):
            having = [m[v] for m, _ in items if m[v] > 0]
            if len(having) >= 2:
                key = (len(having), min(having), -v)
                if best_key is None or key > best_key:
                    best, best_key = v, key
        if best is None:
            return sp.Add(*(times(leaf, sp.Mul(*(g**e for g, e in zip(gens, m) if e))) for m, leaf in items))
        power = best_key[1]
        inside = [(tuple(e - power if k == best else e for k, e in enumerate(m)), leaf) for m, leaf in items if m[best] > 0]
        outside = [(m, leaf) for m, leaf in items if m[best] == 0]
        return gens[best] ** power * build(inside) + build(outside)

    return build(sorted(leaves.items())) if leaves else sp.Integer(0)


def _coefficient_expr(terms: dict, gens, to_sympy) -> sp.Expr:
    """A polynomial in the parameters, grouped by them (`_horner`), or `factor`ed when shorter."""
    leaves = {m: to_sympy(c) for m, c in terms.items()}
    if len(terms) < 2:
        return _horner(leaves, gens)
    grouped = sp.factor_terms(_horner(leaves, gens))
    if len(terms) <= 12 and not any(isinstance(c, sp.Float) for c in leaves.values()):
        factored = sp.factor(sp.Add(*(c * sp.Mul(*(g**e for g, e in zip(gens, m))) for m, c in leaves.items())))
        if count_ops(factored) < count_ops(grouped):
            return factored
    return grouped


def _group(p, polys: _Polynomials, grouping: list[int]) -> sp.Expr:
    """Collect by the monomials in the `grouping` generators (velocities, trig), factor them out
    greedily (`_horner`); the leaves are the parameter polynomials, grouped the same way."""
    gens = polys.gens
    inner_positions = [k for k in range(len(gens)) if k not in set(grouping)]
    collected: dict[tuple, dict] = {}
    for monom, coeff in p.items():
        outer = tuple(monom[k] for k in grouping)
        inner = tuple(monom[k] for k in inner_positions)
        collected.setdefault(outer, {})[inner] = coeff
    inner_gens = [gens[k] for k in inner_positions]
    leaves = {outer: _coefficient_expr(inner, inner_gens, polys.to_sympy) for outer, inner in collected.items()}
    return _horner(leaves, [gens[k] for k in grouping])


def _flat(p, polys: _Polynomials) -> sp.Expr:
    gens = polys.gens
    return sp.Add(*(times(polys.to_sympy(c), sp.Mul(*(g**e for g, e in zip(gens, m) if e))) for m, c in sorted(p.items())))


def _flat_ops(p, weights: Sequence[int] = ()) -> int:
    """`count_ops` of the flat sum of `p`'s terms, counted on the terms (building the sum as a
    SymPy expression takes longer than the rest of `closed_form`): per term its factors - 1 (a
    coefficient other than +-1 is a factor) plus one per power plus the `weights` of its
    generators (the operations inside an opaque one, sign(qd1)), plus the additions, plus one
    negation when every term is negative."""
    if not p:
        return 0
    total = len(p) - 1
    negative = 0
    for monom, coeff in p.items():
        unit = coeff == 1 or coeff == -1
        factors = sum(1 for e in monom if e) + (0 if unit else 1)
        total += max(factors - 1, 0) + sum(1 for e in monom if e > 1)
        total += sum(w for w, e in zip(weights, monom) if e)
        negative += coeff < 0
    return total + (1 if negative == len(p) else 0)


# -- steps 6 and 7: the reading layout and the approximation ---------------------------------------


def _interval(angle: sp.Expr, limits: dict) -> tuple[float, float] | None:
    """The range of an angle a_0 + sum a_k q_k over the joint limits, or None when a joint has none."""
    lo = hi = 0.0
    for term in sp.Add.make_args(angle):
        if term.is_number:
            lo += float(term)
            hi += float(term)
            continue
        coeff, rest = term.as_coeff_Mul()
        if rest not in limits or limits[rest] is None:
            return None
        a, b = (float(coeff) * x for x in limits[rest])
        lo, hi = lo + min(a, b), hi + max(a, b)
    return lo, hi


def _cos_max(lo: float, hi: float, phase: float = 0.0) -> float:
    """max |cos(x - phase)| over [lo, hi], rounded up (phase pi/2 for the sine)."""
    if hi - lo >= math.pi or math.ceil((lo - phase) / math.pi) * math.pi + phase <= hi:
        return 1.0
    return min(1.0, max(abs(math.cos(lo - phase)), abs(math.cos(hi - phase))) * (1 + 1e-12) + 1e-15)


def _ranges(polys: _Polynomials, trig: _Trig, dynamics, opaque_back: dict) -> list[float]:
    """The largest |value| of each generator: a sine or cosine over the joint limits (1 without
    them), 1 for a velocity, acceleration, tip wrench or sign (per unit), |q| of a prismatic joint
    over its limits (inf without), inf for another opaque factor, nan for a parameter."""
    robot = dynamics.robot
    coordinates = getattr(robot, "coordinates", tuple(range(len(dynamics.q))))
    limits = {}
    for q, link in zip(dynamics.q, coordinates):
        bounds = robot.links[link].limits
        try:
            limits[q] = tuple(float(x) for x in bounds) if len(bounds) == 2 else None
        except TypeError:  # symbolic limits: as if there were none
            limits[q] = None
    out = [math.nan] * len(polys.gens)
    for key, (c, s) in trig.symbols.items():
        interval = _interval(trig.angles[key], limits)
        out[polys.position[c]] = 1.0 if interval is None else _cos_max(*interval)
        out[polys.position[s]] = 1.0 if interval is None else _cos_max(*interval, math.pi / 2)
    unit = {*dynamics.qd, *dynamics.qdd, *dynamics.f_tip} | {s for s in dynamics.trig}
    for k, g in enumerate(polys.gens):
        if g in unit:
            out[k] = 1.0
        elif g in opaque_back:
            out[k] = 1.0 if isinstance(opaque_back[g], (sp.sign, sp.sin, sp.cos)) else math.inf
        elif g in limits:
            out[k] = math.inf if limits[g] is None else max(abs(x) for x in limits[g])
    return out


def round_up(value: float, digits: int) -> float:
    """The smallest number of `digits` significant digits at least `value` (a bound stays a bound
    when printed)."""
    if value <= 0 or not math.isfinite(value):
        return value
    exact = Decimal(repr(value))  # the shortest decimal that reads back as `value`
    step = Decimal(1).scaleb(exact.adjusted() - digits + 1)
    return float((exact / step).to_integral_value(rounding=ROUND_CEILING) * step)


def _round_up(value: Fraction) -> float:
    result = float(value)
    return result if Fraction(result) >= value else math.nextafter(result, math.inf)


class _Reading:
    """Step 6, a polynomial as the items of the reading layout, and step 7, its approximation."""

    def __init__(self, polys: _Polynomials, ranges: list[float], velocity: list[int], collect: list[int], grouping: list[int]):
        self.polys = polys
        self.ranges = ranges
        self.velocity = velocity
        self.collect = collect
        self.monomial = [k for k in grouping if k not in set(velocity)]  # trig, opaque, prismatic q
        self.parameters = [k for k in range(len(polys.gens)) if k not in set(grouping)]

    def _magnitude(self, monom, positions) -> Fraction | float:
        value = 1.0
        for k in positions:
            if monom[k]:
                value *= self.ranges[k] ** monom[k]
        return value

    def approximate(self, p, tolerance: float):
        """`p` without its terms below `tolerance` times its largest term (each at its largest over
        the ranges), the bound (the exact sum of the dropped terms' largest magnitudes, rounded up)
        and that largest term's magnitude (the entry's scale)."""
        positions = [k for k in range(len(self.polys.gens)) if k not in set(self.parameters)]
        magnitude = {m: abs(float(c)) * self._magnitude(m, positions) for m, c in p.items()}
        finite = [v for v in magnitude.values() if math.isfinite(v)]
        if not finite:
            return p, 0.0, 0.0
        limit = tolerance * max(finite)
        dropped = [m for m, v in magnitude.items() if v < limit]
        bound = Fraction(0)
        for m in dropped:
            term = Fraction(abs(float(p[m])))
            for k in positions:
                if m[k]:
                    term *= Fraction(self.ranges[k]) ** m[k]
            bound += term
        drop = set(dropped)
        return self.polys.ring.from_dict({m: c for m, c in p.items() if m not in drop}), _round_up(bound), max(finite)

    def sizes(self, p) -> tuple:
        """(coefficient, largest |monomial|) of each numeric term of `p` (the rounding of printed
        coefficients costs |c - rounded c| times that); nothing for symbolic coefficients."""
        positions = [k for k in range(len(self.polys.gens)) if k not in set(self.parameters)]
        return tuple((float(c), self._magnitude(m, positions)) for m, c in sorted(p.items()))

    def items(self, p, opaque_back: dict) -> tuple:
        """The terms of `p` in reading order: grouped by velocity product (or else by base
        parameter), the groups in index order (qd1^2, qd1 qd2, ..., qd2^2); in a group the constant
        first, then the largest magnitude first (numeric) or the parameter order (symbolic)."""
        polys, gens = self.polys, self.polys.gens
        outer = [k for k in self.velocity if any(m[k] for m in p)] or [k for k in self.collect if any(m[k] for m in p)]
        inner = [k for k in self.parameters if k not in set(outer)]
        groups: dict = {}
        for m, c in p.items():
            key = tuple(m[k] for k in outer)
            mono = tuple(m[k] for k in self.monomial)
            groups.setdefault(key, {}).setdefault(mono, {})[tuple(m[k] for k in inner)] = c
        inner_gens = [gens[k] for k in inner]
        monomial_gens = [opaque_back.get(gens[k], gens[k]) for k in self.monomial]
        monomial_ranges = [self.ranges[k] for k in self.monomial]
        out = []
        for key in sorted(groups, key=lambda o: (any(o), tuple(-e for e in o))):
            terms = []
            for mono, coeffs in groups[key].items():
                numeric = all(not any(a) for a in coeffs)
                if numeric:
                    (c,) = coeffs.values()
                    coefficient = polys.to_sympy(c)
                    size = abs(float(c)) * math.prod(r**e for r, e in zip(monomial_ranges, mono) if e)
                    rank = (any(mono), 0, -size if math.isfinite(size) else -math.inf, ())
                else:
                    coefficient = _coefficient_expr(coeffs, inner_gens, polys.to_sympy)
                    rank = (any(mono), 1, 0.0, tuple(-e for e in max(coeffs)))
                if not any(mono) and coefficient.is_Add:  # the constant: its terms, in parameter order
                    for k, part in enumerate(coefficient.as_ordered_terms()):
                        terms.append(((*rank, (k,)), part))
                    continue
                expr = times(coefficient, sp.Mul(*(g if e == 1 else g**e for g, e in zip(monomial_gens, mono) if e)))
                terms.append(((*rank, tuple(-e for e in mono)), expr))
            terms = [e for _, e in sorted(terms, key=lambda t: t[0])]
            factor = sp.Mul(*(gens[k] ** e for k, e in zip(outer, key) if e))
            if factor == 1:
                out += terms
            elif len(terms) == 1:
                out.append(factor * terms[0])
            else:
                out.append((factor, tuple(terms)))
        return tuple(out)


def times(c: sp.Expr, m: sp.Expr) -> sp.Expr:
    """c * m as SymPy's `Mul` makes it, for a number c and a product m of powers: the number
    first, then m's factors in m's (canonical) order, without `Mul`'s flattening, whose queries
    of a new Float's assumptions took most of the reading layout's time; c itself when m is 1.
    Anything else (c not a finite nonzero number other than 1, a factor that is a sum, a product
    or a number, which Mul would distribute over or merge) goes through `Mul`."""
    if m is sp.S.One:
        return c
    if c.is_Float:
        plain = math.isfinite(float(c)) and float(c) != 0
    else:
        plain = c.is_Rational and c is not sp.S.One and c.p != 0
    factors = m.args if m.is_Mul else (m,)
    if plain and not any(f.is_Add or f.is_Mul or f.is_Number or (f.is_Pow and (f.base.is_Number or f.base.is_Add))
                         for f in factors):
        return sp.Mul._from_args((c, *factors))
    return sp.Mul(c, m)


def _sum_of_items(items) -> sp.Expr:
    """The expression of a reading layout's items."""
    return sp.Add(*(it if isinstance(it, sp.Expr) else it[0] * sp.Add(*it[1]) for it in items))


# -- the public functions -----------------------------------------------------------------------


def _partitions(run: tuple[int, ...]):
    """The ways to cut a run into consecutive blocks (2^(k-1) of them)."""
    for cuts in itertools.product((False, True), repeat=len(run) - 1):
        blocks, start = [], 0
        for k, cut in enumerate(cuts, start=1):
            if cut:
                blocks.append(run[start:k])
                start = k
        blocks.append(run[start:])
        yield tuple(blocks)


@paused()
def closed_form(program: Program, dynamics, *, layout: str = "terms", tolerance: float = 0.0,
                roundoff: float = 1e-12, budget: int | None = None, compare: bool = False,
                max_variants: int = 16) -> ClosedForm:
    """The closed form of one term (`program` from `dynamics.programs`); see the module docstring.

    `layout` is "terms" (the reading layout, step 6) or "nested" (step 5, fewest operations);
    `compare` also counts the operations of the nested layout when the reading one is chosen.
    `tolerance` > 0 drops the terms below that fraction of their entry's largest term and bounds the
    error (step 7; numeric models only). `roundoff` is the relative size below which float
    coefficients count as round-off. With a `budget` (operations), `TooLong` is raised as soon as
    the form is sure, or all but sure, to exceed it: an expansion that outgrows it is stopped."""
    if layout not in LAYOUTS:
        raise ValueError(f"layout is one of {', '.join(LAYOUTS)}, not {layout!r}")
    if not 0 <= tolerance < 1:
        raise ValueError(f"tolerance is a fraction in [0, 1), not {tolerance!r}")
    start = time.perf_counter()
    inputs = program.input_symbols()
    q = dynamics.q
    taken = {s.name for s in inputs} | {s.name for s in dynamics.trig}
    trig = _Trig(dynamics.trig, q, parallel_runs(dynamics.robot), taken)
    trig_symbols = {x for pair in trig.symbols.values() for x in pair}
    parts = _Program(program, {s.name for s in dynamics.trig})
    extra_trig = set(dynamics.trig) - trig_symbols  # trig symbols left out of the ring (odd angles)
    symbols = natural_sorted(s for s in inputs if s not in trig_symbols) + natural_sorted(extra_trig)
    opaque = {parts.sympy(key): key for key in parts.opaque}  # the SymPy forms sort the generators
    opaque_symbols = {opaque[e]: sp.Dummy(f"opaque{k}") for k, e in enumerate(sorted(opaque, key=sp.default_sort_key))}
    domain = parts.domain
    polys = _Polynomials(trig, symbols + list(opaque_symbols.values()), domain, roundoff)
    R = polys.ring
    env: dict = {g.name: R.gens[k] for k, g in enumerate(polys.gens) if not isinstance(g, sp.Dummy)}
    kept = {v.index for v in parts.assignments}
    for v in parts.ir.assignments:  # the trig table's variables: their generators
        if v.index not in kept and v.a in env:
            env[v.index] = env[v.a]
    env.update({key: R.gens[polys.position[d]] for key, d in opaque_symbols.items()})
    # a bounded expansion: an exact closed form over budget shows in its intermediates already
    limit = budget + 200 if budget is not None and not tolerance else None
    evaluate = _RingEvaluator(polys, env, limit)
    for v in parts.assignments:
        env[v.index] = evaluate(v.b)

    # variants: one per combination of run partitions (cumulative angles per block)
    per_run = [list(_partitions(run)) for run in trig.runs]
    variants = list(itertools.product(*per_run)) if math.prod(len(v) for v in per_run) <= max_variants else [tuple((run,) for run in trig.runs)]
    variants = [tuple(block for blocks in v for block in blocks) for v in variants] or [()]
    rules = polys.rules()
    base_keys = [(j,) for j in sorted(j for (j, *rest) in trig.symbols if not rest)]
    lone_keys = [k for k in base_keys if not any(k[0] in run for run in trig.runs)]
    moving = [*dynamics.qd, *dynamics.qdd, *dynamics.f_tip]
    velocity = [polys.position[s] for s in moving if s in polys.position]
    opaque_positions = [polys.position[d] for d in opaque_symbols.values()]
    trig_positions = sorted(polys.trig_positions)
    q_positions = [polys.position[s] for s in q if s in polys.position]  # prismatic joints
    grouping = velocity + opaque_positions + q_positions + trig_positions
    # a model in its base parameters reads as a linear combination of them (Khalil & Dombre 14.5)
    collect = [polys.position[s] for s in getattr(dynamics, "collect", ()) if s in polys.position]

    opaque_back = {d: parts.sympy(key, inline=True) for key, d in opaque_symbols.items()}  # sign(x5): x5 written out
    weights = [count_ops(opaque_back[g]) if g in opaque_back else 0 for g in polys.gens]
    ranges = _ranges(polys, trig, dynamics, opaque_back)
    if tolerance and any(math.isnan(r) for r in ranges):
        raise ValueError(f"{program.name}: tolerance needs a numeric model (free parameters: "
                         f"{', '.join(g.name for g, r in zip(polys.gens, ranges) if math.isnan(r))})")
    reading = _Reading(polys, ranges, velocity, collect, grouping)
    rows, cols = program.shape
    out = parts.outputs
    symmetric = rows == cols and all(out[i][j] is out[j][i] for i in range(rows) for j in range(i))
    entries = [[sp.Integer(0)] * cols for _ in range(rows)]
    ops = [[0] * cols for _ in range(rows)]
    items = [[()] * cols for _ in range(rows)]
    bounds = [[0.0] * cols for _ in range(rows)]
    scales = [[0.0] * cols for _ in range(rows)]
    sizes = [[()] * cols for _ in range(rows)]
    counts = [[(0, 0)] * cols for _ in range(rows)]
    polynomial_ops = terms_ops = 0
    nested_ops = 0 if layout == "nested" or compare else None
    compared = []  # the reading layout's entries, for `compare`

    def nested(kept) -> tuple[sp.Expr, int]:
        """Step 5's form of an entry and its operations: grouped, or flat where grouping did not pay."""
        grouped = _group(kept, polys, collect or grouping).xreplace(opaque_back)
        count = count_ops(grouped)
        if domain != EX and _flat_ops(kept, weights) < count:
            flat_expr = _flat(kept, polys).xreplace(opaque_back)
            flat_count = count_ops(flat_expr)
            if flat_count < count:
                return flat_expr, flat_count
        return grouped, count

    polynomials: dict = {}  # the entries in the ring, all first: an over-budget form is refused before any normal form
    for i in range(rows):
        for j in range(cols):
            if not (symmetric and j < i):
                polynomials[i, j] = polys.chop(evaluate(out[i][j]))
                if limit is not None and sum(len(p) // 2 for p in polynomials.values()) > budget:
                    raise TooLong(f"{program.name}: more than {budget} operations")  # the normal forms do not halve it
    ahead = sum(len(p) // 2 for p in polynomials.values())  # the lower bounds of the entries still to come
    for i in range(rows):
        for j in range(cols):
            if symmetric and j < i:
                for grid in (entries, ops, items, bounds, scales, sizes, counts):
                    grid[i][j] = grid[j][i]
                continue
            p = polynomials[i, j]
            ahead -= len(p) // 2
            if limit is not None and terms_ops + len(p) // 2 + ahead > budget:  # the normal forms do not halve it
                raise TooLong(f"{program.name}: more than {budget} operations")
            bare = polys.shortest_normal_form(p, base_keys)
            polynomial_ops += _flat_ops(bare, weights) if domain != EX else polys.cost(bare)
            best = None
            for partition in variants:
                candidate = polys.in_cumulative_angles(p, [b for b in partition if len(b) > 1])
                keys = [b[: t + 1] for b in partition for t in range(len(b))] + lone_keys
                candidate = polys.shortest_normal_form(candidate, keys)
                candidate = polys.merge_angle_sums(candidate, rules)
                if best is None or polys.cost(candidate) < polys.cost(best):
                    best = candidate
            kept, bounds[i][j], scales[i][j] = reading.approximate(best, tolerance) if tolerance else (best, 0.0, 0.0)
            if tolerance:
                sizes[i][j] = reading.sizes(kept)
            counts[i][j] = (len(best), len(kept))
            flat = _flat_ops(kept, weights) if domain != EX else polys.cost(kept)
            if budget is not None and layout == "terms" and terms_ops + flat + ahead > budget:
                raise TooLong(f"{program.name}: more than {budget} operations")
            items[i][j] = reading.items(kept, opaque_back)
            expr = _sum_of_items(items[i][j])
            count = count_ops(expr)
            terms_ops += count
            if layout == "nested":
                expr, count = nested(kept)
                nested_ops += count
                if budget is not None and nested_ops > budget:
                    raise TooLong(f"{program.name}: more than {budget} operations")
            elif compare:
                compared.append(kept)  # counted once the reading form is within the budget
            entries[i][j] = expr
            ops[i][j] = count
    if compare and layout != "nested":
        nested_ops = sum(nested(kept)[1] for kept in compared)
    matrix = sp.ImmutableMatrix(entries)
    used = matrix.free_symbols
    definitions = {**{s: e for s, e in dynamics.trig.items() if s in extra_trig}, **trig.definitions()}
    table = tuple((s, definitions[s]) for s in natural_sorted(s for s in definitions if s in used))
    return ClosedForm(
        program.name,
        matrix,
        table,
        tuple(tuple(r) for r in ops),
        symmetric,
        time.perf_counter() - start,
        program.doc,
        polynomial_ops,
        layout=layout,
        items=tuple(tuple(r) for r in items),
        bounds=tuple(tuple(r) for r in bounds),
        scales=tuple(tuple(r) for r in scales),
        sizes=tuple(tuple(r) for r in sizes),
        counts=tuple(tuple(r) for r in counts),
        tolerance=tolerance,
        terms_ops=terms_ops,
        nested_ops=nested_ops,
    )


def closed_forms(dynamics, terms: Iterable[str] = CLOSED_FORM_TERMS, *, budget: int | None = None,
                 **options) -> dict[str, ClosedForm | None]:
    """Closed forms of the `terms` of `dynamics` that it has (derived, or built from the derived
    ones: `Dynamics.available`); with a `budget`, a term whose closed form exceeds it maps to None
    (it is printed as its program)."""
    out: dict[str, ClosedForm | None] = {}
    for t in terms:
        program = dynamics.available(t)
        if program is not None:
            try:
                out[t] = closed_form(program, dynamics, budget=budget, **options)
            except TooLong:
                out[t] = None
    return out
