"""Straight-line programs: named intermediate variables plus outputs.

The recursion never builds one big expression. Every non-trivial quantity it computes passes through
`Recorder.__call__` (SymPyBotics' per-step hook), which

- keeps exact numbers, symbols and their negatives as they are (so zeros and ones from alpha = +-pi/2
  and zero lengths vanish at once),
- gives every other expression a named intermediate variable, and
- shares identical expressions (and their negatives) through a table, so common sub-expressions are
  computed once.

The result is a `Program`: inputs, assignments `x_k = f(inputs, x_0 .. x_{k-1})` and an output
matrix. Exporters print programs; `closed_form` substitutes them back entry by entry.
"""

from __future__ import annotations

from functools import cached_property
from typing import Callable, Iterable, Mapping, Sequence

import sympy as sp

from . import ir
from .matrix import Matrix

__all__ = ["Recorder", "Program", "Merger", "parameter_vector", "Hook", "no_record", "named_vector", "count_operations", "is_trivial"]

Hook = Callable[..., sp.Expr]
"""What the recursions record into: `record(x, name=None)` gives x or its name, `record.lower(e)`
the model's SymPy value e in the hook's scalars. A `Recorder` (SymPy), an `ir.Graph` (IR nodes),
or `no_record`."""


class _NoRecord:
    """The identity hook: the recursions evaluate plain numbers or whole expressions."""

    def __call__(self, x, name=None):
        return x

    def lower(self, e):
        return e


no_record = _NoRecord()


def named_vector(record: Hook, v) -> Matrix:
    """Every component of `v` through the hook, as a column (of a column matrix, its stored
    entries in row order: the zeros it does not store record nothing)."""
    if v.__class__ is Matrix and v.cols == 1:
        d = {}
        stored = v._d
        for i in sorted(stored):
            x = stored[i].get(0)
            if x is None:
                continue
            y = record(x)
            if y != 0:
                d[i] = {0: y}
        return Matrix._new(v.rows, 1, d)
    return Matrix([record(x) for x in v])


def is_trivial(expr: sp.Expr) -> bool:
    """Numbers, symbols and negated symbols need no variable of their own."""
    if expr.is_Atom:
        return True
    if expr.is_Mul and len(expr.args) == 2 and expr.args[0] == -1 and expr.args[1].is_Atom:
        return True
    return False


def _signature(expr: sp.Expr) -> tuple:
    """A key that determines `expr` (a sum by its (coefficient, rest) terms, anything else by its
    coefficient and rest), from which the key of -expr follows without building -expr."""
    if expr.is_Add:
        return ("+", frozenset(t.as_coeff_Mul() for t in expr.args))
    return ("*",) + tuple(expr.as_coeff_Mul())


def _negated(signature: tuple) -> tuple:
    if signature[0] == "+":
        return ("+", frozenset((-c, rest) for c, rest in signature[1]))
    return ("*", -signature[1], signature[2])


class Recorder:
    """Collects assignments for one program; call it on every intermediate quantity."""

    def __init__(self, prefix: str = "x", reserved: Iterable[sp.Symbol] = ()):
        self.prefix = prefix
        self.assignments: list[tuple[sp.Symbol, sp.Expr]] = []
        self._table: dict[sp.Expr, sp.Symbol] = {}
        self._signatures: dict[tuple, sp.Symbol] = {}  # the recorded expressions by `_signature`
        self._reserved = {s.name for s in reserved}
        self._counter = 0

    def _new_symbol(self, name: str | None) -> sp.Symbol:
        if name is None or name in self._reserved:
            while True:
                name = f"{self.prefix}{self._counter}"
                self._counter += 1
                if name not in self._reserved:
                    break
        self._reserved.add(name)
        return sp.Symbol(name, real=True)

    def __call__(self, expr, name: str | None = None):
        expr = sp.sympify(expr)
        if is_trivial(expr):
            return expr
        hit = self._table.get(expr)
        if hit is not None:
            return hit
        signature = _signature(expr)
        hit = self._signatures.get(_negated(signature))  # -expr recorded (found without building -expr)
        if hit is not None:
            return -hit
        symbol = self._new_symbol(name)
        self.assignments.append((symbol, expr))
        self._table[expr] = symbol
        self._signatures.setdefault(signature, symbol)
        return symbol

    def vector(self, v) -> Matrix:
        """Name every component of a vector."""
        return named_vector(self, v)

    def lower(self, e):
        """The model's SymPy values are this hook's scalars already."""
        return e

    def program(self, name: str, inputs: Sequence[tuple[str, Sequence[sp.Symbol]]], outputs) -> "Program":
        return Program(name, tuple((k, tuple(v)) for k, v in inputs), tuple(self.assignments), sp.ImmutableMatrix(outputs)).pruned()


