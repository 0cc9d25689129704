"""Joint models: everything that differs between joint types, in one place (spatial_v2's `jcalc`,
Pinocchio's `JointModel*`, whose coordinates they use, so that its algorithms are an oracle).

A joint moves link i relative to its parent by Motion(q_i): a rotation R and a translation p of the
child's joint frame {i}, from the link's `axis` Z (in {i}), `axis2` (a universal joint's second
axis) and `pitch` (a helical joint's). Its velocity v_i = S(q_i) qd_i is the child's twist relative
to the parent, in the child's frame, (angular; linear) = (S_w; S_v) qd_i (Featherstone 4.4,
Table 4.1; Pinocchio's local convention), with the bias c = Sdot qd where S depends on q:

    joint          nq nv  q                                 S = (S_w; S_v)
    revolute        1  1  theta                             (Z; 0)
    prismatic       1  1  d                                 (0; Z)
    helical         1  1  theta (rotation, pitch theta)     (Z; pitch Z)
    cylindrical     2  2  theta, d along Z                  (Z 0; 0 Z)
    universal       2  2  angles about Z, then axis2        (R2^T Z  axis2; 0)
    spherical_zyx   3  3  Euler angles z, y, x (R = Rz Ry Rx)  the axes carried to the child
    translation     3  3  x, y, z                           (0; 1)
    planar          4  3  x, y, cos, sin (normal Z)          (0 0 Z; e1 e2 0), v local
    spherical       4  3  quaternion x y z w                 (1; 0), v = angular velocity
    floating        7  6  p, quaternion x y z w              1_6 (v = (linear; angular) in Pinocchio's order)

From S follow the joint force (tau = S^T (n; f), Craig 6.53), the wrench of a unit joint
acceleration of a composite body (Featherstone 6.2) and the screw axis at another point (Lynch &
Park 3.3.2). Where v is not the time derivative of q (`lie`: spherical, planar, floating), q moves
on its group (`integrate`, `tangent`) and the Christoffel symbols gain the group's structure
constants (`symdyn.algorithms.coriolis_matrix`).

`Link.joint` stays the name; `model(name)` gives its joint model. The methods take a `joint`, what
the kinematics knows of link i (`symdyn.algorithms.kinematics.Joint`): its axis in the hook's
scalars (`axis`, `unit`, `second`), its named cosines and sines (`cos_sin(k)`), its coordinates in
SymPy (`q`), `pitch`, and `record` to name an intermediate.
"""

from __future__ import annotations

import sympy as sp

from . import spatial
from ..programs.matrix import Matrix

__all__ = ["REVOLUTE", "PRISMATIC", "FLOATING", "SPHERICAL", "JOINT_TYPES", "JointModel", "Revolute", "Prismatic",
           "FreeFlyer", "model", "axis_norm", "quaternion_rotation", "quaternion_rotation_rows", "quaternion_product",
           "planar_basis"]

REVOLUTE = "revolute"
PRISMATIC = "prismatic"
FLOATING = "floating"
SPHERICAL = "spherical"


UNIT_TOLERANCE = 1e-12  # |axis|^2 of floats this close to 1 is 1 (the rounding of a normalized axis)


def axis_norm(axis) -> sp.Expr:
    """|axis|, exactly 1 for the unit vectors of DH tables and for float axes unit to rounding (an
    MJCF or URDF axis (-1, 1, 2)/sqrt(6) read as floats), so theta stays q; a longer screw axis scales theta."""
    n2 = sum(a**2 for a in axis)
    if n2 == 1 or (isinstance(n2, sp.Float) and abs(float(n2) - 1.0) < UNIT_TOLERANCE):
        return sp.Integer(1)
    return sp.sqrt(n2)


