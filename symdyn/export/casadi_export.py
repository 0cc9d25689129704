"""CasADi export: `casadi.Function` objects on `SX`, built node by node from the straight-line programs.

One function per exported term (`symdyn.dynamics.registry.FUNCTIONS`, or `Dynamics.exports`), with the names and argument order of
the other targets (`symdyn.export.context`), among them:

    inverse_dynamics(q, qd, qdd, f_tip[, p]) -> tau   tau = M qdd + V + G + F + J^T F_tip (Craig 6.59)
    mass_matrix(q[, p]) -> M
    coriolis_vector(q, qd[, p]) -> V
    coriolis_matrix(q, qd[, p]) -> C
    gravity_vector(q[, p]) -> G
    friction(qd[, p]) -> F
    tip_wrench(q, f_tip[, p]) -> tau_tip              tau_tip = J_tool^T f_tip, what the others add
    forward_dynamics(q, qd, tau, f_tip[, p]) -> qdd   M qdd = tau - (V + G + F + J^T F_tip), by the
                                                      unrolled LDL^T factorization of `symdyn.algorithms.forward_dynamics`
    inverse_dynamics_derivatives(q, qd, qdd[, p]) -> dtau_dx, forward_dynamics_derivatives(q, qd, tau[, p])
        -> dqdd_dx                                    symdyn's own derivatives (`symdyn.algorithms.derivatives`),
                                                      beside CasADi's AD of the functions above
    forward_kinematics(q[, p]) -> T                   the tool pose, 4 x 4
    jacobian(q[, p]) -> J, tool_jacobian(q[, p]) -> J_tool, jacobian_dot_qd(q, qd[, p]) -> Jdot_qd
    task_inertia(q[, p]) -> Lambda, task_bias(q, qd[, p]) -> mu_p

`p` holds the model's free parameters in `Robot.parameters()` order. Forward dynamics stays a
differentiable SX expression (no inverse, no branch). Coulomb friction uses the exact `sign`, or, when
asked for with `coulomb="smooth"`, `tanh(qd / eps)` for gradient-based solvers; the derivative
functions take sign's derivative as 0 either way (take `casadi.jacobian` of the smooth functions
for the smooth model's).

Two paths make the same graphs: `SXBuilder` walks each assignment's expression tree and calls CasADi
directly (`to_casadi`); `CasadiCodePrinter` writes the same operations, in the same order, as Python
source for the generated module (`export`). Both inherit the lowering of sums and products from
`CasadiLowering`: negative terms become subtractions and terms sharing a numeric coefficient are
factored, `c a + c b -> c (a + b)`. Both end with `casadi.cse` on the outputs.
"""

from __future__ import annotations

from typing import Callable, Mapping

import casadi as ca
import sympy as sp

from ..programs import ir
from ..programs.program import Program
from ..dynamics.terms import Dynamics
from .context import (
    FUNCTIONS,
    OUTPUTS,
    exported,
    floating_note,
    robot_phrase,
    has_base_parameters,
    joint_identifiers,
    model_names,
    tip_identifiers,
    tips_note,
)
from .manifest import model_hash
from .printing import PYTHON_RESERVED, Namer, comment_text, float_text, identifier
from .templating import render

__all__ = [
    "FUNCTIONS",
    "OUTPUT_NAMES",
    "COULOMB",
    "user_programs",
    "coulomb_function",
    "SXBuilder",
    "CasadiCodePrinter",
    "function",
    "to_casadi",
    "base_parameters_program",
    "serialize",
    "export",
    "file_names",
]

OUTPUT_NAMES = OUTPUTS
COULOMB = ("sign", "smooth")
DEFAULT_EPS = 1e-2


# -- one program per function ---------------------------------------------------------------------


def base_parameters_program(dynamics: Dynamics) -> Program:
    """beta(pi[, p]): the base parameters from the standard ones (and the geometry's symbols
    where the model has them), `dynamics.base_parameters.expressions`."""
    base = dynamics.base_parameters
    pi = tuple(base.standard)
    geometry = tuple(s for s in dynamics.parameters if s not in set(pi) and any(e.has(s) for e in base.expressions))
    inputs = (("pi", pi),) + ((("p", geometry),) if geometry else ())
    doc = "beta = K pi: the base parameters from the standard ones (Gautier & Khalil 1990)"
    return Program("base_parameters", inputs, (), sp.ImmutableMatrix(list(base.expressions)), doc)


