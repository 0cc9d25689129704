"""A fast intermediate representation for symdyn's straight-line programs.

Straight-line SSA over real scalars. Every value is a `Node` of one `Graph`; nodes are built with
Python's operators (+, -, *, /, ** int, unary -) and the functions of this module (`sin`, `cos`,
`tan`, `exp`, `log`, `sqrt`, `sign`, `abs`, ...), so that algorithm code written for numbers runs on
them unchanged. A node is one of

- ``input``:  a named input scalar (``Graph.input``);
- ``const``:  an exact number (int or `fractions.Fraction`) or a Python float;
- ``lin``:    a linear combination  sum_i c_i * t_i + c_0  (operand index -> numeric coefficient);
- ``mono``:   a monomial  prod_i f_i ** e_i  (operand index -> integer exponent), coefficient-free;
- ``fn``:     a function application f(a) (sin, cos, tan, exp, log, sqrt, sign, abs, asin, acos,
              atan, sinh, cosh, tanh);
- ``var``:    a named program variable (``Graph.record``), an opaque operand standing for its
              definition.

Design
------
*Where the coefficient lives.* Numbers live only in the linear-combination layer: ``3*x*y`` is
``lin({mono(x, y): 3})`` and ``-x`` is ``lin({x: -1})``; monomials never carry a coefficient, so
``x*y`` has one node whatever multiple of it is used, and a product takes its operands'
coefficients out first (``(2*x)*(3*y)`` is ``6*mono(x, y)``).

*Flattening.* Unnamed nodes are views: a sum reads the terms of an unnamed ``lin`` operand, a
product the factors of an unnamed ``mono`` (and the coefficient of a one-term ``lin``), as SymPy's
automatic evaluation does: ``(a + b) + c`` is one ``lin``, ``(x*y)*z`` one ``mono``, ``x*x`` is
``x**2``, ``(3*x*y)**2`` is ``9*x**2*y**2``, a number times an unnamed sum distributes
(``2*(a + b)`` is ``2*a + 2*b``, floats too, like SymPy 1.14), and a product that reduces to a
number times one sum distributes as well (SymPy's two-argument rule). Like terms and like factors
combine exactly; a zero coefficient or exponent drops its term or factor, so ``(a + b) - (b + a)``
is the exact zero node; a coefficient of +-1.0 is the exact +-1 (``1.0*x`` is ``x`` in IEEE
arithmetic, where SymPy keeps the multiplication). ``sqrt(a)**2`` folds to ``a``. Exact zeros and ones fold at construction
(``x*0``, ``x*1``, ``x + 0``, ``x**0``), constants fold (exact `Fraction` arithmetic; floats
evaluate; a float zero becomes the exact zero, like SymPy's ``0.0*x -> 0``), and sin, cos, tan,
sign, abs, ... take a negative (or, for sign and abs, positive) coefficient out of a one-term
argument (``sin(-x) = -sin(x)``, ``cos(-x) = cos(x)``, ``sign(2.5*x) = sign(x)``).

*Naming.* ``Graph.record(node, name)`` (what symdyn's ``Recorder.__call__`` does on every
intermediate) returns a ``var`` node for a non-trivial node. A ``var`` is never looked into by the
flattening rules: it is an operand like an input, so ``record(a + b) + c`` is a two-term sum.
Inputs, constants, variables and negated inputs or variables are trivial (returned as they are).
Recording a value again returns its variable; recording the negation of a recorded value returns
``-var`` (a trivial node), so a program stores ``e`` once and prints ``-x`` where it needs ``-e``.

*Value numbering.* Every node except ``var`` is hash-consed on a structural key built from operand
indices and exact constants (operands sorted by index; floats tagged so that ``2.0`` and ``2``
stay apart): building the same value twice gives the same node, and ``-e`` of an existing ``e`` is
found by its key (`Graph.find_negation`, without building it). Node indices follow construction
order; no key, ordering or printed text depends on ``id()``, on string hashing or on set order, so
numbering and printed code are identical under any PYTHONHASHSEED.

*Counting.* `operations` counts a node as a tree (variables, inputs and constants are leaves) the
way symdyn's ``count_operations`` counts the equivalent SymPy expression: a sum of k terms k - 1
additions, negation free, a product of k factors k - 1 multiplications, a coefficient other than
exact +-1 one more, ``x**n`` n - 1 multiplications (``x**-n`` one more, the division), functions
(and SymPy's non-integer powers, ``sqrt``) counted apart.

Only the standard library, SymPy (for `from_sympy` / `to_sympy`) and NumPy (for the vectorized
evaluator) are used; nothing on the construction path calls SymPy.
"""

from __future__ import annotations

import builtins
import keyword
import math
import numbers
import re
from fractions import Fraction
from typing import Callable, Iterable, Mapping, Sequence

__all__ = [
    "Node", "Graph", "Program", "KINDS", "FUNCTIONS",
    "sin", "cos", "tan", "exp", "log", "sqrt", "sign", "abs", "absolute", "asin", "acos", "atan", "sinh",
    "cosh", "tanh",
    "from_sympy", "to_sympy", "replay", "transfer", "leaves", "operations", "partial", "c_code", "python_code",
    "Language", "LANGUAGES", "Printer", "used_inputs", "reads",
]

INPUT, CONST, LIN, MONO, FN, VAR = range(6)
KINDS = ("input", "const", "lin", "mono", "fn", "var")

_babs = builtins.abs
_isqrt = math.isqrt

# unary functions: float evaluation, oddness (f(-x) = -f(x)), evenness (f(-x) = f(x)), value at exact 0
_ODD = frozenset(("sin", "tan", "asin", "atan", "sinh", "tanh", "sign"))
_EVEN = frozenset(("cos", "cosh", "abs"))
_AT_ZERO = {"sin": 0, "tan": 0, "asin": 0, "atan": 0, "sinh": 0, "tanh": 0, "cos": 1, "cosh": 1, "exp": 1,
            "sign": 0, "abs": 0, "sqrt": 0}
FUNCTIONS = ("sin", "cos", "tan", "exp", "log", "sqrt", "sign", "abs", "asin", "acos", "atan", "sinh", "cosh",
             "tanh")
_FLOAT_FN = {"sin": math.sin, "cos": math.cos, "tan": math.tan, "exp": math.exp, "log": math.log,
             "sqrt": math.sqrt, "asin": math.asin, "acos": math.acos, "atan": math.atan, "sinh": math.sinh,
             "cosh": math.cosh, "tanh": math.tanh}


# --------------------------------------------------------------------------------------- numbers

def _number(v):
    """`v` as an IR number (int, Fraction or float), or NotImplemented."""
    t = v.__class__
    if t is int or t is float or t is Fraction:
        return v
    if t is bool:
        return int(v)
    if isinstance(v, numbers.Integral):
        return int(v)
    if isinstance(v, numbers.Rational):
        f = Fraction(int(v.numerator), int(v.denominator))
        return f.numerator if f.denominator == 1 else f
    if isinstance(v, numbers.Real):
        return float(v)
    return NotImplemented


def _ckey(v):
    """A number as a key component: floats tagged so that 2.0 and 2 differ (2.0 == 2 in Python)."""
    return v if v.__class__ is not float else (v,)


def _npow(c, e: int):
    """c ** e, exact for exact c (a Fraction for negative e)."""
    if e >= 0 or c.__class__ is float:
        return c ** e
    if c == 0:
        raise ZeroDivisionError("0 to a negative power")
    f = Fraction(1) / (Fraction(c) ** -e)
    return f.numerator if f.denominator == 1 else f


def _ninv(c):
    """1 / c, exact for exact c."""
    if c.__class__ is float:
        return 1.0 / c
    if c == 0:
        raise ZeroDivisionError("division by an exact zero")
    f = Fraction(1) / c
    return f.numerator if f.denominator == 1 else f


def _nsign(v) -> int:
    return (v > 0) - (v < 0)


# ------------------------------------------------------------------------------------------ nodes

try:  # SymPy's strict sympify asks float() of an operand: a node answers that it is not SymPy's
    from sympy.core.sympify import SympifyError as _SympifyError
except ImportError:  # pragma: no cover - SymPy is a dependency; the IR itself does not need it
    _SympifyError = TypeError


class _NoValue(TypeError, _SympifyError):
    """float() of a node that is not a constant (a TypeError; to SymPy, not sympifiable, so that
    SymPy's operators return NotImplemented and the node's reflected operator runs)."""