class JointModel:
    """One joint type; see the module docstring for the table of joints and the `joint` argument."""

    name = ""
    letter = "?"  # in `Robot`'s repr
    nq = 1
    nv = 1
    #: the motion rotates the child (theta is an angle, with cosine and sine)
    rotates = False
    #: a body on the axis, symmetric about it, is not moved by the joint: it may be handed to the
    #: parent (regrouping, Khalil & Dombre 14.5)
    regroupable = False
    #: the DH parameter the joint variable adds to ("" for joints a DH table cannot write)
    dh_variable = ""
    #: v is the child's velocity on a Lie group, not dq/dt (`integrate`, `tangent`, Hamel terms)
    lie = False
    #: the joint takes a second axis (`Link.axis2`)
    two_axes = False
    #: S depends on q (a bias acceleration c = Sdot qd, `bias`)
    varying = False
    #: the (start, stop) of each unit vector among the joint's q (a quaternion; a planar joint's cos, sin)
    unit_vectors: tuple = ()
    #: the unit of each position coordinate, and (velocity, force) of each velocity coordinate
    q_units: tuple = ("m",)
    v_units: tuple = (("m/s", "N"),)

    def rotation(self, joint) -> Matrix:
        """The rotation R of Motion(q) in the hook's scalars."""
        return Matrix.eye(3)

    def angle(self, link, q, k: int = 0):
        """The angle (SymPy) whose cosine and sine `joint.cos_sin(k)` names: |axis| (q + offset)."""
        return (q + link.offset) * axis_norm(link.axis)

    def translation(self, link, q) -> Matrix:
        """The translation p of Motion(q) in SymPy (q: the link's coordinates, one number for nq = 1)."""
        return Matrix.zeros(3, 1)

    def subspace(self, joint) -> tuple[Matrix, Matrix]:
        """The motion subspace S as (angular part, linear part), 3 x nv each."""
        raise NotImplementedError

    def bias(self, joint, x, y):
        """Sdot(x) y as (angular, linear) for velocities x and y of the joint (Sdot qd: the joint's
        bias acceleration c, Featherstone 4.4 / Pinocchio's `c`); None where S does not depend on q."""
        return None

    def project(self, joint, n: Matrix, f: Matrix):
        """The joint force tau = S^T (n; f) of the moment n and force f on the link (a number for
        nv = 1, else a list; `joint.subspace`, formed once per joint and recorder)."""
        Sw, Sv = joint.subspace
        out = [Sw[:, k].dot(n) + Sv[:, k].dot(f) for k in range(self.nv)]
        return out[0] if self.nv == 1 else out

    def unit_wrench(self, joint, m, MS: Matrix, J: Matrix) -> tuple[Matrix, Matrix]:
        """Force F and moment N about the origin, one column per velocity, that give a body (mass m,
        first moment MS, inertia J about the origin) a unit joint acceleration from rest (the CRBA's
        I^c S: F = m S_v + S_w x MS, N = J S_w + MS x S_v, Featherstone 2.13)."""
        Sw, Sv = joint.subspace
        F = [m * Sv[:, k] + Sw[:, k].cross(MS) for k in range(self.nv)]
        N = [J * Sw[:, k] + MS.cross(Sv[:, k]) for k in range(self.nv)]
        return Matrix.hstack(*F), Matrix.hstack(*N)

    def screw(self, joint, point: Matrix) -> Matrix:
        """S as a twist (angular; linear) in a parallel frame with its origin at `point`."""
        if self.nv != 1:
            raise NotImplementedError(f"the screw axis of a {self.name} joint")
        w, v = joint.subspace
        return Matrix.vstack(w, v + w.cross(point))

    def neutral(self) -> list:
        """The coordinates of the joint at rest (Pinocchio's `neutral`)."""
        return [0] * self.nq

    def random(self, rng, samples: int):
        """`samples` random configurations (NumPy, samples x nq): angles and lengths in (-1.5, 1.5),
        translations of a free-flyer and a planar joint in (-1, 1), random unit quaternions and a
        planar joint's cosine and sine of a random angle."""
        return rng.uniform(-1.5, 1.5, (samples, self.nq))

    def integrate(self, q, v):
        """q (+) v (Pinocchio's `integrate`) for NumPy vectors of the joint's coordinates: q + v,
        but for the `lie` joints."""
        return q + v

    def bracket(self, a, b):
        """The Lie bracket [a, b] of two velocities of the joint (NumPy vectors): zero but for the
        `lie` joints (the motion cross product of their twists, Featherstone 2.9)."""
        import numpy as np

        return np.zeros(self.nv)

    def tangent(self, q) -> list:
        """dq/ddelta at delta = 0 of q (+) delta: nq rows of nv entries in the arithmetic of `q`'s
        entries (SymPy, NumPy, CasADi); dq/dt = tangent(q) v."""
        return [[1 if r == c else 0 for c in range(self.nv)] for r in range(self.nq)]

    def __repr__(self) -> str:
        return f"{type(self).__name__}()"