def user_programs(dynamics: Dynamics) -> dict[str, Program]:
    """One program per exported function (`context.exported`), with the names and argument order
    of the other targets, the tip wrench merged into those that take it (`Dynamics.with_tip`)."""
    return {name: dynamics.with_tip(name) for name in exported(dynamics)}


# -- lowering IR nodes to CasADi operations ----------------------------------------------------


def coulomb_function(coulomb: str, eps: float) -> Callable:
    """The Coulomb switch: the exact `sign`, or the smooth `tanh(x / eps)` for gradient-based solvers."""
    if coulomb == "sign":
        return ca.sign
    if coulomb == "smooth":
        if not eps > 0:
            raise ValueError(f"the smooth Coulomb switch needs eps > 0, got {eps!r}")
        return lambda x: ca.tanh(x / eps)
    raise ValueError(f"coulomb must be one of {COULOMB}, got {coulomb!r}")


class CasadiLowering:
    """IR nodes -> CasADi operations, shared by the SX builder and the code printer.

    A linear combination adds its positive terms and subtracts the others (so `a - b` costs one
    operation, not a negation and an addition) and factors the terms with the same coefficient,
    `c a + c b -> c (a + b)` (groups in the order of their first term); a monomial multiplies its
    factors left to right (`x**k` for a power), divides by the product of those with negative
    exponents. A function of a constant is its double. Sub-trees are lowered once per assignment
    (`value`). Subclasses supply the algebra (`_leaf`, `_number`, `_add`, `_sub`, `_mul`, `_div`,
    `_neg`, `_pow`, `_call`, `_coulomb`)."""

    calls = {"sin": "sin", "cos": "cos", "tan": "tan", "exp": "exp", "log": "log", "sqrt": "sqrt", "abs": "fabs",
             "asin": "asin", "acos": "acos", "atan": "atan", "sinh": "sinh", "cosh": "cosh", "tanh": "tanh"}

    def __init__(self):
        self._memo: dict = {}

    def value(self, node: ir.Node):
        """The lowered `node` (a fresh memo)."""
        self._memo = {}
        return self._lower(node)

    def lowered(self, node: ir.Node):
        """The lowered `node`, sharing the sub-trees lowered before by this lowering (one
        function's nodes, of one graph)."""
        return self._lower(node)

    def _signed_sum(self, items: list) -> tuple[bool, object]:
        """Fold (negative, value) pairs into (negative, sum) with the fewest negations."""
        first = next((k for k, (negative, _) in enumerate(items) if not negative), 0)
        negative, total = items[first]
        for k, (neg, value) in enumerate(items):
            if k != first:
                total = self._sub(total, value) if neg != negative else self._add(total, value)
        return negative, total

    def _product(self, factors: list):
        value = None
        for factor in factors:
            value = factor if value is None else self._mul(value, factor)
        return value

    def _lower(self, n: ir.Node):
        hit = self._memo.get(n.index)
        if hit is not None:
            return hit
        kind = n.kind
        if kind == ir.INPUT or kind == ir.VAR:
            return self._leaf(n)
        nodes = n.g.nodes
        lower = self._lower
        if kind == ir.CONST:
            value = self._number(float(n.a))
        elif kind == ir.FN:
            if n.b.kind == ir.CONST:
                value = self._number(float(getattr(ir, n.a)(float(n.b.a))))
            elif n.a == "sign":
                value = self._coulomb(lower(n.b))
            else:
                value = self._call(self.calls[n.a], lower(n.b))
        elif kind == ir.MONO:
            above, below = [], []
            for i, e in n.a.items():
                c = nodes[i]
                base = self._leaf(c) if c.kind == ir.INPUT or c.kind == ir.VAR else lower(c)
                if e > 0:
                    above.append(base if e == 1 else self._pow(base, e))
                else:
                    below.append(base if e == -1 else self._pow(base, -e))
            value = self._product(above) if above else self._number(1.0)
            if below:
                value = self._div(value, self._product(below))
        else:  # a linear combination
            groups: dict = {}
            for i, c in n.a.items():
                x = nodes[i]
                member = (c < 0, self._leaf(x) if x.kind == ir.INPUT or x.kind == ir.VAR else lower(x))
                group = groups.get(abs(c))
                if group is None:
                    groups[abs(c)] = [member]
                else:
                    group.append(member)
            items = [(n.b < 0, self._number(float(abs(n.b))))] if n.b != 0 else []
            for magnitude, members in groups.items():
                negative, inner = self._signed_sum(members) if len(members) > 1 else members[0]
                items.append((negative, inner if magnitude == 1 else self._mul(inner, self._number(float(magnitude)))))
            negative, value = self._signed_sum(items) if len(items) > 1 else items[0]
            if negative:
                value = self._neg(value)
        self._memo[n.index] = value
        return value


