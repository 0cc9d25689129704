"""Kinematics of the joint frames: each joint's placement ^{p}_{i}T(q_i) = X_tree_i Motion_i(q_i +
offset_i) (see `symdyn.model.robot`), with the joint's cosine and sine as named intermediates.

`JointTransforms` is what the recursions (`symdyn.algorithms`) use to carry vectors between a link's
joint frame and its parent's (Craig 6.5: ^{i}_{p}R, ^{p}_{i}R and ^{p}P_{i}). Forward kinematics
and the Jacobians (`symdyn.algorithms.forward_kinematics`, `symdyn.algorithms.jacobian`) chain the
same maps from the base (`pose`, `frame_pose`): one kinematics, whichever term asks.
"""

from __future__ import annotations

from typing import Sequence

import sympy as sp

from ..model import spatial
from ..model.joints import axis_norm
from ..model.robot import Robot
from ..programs.program import Hook, named_vector, no_record

__all__ = ["JointTransforms"]


def _times(rows, v) -> list:
    """The product of a 3x3 matrix (`rows`, nested lists) and a vector, entry for entry the
    expressions SymPy's Matrix product builds (the sum of the products of the non-zero entries in
    column order, a numeric zero as 0) without its conversions to and from a DomainMatrix, which
    took most of the time of the recursion's rotations."""
    v = [sp.sympify(x) for x in v]
    nonzero = [k for k, x in enumerate(v) if x != 0]
    out = []
    for row in rows:
        value = sp.Add(*[row[k] * v[k] for k in nonzero if row[k] != 0])
        out.append(value if value else sp.S.Zero)
    return out