class Revolute(JointModel):
    """Rotation about the axis by |axis| theta."""

    name = REVOLUTE
    letter = "R"
    rotates = True
    regroupable = True
    dh_variable = "theta"
    q_units = ("rad",)
    v_units = (("rad/s", "N m"),)

    def rotation(self, joint):
        c, s = joint.cos_sin()
        return spatial.rot_axis(joint.unit, c, s)

    def subspace(self, joint):
        return joint.axis, Matrix.zeros(3, 1)

    def project(self, joint, n, f):
        return n.dot(joint.axis)

    def unit_wrench(self, joint, m, MS, J):
        Z = joint.axis
        return Z.cross(MS), J * Z


class Prismatic(JointModel):
    """Translation along the axis by theta."""

    name = PRISMATIC
    letter = "P"
    dh_variable = "d"

    def translation(self, link, q):
        return Matrix(link.axis) * (q + link.offset)

    def subspace(self, joint):
        return Matrix.zeros(3, 1), joint.axis

    def project(self, joint, n, f):
        return f.dot(joint.axis)

    def unit_wrench(self, joint, m, MS, J):
        Z = joint.axis
        return m * Z, MS.cross(Z)


class Helical(Revolute):
    """Rotation about the axis by |axis| theta with a translation pitch theta along it (a screw;
    Pinocchio's `JointModelHelicalUnaligned`)."""

    name = "helical"
    letter = "H"
    regroupable = False
    dh_variable = ""

    def translation(self, link, q):
        return Matrix(link.axis) * (link.pitch * (q + link.offset))

    def subspace(self, joint):
        return joint.axis, joint.axis * joint.pitch

    project = JointModel.project
    unit_wrench = JointModel.unit_wrench


class Cylindrical(JointModel):
    """Rotation about the axis by |axis| theta and translation d along it (q = (theta, d)); the two
    commute."""

    name = "cylindrical"
    letter = "C"
    nq = nv = 2
    rotates = True
    q_units = ("rad", "m")
    v_units = (("rad/s", "N m"), ("m/s", "N"))

    def rotation(self, joint):
        c, s = joint.cos_sin(0)
        return spatial.rot_axis(joint.unit, c, s)

    def angle(self, link, q, k=0):
        return q[0] * axis_norm(link.axis)

    def translation(self, link, q):
        return Matrix(link.axis) * q[1]

    def subspace(self, joint):
        Z, zero = joint.axis, Matrix.zeros(3, 1)
        return Matrix.hstack(Z, zero), Matrix.hstack(zero, Z)