_BINARY, _UNARY = ca.SX.binary, ca.SX.unary
_OP_ADD, _OP_SUB, _OP_MUL, _OP_DIV, _OP_NEG = ca.OP_ADD, ca.OP_SUB, ca.OP_MUL, ca.OP_DIV, ca.OP_NEG


class SXBuilder(CasadiLowering):
    """Builds CasADi SX from IR nodes through `SX.binary` and `SX.unary` (the graph Python's
    operators on SX build, seven times faster than the operators' overloads); numbers become SX
    constants, one per value. `symbols` maps input node indices to SX scalars; `assign` adds one
    assignment (a variable node). A sub-tree used by two assignments is built once here (the memo
    lasts the function) and twice by the printed module; `casadi.cse`, which both apply to the
    outputs, merges the module's copies, so the two graphs are the same, byte for byte once
    serialized."""

    OPS = {"sin": ca.OP_SIN, "cos": ca.OP_COS, "tan": ca.OP_TAN, "exp": ca.OP_EXP, "log": ca.OP_LOG,
           "sqrt": ca.OP_SQRT, "fabs": ca.OP_FABS, "asin": ca.OP_ASIN, "acos": ca.OP_ACOS, "atan": ca.OP_ATAN,
           "sinh": ca.OP_SINH, "cosh": ca.OP_COSH, "tanh": ca.OP_TANH}

    def __init__(self, symbols: dict, coulomb: str = "sign", eps: float = DEFAULT_EPS):
        super().__init__()
        self.symbols = dict(symbols)
        self._sign = coulomb_function(coulomb, eps)
        self._constants: dict = {}

    def assign(self, variable: ir.Node) -> None:
        self.symbols[variable.index] = self.lowered(variable.b)

    def _leaf(self, n):
        try:
            return self.symbols[n.index]
        except KeyError:
            raise ValueError(f"CasADi export: {n.a} is neither an input nor an earlier assignment") from None

    def _number(self, value):
        constant = self._constants.get(value)
        if constant is None:
            constant = self._constants[value] = ca.SX(value)
        return constant

    def _add(self, a, b):
        return _BINARY(_OP_ADD, a, b)

    def _sub(self, a, b):
        return _BINARY(_OP_SUB, a, b)

    def _mul(self, a, b):
        return _BINARY(_OP_MUL, a, b)

    def _div(self, a, b):
        return _BINARY(_OP_DIV, a, b)

    def _neg(self, a):
        return _UNARY(_OP_NEG, a)

    def _pow(self, a, exponent):
        return a**exponent

    def _call(self, name, a):
        return _UNARY(self.OPS[name], a)

    def _coulomb(self, a):
        return self._sign(a)


class _Code:
    """Python source of one CasADi operation and its precedence (for parentheses)."""

    ADD, MUL, NEG, POW, ATOM = range(5)
    __slots__ = ("text", "precedence")

    def __init__(self, text: str, precedence: int):
        self.text = text
        self.precedence = precedence

    def at(self, precedence: int) -> str:
        """The text as an operand that needs at least `precedence`."""
        return self.text if self.precedence >= precedence else f"({self.text})"


