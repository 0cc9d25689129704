"""Rigid-body inertia: the parallel-axis theorem, bodies moved between frames, and the per-link
bodies about the joint-frame origins that the recursions use (with regrouping).

A body is described either by its mass m, centre of mass c and inertia I_C about it, or, linearly in
the parameters, by m, its first moment h = m c and its inertia J about the frame origin (the
barycentric parameters, Khalil & Dombre 14.2). The two are related by the parallel-axis theorem
(Craig 6.25).
"""

from __future__ import annotations


from typing import TYPE_CHECKING

import sympy as sp

from . import spatial
from .caching import per_robot
from .joints import axis_norm
from ..programs.matrix import Matrix
from ..programs.program import Hook, no_record

if TYPE_CHECKING:  # the model imports this module (for `parallel_axis`)
    from .robot import Link, Robot

__all__ = ["parallel_axis", "add_moved", "in_frame", "body_in_joint_frame", "payload_body", "held_body", "payload_map", "body_at_com", "joint_frame_bodies", "regrouped", "lowered",
           "origin_inertias"]


def parallel_axis(m, c, I_C) -> Matrix:
    """Inertia about a point from which the centre of mass lies at c (Craig 6.25):
    J = I_C + m (c.c 1 - c c^T)."""
    c = Matrix.of(c)
    return Matrix.of(I_C) + m * (c.dot(c) * Matrix.eye(3) - c * c.T)


def add_moved(body, m, h: Matrix, J: Matrix, p: Matrix) -> tuple:
    """body = (m0, h0, J0) plus a body of mass m with first moment h and inertia J about a point
    at p (axes parallel), all about the body's reference point (Craig 6.25, with h):
    (m0 + m, h0 + m p + h, J0 + J + m (p.p 1 - p p^T) + (2 p.h 1 - p h^T - h p^T))."""
    m0, h0, J0 = body
    return m0 + m, h0 + m * p + h, J0 + (parallel_axis(m, p, J) + (2 * p.dot(h) * Matrix.eye(3) - p * h.T - h * p.T))


def in_frame(T, c, I_C) -> tuple[Matrix, Matrix]:
    """Centre of mass and inertia about it, given in frame {b}, in frame {a} (T = ^{a}_{b}T)."""
    R, p = spatial.split(Matrix(T))
    return R * Matrix(c) + p, R * Matrix(I_C) * R.T


def body_in_joint_frame(link: Link) -> tuple[sp.Expr, Matrix, Matrix]:
    """Mass, centre of mass and inertia about it, all in the link's joint frame."""
    com, inertia = in_frame(link.X_body, link.com, link.inertia)
    return link.mass, com, inertia


def payload_body(robot: Robot) -> tuple[int, tuple] | None:
    """The robot's payload (`Robot.payload`) as (link index, (m, h, J)) about the origin of that
    link's joint frame, in it (`held_body`); None without one."""
    if robot.payload is None:
        return None
    frame = robot.frame(robot.payload.frame)
    return frame.link, held_body(frame.pose, robot.payload.mass, robot.payload.first_moment, robot.payload.inertia)


def held_body(pose, m, h, J) -> tuple:
    """(m, h, J) of a body given about the origin of a frame at `pose` in a link's joint frame, in
    that frame, about the joint frame's origin (`add_moved` of the body rotated into the link's
    axes at the frame's origin); linear in (m, h, J)."""
    R, p = spatial.split(Matrix(pose))
    zero = (sp.Integer(0), Matrix.zeros(3, 1), Matrix.zeros(3, 3))
    return add_moved(zero, m, R * Matrix(h), R * Matrix(J) * R.T, p)


def payload_map(robot: Robot, frame: str) -> tuple[int, list[list[sp.Expr]]]:
    """(link index, A): a payload's ten parameters in frame `frame` (m, MX, MY, MZ, XX, XY, XZ, YY,
    YZ, ZZ about the frame's origin, `symdyn.model.parameters.PAYLOAD_NAMES`) give its link's
    standard parameters (XX XY XZ YY YZ ZZ MX MY MZ m, the regressor's `INERTIAL_SLOTS`) as A phi:
    `held_body` of each unit payload, which is linear in it."""
    names = ("m", "MX", "MY", "MZ", "XX", "XY", "XZ", "YY", "YZ", "ZZ")
    slots = ("XX", "XY", "XZ", "YY", "YZ", "ZZ", "MX", "MY", "MZ", "m")
    index = {"XX": (0, 0), "XY": (0, 1), "XZ": (0, 2), "YY": (1, 1), "YZ": (1, 2), "ZZ": (2, 2)}
    where = robot.frame(frame)
    columns = []
    for name in names:
        J = Matrix.zeros(3, 3)
        if name in index:
            r, c = index[name]
            J[r, c] = J[c, r] = sp.Integer(1)
        h = Matrix([sp.Integer(1 if name == f"M{a}" else 0) for a in "XYZ"])
        m, MS, Jl = held_body(where.pose, sp.Integer(1 if name == "m" else 0), h, J)
        values = {"m": m, "MX": MS[0], "MY": MS[1], "MZ": MS[2], **{k: Jl[rc] for k, rc in index.items()}}
        columns.append([values[s] for s in slots])
    return where.link, [[columns[j][i] for j in range(10)] for i in range(10)]


