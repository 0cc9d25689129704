"""Rotations, homogeneous transforms and 6D twist/wrench helpers (Craig ch. 2, Lynch & Park ch. 3).

Every function builds `symdyn.programs.matrix.Matrix`es of any scalars (SymPy expressions for the
model, IR nodes in the recursions) and takes any matrices (SymPy's too); exact inputs (integers,
rationals, multiples of pi/2) give exact results, so the recursion sees exact zeros. An angle
without its cosine and sine is a SymPy one.
"""

from __future__ import annotations

import sympy as sp

from ..programs.matrix import Matrix

__all__ = [
    "rot_x",
    "rot_y",
    "rot_z",
    "rot_axis",
    "rpy",
    "transform",
    "trans",
    "split",
    "inverse",
    "skew",
    "adjoint",
    "ad",
]


def rot_x(angle, c=None, s=None) -> Matrix:
    """Rotation about X by `angle` (or by given cosine `c` and sine `s`)."""
    c = sp.cos(angle) if c is None else c
    s = sp.sin(angle) if s is None else s
    return Matrix([[1, 0, 0], [0, c, -s], [0, s, c]])


def rot_y(angle, c=None, s=None) -> Matrix:
    """Rotation about Y by `angle` (or by given cosine `c` and sine `s`)."""
    c = sp.cos(angle) if c is None else c
    s = sp.sin(angle) if s is None else s
    return Matrix([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def rot_z(angle, c=None, s=None) -> Matrix:
    """Rotation about Z by `angle` (or by given cosine `c` and sine `s`)."""
    c = sp.cos(angle) if c is None else c
    s = sp.sin(angle) if s is None else s
    return Matrix([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def rot_axis(axis, c, s) -> Matrix:
    """Rotation about the unit vector `axis` with cosine `c` and sine `s` (Rodrigues, MR eq. 3.51).

    The coordinate axes use the exact elementary rotations, so no `1 - c` terms appear for them.
    """
    k = Matrix(axis)
    for index, build in enumerate((rot_x, rot_y, rot_z)):
        unit = Matrix.zeros(3, 1)
        unit[index] = 1
        if k == unit:
            return build(None, c, s)
        if k == -unit:
            return build(None, c, -s)
    return c * Matrix.eye(3) + s * skew(k) + (1 - c) * (k * k.T)


def rpy(roll, pitch, yaw, cos_sin=None) -> Matrix:
    """Rotation from roll-pitch-yaw angles, R = Rz(yaw) Ry(pitch) Rx(roll): fixed axes X, Y, Z in
    turn, as URDF's `rpy` (Craig 2.8, X-Y-Z fixed angles gamma, beta, alpha = roll, pitch, yaw).
    Exact for exact angles. `cos_sin`, if given, maps an angle to its (cosine, sine), e.g. snapped."""
    (cr, sr), (cp, sp_), (cy, sy) = ((None, None) if cos_sin is None else cos_sin(a) for a in (roll, pitch, yaw))
    return rot_z(yaw, cy, sy) * rot_y(pitch, cp, sp_) * rot_x(roll, cr, sr)


def transform(R=None, p=None) -> Matrix:
    """Homogeneous 4x4 transform from a rotation `R` and a translation `p`."""
    T = Matrix.eye(4)
    if R is not None:
        T[:3, :3] = R
    if p is not None:
        T[:3, 3] = Matrix(p)
    return T


def trans(x=0, y=0, z=0) -> Matrix:
    """Pure translation."""
    return transform(p=(x, y, z))


def split(T) -> tuple[Matrix, Matrix]:
    """Rotation and translation parts of a homogeneous transform."""
    T = Matrix.of(T)
    return T[:3, :3], T[:3, 3]


def inverse(T) -> Matrix:
    """Inverse of a rigid transform, using R^T (no general matrix inversion)."""
    R, p = split(T)
    return transform(R.T, -R.T * p)


def skew(v) -> Matrix:
    """The 3x3 skew-symmetric matrix [v] with [v] u = v x u."""
    x, y, z = v
    return Matrix([[0, -z, y], [z, 0, -x], [-y, x, 0]])


def adjoint(T) -> Matrix:
    """The 6x6 adjoint Ad_T acting on twists (w, v) (MR eq. 3.83)."""
    R, p = split(T)
    A = Matrix.zeros(6, 6)
    A[:3, :3] = R
    A[3:, 3:] = R
    A[3:, :3] = skew(p) * R
    return A


def ad(V) -> Matrix:
    """The 6x6 Lie bracket matrix ad_V = [[w], 0; [v], [w]] for a twist V = (w, v) (MR eq. 8.38)."""
    V = Matrix(V)
    A = Matrix.zeros(6, 6)
    A[:3, :3] = skew(V[:3])
    A[3:, 3:] = skew(V[:3])
    A[3:, :3] = skew(V[3:])
    return A