class Node:
    """A value of a `Graph` (a small handle: its graph, index, kind and payload).

    Payload by kind: input (name, None); const (value, None); lin ({index: coeff} sorted by index,
    constant term); mono ({index: exponent} sorted by index, None); fn (function name, argument
    node); var (name, definition node). Arithmetic with nodes and numbers builds nodes of the same
    graph. ``==`` is structural identity (value numbering makes equal constructions the same node;
    a constant node equals its number), ``hash`` is consistent with it."""

    __slots__ = ("g", "index", "kind", "a", "b")

    def __init__(self, g, index, kind, a, b):
        self.g = g
        self.index = index
        self.kind = kind
        self.a = a
        self.b = b

    # -- structure
    @property
    def kind_name(self) -> str:
        return KINDS[self.kind]

    @property
    def name(self) -> str | None:
        """The name of an input or a variable (else None)."""
        return self.a if self.kind in (INPUT, VAR) else None

    @property
    def definition(self) -> "Node | None":
        """The node a variable stands for (else None)."""
        return self.b if self.kind == VAR else None

    @property
    def value(self):
        """The number of a constant node (else None)."""
        return self.a if self.kind == CONST else None

    def operands(self) -> list:
        """The nodes this node reads directly (a variable reads none: it is a leaf)."""
        if self.kind in (LIN, MONO):
            nodes = self.g.nodes
            return [nodes[i] for i in self.a]
        if self.kind == FN:
            return [self.b]
        return []

    def is_trivial(self) -> bool:
        return self.g.is_trivial(self)

    def __repr__(self) -> str:
        return f"<Node {self.index} {KINDS[self.kind]}: {self.g.text(self)}>"

    def __str__(self) -> str:
        return self.g.text(self)

    # -- comparisons and conversions
    def __eq__(self, other):
        if other.__class__ is Node:
            return self is other
        if self.kind == CONST:
            v = _number(other)
            return v is not NotImplemented and self.a == v
        return False

    def __ne__(self, other):
        return not self.__eq__(other)

    def __hash__(self):
        return hash(self.a) if self.kind == CONST else self.index

    def __bool__(self):
        return not (self.kind == CONST and self.a == 0)

    def __float__(self):
        if self.kind == CONST:
            return float(self.a)
        raise _NoValue(f"the {KINDS[self.kind]} node {self} has no numeric value")

    # -- arithmetic (a SymPy operand is lowered into the graph: inputs by its symbols' names)
    def _foreign(self, other):
        """`other` (a SymPy scalar expression) as a node or number of this graph, else None."""
        if getattr(other, "is_Matrix", True) is False and hasattr(other, "free_symbols"):
            return self.g.lower(other)
        return None

    def __add__(self, other):
        if other.__class__ is Node:
            return self.g._add(self, other, 1)
        v = _number(other)
        if v is NotImplemented:
            o = self._foreign(other)
            return NotImplemented if o is None else self + o
        return self.g._shift(self, v)

    def __radd__(self, other):
        v = _number(other)
        if v is NotImplemented:
            o = self._foreign(other)
            return NotImplemented if o is None else o + self
        return self.g._shift(self, v)

    def __sub__(self, other):
        if other.__class__ is Node:
            return self.g._add(self, other, -1)
        v = _number(other)
        if v is NotImplemented:
            o = self._foreign(other)
            return NotImplemented if o is None else self - o
        return self.g._shift(self, -v)

    def __rsub__(self, other):
        v = _number(other)
        if v is NotImplemented:
            o = self._foreign(other)
            return NotImplemented if o is None else o - self
        return self.g._shift(self.g.scale(self, -1), v)

    def __mul__(self, other):
        if other.__class__ is Node:
            return self.g._mul(self, other)
        v = _number(other)
        if v is NotImplemented:
            o = self._foreign(other)
            return NotImplemented if o is None else self * o
        return self.g.scale(self, v)

    def __rmul__(self, other):
        v = _number(other)
        if v is NotImplemented:
            o = self._foreign(other)
            return NotImplemented if o is None else o * self
        return self.g.scale(self, v)

    def __truediv__(self, other):
        if other.__class__ is Node:
            return self.g._div(self, other)
        v = _number(other)
        if v is NotImplemented:
            o = self._foreign(other)
            return NotImplemented if o is None else self / o
        return self.g.scale(self, _ninv(v))

    def __rtruediv__(self, other):
        v = _number(other)
        if v is NotImplemented:
            o = self._foreign(other)
            return NotImplemented if o is None else o / self
        return self.g._prod(((self, -1),), v)

    def __neg__(self):
        return self.g.scale(self, -1)

    def __pos__(self):
        return self

    def __pow__(self, e):
        return self.g.pow(self, e)

    def __abs__(self):
        return self.g.fn("abs", self)


# ------------------------------------------------------------------------------------------ graph

