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
from ..programs.matrix import Matrix
from ..programs.program import Hook, named_vector, no_record

__all__ = ["JointTransforms", "Joint"]


class Joint:
    """What a joint model (`symdyn.model.joints`) reads of link i: the axis Z (`axis`), its unit
    vector (`unit`), the second axis (`second`, unit) and the pitch in the hook's scalars, the
    link's coordinates in SymPy (`q`), the named cosine and sine of coordinate k (`cos_sin(k)`),
    `named` (a SymPy value lowered and named) and `record`."""

    def __init__(self, kin: "JointTransforms", i: int):
        link = kin.robot.links[i]
        self.link = link
        self.record = kin.record
        self.axis = kin.axis(i)
        self.unit = kin.constant(Matrix(link.axis) / axis_norm(link.axis))
        self.q = kin.q[i] if isinstance(kin.q[i], list) else [kin.q[i]]
        self._kin, self._i = kin, i

    @property
    def second(self) -> Matrix:
        return self._kin.constant(Matrix(self.link.axis2) / axis_norm(self.link.axis2))

    @property
    def pitch(self):
        return self.record.lower(self.link.pitch)

    def cos_sin(self, k: int = 0):
        return self._kin.cos_sin(self._i, k)

    @property
    def subspace(self):
        return self._kin.subspace(self._i)

    def named(self, expr):
        return self.record(self.record.lower(expr))