class _Rotations(JointModel):
    """Rotations about several axes through one point, in turn: R = R_1(q_1) ... R_n(q_n), axis k
    in the frame R_1 ... R_{k-1} leaves. Column k of S_w is axis k carried to the child,
    (R_{k+1} ... R_n)^T a_k; Sdot(x) y = sum_{k<j} (S_k y_k) x (S_j x_j) (the later rotations turn
    the earlier axes)."""

    rotates = True
    varying = True

    def axes(self, joint) -> list[Matrix]:
        raise NotImplementedError

    def angle(self, link, q, k=0):
        return q[k]

    def _turns(self, joint) -> list[Matrix]:
        return [spatial.rot_axis(a, *joint.cos_sin(k)) for k, a in enumerate(self.axes(joint))]

    def rotation(self, joint):
        R = Matrix.eye(3)
        for turn in self._turns(joint):
            R = (R * turn).applyfunc(joint.record)
        return R

    def subspace(self, joint):
        turns = self._turns(joint)
        columns = []
        for k, a in enumerate(self.axes(joint)):
            for turn in turns[k + 1:]:
                a = (turn.T * a).applyfunc(joint.record)
            columns.append(a)
        return Matrix.hstack(*columns), Matrix.zeros(3, self.nv)

    def bias(self, joint, x, y):
        Sw, _ = joint.subspace
        c = Matrix.zeros(3, 1)
        for k in range(self.nv):
            for j in range(k + 1, self.nv):
                c = c + (Sw[:, k] * y[k]).cross(Sw[:, j] * x[j])
        return c, Matrix.zeros(3, 1)


class Universal(_Rotations):
    """Rotation about `axis` by q_1, then about `axis2` (in the turned frame) by q_2 (Pinocchio's
    `JointModelUniversal`; the axes must not be parallel)."""

    name = "universal"
    letter = "U"
    nq = nv = 2
    two_axes = True
    q_units = ("rad",) * 2
    v_units = (("rad/s", "N m"),) * 2

    def axes(self, joint):
        return [joint.unit, joint.second]


class SphericalZYX(_Rotations):
    """Euler angles q = (z, y, x): R = Rz(q_1) Ry(q_2) Rx(q_3) (Pinocchio's `JointModelSphericalZYX`;
    singular at q_2 = +-pi/2)."""

    name = "spherical_zyx"
    letter = "E"
    nq = nv = 3
    q_units = ("rad",) * 3
    v_units = (("rad/s", "N m"),) * 3

    def axes(self, joint):
        return [Matrix([0, 0, 1]), Matrix([0, 1, 0]), Matrix([1, 0, 0])]


class Translation(JointModel):
    """Translation by q = (x, y, z) (Pinocchio's `JointModelTranslation`)."""

    name = "translation"
    letter = "T"
    nq = nv = 3
    q_units = ("m",) * 3
    v_units = (("m/s", "N"),) * 3

    def translation(self, link, q):
        return Matrix(list(q))

    def subspace(self, joint):
        return Matrix.zeros(3, 3), Matrix.eye(3)


def planar_basis(normal) -> tuple[Matrix, Matrix]:
    """(e1, e2) of a planar joint's plane for its unit `normal` along a coordinate axis: (x, y)
    for +z, cyclic for the others, e2 = normal x e1."""
    n = Matrix(normal)
    k = next(k for k in range(3) if n[k] != 0)
    e1 = Matrix.zeros(3, 1)
    e1[(k + 1) % 3] = 1
    return e1, n.cross(e1)