class Graph:
    """The nodes of one or more programs: construction with value numbering, and recording.

    `record` names intermediates as symdyn's ``Recorder`` does; `variables` holds the variables in
    recording order; `program` makes a `Program` of them."""

    def __init__(self, prefix: str = "x", reserved: Iterable[str] = ()):
        self.nodes: list[Node] = []
        self.variables: list[Node] = []  # the var nodes in recording order
        self.prefix = prefix
        self._table: dict = {}
        self._names: dict[str, Node] = {}  # input and variable names -> nodes
        self._reserved = set(reserved)  # names no variable may take (membership only)
        self._recorded: dict[int, Node] = {}  # definition index -> its var
        self._sqrt: dict[int, Node] = {}  # sqrt node index -> its argument
        self._lowerer: Callable | None = None  # `lower`'s, with its cache (SymPy expression -> node)
        self._counter = 0
        self._text_cache: dict = {}
        self.zero = self.const(0)
        self.one = self.const(1)

    def __len__(self) -> int:
        return len(self.nodes)

    def _new(self, kind, a, b, key) -> Node:
        n = Node(self, len(self.nodes), kind, a, b)
        self.nodes.append(n)
        if key is not None:
            self._table[key] = n
        return n

    def _check(self, n: Node) -> Node:
        if n.g is not self:
            raise ValueError("the node belongs to another graph")
        return n

    def node(self, x) -> Node:
        """`x` as a node of this graph (numbers become constants)."""
        if x.__class__ is Node:
            return self._check(x)
        v = _number(x)
        if v is NotImplemented:
            if getattr(x, "is_Matrix", True) is False and hasattr(x, "free_symbols"):  # SymPy: lowered
                v = self.lower(x)
                return v if v.__class__ is Node else self.const(v)
            raise TypeError(f"cannot make a node of {x!r}")
        return self.const(v)

    # -- leaves
    def input(self, name: str) -> Node:
        """The input scalar `name` (the same node when asked again)."""
        key = (INPUT, name)
        hit = self._table.get(key)
        if hit is not None:
            return hit
        if name in self._names:
            raise ValueError(f"{name!r} already names a variable")
        n = self._new(INPUT, name, None, key)
        self._names[name] = n
        return n

    def inputs(self, names: Iterable[str]) -> list[Node]:
        return [self.input(s) for s in names]

    def const(self, v) -> Node:
        """The constant `v` (int, Fraction, float or any real number type; exact stays exact)."""
        v = _number(v)
        if v is NotImplemented:
            raise TypeError("not a real number")
        if v == 0:
            v = 0
        elif v.__class__ is Fraction and v.denominator == 1:
            v = v.numerator
        elif v.__class__ is float and not math.isfinite(v):
            raise ValueError(f"non-finite constant {v}")
        key = (CONST, _ckey(v))
        hit = self._table.get(key)
        return hit if hit is not None else self._new(CONST, v, None, key)

    # -- linear combinations
    def _lin(self, d: dict, c) -> Node:
        """The node of sum_i d[i] * node_i + c (d's coefficients nonzero)."""
        if c == 0:
            c = 0
        n = len(d)
        if n == 0:
            return self.const(c)
        if n == 1 and c == 0:
            for i, k in d.items():
                if k == 1 and k.__class__ is not float:
                    return self.nodes[i]
        items = sorted(d.items())
        if any(k.__class__ is float and (k == 1 or k == -1) for _, k in items):  # 1.0*x is x, exactly
            items = [(i, (1 if k > 0 else -1) if k.__class__ is float and (k == 1 or k == -1) else k) for i, k in items]
            if n == 1 and c == 0 and items[0][1] == 1:
                return self.nodes[items[0][0]]
        key = (LIN, c if c.__class__ is not float else (c,),
               tuple([(i, k) if k.__class__ is not float else (i, (k,)) for i, k in items]))
        hit = self._table.get(key)
        if hit is not None:
            return hit
        return self._new(LIN, dict(items), c, key)

    def _add(self, x: Node, y: Node, s: int) -> Node:
        """x + s*y for s = +-1."""
        if y.g is not self or x.g is not self:
            raise ValueError("the nodes belong to different graphs")
        ky = y.kind
        if ky == CONST:
            return self._shift(x, y.a if s > 0 else -y.a)
        kx = x.kind
        if kx == LIN:
            d = dict(x.a)
            c = x.b
        elif kx == CONST:
            if x.a == 0 and s > 0:
                return y
            d = {}
            c = x.a
        else:
            d = {x.index: 1}
            c = 0
        get = d.get
        if ky == LIN:
            for i, k in y.a.items():
                if s < 0:
                    k = -k
                v = get(i)
                if v is None:
                    d[i] = k
                else:
                    v = v + k
                    if v == 0:
                        del d[i]
                    else:
                        d[i] = v
            c = c + y.b if s > 0 else c - y.b
        else:
            i = y.index
            v = get(i)
            if v is None:
                d[i] = s
            else:
                v = v + s
                if v == 0:
                    del d[i]
                else:
                    d[i] = v
        return self._lin(d, c)

    def _shift(self, x: Node, v) -> Node:
        """x + v for a number v."""
        if v == 0:
            return x
        k = x.kind
        if k == CONST:
            return self.const(x.a + v)
        if k == LIN:
            return self._lin(x.a, x.b + v)
        return self._lin({x.index: 1}, v)

    def scale(self, x: Node, k) -> Node:
        """k * x for a number k (distributed over an unnamed sum)."""
        if k == 0:
            return self.zero
        if k == 1:  # 1.0*x is x, exactly
            return x
        if k == -1 and k.__class__ is float:
            k = -1
        kind = x.kind
        if kind == CONST:
            return self.const(x.a * k)
        if kind == LIN:
            d = {i: c * k for i, c in x.a.items()}
            if k.__class__ is float:
                d = {i: c for i, c in d.items() if c != 0}  # underflow
            return self._lin(d, x.b * k)
        i = x.index  # one term: the key directly
        key = (LIN, 0, ((i, k if k.__class__ is not float else (k,)),))
        hit = self._table.get(key)
        if hit is not None:
            return hit
        return self._new(LIN, {i: k}, 0, key)

    def linear(self, pairs: Iterable, const=0) -> Node:
        """sum c * x over (x, c) in `pairs` (x a node or a number, c a number) plus `const`, in one
        step (no intermediate sums are built)."""
        c0 = _number(const)
        checked = []
        for x, c in pairs:
            c = _number(c)
            if x.__class__ is not Node:
                c0 = c0 + _number(x) * c
            elif x.g is not self:
                raise ValueError("the node belongs to another graph")
            else:
                checked.append((x, c))
        return self._linear(checked, c0)

    def _linear(self, pairs, c0) -> Node:
        """`linear` on checked nodes and IR numbers."""
        d: dict = {}
        get = d.get
        for x, c in pairs:
            if c == 0:
                continue
            kind = x.kind
            if kind == LIN:
                one = c == 1 and c.__class__ is not float
                for i, k in x.a.items():
                    if not one:
                        k = k * c
                    v = get(i)
                    if v is None:
                        if k != 0:
                            d[i] = k
                    else:
                        v = v + k
                        if v == 0:
                            del d[i]
                        else:
                            d[i] = v
                c0 = c0 + x.b * c
            elif kind == CONST:
                c0 = c0 + x.a * c
            else:
                i = x.index
                v = get(i)
                if v is None:
                    d[i] = c
                else:
                    v = v + c
                    if v == 0:
                        del d[i]
                    else:
                        d[i] = v
        return self._lin(d, c0)

    def sum(self, xs: Iterable) -> Node:
        return self.linear([(x, 1) for x in xs])

    # -- products
    def _prod(self, pairs, coeff) -> Node:
        """coeff * prod x**e over (x, e) in `pairs` (integer e)."""
        d: dict = {}
        get = d.get
        nodes = self.nodes
        for x, e in pairs:  # the callers check that the nodes are this graph's
            if e == 0:
                continue
            kind = x.kind
            if kind == CONST:
                coeff = coeff * (x.a if e == 1 else _npow(x.a, e))
                continue
            if kind == LIN and x.b == 0 and len(x.a) == 1:
                for i, k in x.a.items():
                    coeff = coeff * (k if e == 1 else _npow(k, e))
                    x = nodes[i]
                    kind = x.kind
            if kind == MONO:
                for i, ex in x.a.items():
                    if e != 1:
                        ex = ex * e
                    v = get(i)
                    if v is None:
                        d[i] = ex
                    else:
                        v = v + ex
                        if v == 0:
                            del d[i]
                        else:
                            d[i] = v
            else:
                i = x.index
                v = get(i)
                if v is None:
                    d[i] = e
                else:
                    v = v + e
                    if v == 0:
                        del d[i]
                    else:
                        d[i] = v
        if coeff == 0:
            return self.zero
        if self._sqrt:  # sqrt(a)**e a**k in the form a**q sqrt(a)**r, r in {-1, 0, 1} of q's sign
            extra = []
            for i in [i for i in d if i in self._sqrt]:
                e = d[i]
                a = self._sqrt[i]
                k = get(a.index, 0)
                if -2 < e < 2 and k * e >= 0:
                    continue
                h = e + 2 * k
                q = h // 2 if h >= 0 else -((-h) // 2)
                r = h - 2 * q
                if r:
                    d[i] = r
                else:
                    del d[i]
                if k:
                    del d[a.index]
                if q:
                    extra.append((a, q))
            if extra:
                return self._prod([(nodes[i], e) for i, e in d.items()] + extra, coeff)
        if not d:
            return self.const(coeff)
        if len(d) == 1:
            for i, e in d.items():
                if e == 1:
                    return self.scale(nodes[i], coeff)
        items = sorted(d.items())
        key = (MONO, tuple(items))
        m = self._table.get(key)
        if m is None:
            m = self._new(MONO, dict(items), None, key)
        return self.scale(m, coeff)

    def _mul(self, x: Node, y: Node) -> Node:
        if y.g is not self:
            raise ValueError("the nodes belong to different graphs")
        kx = x.kind
        ky = y.kind
        if kx == CONST:
            return self.scale(y, x.a)
        if ky == CONST:
            return self.scale(x, y.a)
        if (kx == INPUT or kx == VAR) and (ky == INPUT or ky == VAR):  # the common x*y: key directly
            i = x.index
            j = y.index
            key = (MONO, ((i, 1), (j, 1)) if i < j else (((j, 1), (i, 1)) if j < i else ((i, 2),)))
            hit = self._table.get(key)
            if hit is not None:
                return hit
            return self._new(MONO, dict(key[1]), None, key)
        return self._prod(((x, 1), (y, 1)), 1)

    def _div(self, x: Node, y: Node) -> Node:
        if y.g is not self:
            raise ValueError("the nodes belong to different graphs")
        if y.kind == CONST:
            return self.scale(x, _ninv(y.a))
        return self._prod(((x, 1), (y, -1)), 1)

    def product(self, xs: Iterable, coeff=1) -> Node:
        """coeff times the product of `xs` (nodes, numbers, or (node, integer exponent) pairs)."""
        pairs = []
        for x in xs:
            if x.__class__ is tuple:
                pairs.append((self._check(x[0]), int(x[1])))
            elif x.__class__ is Node:
                pairs.append((self._check(x), 1))
            else:
                coeff = coeff * _number(x)
        return self._prod(pairs, _number(coeff))

    def pow(self, x, e) -> Node:
        """x ** e for an integer e (or e = k/2: sqrt(x) ** k)."""
        x = self.node(x)
        if e.__class__ is Node and e.kind == CONST:
            e = e.a
        if e.__class__ is not int:
            e = _number(e)
            if e is NotImplemented:
                return NotImplemented
            if e.__class__ is float and e.is_integer():
                e = int(e)
            elif e.__class__ is float and (2 * e).is_integer():
                e = Fraction(int(2 * e), 2)
            if e.__class__ is Fraction and e.denominator == 1:
                e = e.numerator
            if e.__class__ is Fraction:
                if e.denominator != 2:
                    raise ValueError(f"unsupported exponent {e} (integers and halves only)")
                return self._prod(((self.fn("sqrt", x), e.numerator),), 1)
            if e.__class__ is not int:
                raise ValueError(f"unsupported exponent {e} (integers and halves only)")
        if e == 0:
            return self.one
        if e == 1:
            return x
        return self._prod(((x, e),), 1)

    # -- functions
    def fn(self, name: str, x) -> Node:
        """name(x) for one of `FUNCTIONS`."""
        if name not in _AT_ZERO and name not in _FLOAT_FN:
            raise ValueError(f"unknown function {name!r}")
        x = self.node(x)
        kind = x.kind
        if kind == CONST:
            v = x.a
            if name == "sign":
                return self.const(_nsign(v))
            if name == "abs":
                return self.const(_babs(v))
            if name == "sqrt":
                if v < 0:
                    raise ValueError("sqrt of a negative constant")
                if v.__class__ is not float:
                    p, q = Fraction(v).numerator, Fraction(v).denominator
                    rp, rq = _isqrt(p), _isqrt(q)
                    if rp * rp == p and rq * rq == q:
                        return self.const(Fraction(rp, rq))
            elif v == 0 and name in _AT_ZERO:
                return self.const(_AT_ZERO[name])
            elif name in ("log", "acos") and v == 1:
                return self.zero
            if v.__class__ is float:
                return self.const(_FLOAT_FN[name](v))
        elif kind == LIN and x.b == 0 and len(x.a) == 1:
            ((i, c),) = x.a.items()
            if c < 0 and name in _ODD:
                return self.scale(self.fn(name, self.scale(x, -1)), -1)
            if c < 0 and name in _EVEN:
                return self.fn(name, self.scale(x, -1))
            if name == "sign":  # sign(c y) = sign(c) sign(y) for a positive number c
                return self.fn(name, self.nodes[i])
            if name == "abs":
                return self.scale(self.fn(name, self.nodes[i]), c)
        key = (FN, name, x.index)
        hit = self._table.get(key)
        if hit is not None:
            return hit
        n = self._new(FN, name, x, key)
        if name == "sqrt":
            self._sqrt[n.index] = x
        return n

    # -- recording
    def is_trivial(self, n: Node) -> bool:
        """Inputs, constants, variables and negated inputs or variables (symdyn's `is_trivial`)."""
        k = n.kind
        if k == INPUT or k == CONST or k == VAR:
            return True
        if k == LIN and n.b == 0 and len(n.a) == 1:
            for i, c in n.a.items():
                return c == -1 and c.__class__ is not float and self.nodes[i].kind in (INPUT, VAR)
        return False

    def find_negation(self, n: Node) -> Node | None:
        """The existing node equal to -n, found by its key without building it (None if -n was
        never built)."""
        k = n.kind
        if k == CONST:
            v = -n.a
            return self._table.get((CONST, _ckey(0 if v == 0 else v)))
        if k == LIN:
            a = n.a
            if n.b == 0 and len(a) == 1:
                for i, c in a.items():
                    if c == -1 and c.__class__ is not float:
                        return self.nodes[i]
            c = -n.b
            key = (LIN, 0 if c == 0 else _ckey(c),
                   tuple([(i, -v) if v.__class__ is not float else (i, (-v,)) for i, v in a.items()]))
            return self._table.get(key)
        return self._table.get((LIN, 0, ((n.index, -1),)))

    def _new_name(self, name: str | None) -> str:
        if name is None or name in self._names or name in self._reserved:
            while True:
                name = f"{self.prefix}{self._counter}"
                self._counter += 1
                if name not in self._names and name not in self._reserved:
                    break
        return name

    def record(self, x, name: str | None = None) -> Node:
        """`x` as a program variable (symdyn's `Recorder.__call__`): trivial nodes as they are, a
        recorded value's variable, a recorded negation's -variable, else a new variable `name`
        (or prefix + counter when None or taken)."""
        n = x if x.__class__ is Node else self.node(x)
        if n.g is not self:
            raise ValueError("the node belongs to another graph")
        k = n.kind
        if k == INPUT or k == CONST or k == VAR:
            return n
        if k == LIN and n.b == 0 and len(n.a) == 1 and self.is_trivial(n):
            return n
        hit = self._recorded.get(n.index)
        if hit is not None:
            return hit
        neg = self.find_negation(n)
        if neg is not None:
            hit = self._recorded.get(neg.index)
            if hit is not None:
                return self.scale(hit, -1)
        name = self._new_name(name)
        v = self._new(VAR, name, n, None)
        self._names[name] = v
        self._recorded[n.index] = v
        self.variables.append(v)
        return v

    __call__ = record

    def vector(self, xs: Iterable) -> list[Node]:
        return [self.record(x) for x in xs]

    def lower(self, e):
        """A SymPy value in this graph (symdyn's recording hook): a SymPy number as the Python
        number (`_number`), any other expression by `from_sympy` with its symbols as the inputs of
        their names, cached (the model's constants are lowered once per graph); nodes and Python
        numbers as they are."""
        if e.__class__ is Node:
            return self._check(e)
        v = _number(e)
        if v is not NotImplemented:
            return v
        if self._lowerer is None:
            self._lowerer = _lowerer(self, None, {})
        return self._lowerer(e)

    def variable(self, name: str) -> Node:
        """The input or variable called `name`."""
        return self._names[name]

    # -- programs
    def program(self, name: str, inputs: Sequence, outputs, doc: str = "") -> "Program":
        """A pruned `Program` of this graph's variables: `inputs` as (group, names or nodes) pairs,
        `outputs` a matrix (a list of rows) or a flat list (a column)."""
        groups = tuple((g, tuple(self.input(s) if isinstance(s, str) else self._check(s) for s in group))
                       for g, group in inputs)
        return Program(name, self, groups, tuple(self.variables), _rows(self, outputs), doc).pruned()

    # -- substitution
    def substitute(self, x: Node, mapping: Mapping[Node, Node], cache: dict | None = None) -> Node:
        """`x` with the inputs or variables of `mapping` replaced (a variable not in it kept),
        rebuilt through the construction rules (so the result flattens and folds)."""
        table = {k.index: self.node(v) for k, v in mapping.items()}
        return self._substitute(x, table, {} if cache is None else cache)

    def _substitute(self, x: Node, table: dict, memo: dict) -> Node:
        return _rebuild(x, self, lambda n: table.get(n.index, n), memo)

    # -- inspection
    def dump(self) -> str:
        """One line per node: index, kind and payload by indices (a structural fingerprint)."""
        lines = []
        for n in self.nodes:
            k = n.kind
            if k == LIN:
                body = f"{n.b!r} " + " ".join(f"{c!r}*#{i}" for i, c in n.a.items())
            elif k == MONO:
                body = " ".join(f"#{i}^{e}" for i, e in n.a.items())
            elif k == FN:
                body = f"{n.a}(#{n.b.index})"
            elif k == VAR:
                body = f"{n.a} = #{n.b.index}"
            else:
                body = repr(n.a)
            lines.append(f"{n.index} {KINDS[k]} {body}")
        return "\n".join(lines)

    def text(self, x: Node) -> str:
        """`x` as readable text (names as given, exact numbers as p/q)."""
        return Printer(self, None, "str", self._text_cache).expr(x)


