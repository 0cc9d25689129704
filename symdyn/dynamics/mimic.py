"""Robots with mimic joints: the programs of the unconstrained robot carried to its coordinates.

A mimic joint follows a leader, q_f = multiplier q_l + offset, so the positions of all the links'
joints are q_links = G q + b in the independent joints q (`Robot.mimic_map`), and, G being
constant, qd_links = G qd and qdd_links = G qdd. On a floating base (never a mimic joint nor a
leader) the free-flyer's coordinates map to themselves: seven in q (the quaternion untouched), six
in qd, so G below is the map of velocities, nv of the links x nv. The constrained system's
dynamics follow from the principle of virtual work (Featherstone 3.4, Pinocchio's mimic joints):
with the unconstrained robot's terms at (G q + b, G qd, G qdd),

    tau_q = G^T tau,   M_q = G^T M G,   V_q = G^T V,   C_q = G^T C G,   G_q = G^T G(q),
    F_q = G^T F(G qd),   J_q^T f = G^T J^T f,   Y_q = G^T Y   (the same standard parameters),

and C_q is again the Christoffel matrix of M_q (G is constant), so V_q = C_q qd and Mdot_q - 2 C_q
is skew-symmetric. Forward dynamics and the base parameters are then built from these, as for
any robot.

`carry` does this to one straight-line program: its assignments re-recorded with q, qd and qdd of
the links replaced by G q + b, G qd, G qdd (`symdyn.programs.program.Merger`), then its outputs multiplied
as the term's `joint_axes` say (`symdyn.dynamics.registry.Term`). The sines and cosines of the coordinates
keep their names (c_k, s_k for coordinate k); those of the mimic joints' angles are shared with
their leader's where the angle is the same (multiplier +-1, no offset).
"""

from __future__ import annotations

import re

import sympy as sp

from ..model.robot import Robot
from ..programs.matrix import Matrix
from ..programs.program import Merger, Program

__all__ = ["carry", "trig_table"]

_TRIG_NAME = re.compile(r"([A-Za-z_]+?)(\d+)\Z")


def _link_values(robot: Robot, full: Robot) -> dict[sp.Symbol, sp.Expr]:
    """The unconstrained robot's q, qd, qdd of every link in the coordinates' symbols: q by the map
    of positions, qd and qdd by that of velocities (`Robot.mimic_map`; they differ on a floating base)."""
    values: dict[sp.Symbol, sp.Expr] = {}
    for kind, links, coordinates in zip("qvv", full.joint_symbols(), robot.joint_symbols()):
        G, b = robot.mimic_map(kind)
        values.update(zip(links, G * sp.Matrix(coordinates) + b))
    return values


def trig_table(robot: Robot, full_trig: dict) -> dict[sp.Symbol, sp.Expr]:
    """The sines and cosines of the coordinates' angles, named for the coordinates' positions: from
    the unconstrained robot's table (c4 = cos(q4) of link 4, coordinate 3, becomes c3 = cos(q3); on
    a floating base c9 = cos(q9) of link 3, coordinate 2, becomes c8 = cos(q8)). The link is the
    one whose position the entry depends on."""
    full = robot.unconstrained()
    values = _link_values(robot, full)
    link_of = dict(zip(full.joint_symbols()[0], _owners(full)))
    position = robot.coordinate_index("q")
    table: dict[sp.Symbol, sp.Expr] = {}
    for symbol, expr in full_trig.items():
        match = _TRIG_NAME.match(symbol.name)
        links = {link_of[s] for s in expr.free_symbols if s in link_of}
        if not match or len(links) != 1 or next(iter(links)) not in position:
            continue
        table[sp.Symbol(f"{match.group(1)}{position[links.pop()] + 1}", real=True)] = expr.xreplace(values)
    return table


def _owners(robot: Robot) -> list[int]:
    """Per position coordinate of `robot`, the link it belongs to."""
    return [i for i, link in enumerate(robot.links) for _ in range(link.joint_model.nq)]


def carry(program: Program, robot: Robot, joint_axes: str, trig: dict[sp.Symbol, sp.Expr]) -> Program:
    """`program` of `robot.unconstrained()` as the program of `robot` (see the module docstring);
    `trig` is `trig_table`'s, recorded first so that the coordinates' sines and cosines keep their
    names."""
    full = robot.unconstrained()
    G, _ = robot.mimic_map("v")
    values = _link_values(robot, full)
    independent = dict(zip(("q", "qd", "qdd"), robot.joint_symbols()))
    inputs = [(group, independent.get(group, symbols)) for group, symbols in program.inputs]
    reserved = set(values) | {s for _, group in inputs for s in group}
    merger = Merger(reserved)
    for symbol, expr in trig.items():
        merger.record(expr, name=symbol.name)
    out = merger.add(program, values)
    axes = set(joint_axes.split())
    if "rows" in axes:
        out = Matrix.of(G).T * out
    if "cols" in axes:
        out = out * Matrix.of(G)
    out = out.applyfunc(merger.record)
    return merger.program(program.name, inputs, out, program.doc, program.metadata)
