"""Frame origins for the recursion: each revolute link's frame slid along its joint axis to the
point that leaves the fewest nonzero entries in the joint placements (Khalil & Dombre 2.3: the
modified Denavit-Hartenberg frames put each origin at the foot of a common normal, so that a
placement is at most a distance along x and one along z; Craig 3.4).

Sliding frame {i} by t_i along its axis a_i leaves the joint's motion a pure turn about the same
line (a rotation about a commutes with a translation along it) and the torque a_i . n_i unchanged
(the moment about any point of the axis has the same component along it): the recursion on the
slid model gives the same tau, M, V, G and C with the placements p_i' = p_i + t_i R_i a_i -
t_parent a_parent. What is fixed to a link moves with it: its body (`X_body`), the tool, the
named frames and the loops' frames on it are placed by -t_i a_i. The slid model is the recursion's
alone: the links' frames that users see (poses, Jacobians, the regressor's parameters about the
joint-frame origins) stay the model's.

The choice minimizes a count of nonzero entries, exactly by dynamic programming over the tree
(each placement depends on a link's t and its parent's), over candidate slides that zero an entry
of the link's own placement, a child's or a tip's: the links' placements (`WEIGHT` each; the first
links' cost nothing, the fixed base does not turn), the tool's and the named frames' (1), and,
weighted by `body`, the entries of each body about its slid origin that the regrouping keeps (a
slide off the centre of mass adds products of inertia). The count is a proxy: the derivation
keeps the slid model only where its inverse dynamics is shorter (`symdyn.dynamics.terms.
recursion_model`, over the weights `BODIES`). A model with free parameters (symbolic lengths among
them) or no slide that gains is returned as it is.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import sympy as sp

from . import spatial
from .caching import per_robot
from .inertia import joint_frame_bodies, parallel_axis
from .joints import REVOLUTE
from .robot import Robot

__all__ = ["slides", "slid", "BODIES"]

WEIGHT = 3  # a link placement's entry against a tool's or frame's: the recursion's passes read it, the tips' rarely
BODY = 2  # a body's kept entry (a product of inertia, a first moment across the axis)
BODIES = (0, BODY)  # the weights worth trying: placements only, and with the bodies
CANDIDATES = 16  # slides tried per link, the shortest (they multiply down a chain)
ZERO = 1e-12  # metres: a placement entry this small after a slide is the zero the slide aimed at


def _unit(axis) -> np.ndarray:
    a = np.array(axis, dtype=float).ravel()
    return a / np.linalg.norm(a)


def slides(robot: Robot, body: int = BODY) -> tuple[float, ...]:
    """t_i per link (0 where it does not slide), see the module docstring; `body` weighs a body's
    kept entry against a placement's (0: placements only)."""
    links = robot.links
    n = len(links)
    movable = [link.joint == REVOLUTE for link in links]
    if robot.parameters() or not any(movable):  # symbolic lengths are parameters too
        return (0.0,) * n
    axis = [_unit(link.axis) if movable[i] else np.zeros(3) for i, link in enumerate(links)]
    X = [np.array(link.X_tree, dtype=float) for link in links]
    children = [[k for k in range(n) if links[k].parent == i] for i in range(n)]

    def placement(i: int, t_parent: float, t: float) -> np.ndarray:
        p = X[i][:3, 3] + t * (X[i][:3, :3] @ axis[i])
        return p - t_parent * axis[links[i].parent] if links[i].parent >= 0 else p

    fixed = [[] for _ in range(n)]  # the placements of what is fixed to each link: the tool, the frames
    fixed[robot.tool_link if robot.tool_link is not None else n - 1].append(np.array(robot.tool, dtype=float)[:3, 3])
    for frame in robot.frames:
        fixed[frame.link].append(np.array(frame.pose, dtype=float)[:3, 3])

    def nonzero(p: np.ndarray) -> int:
        return int(np.count_nonzero(np.abs(p) > ZERO))

    bodies = []  # per link: mass, centre of mass and inertia about it, in its frame (floats)
    for m, MS, J in joint_frame_bodies(robot) if body else ():
        m = float(m)
        c = [float(x) / m for x in MS] if m else [0.0, 0.0, 0.0]
        bodies.append((m, c, parallel_axis(-m, c, J) if m else J))
    entries: dict = {}  # (i, t) -> body_entries(i, t): each parent candidate asks again

    def body_entries(i: int, t: float) -> int:
        """The nonzero entries of link i's body about its slid origin that the regrouping keeps:
        the first moment across the axis and the products of inertia (Craig 6.25)."""
        if (i, t) not in entries:
            m, c, I_C = bodies[i]
            c_t = np.array(c) - t * axis[i]
            J = np.array(parallel_axis(m, list(c_t), I_C).tolist(), dtype=float)
            across = m * (c_t - c_t.dot(axis[i]) * axis[i])
            entries[i, t] = nonzero(across) + nonzero(J[np.triu_indices(3, 1)])
        return entries[i, t]

    def cost(i: int, t_parent: float, t: float) -> int:
        # the first links' placements cost nothing: the fixed base's U = [w][w] + [wd] is zero
        own = WEIGHT * nonzero(placement(i, t_parent, t)) if links[i].parent >= 0 else 0
        return own + (body * body_entries(i, t) if body else 0) + sum(nonzero(p - t * axis[i]) for p in fixed[i])

    candidates: list[list[float]] = []
    for i, link in enumerate(links):
        options = {0.0}
        if movable[i]:
            u = X[i][:3, :3] @ axis[i]
            for t_parent in (candidates[link.parent] if link.parent >= 0 else [0.0]):
                rest = placement(i, t_parent, 0.0)
                options |= {round(-rest[k] / u[k], 12) for k in range(3) if abs(u[k]) > ZERO}
            ahead = [X[k][:3, 3] for k in children[i]] + fixed[i]
            options |= {round(p[j] / axis[i][j], 12) for p in ahead for j in range(3) if abs(axis[i][j]) > ZERO}
        candidates.append(sorted(options, key=lambda t: (abs(t), t))[:CANDIDATES])
    below = [dict() for _ in range(n)]  # below[i][t]: the least cost of the placements of link i's children
    for i in reversed(range(n)):
        for t in candidates[i]:
            below[i][t] = sum(min(cost(k, t, s) + below[k][s] for s in candidates[k]) for k in children[i])
    t_of = [0.0] * n
    for i, link in enumerate(links):
        t_parent = t_of[link.parent] if link.parent >= 0 else 0.0
        t_of[i] = min(candidates[i], key=lambda t: (cost(i, t_parent, t) + below[i][t], abs(t), t))
    return tuple(float(t) for t in t_of)