def _rows(g: Graph, outputs) -> tuple:
    rows = [list(r) if isinstance(r, (list, tuple)) else [r] for r in outputs]
    if rows and any(len(r) != len(rows[0]) for r in rows):
        raise ValueError("the output rows differ in length")
    return tuple(tuple(g.node(x) for x in r) for r in rows)


# -------------------------------------------------------------------------------------- functions

def _fn(name):
    fl = _FLOAT_FN.get(name)

    def f(x):
        if x.__class__ is Node:
            return x.g.fn(name, x)
        v = _number(x)
        if v is NotImplemented:
            raise TypeError(f"{name} of {x!r}")
        if name == "sign":
            return _nsign(v)
        if name == "abs":
            return _babs(v)
        if v.__class__ is not float and v == 0 and name in _AT_ZERO:
            return _AT_ZERO[name]
        return fl(float(v))

    f.__name__ = f.__qualname__ = name
    f.__doc__ = f"{name}(x) of a node (a node of its graph) or of a number (a number)."
    return f


sin, cos, tan, exp, log, sqrt, sign, asin, acos, atan, sinh, cosh, tanh = (
    _fn(n) for n in ("sin", "cos", "tan", "exp", "log", "sqrt", "sign", "asin", "acos", "atan", "sinh", "cosh", "tanh"))
absolute = _fn("abs")
abs = absolute  # noqa: A001 - the module's abs, as ir.abs (the builtin is _babs inside this module)


# ------------------------------------------------------------------------------------ programs

class Program:
    """A straight-line program on a `Graph`: input groups, variables (assignments) in order, and an
    output matrix of nodes (rows)."""

    def __init__(self, name: str, graph: Graph, inputs: tuple, assignments: tuple, outputs: tuple, doc: str = ""):
        self.name = name
        self.graph = graph
        self.inputs = inputs  # ((group, (input node, ...)), ...)
        self.assignments = assignments  # (var node, ...): var.name = var.definition
        self.outputs = outputs  # ((node, ...), ...) rows
        self.doc = doc
        self._ops = None
        self._evaluators: dict = {}  # module -> the compiled evaluator

    @property
    def shape(self) -> tuple[int, int]:
        return (len(self.outputs), len(self.outputs[0]) if self.outputs else 0)

    def input_nodes(self) -> tuple[Node, ...]:
        return tuple(s for _, group in self.inputs for s in group)

    def output_list(self) -> list[Node]:
        return [x for row in self.outputs for x in row]

    def pruned(self) -> "Program":
        """Drop the assignments no output depends on (dead-code elimination): one sweep down the
        node indices (operands always precede their readers) marking what the outputs read."""
        nodes = self.graph.nodes
        live = bytearray(len(nodes))
        top = -1
        for x in self.output_list():
            live[x.index] = 1
            top = max(top, x.index)
        for i in range(top, -1, -1):
            if live[i]:
                n = nodes[i]
                k = n.kind
                if k == LIN or k == MONO:
                    for j in n.a:
                        live[j] = 1
                elif k == FN or k == VAR:
                    live[n.b.index] = 1
        kept = tuple(v for v in self.assignments if live[v.index])
        return Program(self.name, self.graph, self.inputs, kept, self.outputs, self.doc)

    def with_outputs(self, outputs, name: str | None = None) -> "Program":
        """The same assignments (and the graph's other recorded variables) feeding new outputs,
        pruned; in index order, which is an order of definition."""
        variables = {v.index: v for v in self.graph.variables}
        variables.update((v.index, v) for v in self.assignments)
        return Program(name or self.name, self.graph, self.inputs, tuple(variables[i] for i in sorted(variables)),
                       _rows(self.graph, outputs), self.doc).pruned()

    def operations(self) -> dict[str, int]:
        """Multiplications, additions and function calls of the whole program, as symdyn's
        `count_operations` counts the equivalent SymPy program."""
        if self._ops is None:
            counts = _counts([v.b for v in self.assignments] + self.output_list(), {})
            self._ops = {"mul": sum(c[0] for c in counts), "add": sum(c[1] for c in counts),
                         "fn": sum(c[2] for c in counts)}
        return dict(self._ops)

    def folded(self) -> "Program":
        """Scaled copies x = k y (k a number, y an input or variable) substituted into their readers
        where that does not add operations (symdyn's `Program.folded`): c x becomes (c k) y, a
        multiplication saved wherever x is only ever scaled by numbers. The folded program is built
        in this graph."""
        g = self.graph
        nodes = g.nodes
        exprs = [v.b for v in self.assignments] + self.output_list()
        readers: dict[int, list[int]] = {}
        for k, e in enumerate(exprs):
            for i in _variables_read(e):
                readers.setdefault(i, []).append(k)
        # in order, each candidate judged on its readers as the earlier decisions left them (a
        # reader is brought up to date, by the variables folded since, when it is next read)
        table: dict[int, Node] = {}
        counts: dict = {}
        pending: dict[int, list[int]] = {}  # expression -> variables folded since it was last brought up to date

        def current(r: int) -> Node:
            folded = pending.pop(r, None)
            if folded:
                exprs[r] = g._substitute(exprs[r], {i: table[i] for i in folded}, {})
            return exprs[r]

        for position, v in enumerate(self.assignments):
            d = current(position)
            if not (d.kind == LIN and d.b == 0 and len(d.a) == 1):
                continue
            ((y, k),) = d.a.items()
            if nodes[y].kind not in (INPUT, VAR):
                continue
            change = 0  # operations of the readers after the substitution less before
            one = None
            for r in readers.get(v.index, ()):
                e = current(r)
                delta = _fold_delta(e, v.index, k, y, {})
                if delta is None:  # a case the local rule does not cover: substitute and count
                    one = one or {v.index: d}
                    m0, a0, _ = _count(e, counts)
                    m1, a1, _ = _count(g._substitute(e, one, {}), counts)
                    delta = m1 + a1 - m0 - a0
                change += delta
            if change < 1:  # v's own multiplication is saved
                table[v.index] = d
                for r in readers.get(v.index, ()):
                    pending.setdefault(r, []).append(v.index)
        if not table:
            return self
        # substituted in this graph: only what reads a folded variable is rebuilt; a variable whose
        # definition changes becomes a new variable node of the same name; definitions made equal
        # (or opposite) by the substitution share one variable
        replaced: dict[int, Node] = {}
        memo: dict[int, Node] = {}
        defined: dict[int, Node] = {}  # definition index -> its variable, in the folded program
        assignments = []
        for v in self.assignments:
            d = g._substitute(v.b, replaced, memo)
            if v.index in table or (d is not v.b and g.is_trivial(d)):
                replaced[v.index] = d
                continue
            hit = defined.get(d.index)
            if hit is None:
                negation = g.find_negation(d)
                hit = defined.get(negation.index) if negation is not None else None
                if hit is not None:
                    hit = g.scale(hit, -1)
            if hit is not None:
                replaced[v.index] = hit
                continue
            if d is not v.b:
                w = g._new(VAR, v.a, d, None)
                replaced[v.index] = w
                v = w
            defined[d.index] = v
            assignments.append(v)
        outputs = tuple(tuple(g._substitute(x, replaced, memo) for x in row) for row in self.outputs)
        return Program(self.name, g, self.inputs, tuple(assignments), outputs, self.doc).pruned()

    def inlined(self, keep: Callable[[Node], bool] = lambda v: False) -> tuple:
        """The output rows with every variable replaced by its (inlined) definition, except the
        variables `keep` selects."""
        g = self.graph
        table: dict[int, Node] = {}
        memo: dict[int, Node] = {}
        for v in self.assignments:
            if keep(v):
                continue
            table[v.index] = g._substitute(v.b, table, memo)
            memo.pop(v.index, None)
        return tuple(tuple(g._substitute(x, table, memo) for x in row) for row in self.outputs)

    def to_sympy(self, symbols: dict | None = None):
        """(inputs, assignments, outputs) in SymPy: ((group, (Symbol, ...)), ...), ((Symbol, expr),
        ...), ImmutableMatrix; symbols named as the inputs and variables (real)."""
        import sympy as sp

        symbols = {} if symbols is None else symbols
        cache: dict = {}
        inputs = tuple((g, tuple(to_sympy(s, symbols, cache=cache) for s in group)) for g, group in self.inputs)
        assignments = tuple((to_sympy(v, symbols, cache=cache), to_sympy(v.b, symbols, cache=cache))
                            for v in self.assignments)
        rows, cols = self.shape
        outputs = sp.ImmutableMatrix(rows, cols, [to_sympy(x, symbols, cache=cache) for x in self.output_list()])
        return inputs, assignments, outputs

    def c_code(self, function: str | None = None) -> str:
        return c_code(self, function)

    def python_code(self, module: str = "numpy", function: str = "evaluate") -> str:
        return python_code(self, module, function)

    def evaluator(self, module: str = "numpy") -> Callable:
        """A Python function of the input groups (in order) from the printed Python source: with
        "numpy" every group an array whose last axis holds it, outputs of shape batch + (rows,
        cols); with "math" scalars in, nested lists out. Compiled once per module."""
        hit = self._evaluators.get(module)
        if hit is not None:
            return hit
        source = python_code(self, module, "evaluate")
        import numpy

        namespace: dict = {"math": math, "numpy": numpy, "_sign": lambda v: 1.0 if v > 0 else (-1.0 if v < 0 else 0.0)}
        exec(compile(source, f"<ir program {self.name}>", "exec"), namespace)  # noqa: S102 - our own code
        self._evaluators[module] = namespace["evaluate"]
        return namespace["evaluate"]

    def __repr__(self) -> str:
        rows, cols = self.shape
        ops = self.operations()
        return (f"<ir.Program {self.name}({', '.join(g for g, _ in self.inputs)}) -> {rows}x{cols}: "
                f"{len(self.assignments)} assignments, {ops['mul']} mul, {ops['add']} add, {ops['fn']} fn>")