SHOWN_OPERATIONS = 400  # Jupyter shows a closed form of at most this many operations, else the program's size


class Program:
    """A straight-line program computing `outputs` from `inputs` through `assignments`.

    Held in one of two forms and converted to the other on demand (once, cached): an IR program
    (`ir`, `symdyn.programs.ir.Program`: what the recursions, the merging, the differentiation,
    the printers, CasADi and the evaluators read) or SymPy (`assignments`, (Symbol, expr) pairs,
    and `outputs`, a matrix: what users, the closed forms and LaTeX read). `Program(name, inputs,
    assignments, outputs)` makes a SymPy one, `Program.from_ir` an IR one; `inputs` are (group,
    Symbols) pairs either way."""

    def __init__(self, name: str, inputs, assignments=None, outputs=None, doc: str = "",
                 metadata: dict | None = None):
        self.name = name
        self.inputs: tuple[tuple[str, tuple[sp.Symbol, ...]], ...] = tuple((k, tuple(v)) for k, v in inputs)
        self.doc = doc
        self.metadata = {} if metadata is None else metadata
        self._sympy = None if outputs is None else (tuple(assignments or ()), sp.ImmutableMatrix(outputs))
        self._ir = None
        self._ops = None

    @classmethod
    def from_ir(cls, program: "ir.Program", inputs, doc: str | None = None, metadata: dict | None = None) -> "Program":
        """The program of an IR program whose input groups are named as the Symbols of `inputs`."""
        p = cls(program.name, inputs, doc=program.doc if doc is None else doc, metadata=metadata)
        p._ir = program
        return p

    def replaced(self, name: str | None = None, doc: str | None = None, metadata: dict | None = None) -> "Program":
        """The same program (both forms shared) under another name, doc or metadata."""
        p = Program(self.name if name is None else name, self.inputs, doc=self.doc if doc is None else doc,
                    metadata=self.metadata if metadata is None else metadata)
        p._sympy, p._ir, p._ops = self._sympy, self._ir, self._ops
        return p

    # -- the two forms
    @property
    def ir(self) -> "ir.Program":
        """The IR form (a SymPy program lowered on first use)."""
        if self._ir is None:
            self._ir = ir.replay(self)
        return self._ir

    def _symbols(self) -> dict:
        return {s.name: s for _, group in self.inputs for s in group}

    def _raised(self) -> tuple:
        if self._sympy is None:
            _, assignments, outputs = self._ir.to_sympy(self._symbols())
            self._sympy = (assignments, outputs)
        return self._sympy

    @property
    def assignments(self) -> tuple[tuple[sp.Symbol, sp.Expr], ...]:
        """(Symbol, expression) per intermediate, in order (SymPy, raised on first use)."""
        return self._raised()[0]

    @property
    def outputs(self) -> sp.ImmutableMatrix:
        """The output matrix (SymPy, raised on first use)."""
        return self._raised()[1]

    @property
    def shape(self) -> tuple[int, int]:
        return self._sympy[1].shape if self._sympy is not None else self._ir.shape

    @property
    def intermediates(self) -> int:
        """The number of assignments (without raising an IR program to SymPy)."""
        return len(self._ir.assignments) if self._ir is not None else len(self._sympy[0])

    def used_symbols(self) -> set[sp.Symbol]:
        """The input Symbols the assignments and outputs read."""
        if self._ir is None:
            return set(self.outputs.free_symbols).union(*(e.free_symbols for _, e in self.assignments)) & set(
                self.input_symbols())
        nodes = self._ir.graph.nodes
        names = {nodes[i].a for i in ir.used_inputs(self._ir)}
        return {s for s in self.input_symbols() if s.name in names}

    def input_symbols(self) -> tuple[sp.Symbol, ...]:
        return tuple(s for _, group in self.inputs for s in group)

    def pruned(self) -> "Program":
        """Drop assignments that no output depends on (dead code elimination)."""
        if self._ir is not None:
            return Program.from_ir(self._ir.pruned(), self.inputs, self.doc, self.metadata)
        needed = set().union(*(e.free_symbols for e in self.outputs)) if len(self.outputs) else set()
        kept = []
        for symbol, expr in reversed(self.assignments):
            if symbol in needed:
                kept.append((symbol, expr))
                needed |= expr.free_symbols
        return Program(self.name, self.inputs, tuple(reversed(kept)), self.outputs, self.doc, self.metadata)

    def folded(self) -> "Program":
        """Scaled copies x = k y (k a number) substituted into their readers when that does not add
        operations: c x becomes (c k) y, a multiplication saved wherever x is only ever scaled by
        numbers (the doubled diagonal of the bilinear [w][w], a length times a scaled quantity).
        On the IR (`ir.Program.folded`)."""
        return Program.from_ir(self.ir.folded(), self.inputs, self.doc, self.metadata)

    def with_outputs(self, outputs, name: str | None = None) -> "Program":
        """The same assignments feeding new outputs (pruned): a SymPy matrix in the program's
        symbols, or for an IR program a matrix of its graph's nodes."""
        if self._ir is not None and not any(isinstance(x, sp.Basic) for x in Matrix.of(outputs)):
            return Program.from_ir(self._ir.with_outputs(Matrix.of(outputs).tolist(), name), self.inputs, self.doc,
                                   self.metadata)
        return Program(name or self.name, self.inputs, self.assignments, sp.ImmutableMatrix(outputs), self.doc,
                       self.metadata).pruned()

    def with_inputs(self, inputs) -> "Program":
        """The same program on other input groups ((group, Symbols) pairs; the symbols it reads
        must be among them, by name)."""
        inputs = tuple((k, tuple(v)) for k, v in inputs)
        if self._ir is None:
            return Program(self.name, inputs, self.assignments, self.outputs, self.doc, self.metadata)
        program = self._ir
        graph = program.graph
        groups = tuple((g, tuple(graph.input(s.name) for s in group)) for g, group in inputs)
        moved = ir.Program(program.name, graph, groups, program.assignments, program.outputs, program.doc)
        return Program.from_ir(moved, inputs, self.doc, self.metadata)

    def output_nodes(self) -> Matrix:
        """The outputs as a matrix of the IR graph's nodes."""
        return Matrix(self.ir.outputs)

    def inlined(self, keep: Callable[[sp.Symbol, sp.Expr], bool] | None = None) -> sp.ImmutableMatrix:
        """The outputs with every intermediate substituted back, except those `keep` selects."""
        if keep is None and self._ir is not None:
            symbols, cache = self._symbols(), {}
            rows, cols = self.shape
            return sp.ImmutableMatrix(rows, cols, [ir.to_sympy(x, symbols, inline=True, cache=cache)
                                                   for x in self._ir.output_list()])
        keep = keep or (lambda s, e: False)
        table: dict[sp.Symbol, sp.Expr] = {}
        for symbol, expr in self.assignments:
            if keep(symbol, expr):
                continue
            table[symbol] = expr.xreplace(table)
        return self.outputs.xreplace(table)

    def operations(self) -> dict[str, int]:
        """Multiplications, additions and function calls of the whole program."""
        if self._ops is None:
            if self._ir is not None:
                self._ops = self._ir.operations()
            else:
                total = {"mul": 0, "add": 0, "fn": 0}
                for expr in [e for _, e in self.assignments] + list(self.outputs):
                    for k, v in count_operations(expr).items():
                        total[k] += v
                self._ops = total
        return dict(self._ops)

    def __call__(self, *groups, **named):
        """The outputs at numbers: `dynamics.M(q)`, `dynamics.tau(q, qd, qdd, p)`.

        Each input group (in the order of `inputs`; by name as keywords) is an array whose last
        axis holds the group, leading axes broadcast as a batch; `p` may also be a mapping from
        parameter names to values. Vectors come back with shape batch + (rows,), matrices batch +
        (rows, cols), float64. The NumPy evaluator is built on the first call and kept."""
        import numpy

        names = [g for g, _ in self.inputs]
        signature = f"{self.name}({', '.join(names)})"
        if len(groups) > len(names):
            raise TypeError(f"{signature} takes {len(names)} arguments, got {len(groups)}")
        values = dict(zip(names, groups))
        for key, value in named.items():
            if key not in names:
                raise TypeError(f"{signature} has no argument {key!r}")
            if key in values:
                raise TypeError(f"{signature} got {key!r} twice")
            values[key] = value
        missing = [g for g in names if g not in values]
        if missing:
            raise TypeError(f"{signature} is missing {', '.join(missing)}")
        if isinstance(values.get("p"), Mapping):
            values["p"] = parameter_vector(dict(self.inputs)["p"], values["p"])
        sizes = dict(self.inputs)
        for g in names:  # as the generated modules check them: the last axis holds the group
            values[g] = numpy.asarray(values[g], dtype=float)
            if values[g].ndim == 0 or values[g].shape[-1] != len(sizes[g]):
                raise ValueError(f"{signature}: {g} must have shape (..., {len(sizes[g])}), got {values[g].shape}")
        out = self._numpy(*(values[g] for g in names))
        return out[..., 0] if self.shape[1] == 1 else out

    @cached_property
    def _numpy(self) -> Callable:
        return self.evaluator("numpy")

    def _repr_latex_(self) -> str:
        """What Jupyter shows: the closed form (`inlined`) when the program has at most
        `SHOWN_OPERATIONS` operations and so has its closed form; else its size, its operation count
        and why the closed form is not shown."""
        rows, cols = self.shape
        name = self.name.replace("_", "\\_")
        head = rf"\operatorname{{{name}}}({', '.join(g for g, _ in self.inputs)})"
        ops = self.operations()
        total = ops["mul"] + ops["add"] + ops["fn"]
        if total <= SHOWN_OPERATIONS:
            closed = self.inlined()
            if sp.count_ops(closed) <= SHOWN_OPERATIONS:
                return f"$\\displaystyle {head} = {sp.latex(closed if cols > 1 or rows > 1 else closed[0, 0])}$"
            total = sp.count_ops(closed)
        return (f"$\\text{{${head}$: {rows} x {cols}, a program of {ops['mul']} mul, {ops['add']} add, "
                f"{ops['fn']} fn; its closed form has over {SHOWN_OPERATIONS} operations, too long to read here "
                "(symdyn show --terms and the LaTeX target simplify it entry by entry)}$")

    def __repr__(self) -> str:
        rows, cols = self.shape
        ops = self.operations()
        arguments = ", ".join(g for g, _ in self.inputs)
        return (f"<Program {self.name}({arguments}) -> {rows}x{cols}: {self.intermediates} assignments, "
                f"{ops['mul']} mul, {ops['add']} add, {ops['fn']} fn>")

    def evaluator(self, module: str = "math") -> Callable:
        """A Python function of the input groups (sequences, in order) returning the outputs.

        With "math", scalars in, a nested list out (for tests and quick numeric use); with
        "numpy", every input an array whose last axis holds the group and the outputs an array of
        shape batch + (rows, cols), batch broadcast over the inputs' leading axes. Symbols get
        positional identifiers, so any name evaluates. Exporters print their own code."""
        if module not in ("math", "numpy"):
            raise ValueError(f"module must be 'math' or 'numpy', not {module!r}")
        try:
            return self.ir.evaluator(module)
        except NotImplementedError:  # a user's expression outside the IR's functions: SymPy prints it
            pass
        from sympy.printing.numpy import NumPyPrinter
        from sympy.printing.pycode import PythonCodePrinter

        vectorized = module == "numpy"
        safe: dict[sp.Symbol, sp.Symbol] = {}
        for k, s in enumerate([s for _, group in self.inputs for s in group] + [s for s, _ in self.assignments]):
            safe.setdefault(s, sp.Symbol(f"_v{k}", real=True))
        printer = (NumPyPrinter if vectorized else PythonCodePrinter)({"fully_qualified_modules": True})
        groups = [f"_g{k}" for k in range(len(self.inputs))]
        lines = [f"def evaluate({', '.join(groups)}):"]
        for name, (_, symbols) in zip(groups, self.inputs):
            if vectorized:
                lines.append(f"    {name} = numpy.asarray({name}, dtype=float)")
            for i, s in enumerate(symbols):
                lines.append(f"    {safe[s].name} = {name}[..., {i}]" if vectorized else f"    {safe[s].name} = {name}[{i}]")
        for symbol, expr in self.assignments:
            lines.append(f"    {safe[symbol].name} = {printer.doprint(expr.xreplace(safe))}")
        rows, cols = self.shape
        entries = [[printer.doprint(self.outputs[r, c].xreplace(safe)) for c in range(cols)] for r in range(rows)]
        if vectorized:
            lines.append(f"    shape = numpy.broadcast_shapes({', '.join(f'{g}.shape[:-1]' for g in groups)})" if groups else "    shape = ()")
            body = ", ".join("[" + ", ".join(f"numpy.broadcast_to({e}, shape)" for e in row) + "]" for row in entries)
            lines.append(f"    return numpy.moveaxis(numpy.array([{body}], dtype=float), (0, 1), (-2, -1))")
        else:
            body = ", ".join("[" + ", ".join(row) + "]" for row in entries)
            lines.append(f"    return [{body}]")
        source = "\n".join(lines)
        import math

        import numpy

        namespace: dict = {"math": math, "numpy": numpy}
        namespace["sign"] = lambda x: (x > 0) - (x < 0)
        exec(compile(source, f"<program {self.name}>", "exec"), namespace)  # noqa: S102 - our own code
        return namespace["evaluate"]