class JointTransforms:
    """Per joint: cosine and sine of theta_i = q_i + offset_i as named intermediates, and the maps
    v -> ^{p}_{i}R v and v -> ^{i}_{p}R v that first apply the constant part, then the joint.
    `trig` collects the named cosines and sines (symbol -> expression)."""

    def __init__(self, robot: Robot, q: Sequence, record: Hook = no_record, trig: dict | None = None):
        self.robot = robot
        self.q = robot.per_link(q, "q")  # one entry per link (a free-flyer's 7 as a list)
        self.record = record
        self.trig = {} if trig is None else trig
        self._cs: dict[int, tuple] = {}
        self._Rj: dict[int, sp.Matrix] = {}
        self._P: dict[int, sp.Matrix] = {}
        self._pose: dict[int, tuple[sp.Matrix, sp.Matrix]] = {}
        self._rows: dict[tuple[str, int], list] = {}  # the rotations' entries as nested lists

    def _trig(self, expr, kind: str, i: int):
        coeff, rest = expr.as_coeff_Mul()
        q = self.q[i]
        if isinstance(q, sp.Symbol) and rest in (sp.sin(q), sp.cos(q)):
            prefix = "s" if isinstance(rest, sp.sin) else "c"
            k = q.name[1:] if self.robot.floating and q.name[1:].isdigit() else i + 1  # c8 = cos(q8)
            symbol = self.record(rest, name=f"{prefix}{k}") if self.record is not no_record else rest
            if isinstance(symbol, sp.Symbol):
                self.trig[symbol] = rest
            return coeff * symbol
        symbol = self.record(expr, name=f"{kind}{i + 1}") if self.record is not no_record else expr
        if isinstance(symbol, sp.Symbol):
            self.trig[symbol] = expr
        return symbol

    def cos_sin(self, i: int):
        """cos and sin of |axis_i| theta_i, named c_i, s_i."""
        if i not in self._cs:
            link = self.robot.links[i]
            theta = (self.q[i] + link.offset) * axis_norm(link.axis)
            self._cs[i] = (self._trig(sp.cos(theta), "c", i), self._trig(sp.sin(theta), "s", i))
        return self._cs[i]

    def joint_rotation(self, i: int) -> sp.Matrix:
        """The rotation of the joint's own motion (identity for a prismatic joint)."""
        if i not in self._Rj:
            link = self.robot.links[i]
            if link.joint_model.nq > 1:  # a free-flyer: the quaternion's rotation, named
                self._Rj[i] = link.joint_model.placement(self.q[i])[0].applyfunc(self.record)
            else:
                self._Rj[i] = link.joint_model.rotation(link.axis, lambda: self.cos_sin(i))
        return self._Rj[i]

    def joint_motion(self, i: int) -> sp.Matrix:
        """Motion_i(q_i + offset_i) as a 4x4 transform."""
        link = self.robot.links[i]
        if link.joint_model.nq > 1:
            translation = link.joint_model.placement(self.q[i])[1]
        else:
            translation = link.joint_model.translation(link.axis) * (self.q[i] + link.offset)
        return spatial.transform(self.joint_rotation(i), translation)

    def _rotation_rows(self, kind: str, i: int) -> list:
        """The rows of X_tree_i's rotation ("tree"), of the joint's ("joint"), or of their
        transposes ("tree^T", "joint^T")."""
        key = (kind, i)
        if key not in self._rows:
            R = self.robot.links[i].X_tree[:3, :3] if kind.startswith("tree") else self.joint_rotation(i)
            self._rows[key] = (R.T if kind.endswith("^T") else R).tolist()
        return self._rows[key]

    def to_child(self, i: int, v) -> sp.Matrix:
        """^{i}_{p}R v: a vector of the parent's frame in link i's joint frame."""
        u = named_vector(self.record, _times(self._rotation_rows("tree^T", i), v))
        return named_vector(self.record, _times(self._rotation_rows("joint^T", i), u))

    def to_parent(self, i: int, v) -> sp.Matrix:
        """^{p}_{i}R v: a vector of link i's joint frame in the parent's frame."""
        u = named_vector(self.record, _times(self._rotation_rows("joint", i), v))
        return named_vector(self.record, _times(self._rotation_rows("tree", i), u))

    def origin(self, i: int) -> sp.Matrix:
        """^{p}P_{i}: the origin of joint frame i in the parent's joint frame."""
        if i not in self._P:
            link = self.robot.links[i]
            if link.joint_model.nq > 1:  # a free-flyer's position
                p = sp.Matrix(link.X_tree[:3, 3]) + link.X_tree[:3, :3] * link.joint_model.placement(self.q[i])[1]
            else:
                direction = link.joint_model.translation(link.axis)  # zero unless the joint slides
                p = sp.Matrix(link.X_tree[:3, 3]) + link.X_tree[:3, :3] * direction * (self.q[i] + link.offset)
            self._P[i] = named_vector(self.record, p)
        return self._P[i]

    def pose(self, i: int) -> tuple[sp.Matrix, sp.Matrix]:
        """^{0}R_i and ^{0}P_i: joint frame i in the base frame, chained from the base through the
        parents. The rows of ^{0}R_i = ^{0}R_p ^{p}R_i are the rows of ^{0}R_p carried by `to_child`
        (r^T ^{p}R_i = (^{i}_{p}R r)^T: the constant part, then the joint), and
        ^{0}P_i = ^{0}P_p + ^{0}R_p ^{p}P_i (`origin`); every entry is named."""
        chain = []
        k = i
        while k >= 0 and k not in self._pose:
            chain.append(k)
            k = self.robot.links[k].parent
        for k in reversed(chain):
            p = self.robot.links[k].parent
            R_p, P_p = self._pose[p] if p >= 0 else (sp.eye(3), sp.zeros(3, 1))
            rows = [self.to_child(k, R_p[r, :].T).T for r in range(3)]
            P = self.origin(k) if p < 0 else named_vector(self.record, P_p + R_p * self.origin(k))
            self._pose[k] = (sp.Matrix.vstack(*rows), P)
        return self._pose[i]

    def frame_pose(self, link: int, pose) -> tuple[sp.Matrix, sp.Matrix]:
        """^{0}R and ^{0}P of a frame fixed to `link` at the constant 4x4 `pose` in its joint frame
        (the tool frame, `Robot.frames`): ^{0}R_link R_f and ^{0}P_link + ^{0}R_link p_f, named."""
        R_l, P_l = self.pose(link)
        R_f, p_f = spatial.split(sp.Matrix(pose))
        if R_f == sp.eye(3) and p_f == sp.zeros(3, 1):
            return R_l, P_l
        R = (R_l * R_f).applyfunc(self.record)
        return R, named_vector(self.record, P_l + R_l * p_f)

    def chain(self, link: int) -> list[int]:
        """The joints that move `link`: its ancestors and itself, from the base."""
        out = []
        while link >= 0:
            out.append(link)
            link = self.robot.links[link].parent
        return out[::-1]
