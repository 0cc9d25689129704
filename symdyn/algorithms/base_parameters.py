"""Base parameters: the minimal set beta of identifiable combinations of the standard parameters,
with tau = Y_b(q, qd, qdd) beta and Y_b of full column rank (Gautier & Khalil 1990; Khalil &
Dombre 14.5; Gautier 1991).

Two steps, the symbolic one first:

1. The regrouping rules (`symdyn.model.inertia.regrouped`, the same ones the recursion runs on): each
   revolute link hands the part of its body that its own joint cannot move (mass, first moment
   along the axis, one moment of inertia) to its parent through the constant joint placement, so
   every regrouped parameter is a linear expression of the standard ones with the geometry
   (numbers or symbolic lengths): `ZZ1R = ZZ1 + YY2 + ...`. The columns of Y_b are columns of Y.
2. What the rules leave (parameters that never act, such as the first moments of link 1 when
   gravity lies along its axis, and dependencies the rules do not cover: arbitrary URDF axes,
   prismatic chains, rotor inertia of the first joint) is settled numerically on Y stacked at
   random states: a column that is exactly zero in the program, or numerically in the span of the
   columns kept before it, is dropped, and its parameter folded into those it depends on,
   beta_i = g_i + sum_d K_di g_d, with K from least squares (rounded to 10 significant digits).

The kept columns are tested in parameter order (link by link, `STANDARD_SLOTS`), so earlier
parameters stay: ZZ1R absorbs Ia1.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import sympy as sp

from ..model import inertia
from ..model.robot import ModelError
from .friction import drive
from .regressor import DRIVE_SLOTS, INERTIAL_SLOTS, STANDARD_SLOTS, body_slots, layout, link_slots, slots_body

__all__ = ["BaseParameters", "standard_symbols", "base_parameters", "in_base_parameters", "base_regressor", "TOLERANCE"]

TOLERANCE = 1e-8  # a column is dependent when its residual is below this fraction of its norm


def standard_symbols(robot) -> tuple[sp.Symbol, ...]:
    """pi: `XX1 .. m1, Ia1, Fv1, Fc1, Fo1, XX2, ...` (`link_slots` per link: a floating base's
    XX1 .. m1 have no drive after them)."""
    from ..model import parameters

    out = []
    for j, link in enumerate(robot.links):
        out += parameters.standard_parameter_symbols(j)
        if link_slots(link) == STANDARD_SLOTS:
            out += parameters.drive_parameter_symbols(j)
    return tuple(out)


@dataclass(frozen=True)
class BaseParameters:
    """beta = the base parameters of a robot.

    `standard` are the standard parameter symbols pi (Y's columns), `columns` the indices of Y's
    columns that make Y_b, `symbols` the names of beta, `expressions` beta in pi (with the model's
    geometry), `values` beta of the model (expressions of its own parameters, numbers when
    numeric) and `standard_values` pi of the model."""

    standard: tuple[sp.Symbol, ...]
    columns: tuple[int, ...]
    symbols: tuple[sp.Symbol, ...]
    expressions: tuple[sp.Expr, ...]
    standard_values: tuple[sp.Expr, ...]
    values: tuple[sp.Expr, ...]

    def __len__(self) -> int:
        return len(self.symbols)

    @property
    def numeric(self) -> bool:
        return all(v.is_number for v in self.values)

    def matrix(self) -> sp.Matrix:
        """K with beta = K pi (when the geometry is numeric)."""
        return sp.Matrix([[sp.expand(e).coeff(s) for s in self.standard] for e in self.expressions])

    def table(self) -> list[tuple[str, sp.Expr, sp.Expr]]:
        """(name, expression in pi, value) per base parameter."""
        return [(s.name, e, v) for s, e, v in zip(self.symbols, self.expressions, self.values)]


def _regrouped(robot, pi: tuple[sp.Symbol, ...]) -> list[sp.Expr]:
    """g: the regrouped parameters in `layout` order, linear in pi."""
    columns = layout(robot)
    per_link = [{} for _ in robot.links]
    for (j, slot), symbol in zip(columns, pi):
        per_link[j][slot] = symbol
    grouped = inertia.regrouped(robot, [list(slots_body(values)) for values in per_link])
    slots = [body_slots(*body) for body in grouped]
    return [sp.expand(slots[j][slot]) if slot in INERTIAL_SLOTS else per_link[j][slot] for j, slot in columns]


def _values(robot) -> list[sp.Expr]:
    """pi of the model: its bodies about the joint-frame origins (no regrouping), its drives."""
    bodies = inertia.joint_frame_bodies(robot)
    out = []
    for link, body in zip(robot.links, bodies):
        slots = {**body_slots(*body), **drive(link)}
        out.extend(sp.cancel(sp.expand(slots[s])) for s in link_slots(link))
    return out


def _stacked(program, robot, samples: int, seed: int) -> np.ndarray:
    """Y at `samples` random states (rows stacked), random values for free geometry symbols (a
    floating base's quaternion normalized, and every other unit vector of q)."""
    rng = np.random.default_rng(seed)
    n = robot.nv
    groups = dict(program.inputs)
    q = rng.uniform(-math.pi, math.pi, (samples, robot.nq))
    if robot.floating:
        q[:, 3:7] = rng.normal(size=(samples, 4))
        q[:, 3:7] /= np.linalg.norm(q[:, 3:7], axis=1, keepdims=True)
    start = robot.coordinate_index("q")
    for i in robot.coordinates[1 if robot.floating else 0:]:  # the other unit vectors: normalized as drawn
        for a, b in robot.links[i].joint_model.unit_vectors:
            part = slice(start[i] + a, start[i] + b)
            q[:, part] /= np.linalg.norm(q[:, part], axis=1, keepdims=True)
    args = {
        "q": q,
        "qd": rng.normal(size=(samples, n)),
        "qdd": rng.normal(size=(samples, n)),
        "p": np.broadcast_to(rng.uniform(0.5, 1.5, len(groups.get("p", ()))), (samples, len(groups.get("p", ())))),
    }
    Y = program.evaluator("numpy")(*[args[g] for g, _ in program.inputs])
    return Y.reshape(samples * n, -1)


def _round(x: float) -> sp.Expr:
    if abs(x) < 1e-12:
        return sp.Integer(0)
    r = sp.Rational(x).limit_denominator(1000)
    if abs(float(r) - x) <= 1e-12 * max(1.0, abs(x)):
        return r
    return sp.Float(float(f"{x:.10g}"), 15)


def base_parameters(robot, regressor_program, *, samples: int | None = None, seed: int = 0) -> BaseParameters:
    """The base parameters of `robot`, from its regressor program (see the module docstring)."""
    from ..model import parameters

    n = robot.nv  # the rows of Y: one per velocity coordinate (mimic joints follow theirs)
    pi = standard_symbols(robot)
    g = _regrouped(robot, pi)
    outputs = regressor_program.output_nodes()
    candidates = [c for c in range(len(pi)) if g[c] != 0 and any(outputs[i, c] != 0 for i in range(n))]
    samples = samples or max(20, 3 * len(pi) // max(n, 1))
    W = _stacked(regressor_program, robot, samples, seed)
    scale = np.linalg.norm(W, axis=0)
    kept: list[int] = []
    basis = np.zeros((W.shape[0], 0))
    dependent: list[int] = []
    largest = float(scale.max()) if scale.size else 1.0
    for c in candidates:
        column = W[:, c]
        if scale[c] <= TOLERANCE * largest:
            continue  # numerically never acts
        residual = column - basis @ (basis.T @ column)
        residual -= basis @ (basis.T @ residual)
        if np.linalg.norm(residual) > TOLERANCE * scale[c]:
            kept.append(c)
            basis = np.column_stack([basis, residual / np.linalg.norm(residual)])
        else:
            dependent.append(c)
    expressions = {c: g[c] for c in kept}
    if dependent:
        K, *_ = np.linalg.lstsq(W[:, kept], W[:, dependent], rcond=None)
        if robot.parameters() and any(s.name not in {p.name for p in pi} for s in robot.parameters()):
            check = _stacked(regressor_program, robot, samples, seed + 1)
            K2, *_ = np.linalg.lstsq(check[:, kept], check[:, dependent], rcond=None)
            if not np.allclose(K, K2, rtol=1e-6, atol=1e-9):
                raise ModelError(f"robot {robot.name!r}", "its base parameters depend on the symbolic lengths "
                                 "beyond the regrouping rules; give numeric lengths")
        for i, c in enumerate(kept):
            expressions[c] = g[c] + sum((_round(K[i, j]) * g[d] for j, d in enumerate(dependent)), sp.Integer(0))
    exprs = tuple(sp.expand(expressions[c]) for c in kept)
    symbols = tuple(parameters.base(pi[c], e != pi[c]) for c, e in zip(kept, exprs))
    values_pi = tuple(_values(robot))
    table = dict(zip(pi, values_pi))
    values = tuple(sp.cancel(sp.expand(e.xreplace(table))) for e in exprs)
    return BaseParameters(pi, tuple(kept), symbols, exprs, values_pi, values)


def in_base_parameters(robot, base: BaseParameters) -> tuple[list, list, tuple]:
    """The bodies (m, MS, J) and drives of `robot` written in its base parameters: each kept slot
    holds its beta symbol, every other slot zero, so that any algorithm run on them gives the term
    as a linear combination of beta (tau = Y_b beta); and the free parameters of that model: beta,
    then the geometry's own symbols. The drives are per velocity coordinate (a free-flyer's six
    have none)."""
    held = dict(zip(base.columns, base.symbols))
    values = [{slot: sp.Integer(0) for slot in STANDARD_SLOTS} for _ in robot.links]
    for c, (j, slot) in enumerate(layout(robot)):
        values[j][slot] = held.get(c, sp.Integer(0))
    bodies, drives = [], []
    for link, value in zip(robot.links, values):
        bodies.append(slots_body(value))
        drives += [{slot: value[slot] for slot in DRIVE_SLOTS}] * link.joint_model.nv
    geometry = _geometry_symbols(robot)
    return bodies, drives, tuple(base.symbols) + tuple(s for s in geometry if s not in set(base.symbols))


def _geometry_symbols(robot) -> tuple[sp.Symbol, ...]:
    """The free symbols of the kinematics and gravity (not of the inertial or drive data)."""
    from ..model.robot import natural_sorted

    symbols: set = set(robot.gravity.free_symbols) | set(robot.tool.free_symbols)
    for link in robot.links:
        for value in (link.X_tree, link.axis, link.offset):
            symbols |= value.free_symbols
    for frame in getattr(robot, "frames", ()):
        symbols |= sp.Matrix(frame.pose).free_symbols
    return tuple(natural_sorted(symbols))


def base_regressor(d):
    """Y_b(q, qd, qdd): the columns of Y that the base parameters keep."""
    Y = d.programs["regressor"]
    base = d.base if d.base is not None else base_parameters(d.robot, Y)
    program = Y.with_outputs(Y.output_nodes()[:, list(base.columns)], name="base_regressor")
    return program.replaced(doc=d.doc("base_regressor"), metadata={"base_parameters": base})