def parameter_vector(symbols: Sequence[sp.Symbol], values: Mapping) -> list:
    """`values` (parameter name or symbol -> number or array) in the order of `symbols`; unknown or
    missing names raise a ValueError listing them."""
    names = [s.name for s in symbols]
    given = {(k.name if isinstance(k, sp.Symbol) else str(k)): v for k, v in values.items()}
    unknown = [k for k in given if k not in names]
    missing = [k for k in names if k not in given]
    if unknown or missing:
        problems = ([f"unknown {', '.join(unknown)}"] if unknown else []) + ([f"missing {', '.join(missing)}"] if missing else [])
        raise ValueError(f"parameters: {'; '.join(problems)} (the parameters are {', '.join(names)})")
    import numpy

    return numpy.stack(numpy.broadcast_arrays(*(numpy.asarray(given[k], dtype=float) for k in names)), axis=-1)


class Merger:
    """Re-records the assignments of several programs into one IR graph (`record`), so that
    expressions equal after renaming (the sines and cosines of every term, shared rotations) are
    computed once (`ir.transfer`). Substitutions (e.g. qdd -> 0) are applied on the way; what
    becomes trivial disappears. Outputs come back as matrices of the graph's nodes, which the
    algorithms combine with ordinary arithmetic (SymPy values mixed in are lowered)."""

    def __init__(self, reserved: Iterable[sp.Symbol]):
        self.record = ir.Graph("x", {getattr(s, "name", s) for s in reserved})

    def add(self, program: Program, values: Mapping | None = None) -> Matrix:
        """Append `program`'s assignments (renamed where their names are taken); its outputs.
        `values` maps input Symbols (or names) to nodes, numbers or SymPy expressions."""
        values = {getattr(k, "name", k): self.record.node(v) for k, v in (values or {}).items()}
        return Matrix(ir.transfer(program.ir, self.record, values))

    def program(self, name: str, inputs, outputs, doc: str = "", metadata: dict | None = None) -> Program:
        inputs = tuple((k, tuple(v)) for k, v in inputs)
        rows = Matrix.of(outputs).tolist()
        program = self.record.program(name, [(g, [s.name for s in group]) for g, group in inputs], rows, doc)
        return Program.from_ir(program, inputs, doc, metadata)


def count_operations(expr: sp.Expr) -> dict[str, int]:
    """Operation count as the customized Newton-Euler literature counts it: a sum of k terms is k-1
    additions (subtractions included), a product of k factors k-1 multiplications, a negation is
    free, x**2 is one multiplication, x**-1 a division (counted as a multiplication), functions
    (sin, cos, sign) are counted apart."""
    counts = {"mul": 0, "add": 0, "fn": 0}

    def visit(e):
        if e.is_Atom:
            return
        if e.is_Add:
            counts["add"] += len(e.args) - 1
        elif e.is_Mul:
            factors = [a for a in e.args if a != -1]
            counts["mul"] += max(len(factors) - 1, 0)
        elif e.is_Pow:
            base, exp = e.args
            if exp.is_Integer:
                counts["mul"] += max(abs(int(exp)) - 1, 0) + (1 if exp < 0 else 0)
            else:
                counts["fn"] += 1
        elif isinstance(e, sp.Function) or e.is_Function:
            counts["fn"] += 1
        for a in e.args:
            visit(a)

    visit(expr)
    return counts