def _postorder(x: Node, memo: dict, leaf: Callable, compose: Callable, inline: bool = False):
    """memo[x.index] = the value of x, every operand's first (iteratively: deep sums must not hit
    the recursion limit). Inputs, constants and, unless `inline`, variables are leaves
    (`leaf(node)`); the other nodes are `compose(node)`, their operands' values in `memo` (a
    variable's definition its operand when `inline`)."""
    hit = memo.get(x.index)
    if hit is not None:
        return hit
    nodes = x.g.nodes
    stack = [x]
    while stack:
        n = stack[-1]
        if n.index in memo:
            stack.pop()
            continue
        k = n.kind
        if k == INPUT or k == CONST or (k == VAR and not inline):
            memo[n.index] = leaf(n)
            stack.pop()
            continue
        children = [nodes[i] for i in n.a] if k == LIN or k == MONO else (n.b,)
        missing = [c for c in children if c.index not in memo]
        if missing:
            stack.extend(missing)
            continue
        stack.pop()
        memo[n.index] = compose(n)
    return memo[x.index]


def _leaves_read(x: Node, variables_only: bool) -> list[int]:
    """The indices of the variables (and, unless `variables_only`, the inputs) x's tree reads, once
    each, in no particular order (not looking into variables): one loop, no generator, since
    folding and scheduling ask it of every assignment."""
    nodes = x.g.nodes
    seen: set[int] = set()
    out: list[int] = []
    stack = [x.index]
    while stack:
        i = stack.pop()
        if i in seen:
            continue
        seen.add(i)
        n = nodes[i]
        k = n.kind
        if k == LIN or k == MONO:
            stack.extend(n.a)
        elif k == FN:
            stack.append(n.b.index)
        elif k == VAR or (k == INPUT and not variables_only):
            out.append(i)
    return out


def _count(x: Node, memo: dict) -> tuple[int, int, int]:
    """(mul, add, fn) of x's tree (variables, inputs, constants are leaves)."""
    return _counts([x], memo)[0]


def _counts(roots: list, memo: dict) -> list:
    """`_count` of each root, sharing `memo`: the nodes not yet counted are gathered once and
    counted in index order (operands always precede their readers)."""
    if not roots:
        return []
    nodes = roots[0].g.nodes
    todo = []
    stack = [r.index for r in roots]
    while stack:
        i = stack.pop()
        if i in memo:
            continue
        n = nodes[i]
        k = n.kind
        if k == INPUT or k == CONST or k == VAR:
            memo[i] = _NO_OPERATIONS
            continue
        memo[i] = None  # gathered: counted below
        todo.append(i)
        if k == LIN or k == MONO:
            stack.extend(n.a)
        else:
            stack.append(n.b.index)
    todo.sort()
    for i in todo:
        n = nodes[i]
        k = n.kind
        m = a = f = 0
        if k == LIN:
            a = len(n.a) - (0 if n.b != 0 else 1)
            for j, c in n.a.items():
                cm, ca, cf = memo[j]
                m += cm if (c == 1 or c == -1) and c.__class__ is not float else cm + 1
                a += ca
                f += cf
        elif k == MONO:
            m = len(n.a) - 1
            for j, e in n.a.items():
                cm, ca, cf = memo[j]
                m += cm
                a += ca
                f += cf
                c = nodes[j]
                if c.kind == FN and c.a == "sqrt":
                    continue  # sqrt(y)**+-1 is SymPy's one Pow(y, +-1/2): a function
                m += _babs(e) - 1 + (1 if e < 0 else 0)
        else:
            m, a, f = memo[n.b.index]
            f += 1
        memo[i] = (m, a, f)
    return [memo[r.index] for r in roots]


_NO_OPERATIONS = (0, 0, 0)  # of a leaf


def _scale_cost(c) -> int:
    return 0 if c == 1 or c == -1 else 1


def _fold_delta(e: Node, v: int, k, y: int, memo: dict, root: bool = True):
    """The change in `operations` of e's tree when the variable v is replaced by k * (node y), in
    the cases where it follows locally: v a term c v of a sum without a y term (c v becomes (c k)
    y), v ** p a factor of a monomial without y, the monomial a term of a sum or the root (its
    coefficient gains k ** p); None in the others (v a function's argument, a one-term sum or a
    monomial with v below a function, y beside v), which the caller counts by substitution."""
    if e.index in memo:
        return memo[e.index]
    if e.index == v:  # the root is v itself (an output): k v
        return _scale_cost(k)
    kind = e.kind
    nodes = e.g.nodes
    total = 0
    if kind == LIN:
        if not root and len(e.a) == 1 and e.b == 0:  # a function's argument c * t: its sign may move out
            ((i, _),) = e.a.items()
            if i == v or (nodes[i].kind == MONO and v in nodes[i].a):
                memo[e.index] = None
                return None
        c = e.a.get(v)
        if c is not None:
            if y in e.a:
                memo[e.index] = None
                return None
            total += _scale_cost(c * k) - _scale_cost(c)
        monomials = [nodes[i].a for i in e.a if nodes[i].kind == MONO]
        if any(v in m for m in monomials):  # v y' becoming y y': a term the sum already has merges with it
            keys = [tuple(sorted(m.items())) for m in monomials if v not in m]
            for m in monomials:
                if v in m:
                    moved = dict(m)
                    moved[y] = moved.get(y, 0) + moved.pop(v)
                    keys.append(tuple(sorted(moved.items())))
            if len(set(keys)) < len(keys):
                memo[e.index] = None
                return None
        for i, c in e.a.items():
            n = nodes[i]
            if n.kind == MONO and v in n.a:  # the term c * (v**p * rest): coefficient c k**p
                if y in n.a:
                    memo[e.index] = None
                    return None
                total += _scale_cost(c * _npow(k, n.a[v])) - _scale_cost(c)
                delta = _fold_children(n, v, k, y, memo, skip=v)
            elif n.kind in (LIN, MONO, FN):
                delta = _fold_delta(n, v, k, y, memo, False)
            else:
                continue
            if delta is None:
                memo[e.index] = None
                return None
            total += delta
    elif kind == MONO:
        if v in e.a:
            if not root or y in e.a:
                memo[e.index] = None
                return None
            total += _scale_cost(_npow(k, e.a[v]))  # the root monomial gains a coefficient
        delta = _fold_children(e, v, k, y, memo, skip=v)
        if delta is None:
            memo[e.index] = None
            return None
        total += delta
    elif kind == FN:
        if e.b.index == v:
            memo[e.index] = None
            return None
        total = _fold_children(e, v, k, y, memo)
    memo[e.index] = total
    return total


def _fold_children(e: Node, v: int, k, y: int, memo: dict, skip: int | None = None):
    """`_fold_delta` summed over the operands of the monomial or function e (not `skip`)."""
    total = 0
    for n in e.operands():
        if n.index == skip or n.kind in (INPUT, CONST, VAR):
            continue
        delta = _fold_delta(n, v, k, y, memo, False)
        if delta is None:
            return None
        total += delta
    return total