_ADD_P, _MUL_P, _NEG_P, _POW_P = _Code.ADD, _Code.MUL, _Code.NEG, _Code.POW  # as module constants


class CasadiCodePrinter(CasadiLowering):
    """Prints IR nodes as Python source with casadi calls (`ca.sin`, ...), operation for operation
    as `SXBuilder` builds them; Python's left-to-right evaluation replays the same folds. Inputs and
    variables print under the identifiers of `names` (node index -> identifier; their own names
    when absent), floats repr-exact; Coulomb terms call `_sign`, which the generated module binds
    to `ca.sign` or the smooth switch."""

    def __init__(self, names: Mapping[int, str] | None = None):
        super().__init__()
        self._names = dict(names or {})

    def doprint(self, node: ir.Node) -> str:
        return self.value(node).text

    def _leaf(self, n):
        return _Code(self._names.get(n.index, n.a), _Code.ATOM)

    def _number(self, value):
        return _Code(float_text(value), _Code.ATOM if value >= 0 else _Code.NEG)

    # the operands' texts, parenthesized below the precedence they need (`_Code.at`, inlined)
    def _add(self, a, b):
        return _Code(f"{a.text} + {b.text if b.precedence >= _MUL_P else f'({b.text})'}", _ADD_P)

    def _sub(self, a, b):
        return _Code(f"{a.text} - {b.text if b.precedence >= _MUL_P else f'({b.text})'}", _ADD_P)

    def _mul(self, a, b):
        return _Code(f"{a.text if a.precedence >= _MUL_P else f'({a.text})'}*"
                     f"{b.text if b.precedence >= _POW_P else f'({b.text})'}", _MUL_P)

    def _div(self, a, b):
        return _Code(f"{a.text if a.precedence >= _MUL_P else f'({a.text})'}/"
                     f"{b.text if b.precedence >= _POW_P else f'({b.text})'}", _MUL_P)

    def _neg(self, a):
        return _Code(f"-{a.text if a.precedence >= _POW_P else f'({a.text})'}", _NEG_P)

    def _pow(self, a, exponent):
        return _Code(f"{a.at(_Code.ATOM)}**{exponent!r}", _Code.POW)

    def _call(self, name, a):
        return _Code(f"ca.{name}({a.text})", _Code.ATOM)

    def _coulomb(self, a):
        return _Code(f"_sign({a.text})", _Code.ATOM)


class _Both(CasadiLowering):
    """`SXBuilder` and `CasadiCodePrinter` in one walk of the nodes (the module's text and the
    serialized graph of each function from the same lowering): values are (SX, code) pairs."""

    def __init__(self, sx: SXBuilder, code: CasadiCodePrinter):
        super().__init__()
        self.sx, self.code = sx, code
        for name in ("_leaf", "_number", "_add", "_sub", "_mul", "_div", "_neg", "_pow", "_call", "_coulomb"):
            setattr(self, f"_sx{name}", getattr(sx, name))  # bound once: two calls per operation, no lookups
            setattr(self, f"_code{name}", getattr(code, name))

    def _leaf(self, n):
        return self._sx_leaf(n), self._code_leaf(n)

    def _number(self, value):
        return self._sx_number(value), self._code_number(value)

    def _add(self, a, b):
        return self._sx_add(a[0], b[0]), self._code_add(a[1], b[1])

    def _sub(self, a, b):
        return self._sx_sub(a[0], b[0]), self._code_sub(a[1], b[1])

    def _mul(self, a, b):
        return self._sx_mul(a[0], b[0]), self._code_mul(a[1], b[1])

    def _div(self, a, b):
        return self._sx_div(a[0], b[0]), self._code_div(a[1], b[1])

    def _neg(self, a):
        return self._sx_neg(a[0]), self._code_neg(a[1])

    def _pow(self, a, exponent):
        return self._sx_pow(a[0], exponent), self._code_pow(a[1], exponent)

    def _call(self, name, a):
        return self._sx_call(name, a[0]), self._code_call(name, a[1])

    def _coulomb(self, a):
        return self._sx_coulomb(a[0]), self._code_coulomb(a[1])