class Planar(JointModel):
    """Translation in the plane normal to `axis` and rotation about it (Pinocchio's
    `JointModelPlanar` for axis z): q = (x, y, cos theta, sin theta), v = (v_x, v_y, w) the child's
    twist in its own frame; q moves on SE(2)."""

    name = "planar"
    letter = "L"
    unit_vectors = ((2, 4),)
    nq, nv = 4, 3
    rotates = True
    lie = True
    q_units = ("m", "m", "1", "1")
    v_units = (("m/s", "N"), ("m/s", "N"), ("rad/s", "N m"))

    def rotation(self, joint):
        return spatial.rot_axis(joint.unit, joint.named(joint.q[2]), joint.named(joint.q[3]))

    def translation(self, link, q):
        e1, e2 = planar_basis(link.axis)
        return e1 * q[0] + e2 * q[1]

    def subspace(self, joint):
        e1, e2 = planar_basis(joint.unit)
        zero = Matrix.zeros(3, 1)
        return Matrix.hstack(zero, zero, joint.unit), Matrix.hstack(e1, e2, zero)

    def neutral(self):
        return [0, 0, 1, 0]

    def random(self, rng, samples):
        import numpy as np

        angle = rng.uniform(-np.pi, np.pi, (samples, 1))
        return np.concatenate([rng.uniform(-1, 1, (samples, 2)), np.cos(angle), np.sin(angle)], axis=-1)

    def integrate(self, q, v):
        """The SE(2) exponential of v applied in the child's frame (Pinocchio's `integrate`)."""
        import numpy as np

        x, y, c, s = q
        vx, vy, w = v
        theta = np.arctan2(s, c)
        a, b = (1 - w * w / 6, w / 2) if abs(w) < 1e-8 else (np.sin(w) / w, (1 - np.cos(w)) / w)
        dx, dy = a * vx - b * vy, b * vx + a * vy
        return np.array([x + np.cos(theta) * dx - np.sin(theta) * dy, y + np.sin(theta) * dx + np.cos(theta) * dy,
                         np.cos(theta + w), np.sin(theta + w)])

    def bracket(self, a, b):
        import numpy as np

        return np.array([b[2] * a[1] - a[2] * b[1], a[2] * b[0] - b[2] * a[0], 0.0])

    def tangent(self, q):
        x, y, c, s = q
        return [[c, -s, 0], [s, c, 0], [0, 0, -s], [0, 0, c]]


def quaternion_product(a, b) -> list:
    """The Hamilton product of quaternions (x, y, z, w) in any arithmetic."""
    x1, y1, z1, w1 = a
    x2, y2, z2, w2 = b
    return [w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2, w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
            w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2, w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2]


def _quaternion_integrate(quat, w):
    """quat (x) exp(w / 2), normalized: the body-frame angular velocity w over unit time (NumPy)."""
    import numpy as np

    t = float(np.linalg.norm(w))
    half = np.concatenate([w * (0.5 - t * t / 48), [1 - t * t / 8]]) if t < 1e-6 else \
        np.concatenate([w * (np.sin(t / 2) / t), [np.cos(t / 2)]])
    out = np.array(quaternion_product(quat, half))
    return out / np.linalg.norm(out)


def _random_quaternions(rng, samples: int):
    """Random unit quaternions (x, y, z, w), samples x 4 (normalized normal vectors: uniform on SO(3))."""
    import numpy as np

    quaternion = rng.normal(size=(samples, 4))
    return quaternion / np.linalg.norm(quaternion, axis=-1, keepdims=True)


def _quaternion_tangent(x, y, z, w) -> list:
    """d quat / d delta at 0 of quat (x) exp(delta / 2): 1/2 [w 1 + [u]; -u^T], quat = (u, w)."""
    return [[e / 2 for e in row] for row in ([w, -z, y], [z, w, -x], [-y, x, w], [-x, -y, -z])]