class JointTransforms:
    """Per joint: cosine and sine of theta_i = q_i + offset_i as named intermediates, and the maps
    v -> ^{p}_{i}R v and v -> ^{i}_{p}R v that first apply the constant part, then the joint.
    `trig` collects the named cosines and sines (symbol -> expression).

    q and the model are SymPy: what depends on them only (the joint maps, the placements, the
    sines and cosines) is formed in SymPy and lowered into the hook's scalars (`Hook.lower`,
    `constant`), so SymPy's own identities (cos(q - pi/2) = sin(q)) still apply."""

    def __init__(self, robot: Robot, q: Sequence, record: Hook = no_record, trig: dict | None = None):
        self.robot = robot
        self.q = robot.per_link(q, "q")  # one entry per link (a free-flyer's 7 as a list)
        self.record = record
        self.trig = {} if trig is None else trig
        self._cs: dict[int, tuple] = {}
        self._Rj: dict[int, Matrix] = {}
        self._P: dict[int, Matrix] = {}
        self._pose: dict[int, tuple[Matrix, Matrix]] = {}
        self._rotations: dict[tuple[str, int], Matrix] = {}
        self._axes: dict[int, Matrix] = {}
        self._joints: dict[int, Joint] = {}
        self._subspaces: dict[int, tuple[Matrix, Matrix]] = {}
        self._numbered = robot.multi_dof  # q's entries are not one per link: c8 = cos(q8) by q's name

    def constant(self, M) -> Matrix:
        """A matrix of the model (SymPy) in the hook's scalars."""
        return Matrix.of(M).applyfunc(self.record.lower)

    def axis(self, i: int) -> Matrix:
        """Link i's joint axis Z in the hook's scalars."""
        if i not in self._axes:
            self._axes[i] = self.constant(self.robot.links[i].axis)
        return self._axes[i]

    def joint(self, i: int) -> Joint:
        """Link i's joint as its joint model reads it."""
        if i not in self._joints:
            self._joints[i] = Joint(self, i)
        return self._joints[i]

    def subspace(self, i: int) -> tuple[Matrix, Matrix]:
        """Link i's motion subspace (S_w, S_v) in its joint frame (`JointModel.subspace`), once."""
        if i not in self._subspaces:
            self._subspaces[i] = self.robot.links[i].joint_model.subspace(self.joint(i))
        return self._subspaces[i]

    def _trig(self, expr, kind: str, i: int, q, k: int):
        coeff, rest = expr.as_coeff_Mul()
        lower = self.record.lower
        if self._numbered and isinstance(q, sp.Symbol) and q.name[1:].isdigit():
            key = q.name[1:]  # c8 = cos(q8), whichever link q8 moves
        else:
            key = f"{i + 1}" + (f"_{k + 1}" if isinstance(self.q[i], list) else "")
        if isinstance(q, sp.Symbol) and rest in (sp.sin(q), sp.cos(q)):
            expr, name = rest, f"{'s' if isinstance(rest, sp.sin) else 'c'}{key}"
        else:
            coeff, name = 1, f"{kind}{key}"
        named = self.record(lower(expr), name=name)
        if getattr(named, "name", None) == name:  # a shared name (not a program's own variable)
            self.trig[sp.Symbol(name, real=True)] = expr
        return lower(coeff) * named

    def cos_sin(self, i: int, k: int = 0):
        """cos and sin of |axis_i| theta_i (of coordinate k of a joint of several: the angle q_ik),
        named c_i, s_i (by q's entry where q is not one per link)."""
        if (i, k) not in self._cs:
            link = self.robot.links[i]
            q = self.q[i][k] if isinstance(self.q[i], list) else self.q[i]
            theta = link.joint_model.angle(link, self.q[i], k)
            self._cs[i, k] = (self._trig(sp.cos(theta), "c", i, q, k), self._trig(sp.sin(theta), "s", i, q, k))
        return self._cs[i, k]

    def joint_rotation(self, i: int) -> Matrix:
        """The rotation of the joint's own motion (identity for a prismatic joint)."""
        if i not in self._Rj:
            self._Rj[i] = self.robot.links[i].joint_model.rotation(self.joint(i))
        return self._Rj[i]

    def _translation(self, i: int) -> Matrix:
        """The translation of Motion_i(q_i + offset_i), in SymPy."""
        link = self.robot.links[i]
        return link.joint_model.translation(link, self.q[i])

    def joint_motion(self, i: int) -> Matrix:
        """Motion_i(q_i + offset_i) as a 4x4 transform."""
        return spatial.transform(self.joint_rotation(i), self.constant(self._translation(i)))

    def rotation(self, kind: str, i: int) -> Matrix:
        """X_tree_i's rotation ("tree"), the joint's ("joint"), or their transposes ("tree^T",
        "joint^T")."""
        key = (kind, i)
        if key not in self._rotations:
            R = self.constant(self.robot.links[i].X_tree[:3, :3]) if kind.startswith("tree") else self.joint_rotation(i)
            self._rotations[key] = R.T if kind.endswith("^T") else R
        return self._rotations[key]

    def to_child(self, i: int, v: Matrix) -> Matrix:
        """^{i}_{p}R v: a vector of the parent's frame in link i's joint frame."""
        u = named_vector(self.record, self.rotation("tree^T", i) * v)
        return named_vector(self.record, self.rotation("joint^T", i) * u)

    def to_parent(self, i: int, v: Matrix) -> Matrix:
        """^{p}_{i}R v: a vector of link i's joint frame in the parent's frame."""
        u = named_vector(self.record, self.rotation("joint", i) * v)
        return named_vector(self.record, self.rotation("tree", i) * u)

    def origin(self, i: int) -> Matrix:
        """^{p}P_{i}: the origin of joint frame i in the parent's joint frame."""
        if i not in self._P:
            R, p = spatial.split(self.robot.links[i].X_tree)
            self._P[i] = named_vector(self.record, self.constant(p + R * self._translation(i)))
        return self._P[i]

    def pose(self, i: int) -> tuple[Matrix, Matrix]:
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
            R_p, P_p = self._pose[p] if p >= 0 else (Matrix.eye(3), Matrix.zeros(3, 1))
            rows = [self.to_child(k, R_p[r, :].T).T for r in range(3)]
            P = self.origin(k) if p < 0 else named_vector(self.record, P_p + R_p * self.origin(k))
            self._pose[k] = (Matrix.vstack(*rows), P)
        return self._pose[i]

    def frame_pose(self, link: int, pose) -> tuple[Matrix, Matrix]:
        """^{0}R and ^{0}P of a frame fixed to `link` at the constant 4x4 `pose` in its joint frame
        (the tool frame, `Robot.frames`): ^{0}R_link R_f and ^{0}P_link + ^{0}R_link p_f, named."""
        R_l, P_l = self.pose(link)
        R_f, p_f = spatial.split(self.constant(pose))
        if R_f == Matrix.eye(3) and p_f == Matrix.zeros(3, 1):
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