# -- casadi.Function objects -----------------------------------------------------------------------


def _assemble(entries, shape):
    """A dense SX matrix of `shape` from row-major scalar entries (floats or SX)."""
    entries = [ca.SX(e) if isinstance(e, float) else e for e in entries]
    rows, cols = shape
    if cols == 1:
        return ca.vertcat(*entries)
    return ca.blockcat([entries[r * cols:(r + 1) * cols] for r in range(rows)])


def _sx_builder(program: Program, coulomb: str, eps: float) -> tuple[list, SXBuilder]:
    """The program's input groups as SX vectors and a builder on their entries."""
    p = program.ir
    inputs = [ca.SX.sym(group, len(nodes)) for group, nodes in p.inputs]
    table = {s.index: x[k] for x, (_, nodes) in zip(inputs, p.inputs) for k, s in enumerate(nodes)}
    return inputs, SXBuilder(table, coulomb, eps)


def _sx_function(program: Program, output: str, inputs: list, entries: list) -> ca.Function:
    out = _assemble(entries, program.ir.shape)
    return ca.Function(program.name, inputs, [ca.cse(out)], [group for group, _ in program.inputs], [output])


def function(program: Program, output: str, *, coulomb: str = "sign", eps: float = DEFAULT_EPS) -> ca.Function:
    """The `casadi.Function` of one program: inputs named by the program's groups, one output."""
    p = program.ir
    inputs, builder = _sx_builder(program, coulomb, eps)
    for v in p.assignments:
        builder.assign(v)
    return _sx_function(program, output, inputs, [builder.lowered(x) for x in p.output_list()])


def to_casadi(dynamics: Dynamics, *, coulomb: str = "sign", eps: float = DEFAULT_EPS) -> dict[str, ca.Function]:
    """`casadi.Function`s for `FUNCTIONS` (named inputs q, qd, qdd, tau, f_tip, p; outputs
    `OUTPUT_NAMES`), built on SX from `dynamics.programs`. `coulomb="smooth"` replaces sign(qd) by
    tanh(qd / eps) in friction, inverse and forward dynamics."""
    return _functions(user_programs(dynamics), coulomb, eps)


def _functions(by_name: dict[str, Program], coulomb: str, eps: float) -> dict[str, ca.Function]:
    coulomb_function(coulomb, eps)
    return {name: function(program, OUTPUT_NAMES[name], coulomb=coulomb, eps=eps) for name, program in by_name.items()}


def serialize(f: ca.Function) -> bytes:
    """The bytes `Function.save` writes (and `casadi.Function.load` reads), without touching a file."""
    serializer = ca.StringSerializer()
    serializer.pack(f)
    return serializer.encode().encode("ascii")


# -- the generated module and the serialized functions ---------------------------------------------

MODULE_TEMPLATE = "casadi/module.py.jinja"
MODULE_NAMES = ("ca", "DOF", "JOINTS", "TIPS", "PARAMETERS", "FUNCTIONS", "STANDARD_PARAMETERS", "BASE_PARAMETERS", "functions", "_coulomb",
                "base_parameters", *FUNCTIONS)
LOCAL_NAMES = ("_sign", "coulomb", "eps", "q", "qd", "qdd", "tau", "f_tip", "p", "baumgarte", "pi", "beta", *OUTPUT_NAMES.values())


def file_names(robot_name: str) -> tuple[str, Callable[[str], str]]:
    """The module's file name, and the file name of each serialized function."""
    stem = identifier(robot_name, "robot").lower()
    return f"{stem}_casadi.py", lambda function_name: f"{stem}_{function_name}.casadi"