class Spherical(JointModel):
    """A ball joint: q the unit quaternion (x, y, z, w) of R, v the child's angular velocity in its
    own frame (Pinocchio's `JointModelSpherical`); q moves on the unit sphere."""

    name = SPHERICAL
    letter = "S"
    unit_vectors = ((0, 4),)
    nq, nv = 4, 3
    rotates = True
    lie = True
    q_units = ("1",) * 4
    v_units = (("rad/s", "N m"),) * 3

    def rotation(self, joint):
        return quaternion_rotation(*joint.q).applyfunc(joint.named)

    def subspace(self, joint):
        return Matrix.eye(3), Matrix.zeros(3, 3)

    def project(self, joint, n, f):
        return list(n)

    def neutral(self):
        return [0, 0, 0, 1]

    def random(self, rng, samples):
        return _random_quaternions(rng, samples)

    def integrate(self, q, v):
        return _quaternion_integrate(q, v)

    def bracket(self, a, b):
        import numpy as np

        return np.cross(a, b)

    def tangent(self, q):
        return _quaternion_tangent(*q)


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
    """The 6-DOF joint of a free body (Featherstone 4.4, Pinocchio's free-flyer): the rotation of the
    quaternion q[3:7] and the translation q[0:3]; the velocity v = (linear; angular) in the body
    frame, S = 1_6 with the angular part first in symdyn's (angular; linear) order. The joint force
    is the net wrench (force; moment) on the body, in Pinocchio's order. Its axis and offset are
    unused."""

    name = FLOATING
    letter = "F"
    unit_vectors = ((3, 7),)
    nq = 7
    nv = 6
    rotates = True
    lie = True
    q_units = ("m",) * 3 + ("1",) * 4
    v_units = (("m/s", "N"),) * 3 + (("rad/s", "N m"),) * 3

    def rotation(self, joint):
        return quaternion_rotation(*joint.q[3:7]).applyfunc(joint.named)

    def translation(self, link, q):
        return Matrix(q[0:3])

    def subspace(self, joint):
        return Matrix.hstack(Matrix.zeros(3, 3), Matrix.eye(3)), Matrix.hstack(Matrix.eye(3), Matrix.zeros(3, 3))

    def project(self, joint, n, f):
        return list(f) + list(n)

    def unit_wrench(self, joint, m, MS, J):
        """Columns 0-2: a unit linear acceleration e_k, F = m e_k, N = MS x e_k; columns 3-5: a unit
        angular one, F = e_k x MS, N = J e_k (the spatial inertia's columns, Featherstone 2.13)."""
        E = Matrix.eye(3)
        F = Matrix.hstack(*[m * E[:, k] for k in range(3)], *[E[:, k].cross(MS) for k in range(3)])
        N = Matrix.hstack(*[MS.cross(E[:, k]) for k in range(3)], J)
        return F, N

    def neutral(self):
        return [0, 0, 0, 0, 0, 0, 1]

    def random(self, rng, samples):
        import numpy as np

        return np.concatenate([rng.uniform(-1, 1, (samples, 3)), _random_quaternions(rng, samples)], axis=-1)

    def integrate(self, q, v):
        """The placement (R(quat), p) times exp(v) of se(3) (Murray, Li & Sastry 2.36: rotation
        exp([w]), p += R (u + (1 - cos t)/t^2 w x u + (t - sin t)/t^3 w x (w x u)), t = |w|), the
        quaternion normalized."""
        import numpy as np

        u, w = v[0:3], v[3:6]
        t = float(np.linalg.norm(w))
        if t < 1e-6:  # the series, exact to rounding here
            a, b = 1 / 2, 1 / 6
        else:
            a, b = (1 - np.cos(t)) / t**2, (t - np.sin(t)) / t**3
        wu = np.cross(w, u)
        p = q[0:3] + np.array(quaternion_rotation_rows(*q[3:7])) @ (u + a * wu + b * np.cross(w, wu))
        return np.concatenate([p, _quaternion_integrate(q[3:7], w)])

    def bracket(self, a, b):
        """(w1 x v2 + v1 x w2; w1 x w2) of a = (v1; w1), b = (v2; w2), linear parts first."""
        import numpy as np

        return np.concatenate([np.cross(a[3:], b[:3]) + np.cross(a[:3], b[3:]), np.cross(a[3:], b[3:])])

    def tangent(self, q):
        zero = [0, 0, 0]
        return ([row + zero for row in quaternion_rotation_rows(*q[3:7])]
                + [zero + row for row in _quaternion_tangent(*q[3:7])])


_MODELS = {m.name: m for m in (Revolute(), Prismatic(), Helical(), Cylindrical(), Universal(), SphericalZYX(),
                                Translation(), Planar(), Spherical(), FreeFlyer())}
#: the joints a description names (FLOATING: a free body, the root's `Robot.floating_base` or one below it)
JOINT_TYPES = tuple(_MODELS)


def model(name: str) -> JointModel:
    """The joint model of a joint type name (KeyError for an unknown one)."""
    return _MODELS[name]