def leaves(x: Node) -> list[Node]:
    """The inputs and variables x's tree reads (not looking into variables), by index."""
    nodes = x.g.nodes
    return [nodes[i] for i in sorted(_leaves_read(x, False))]


def _variables_read(x: Node) -> list[int]:
    """The indices of the variables x's tree reads, once each, in no particular order (not
    looking into variables)."""
    return _leaves_read(x, True)


def _rebuild(x: Node, graph: Graph, leaf: Callable[[Node], Node], memo: dict) -> Node:
    """x rebuilt in `graph` through its construction rules (so that the result flattens and
    folds), its inputs, variables and constants mapped by `leaf` (once each, into `memo`, which
    also keeps what was rebuilt); in x's own graph a node whose operands are unchanged is kept as
    it is."""
    nodes = x.g.nodes
    same = x.g is graph
    linear, product, fn = graph._linear, graph._prod, graph.fn

    def compose(n):
        k = n.kind
        if k == FN:
            b = memo[n.b.index]
            return n if same and b is n.b else fn(n.a, b)  # nothing below changed: the node itself
        if same:
            for i in n.a:
                if memo[i] is not nodes[i]:
                    break
            else:
                return n
        if k == LIN:
            return linear([(memo[i], c) for i, c in n.a.items()], n.b)
        return product([(memo[i], e) for i, e in n.a.items()], 1)

    return _postorder(x, memo, leaf, compose)


def transfer(program: "Program", graph: Graph, values: Mapping[str, object] | None = None) -> tuple:
    """`program`'s assignments re-recorded into `graph` under their names (symdyn's `Merger.add`;
    a name taken there gets the next free one), each definition rebuilt through the construction
    rules, so that what `graph` already holds is shared and what becomes trivial disappears. An
    input is `values[name]` (a node of `graph` or a number) or `graph`'s input of its name.
    Returns the output rows (nodes of `graph`)."""
    values = values or {}
    memo: dict[int, Node] = {}
    record = graph.record

    def leaf(n: Node) -> Node:
        if n.kind == INPUT:
            v = values.get(n.a)
            return graph.input(n.a) if v is None else graph.node(v)
        if n.kind == CONST:
            return graph.const(n.a)
        raise ValueError(f"{program.name} reads the variable {n.a} before its assignment")

    def build(x: Node) -> Node:
        return _rebuild(x, graph, leaf, memo)

    for v in program.assignments:
        memo[v.index] = record(build(v.b), v.a)
    return tuple(tuple(build(x) for x in row) for row in program.outputs)


def operations(x: Node) -> dict[str, int]:
    """Multiplications, additions and function calls of x's tree (symdyn's `count_operations` of
    the equivalent SymPy expression)."""
    m, a, f = _count(x, {})
    return {"mul": m, "add": a, "fn": f}


# ---------------------------------------------------------------------------------- differentiation

def partial(x: Node, wrt: Node) -> Node:
    """d x / d wrt for an input or variable `wrt`, the other variables held fixed (the local
    partial of an assignment); sign' = 0, abs' = sign."""
    g = x.g
    nodes = g.nodes
    memo: dict[int, Node] = {}

    def leaf(n):
        return g.one if n is wrt else g.zero

    def compose(n):
        k = n.kind
        if k == LIN:
            return g._linear([(memo[i], c) for i, c in n.a.items()], 0)
        if k == MONO:
            terms = []
            for i, e in n.a.items():
                di = memo[i]
                if di is g.zero:
                    continue
                rest = [(nodes[j], ej) for j, ej in n.a.items() if j != i]
                terms.append((g._prod(rest + [(nodes[i], e - 1), (di, 1)], e), 1))
            return g._linear(terms, 0)
        a = n.b
        da = memo[a.index]
        if da is g.zero:
            return g.zero
        return _derivative(n) * da

    return _postorder(x, memo, leaf, compose)


def _derivative(n: Node) -> Node:
    """f'(a) of the function node n = f(a); sign' = 0, abs' = sign."""
    g, f, a = n.g, n.a, n.b
    if f == "sin":
        return g.fn("cos", a)
    if f == "cos":
        return -g.fn("sin", a)
    if f == "tan":
        return 1 + n * n
    if f == "exp":
        return n
    if f == "log":
        return g.pow(a, -1)
    if f == "sqrt":
        return g._prod(((n, -1),), Fraction(1, 2))
    if f == "sign":
        return g.zero
    if f == "abs":
        return g.fn("sign", a)
    if f == "asin":
        return g.pow(1 - a * a, Fraction(-1, 2))
    if f == "acos":
        return -g.pow(1 - a * a, Fraction(-1, 2))
    if f == "atan":
        return g.pow(1 + a * a, -1)
    if f == "sinh":
        return g.fn("cosh", a)
    if f == "cosh":
        return g.fn("sinh", a)
    return 1 - n * n  # tanh


# ---------------------------------------------------------------------------------------- SymPy

def from_sympy(expr, graph: Graph, symbols: Mapping | None = None, cache: dict | None = None) -> Node:
    """Lower a SymPy expression into `graph`: Add, Mul, Pow (integer exponents; k/2 as sqrt),
    Integer, Rational (exact), Float (as the Python float, 53 bits), NumberSymbols (pi, E: floats),
    Symbol (through `symbols`, a mapping Symbol -> node; without it, inputs named as the symbols),
    and sin, cos, tan, exp, log, sign, Abs, asin, acos, atan, sinh, cosh, tanh. `cache` (a dict
    SymPy expression -> node, e.g. kept across the assignments of one replay) skips repeated
    sub-expressions; it must not outlive the symbol mapping it was filled with."""
    import sympy as sp

    if not isinstance(expr, sp.Basic):
        expr = sp.sympify(expr)
    return _lowerer(graph, symbols, {} if cache is None else cache)(expr)


def _lowerer(g: Graph, symbols: Mapping | None, memo: dict) -> Callable:
    """The lowering function of `from_sympy` for one graph, symbol mapping and cache (made once
    per replay: the closures are not rebuilt for every expression)."""
    functions = _sympy_functions()
    prod = g._prod
    linear = g._linear
    const = g.const
    fn = g.fn
    get = memo.get
    numbers_seen: dict = {}  # SymPy number -> IR number
    number_get = numbers_seen.get

    def number(e):
        if e.is_Integer:
            return int(e.p)
        key = e._mpf_ if e.is_Float else e  # equal Floats by their mpf tuple (SymPy's Float == is slow)
        v = number_get(key)
        if v is None:
            v = numbers_seen[key] = _sympy_number(e)
        return v

    def factor(a):
        """A Mul argument as a (node, integer exponent) pair."""
        if not a.is_Pow:
            n = get(a)
            return (n if n is not None else low(a)), 1
        base, e = a._args
        if e.is_Integer:
            return low(base), int(e)
        if e.is_Rational and e.q == 2:
            return fn("sqrt", low(base)), int(e.p)
        if e.is_Float and float(e) * 2 == int(float(e) * 2):
            return fn("sqrt", low(base)), int(float(e) * 2)
        raise NotImplementedError(f"power with exponent {e}")

    def low(e):
        n = get(e)
        if n is not None:
            return n
        if e.is_Mul:
            args = e._args
            if args[0].is_Number:
                n = prod([factor(a) for a in args[1:]], number(args[0]))
            else:
                n = prod([factor(a) for a in args], 1)
        elif e.is_Add:
            pairs = []
            c0 = 0
            for t in e._args:
                if t.is_Mul:
                    args = t._args
                    if args[0].is_Number:
                        if len(args) == 2:
                            x = get(args[1])
                            pairs.append((x if x is not None else low(args[1]), number(args[0])))
                        else:
                            pairs.append((prod([factor(a) for a in args[1:]], 1), number(args[0])))
                        continue
                elif t.is_Number:
                    c0 = c0 + number(t)
                    continue
                x = get(t)
                pairs.append((x if x is not None else low(t), 1))
            n = linear(pairs, c0)
        elif e.is_Symbol:
            if symbols is None:
                n = g.input(e.name)
            else:
                try:
                    n = symbols[e]
                except KeyError:
                    raise KeyError(f"symbol {e} has no node") from None
                if n.__class__ is not Node:
                    n = g.node(n)  # a number substituted for the symbol
                elif n.g is not g:
                    raise ValueError(f"symbol {e} maps to a node of another graph")
        elif e.is_Number:
            n = const(number(e))
        elif e.is_Pow:
            n = prod((factor(e),), 1)
        elif e.is_NumberSymbol:
            n = const(float(e))
        else:
            name = functions.get(type(e))
            if name is None or len(e._args) != 1:
                raise NotImplementedError(f"cannot lower {type(e).__name__}: {e}")
            n = fn(name, low(e._args[0]))
        memo[e] = n
        return n

    return low


def _sympy_number(e):
    if e.is_Integer:
        return int(e.p)
    if e.is_Rational:
        return Fraction(int(e.p), int(e.q))
    if e.is_Float:
        return float(e)
    raise NotImplementedError(f"cannot lower the number {e}")


_SYMPY_FUNCTIONS: dict = {}


def _sympy_functions() -> dict:
    if not _SYMPY_FUNCTIONS:
        import sympy as sp

        for name, f in (("sin", sp.sin), ("cos", sp.cos), ("tan", sp.tan), ("exp", sp.exp), ("log", sp.log),
                        ("sign", sp.sign), ("abs", sp.Abs), ("asin", sp.asin), ("acos", sp.acos), ("atan", sp.atan),
                        ("sinh", sp.sinh), ("cosh", sp.cosh), ("tanh", sp.tanh)):
            _SYMPY_FUNCTIONS[f] = name
    return _SYMPY_FUNCTIONS