def _module_function(program: Program, output: str, coulomb: str, eps: float) -> tuple[ca.Function, dict]:
    """The `casadi.Function` of one program (`function`) and the template's view of it (inputs,
    printed assignments and output entries, every symbol under a Python identifier kept off the
    module's names), lowered in one walk (`_Both`)."""
    p = program.ir
    namer = Namer(set(PYTHON_RESERVED) | set(MODULE_NAMES) | set(LOCAL_NAMES))
    names = {s.index: namer(s.index, s.a) for _, group in p.inputs for s in group}
    names.update({v.index: namer(v.index, v.a) for v in p.assignments})
    inputs, builder = _sx_builder(program, coulomb, eps)
    both = _Both(builder, CasadiCodePrinter(names))
    lines = []
    for v in p.assignments:
        value, code = both.lowered(v.b)
        builder.symbols[v.index] = value
        lines.append((names[v.index], code.text))
    values, entries = [], []
    for x in p.output_list():
        value, code = both.lowered(x)
        values.append(value)
        numeric = x.kind_name == "const" or (x.kind_name == "fn" and x.b.kind_name == "const")
        entries.append(f"ca.SX({code.text})" if numeric else code.text)
    f = _sx_function(program, output, inputs, values)
    rows, cols = program.shape
    targets = lambda group: ", ".join(names[s.index] for s in group) + ("," if len(group) == 1 else "")  # noqa: E731
    size = f"{rows}" if cols == 1 else f"{rows}x{cols}"
    return f, {
        "name": program.name,
        "doc": comment_text(program.doc),
        "signature": f"{program.name}({', '.join(f'{g}[{len(s)}]' for g, s in program.inputs)}) -> {output}[{size}]",
        "ops": program.operations(),
        "instructions": f.n_instructions(),
        "inputs": [{"name": g, "size": len(nodes), "targets": targets(nodes)} for g, nodes in p.inputs],
        "lines": lines,
        "output": output,
        "matrix": cols > 1,
        "rows": [entries[r * cols:(r + 1) * cols] for r in range(rows)],
    }


def export(
    dynamics: Dynamics, name: str | None = None, templates=None, *, coulomb: str = "sign", eps: float = DEFAULT_EPS
) -> dict[str, str | bytes]:
    """The CasADi files of `dynamics`, relative file name -> content (nothing is written):

    - `<robot>_casadi.py`: a module that depends only on casadi and rebuilds the same SX graphs, one
      builder per function and `functions(coulomb, eps)` for all, defaulting to the switch given here;
    - `<robot>_<function>.casadi`: each function serialized as `Function.save` writes it (load with
      `casadi.Function.load`), built with the Coulomb switch given here. The bytes are the same
      from run to run, but CasADi's serialization format may change with its version.

    `templates` is a user's templates folder laid over the shipped ones.
    """
    from .. import __version__

    robot = dynamics.robot
    module, serialized = file_names(name or robot.name)
    user = user_programs(dynamics)
    coulomb_function(coulomb, eps)
    lowered = {n: _module_function(p, OUTPUT_NAMES[n], coulomb, eps) for n, p in user.items()}
    beta = base_parameters_program(dynamics) if has_base_parameters(dynamics) else None
    lowered_beta = _module_function(beta, "beta", coulomb, eps) if beta else None
    parameters = Namer(set(PYTHON_RESERVED) | set(MODULE_NAMES) | set(LOCAL_NAMES))
    text = render(
        MODULE_TEMPLATE,
        templates,
        template_name=MODULE_TEMPLATE,
        version=__version__,
        model_hash=model_hash(robot),
        robot=identifier(name or robot.name, "robot").lower(),
        dof=robot.nv,  # the size of qd, qdd, tau (and of q without a floating base)
        floating=floating_note(robot),
        size=robot_phrase(robot),
        tips=tips_note(robot),
        names=model_names(robot),
        nq=robot.nq,
        joints=joint_identifiers(robot),
        tip_names=tip_identifiers(robot),
        parameters=[parameters(s, s.name, "p") for s in dynamics.parameters],
        coulomb=coulomb,
        eps=float_text(eps),
        functions=[view for _, view in lowered.values()],
        base_parameters=lowered_beta[1] if beta else None,
        standard_names=[s.name for s in dynamics.base_parameters.standard] if beta else None,
        base_names=[s.name for s in dynamics.base_parameters.symbols] if beta else None,
    )
    files: dict[str, str | bytes] = {module: text}
    for function_name, (f, _) in {**lowered, **({"base_parameters": lowered_beta} if beta else {})}.items():
        files[serialized(function_name)] = serialize(f)
    return files