def _translation(v) -> sp.Matrix:
    return sp.Matrix(spatial.trans(*v))


def _moved(pose, offset: sp.Matrix) -> sp.ImmutableMatrix:
    """A pose in a link's frame, in the frame slid by `offset` (translated by -offset)."""
    return sp.ImmutableMatrix(_translation(-offset) * sp.Matrix(pose))


def _snapped(T: sp.Matrix, before: sp.Matrix) -> sp.ImmutableMatrix:
    """T with the translation entries a slide brought within ZERO of zero set to an exact zero."""
    T = sp.Matrix(T)
    for r in range(3):
        if T[r, 3] != before[r, 3] and abs(float(T[r, 3])) <= ZERO:
            T[r, 3] = sp.Integer(0)
    return sp.ImmutableMatrix(T)


@per_robot
def slid(robot: Robot, body: int = BODY) -> Robot:
    """The robot with its frames slid (`slides`), for the recursion; `robot` itself when none slides."""
    t = slides(robot, body)
    if not any(t):
        return robot
    links = robot.links
    offset = [sp.Matrix([sp.Float(x) if x else sp.Integer(0) for x in t[i] * _unit(link.axis)]) if t[i] else sp.zeros(3, 1)
              for i, link in enumerate(links)]
    new = []
    for i, link in enumerate(links):
        X = sp.Matrix(link.X_tree) * _translation(offset[i])
        if link.parent >= 0:
            X = _translation(-offset[link.parent]) * X
        new.append(dataclasses.replace(link, X_tree=_snapped(X, sp.Matrix(link.X_tree)),
                                       X_body=_moved(link.X_body, offset[i])))
    tool_link = robot.tool_link if robot.tool_link is not None else len(links) - 1
    frames = tuple(dataclasses.replace(f, pose=_moved(f.pose, offset[f.link])) for f in robot.frames)
    loops = tuple(dataclasses.replace(
        loop, a_pose=_moved(loop.a_pose, offset[loop.a]),
        b_pose=loop.b_pose if loop.b < 0 else _moved(loop.b_pose, offset[loop.b])) for loop in robot.loops)
    return dataclasses.replace(robot, links=tuple(new), tool=_moved(robot.tool, offset[tool_link]), frames=frames,
                               loops=loops)