def to_sympy(x: Node, symbols: dict | None = None, inline: bool = False, cache: dict | None = None):
    """Raise `x` back to SymPy. Inputs and variables become real Symbols of their names (`symbols`,
    a dict name -> Symbol, supplies or collects them); with `inline`, variables are replaced by
    their definitions (closed forms). `cache` (node index -> expression) shares work across calls
    with the same settings."""
    import sympy as sp

    symbols = {} if symbols is None else symbols
    memo = {} if cache is None else cache
    funcs = {name: f for f, name in _sympy_functions().items()}
    funcs["sqrt"] = sp.sqrt

    def number(v):
        if v.__class__ is int:
            return sp.Integer(v)
        if v.__class__ is Fraction:
            return sp.Rational(v.numerator, v.denominator)
        return sp.Float(v)

    def symbol(name):
        s = symbols.get(name)
        if s is None:
            s = symbols[name] = sp.Symbol(name, real=True)
        return s

    def leaf(n):
        return number(n.a) if n.kind == CONST else symbol(n.a)

    def compose(n):
        k = n.kind
        if k == VAR:  # inline
            return memo[n.b.index]
        if k == LIN:
            terms = [memo[i] if (c == 1 and c.__class__ is not float) else sp.Mul(number(c), memo[i])
                     for i, c in n.a.items()]
            if n.b != 0:
                terms.append(number(n.b))
            return sp.Add(*terms)
        if k == MONO:
            return sp.Mul(*[memo[i] if ex == 1 else sp.Pow(memo[i], ex) for i, ex in n.a.items()])
        return funcs[n.a](memo[n.b.index])

    return _postorder(x, memo, leaf, compose, inline)


def replay(program, graph: Graph | None = None, name: str | None = None, values: Mapping | None = None) -> Program:
    """A SymPy straight-line program (anything with `name`, `inputs` ((group, symbols) pairs),
    `assignments` ((symbol, expr) pairs) and `outputs` (a matrix), e.g. symdyn's `Program`) lowered
    into `graph` (a new one by default): each assignment's expression lowered with its symbols
    mapped to the earlier nodes, then recorded under its symbol's name, as symdyn's `Merger.add`
    re-records; `values` substitutes nodes or numbers for input symbols on the way (qdd -> 0)."""
    g = Graph() if graph is None else graph
    table: dict = {}  # SymPy expression (symbols included) -> node: the symbol map and the cache
    groups = []
    for group, symbols in program.inputs:
        nodes = []
        for s in symbols:
            table[s] = n = g.input(s.name)
            nodes.append(n)
        groups.append((group, tuple(nodes)))
    for s, v in (values or {}).items():
        table[s] = g.node(v)
    low = _lowerer(g, table, table)
    record = g.record
    for s, e in program.assignments:
        table[s] = record(low(e), s.name)
    outputs = program.outputs
    rows, cols = outputs.shape
    out = [[low(outputs[r, c]) for c in range(cols)] for r in range(rows)]
    return Program(name or program.name, g, tuple(groups), tuple(g.variables), tuple(tuple(r) for r in out),
                   getattr(program, "doc", "")).pruned()


# -------------------------------------------------------------------------------------- printing

_C_RESERVED = frozenset("""auto break case char const continue default do double else enum extern float for goto if
    inline int long register restrict return short signed sizeof static struct switch typedef union unsigned void
    volatile while _Bool _Complex _Imaginary bool true false NULL main errno sin cos tan asin acos atan atan2 sinh
    cosh tanh exp log log10 pow sqrt cbrt fabs floor ceil fmod hypot fma fmin fmax copysign round trunc out
    ir_sign""".split())
_PY_RESERVED = frozenset(keyword.kwlist) | frozenset(keyword.softkwlist) | frozenset(
    "numpy math abs min max sum len range float int None True False self print object type shape _sign".split())

_ATOM, _MUL, _ADD = 3, 2, 1


class Language:
    """How one target writes the IR's expressions: the name each function is called by
    (`functions`, IR name -> text), the operators between the factors of a product (`times`) and
    before a denominator (`over`; MATLAB's element-wise ``.*`` and ``./``), `power` the text of
    ``x**e`` for e > 8 (a format of the base and e; smaller powers are products), and `exact`
    (numbers as p/q instead of the shortest decimal that reads back as the same double)."""

    __slots__ = ("name", "functions", "times", "over", "power", "exact")

    def __init__(self, name: str, functions: Mapping[str, str], times: str = "*", over: str = "/",
                 power: str = "{0}**{1}", exact: bool = False):
        missing = [f for f in FUNCTIONS if f not in functions]
        if missing:
            raise ValueError(f"language {name} does not name {', '.join(missing)}")
        self.name = name
        self.functions = dict(functions)
        self.times = times
        self.over = over
        self.power = power
        self.exact = exact

    def replaced(self, **changes) -> "Language":
        """This language with some functions renamed (`functions=` a partial map) or settings changed."""
        values = {k: getattr(self, k) for k in self.__slots__}
        values["functions"] = {**self.functions, **changes.pop("functions", {})}
        values.update(changes)
        return Language(**values)

    def number(self, v) -> str:
        if self.exact and v.__class__ is not float:
            return str(v)
        f = float(v)
        if not math.isfinite(f):
            raise ValueError(f"cannot print the non-finite number {v}")
        return repr(f)  # the shortest decimal that reads back as the same double


_SAME = {f: f for f in FUNCTIONS}
LANGUAGES = {
    "c": Language("c", {**_SAME, "abs": "fabs", "sign": "ir_sign"}, power="pow({0}, {1}.0)"),
    "numpy": Language("numpy", {**{f: f"numpy.{f}" for f in FUNCTIONS}, "asin": "numpy.arcsin", "acos": "numpy.arccos",
                                "atan": "numpy.arctan"}),
    "jax": Language("jax", {**{f: f"jnp.{f}" for f in FUNCTIONS}, "asin": "jnp.arcsin", "acos": "jnp.arccos",
                            "atan": "jnp.arctan"}),
    "torch": Language("torch", {f: f"torch.{f}" for f in FUNCTIONS}),
    "math": Language("math", {**{f: f"math.{f}" for f in FUNCTIONS}, "abs": "abs", "sign": "_sign"}),
    "str": Language("str", _SAME, exact=True),
}


# The latency model of `Printer(schedule=True)`, in cycles: an addition or a multiplication, a
# division, a function call.
LATENCY, DIVISION, CALL = 3, 13, 20


class Printer:
    """Expression text of nodes in a `Language` (or the name of one of `LANGUAGES`: C, Python with
    NumPy or math, readable text); `names` maps input and variable indices to identifiers.
    A function of a constant prints as its double (not in exact text).

    `schedule` orders the terms of each sum for a short critical path: the compilers evaluate a
    sum left to right as written (no reassociation without -ffast-math), so the terms are sorted
    by the time their values are ready (`LATENCY` per operation, `CALL`, `DIVISION`; a variable
    is ready when its definition, printed before it by `assignment`, is), and the sorted order is kept only where
    it finishes the sum strictly earlier than the canonical one. The operations are the same."""

    def __init__(self, g: Graph, names: dict | None, lang, cache: dict | None = None, schedule: bool = False):
        self.g = g
        self.names = names
        self.lang = LANGUAGES[lang] if isinstance(lang, str) else lang
        self.cache = {} if cache is None else cache
        self.used: set[str] = set()  # functions used (membership only)
        self.fns = self.lang.functions
        self.ready: dict | None = {} if schedule else None  # node index -> cycle its value is ready

    def expr(self, x: Node) -> str:
        return self._text(x)[0]

    def assignment(self, v: Node) -> str:
        """The text of variable `v`'s definition; with `schedule`, `v` is ready when it is (the
        latency model's `ready` holds every node and variable printed so far; a leaf is ready at 0)."""
        text = self._text(v.b)[0]
        if self.ready is not None:
            self.ready[v.index] = self.ready.get(v.b.index, 0)
        return text

    def _name(self, n: Node) -> str:
        return n.a if self.names is None else self.names[n.index]

    def _power(self, text: str, prec: int, e: int) -> str:
        """text ** e for e >= 1, as a product of factors (the language's power for e > 8)."""
        factor = f"({text})" if prec <= _MUL else text
        if e == 1:
            return factor
        if self.lang.exact:
            return f"{factor}**{e}"
        if e <= 8:
            return self.lang.times.join([factor] * e)
        return self.lang.power.format(factor, e)

    def _number(self, v) -> tuple[str, int]:
        t = self.lang.number(v)
        return t, (_ADD if v < 0 else (_MUL if "/" in t else _ATOM))

    def _leaf(self, n: Node):
        """The text of an input, variable, constant or function of a constant, else None."""
        k = n.kind
        if k == INPUT or k == VAR:
            return self._name(n), _ATOM
        if k == CONST:
            return self._number(n.a)
        if k == FN and n.b.kind == CONST and not self.lang.exact:  # sqrt(2): its double
            return self._number(_FLOAT_FN[n.a](float(n.b.a)))
        return None

    def _text(self, x: Node) -> tuple[str, int]:
        cache = self.cache
        hit = cache.get(x.index)
        if hit is not None:
            return hit
        leaf = self._leaf(x)
        if leaf is not None:
            cache[x.index] = leaf
            return leaf
        nodes = self.g.nodes
        stack = [x]
        while stack:
            n = stack[-1]
            if n.index in cache:
                stack.pop()
                continue
            missing = False
            for c in ([nodes[i] for i in n.a] if n.kind in (LIN, MONO) else (n.b,)):
                if c.index not in cache:
                    leaf = self._leaf(c)
                    if leaf is None:
                        stack.append(c)
                        missing = True
                    else:
                        cache[c.index] = leaf
            if missing:
                continue
            stack.pop()
            cache[n.index] = self._compose(n)
        return cache[x.index]

    def _compose(self, n: Node) -> tuple[str, int]:
        cache = self.cache
        k = n.kind
        ready = self.ready
        if k == FN:
            self.used.add(n.a)
            if ready is not None:
                ready[n.index] = ready.get(n.b.index, 0) + CALL
            return f"{self.fns[n.a]}({cache[n.b.index][0]})", _ATOM
        if k == MONO:
            above, below = [], []
            nodes = self.g.nodes
            latest, steps = 0, -1  # the factors' latest ready time, then one step per multiplication
            for i, e in n.a.items():
                t, p = cache[i]
                f = nodes[i]
                if e > 0:
                    numeric = f.kind == FN and f.b.kind == CONST and not self.lang.exact
                    above.insert(0, self._power(t, p, e)) if numeric else above.append(self._power(t, p, e))
                    steps += e
                else:
                    below.append(self._power(t, p, -e))
                    steps -= e
                if ready is not None:
                    r = ready.get(i, 0)
                    if r > latest:
                        latest = r
            if ready is not None:
                ready[n.index] = latest + LATENCY * steps + (DIVISION if below else 0)
            times, over = self.lang.times, self.lang.over
            numerator = times.join(above) if above else "1.0"
            if not below:
                return numerator, _MUL
            if len(below) == 1 and times not in below[0]:
                return f"{numerator}{over}{below[0]}", _MUL
            return f"{numerator}{over}({times.join(below)})", _MUL
        # LIN
        number = self.lang.number
        parts = []
        for i, c in n.a.items():
            t, p = cache[i]
            r = ready.get(i, 0) if ready is not None else 0
            if c == 1:
                parts.append(("+", t, r))
            elif c == -1:
                parts.append(("-", f"({t})" if p <= _ADD else t, r))
            else:
                negative = c < 0
                body = f"{number(-c if negative else c)}*{f'({t})' if p <= _ADD else t}"
                parts.append(("-" if negative else "+", body, r + LATENCY))
        if n.b != 0:
            parts.append(("-" if n.b < 0 else "+", number(-n.b if n.b < 0 else n.b), 0))
        if ready is not None:
            parts = self._scheduled(n, parts)
        sign, body, _ = parts[0]
        text = ("-" if sign == "-" else "") + body
        for sign, body, _ in parts[1:]:
            text += f" {sign} {body}"
        if len(parts) == 1:
            return text, (_ADD if sign == "-" else _MUL)
        return text, _ADD

    def _scheduled(self, n: Node, parts: list) -> list:
        """The (sign, text, ready) terms of sum `n` in the order that finishes first (see the class
        docstring), a positive term first among the earliest; records when the sum is ready."""

        if len(parts) <= 2:  # one addition at most: every order finishes at the same time
            self.ready[n.index] = parts[0][2] if len(parts) == 1 else max(parts[0][2], parts[1][2]) + LATENCY
            return parts

        def finish(order):
            r = order[0][2]
            for part in order[1:]:
                r = max(r, part[2]) + LATENCY
            return r

        best = finish(parts)
        early = sorted(parts, key=lambda part: part[2])
        if early[0][0] == "-":
            lead = next((k for k, part in enumerate(early) if part[0] == "+" and part[2] == early[0][2]), None)
            if lead is not None:
                early.insert(0, early.pop(lead))
        sooner = finish(early)
        if sooner < best:
            parts, best = early, sooner
        self.ready[n.index] = best
        return parts


