"""Joint models: everything that differs between revolute and prismatic joints, in one place
(spatial_v2's `jcalc`, Pinocchio's `JointModelRevolute` / `JointModelPrismatic`).

A joint moves link i relative to its parent by Motion(theta), theta = q_i + offset_i, along or about
its `axis` Z (in joint frame {i}); it has one position and one velocity coordinate (nq = nv = 1).
A free-flyer (`FreeFlyer`, Pinocchio's `JointModelFreeFlyer`, Featherstone 4.4's 6-DOF joint)
moves a floating base: q = (p; quat_x, quat_y, quat_z, quat_w) (nq = 7), v = (base linear
velocity; angular velocity), both in the body frame (nv = 6), S = identity.
Its motion subspace S splits into an angular and a linear part (Featherstone 4.4, Table 4.1):
revolute S = (Z; 0), prismatic S = (0; Z). From S follow the joint force (tau = S^T (n; f), Craig
6.53), the wrench of a unit joint acceleration of a composite body (Featherstone 6.2) and the
screw axis at another point (Lynch & Park 3.3.2).

`Link.joint` stays the name ("revolute", "prismatic"); `model(name)` gives its joint model.
"""

from __future__ import annotations

from typing import Callable

import sympy as sp

from . import spatial
from ..programs.matrix import Matrix

__all__ = ["REVOLUTE", "PRISMATIC", "FLOATING", "JOINT_TYPES", "JointModel", "Revolute", "Prismatic", "FreeFlyer", "model",
           "axis_norm", "quaternion_rotation", "quaternion_rotation_rows"]

REVOLUTE = "revolute"
PRISMATIC = "prismatic"
FLOATING = "floating"


def axis_norm(axis) -> sp.Expr:
    """|axis|, exactly 1 for the unit vectors of DH tables (a longer screw axis scales theta)."""
    n2 = sum(a**2 for a in axis)
    return sp.Integer(1) if n2 == 1 else sp.sqrt(n2)


class JointModel:
    """One joint type. `Z` is the link's joint axis as a 3x1 matrix; the results are `Matrix`es of
    the scalars of the arguments."""

    name = ""
    nq = 1
    nv = 1
    #: the motion is a rotation about the axis (theta is an angle, with cosine and sine)
    rotates = False
    #: a body on the axis, symmetric about it, is not moved by the joint: it may be handed to the
    #: parent (regrouping, Khalil & Dombre 14.5)
    regroupable = False
    #: the DH parameter the joint variable adds to
    dh_variable = ""

    def rotation(self, unit, cos_sin: Callable[[], tuple]) -> Matrix:
        """The rotation of Motion(theta) about the unit axis `unit`; `cos_sin()` gives cos(|axis| theta),
        sin(|axis| theta)."""
        return Matrix.eye(3)

    def translation(self, axis) -> Matrix:
        """The direction of Motion's translation: Motion(theta) translates by translation(axis) theta."""
        return Matrix.zeros(3, 1)

    def subspace(self, Z: Matrix) -> tuple[Matrix, Matrix]:
        """The motion subspace S as (angular part, linear part)."""
        raise NotImplementedError

    def project(self, Z: Matrix, n: Matrix, f: Matrix):
        """The joint force tau = S^T (n; f) of the moment n and force f on the link."""
        raise NotImplementedError

    def unit_wrench(self, Z: Matrix, m, MS: Matrix, J: Matrix) -> tuple[Matrix, Matrix]:
        """Force F and moment N about the origin that give a body (mass m, first moment MS,
        inertia J about the origin) a unit joint acceleration from rest (the CRBA's I^c S)."""
        raise NotImplementedError

    def screw(self, Z: Matrix, point: Matrix) -> Matrix:
        """S as a twist (angular; linear) in a parallel frame with its origin at `point`."""
        w, v = self.subspace(Z)
        return Matrix.vstack(w, v + w.cross(point))

    def __repr__(self) -> str:
        return f"{type(self).__name__}()"


class Revolute(JointModel):
    """Rotation about the axis by |axis| theta."""

    name = REVOLUTE
    rotates = True
    regroupable = True
    dh_variable = "theta"

    def rotation(self, unit, cos_sin):
        c, s = cos_sin()
        return spatial.rot_axis(unit, c, s)

    def subspace(self, Z):
        return Z, Matrix.zeros(3, 1)

    def project(self, Z, n, f):
        return n.dot(Z)

    def unit_wrench(self, Z, m, MS, J):
        return Z.cross(MS), J * Z


class Prismatic(JointModel):
    """Translation along the axis by theta."""

    name = PRISMATIC
    dh_variable = "d"

    def translation(self, axis):
        return Matrix(axis)

    def subspace(self, Z):
        return Matrix.zeros(3, 1), Z

    def project(self, Z, n, f):
        return f.dot(Z)

    def unit_wrench(self, Z, m, MS, J):
        return m * Z, MS.cross(Z)


def quaternion_rotation_rows(x, y, z, w) -> list:
    """The rows of the rotation matrix of the unit quaternion w + x i + y j + z k (Eigen's
    `toRotationMatrix`, as Pinocchio's free-flyer; the quaternion is not normalized), in the
    arithmetic of its entries (SymPy, NumPy or CasADi)."""
    return [
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ]


def quaternion_rotation(x, y, z, w) -> Matrix:
    """`quaternion_rotation_rows` as a `Matrix`."""
    return Matrix(quaternion_rotation_rows(x, y, z, w))


class FreeFlyer(JointModel):
    """The 6-DOF joint of a floating base (Featherstone 4.4, Pinocchio's free-flyer): the motion is
    the rotation of the quaternion q[3:7] and the translation q[0:3] (`placement`); the velocity
    v = (linear; angular) in the body frame, S = 1_6 with the angular part first in symdyn's
    (angular; linear) order. The joint force is the net wrench (force; moment) on the body, in
    Pinocchio's order. Its axis and offset are unused."""

    name = FLOATING
    nq = 7
    nv = 6

    def placement(self, q) -> tuple[Matrix, Matrix]:
        """(R, p) of the body in its parent's frame for q = (p_x, p_y, p_z, x, y, z, w)."""
        return quaternion_rotation(*q[3:7]), Matrix(q[0:3])

    def subspace(self, Z):
        return Matrix.hstack(Matrix.zeros(3, 3), Matrix.eye(3)), Matrix.hstack(Matrix.eye(3), Matrix.zeros(3, 3))

    def project(self, Z, n, f):
        return list(f) + list(n)

    def unit_wrench(self, Z, m, MS, J):
        """Columns 0-2: a unit linear acceleration e_k, F = m e_k, N = MS x e_k; columns 3-5: a unit
        angular one, F = e_k x MS, N = J e_k (the spatial inertia's columns, Featherstone 2.13)."""
        E = Matrix.eye(3)
        F = Matrix.hstack(*[m * E[:, k] for k in range(3)], *[E[:, k].cross(MS) for k in range(3)])
        N = Matrix.hstack(*[MS.cross(E[:, k]) for k in range(3)], J)
        return F, N

    def screw(self, Z, point):
        raise NotImplementedError("the screw axis of a free-flyer")


_MODELS = {m.name: m for m in (Revolute(), Prismatic(), FreeFlyer())}
JOINT_TYPES = (REVOLUTE, PRISMATIC)  # the joints a description names; FLOATING is the root's (`Robot.floating_base`)


def model(name: str) -> JointModel:
    """The joint model of a joint type name (KeyError for an unknown one)."""
    return _MODELS[name]