def joint_frame_bodies(robot: Robot) -> list:
    """Per link [m, MS = m P_C, J] about the joint-frame origin (`parallel_axis`), the payload's
    link with the payload (`payload_body`; linear in its parameters)."""
    bodies = []
    for link in robot.links:
        m, c, I = body_in_joint_frame(link)
        bodies.append([m, m * c, parallel_axis(m, c, I)])
    held = payload_body(robot)
    if held is not None:
        i, (m, h, J) = held
        bodies[i] = [bodies[i][0] + m, bodies[i][1] + h, bodies[i][2] + J]
    return bodies


def body_at_com(robot: Robot, i: int) -> tuple[sp.Expr, Matrix, Matrix]:
    """Link i's mass, centre of mass and inertia about it in its joint frame (`body_in_joint_frame`),
    with the payload when the link holds it (c = MS / m, I_C = J - m (c.c 1 - c c^T))."""
    held = payload_body(robot)
    if held is None or held[0] != i:
        return body_in_joint_frame(robot.links[i])
    m, MS, J = joint_frame_bodies(robot)[i]
    c = MS / m
    return m, c, parallel_axis(-m, c, J)


def regrouped(robot: Robot, bodies: list) -> list:
    """The bodies [m, MS, J] after the regrouping rules of `origin_inertias` (new lists; linear in
    the bodies' entries, so the same rules give the symbolic base parameters)."""
    bodies = [[m, Matrix(MS), Matrix(J)] for m, MS, J in bodies]
    for i in reversed(range(len(robot.links))):
        link = robot.links[i]
        if not link.joint_model.regroupable:
            continue
        m, MS, J = bodies[i]
        a = Matrix(link.axis) / axis_norm(link.axis)
        MZ = MS.dot(a)
        k = [r for r in range(3) if a[r] != 0]
        S = sp.Integer(0)
        if len(k) == 1:  # a coordinate axis: zero the moment about the last axis across it
            S = J[max(r for r in range(3) if r != k[0]), max(r for r in range(3) if r != k[0])]
        J_t = S * (Matrix.eye(3) - a * a.T)
        bodies[i] = [sp.Integer(0), MS - MZ * a, J - J_t]
        if len(k) == 1:
            other = max(r for r in range(3) if r != k[0])
            bodies[i][1][k[0]] = sp.Integer(0)
            bodies[i][2][other, other] = sp.Integer(0)
        if link.parent < 0:
            continue
        R, p = spatial.split(link.X_tree)
        bodies[link.parent] = list(add_moved(bodies[link.parent], m, MZ * (R * a), R * J_t * R.T, p))
    return bodies


def lowered(body, record: Hook) -> tuple:
    """A body (m, MS, J) of SymPy values in the hook's scalars (`Hook.lower`)."""
    m, MS, J = body
    return record.lower(m), Matrix.of(MS).applyfunc(record.lower), Matrix.of(J).applyfunc(record.lower)


def origin_inertias(robot: Robot, record: Hook = no_record, regroup: bool = True) -> list:
    """Per link: mass m, first moment MS = m P_C and inertia J about the joint-frame origin
    (`parallel_axis`), as parameter-only intermediates.

    With `regroup`, the part of each link that its own joint cannot move (a revolute joint: see
    `JointModel.regroupable`) is handed to the parent (Khalil & Dombre 14.5, base inertial
    parameters): a body on the joint axis a with the link's mass, its first moment along a, and
    inertia S (1 - a a^T) has the same kinetic and potential energy on either side of the joint,
    so moving it changes no torque. The parent receives it through the constant joint placement
    (`add_moved`); for the first link it vanishes into the base. S zeroes one of the two moments across
    a coordinate axis. All relations are linear in the parameters: they are formed in SymPy and
    lowered into the hook's scalars (`Hook.lower`)."""
    def name(e):
        return record(_group_coefficients(sp.S(e), record))

    return [(name(m), MS.applyfunc(name), J.applyfunc(name)) for m, MS, J in _expanded_bodies(robot, regroup)]


@per_robot
def _expanded_bodies(robot: Robot, regroup: bool) -> tuple:
    """`origin_inertias`' bodies in SymPy, each entry expanded: the same for every hook, so formed
    once per robot (a derivation lowers them into each term's recorder)."""
    bodies = joint_frame_bodies(robot)
    if regroup:
        bodies = regrouped(robot, bodies)
    return tuple((sp.expand(m), Matrix.of(MS).applyfunc(sp.expand), Matrix.of(J).applyfunc(sp.expand)) for m, MS, J in bodies)



def _group_coefficients(expr: sp.Expr, record: Hook):
    """a*x + a*y + b*z -> a*(x + y) + b*z in the hook's scalars, the inner sums named (and so
    shared): the regrouped parameters are sums of parameters with repeated length factors."""
    lower = record.lower
    if not expr.is_Add:
        return lower(expr)
    groups: dict = {}
    for term in expr.args:
        coeff, rest = term.as_coeff_Mul()
        groups.setdefault(coeff, []).append(rest)
    if all(len(v) == 1 for v in groups.values()):
        return lower(expr)
    total = 0
    for coeff, terms in groups.items():
        total += lower(coeff) * (record(lower(sp.Add(*terms))) if len(terms) > 1 else lower(terms[0]))
    return total