class _Namer:
    """Unique valid identifiers for one scope, kept off reserved words."""

    def __init__(self, reserved: Iterable[str]):
        self.reserved = set(reserved)
        self.taken: set[str] = set()

    def __call__(self, text: str, fallback: str = "v") -> str:
        name = re.sub(r"[^A-Za-z0-9]+", "_", str(text)).strip("_") or fallback
        if name[0].isdigit():
            name = f"{fallback}_{name}"
        if name in self.reserved:
            name += "_"
        base, k = name, 2
        while name in self.taken or name in self.reserved:
            name = f"{base.rstrip('_')}_{k}"
            k += 1
        self.taken.add(name)
        return name


def _identifiers(program: Program, reserved) -> tuple[list[str], dict[int, str]]:
    namer = _Namer(reserved)
    groups = [namer(g, "g") for g, _ in program.inputs]
    names: dict[int, str] = {}
    for _, group in program.inputs:
        for s in group:
            if s.index not in names:
                names[s.index] = namer(s.a)
    for v in program.assignments:
        names[v.index] = namer(v.a)
    return groups, names


def used_inputs(program: Program) -> set[int]:
    """The input indices the assignments and outputs read (membership only); a ValueError if they
    read an input outside the program's input groups or a variable outside its assignments."""
    return set(reads(program)[0])


def reads(program: Program) -> tuple[frozenset, frozenset, dict]:
    """What the program's assignments and outputs read, from one walk of their trees: the input
    indices, the function names (`sin`, `sign`, ...) and, per input and variable, the position of
    the last assignment reading it (len(assignments) for one the outputs read). The outputs are
    walked first, then the assignments from the last: a node is first reached from the last tree
    that holds it. A ValueError as `used_inputs` raises it."""
    nodes = program.graph.nodes
    assigned = {v.index for v in program.assignments}
    seen: set[int] = set()
    last: dict[int, int] = {}
    functions: set[str] = set()
    roots = [(len(program.assignments), x) for x in program.output_list()]
    roots += [(k, program.assignments[k].b) for k in range(len(program.assignments) - 1, -1, -1)]
    for position, root in roots:
        stack = [root.index]
        while stack:
            i = stack.pop()
            if i in seen:
                continue
            seen.add(i)
            n = nodes[i]
            k = n.kind
            if k == LIN or k == MONO:
                stack.extend(n.a)
            elif k == FN:
                functions.add(n.a)
                stack.append(n.b.index)
            elif k == INPUT or k == VAR:
                if k == VAR and i not in assigned:
                    raise ValueError(f"{program.name} reads the variable {n.a}, which is not one of its assignments")
                last[i] = position
    inputs = frozenset(i for i in last if nodes[i].kind == INPUT)
    declared = {s.index for s in program.input_nodes()}
    for i in sorted(inputs):
        if i not in declared:
            raise ValueError(f"{program.name} reads the input {nodes[i].a}, which is in none of its input groups")
    return inputs, frozenset(functions), last


def c_code(program: Program, function: str | None = None) -> str:
    """The program as a C99 function `void f(const double *group, ..., double *out)` writing the
    outputs row-major into `out` (doubles; x*x for squares; numbers as the shortest decimal that
    reads back as the same double). Compiles with -std=c99 -Wall -Wextra -Werror (the program is
    pruned first: no unused variable)."""
    program = program.pruned()
    groups, names = _identifiers(program, _C_RESERVED)
    function = _Namer(_C_RESERVED | set(groups))(function or program.name, "f")
    printer = Printer(program.graph, names, "c", schedule=True)
    used = used_inputs(program)
    body = []
    for (_, symbols), gname in zip(program.inputs, groups):
        loads = [(names[s.index], k) for k, s in enumerate(symbols) if s.index in used]
        if not loads:
            body.append(f"    (void){gname};")
        body.extend(f"    const double {ident} = {gname}[{k}];" for ident, k in loads)
    for v in program.assignments:
        body.append(f"    const double {names[v.index]} = {printer.assignment(v)};")
    rows, cols = program.shape
    for r, row in enumerate(program.outputs):
        for c, x in enumerate(row):
            body.append(f"    out[{r * cols + c}] = {printer.expr(x)};")
    params = ", ".join([f"const double *restrict {g}" for g in groups] + ["double *restrict out"])
    head = ["#include <math.h>", ""]
    if "sign" in printer.used:
        head += ["#ifndef IR_SIGN_DEFINED", "#define IR_SIGN_DEFINED",
                 "static inline double ir_sign(double v) { return (double)((v > 0.0) - (v < 0.0)); }", "#endif", ""]
    doc = f"/* {program.name}: {rows}x{cols} outputs, row-major in out */"
    return "\n".join(head + [doc, f"void {function}({params})", "{"] + body + ["}", ""])


def python_code(program: Program, module: str = "numpy", function: str = "evaluate") -> str:
    """The program as Python source of `function(group, ...)`: with "numpy" vectorized (each group
    an array, its last axis the group; outputs batch + (rows, cols)), with "math" on scalars (nested
    lists out). The source expects `numpy` or `math` (and `_sign` for math's sign) in its globals."""
    if module not in ("numpy", "math"):
        raise ValueError(f"module must be 'numpy' or 'math', not {module!r}")
    groups, names = _identifiers(program, _PY_RESERVED | {function})
    printer = Printer(program.graph, names, module, schedule=True)
    used = used_inputs(program)
    lines = [f"def {function}({', '.join(groups)}):"]
    for (_, symbols), gname in zip(program.inputs, groups):
        if module == "numpy":
            lines.append(f"    {gname} = numpy.asarray({gname}, dtype=float)")
        for k, s in enumerate(symbols):
            if s.index in used:
                lines.append(f"    {names[s.index]} = {gname}[..., {k}]" if module == "numpy"
                             else f"    {names[s.index]} = {gname}[{k}]")
    for v in program.assignments:
        lines.append(f"    {names[v.index]} = {printer.assignment(v)}")
    entries = [[printer.expr(x) for x in row] for row in program.outputs]
    if module == "numpy":
        if groups:
            lines.append(f"    shape = numpy.broadcast_shapes({', '.join(f'{g}.shape[:-1]' for g in groups)})")
        else:
            lines.append("    shape = ()")
        body = ", ".join("[" + ", ".join(f"numpy.broadcast_to({e}, shape)" for e in row) + "]" for row in entries)
        lines.append(f"    return numpy.moveaxis(numpy.array([{body}], dtype=float), (0, 1), (-2, -1))")
    else:
        lines.append("    return [" + ", ".join("[" + ", ".join(row) + "]" for row in entries) + "]")
    return "\n".join(lines) + "\n"
