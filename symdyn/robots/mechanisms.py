"""Helpers that write the bundled closed chains (`delta`, `stewart`) as "frames" description files:
a joint table from a placement given as a rotation matrix, a loop table, rigid bodies."""

from __future__ import annotations

import math

import numpy as np

__all__ = ["rpy", "frame_of", "frame_along_z", "joint", "loop", "rod_inertia"]


def rpy(R) -> tuple[float, float, float]:
    """URDF's roll, pitch, yaw of a rotation matrix (R = Rz(yaw) Ry(pitch) Rx(roll))."""
    R = np.asarray(R, dtype=float)
    pitch = math.atan2(-R[2, 0], math.hypot(R[0, 0], R[1, 0]))
    return math.atan2(R[2, 1], R[2, 2]), pitch, math.atan2(R[1, 0], R[0, 0])


def frame_of(x, z) -> np.ndarray:
    """The rotation with its x axis along `x` and its z axis along the part of `z` across it."""
    x = np.asarray(x, dtype=float) / np.linalg.norm(x)
    z = np.asarray(z, dtype=float) - x * np.dot(x, z)
    z /= np.linalg.norm(z)
    return np.column_stack([x, np.cross(z, x), z])


def frame_along_z(z, x) -> np.ndarray:
    """The rotation with its z axis along `z` and its x axis along the part of `x` across it."""
    R = frame_of(z, x)  # x' along z, z' along x's part across it
    return np.column_stack([R[:, 2], -R[:, 1], R[:, 0]])


def _list(v) -> str:
    return "[" + ", ".join(repr(round(float(x), 15) + 0.0) for x in v) + "]"


def joint(name: str, parent: str, kind: str, xyz, R=None, *, mass: float, com, inertia, actuated: bool = True,
          axes=None, axis=None) -> str:
    """One [[joint]] table: the joint frame at `xyz` with rotation `R` in the parent's frame."""
    lines = ["[[joint]]", f'name = "{name}"', f'parent = "{parent}"', f'type = "{kind}"', f"xyz = {_list(xyz)}"]
    if R is not None:
        lines.append(f"rpy = {_list(rpy(R))}")
    if axes is not None:
        lines.append("axes = [" + ", ".join(_list(a) for a in axes) + "]")
    if axis is not None:
        lines.append(f"axis = {_list(axis)}")
    if not actuated:
        lines.append("actuated = false")
    lines += [f"mass = {mass!r}", f"com = {_list(com)}", f"inertia = {_list(inertia)}", ""]
    return "\n".join(lines) + "\n"


def loop(name: str, a: str, a_xyz, b: str, b_xyz) -> str:
    """One point [[loop]] table."""
    return "\n".join(["[[loop]]", f'name = "{name}"', 'type = "point"', f'a = "{a}"', f"a_xyz = {_list(a_xyz)}",
                      f'b = "{b}"', f"b_xyz = {_list(b_xyz)}", "", ""])


def rod_inertia(mass: float, length: float, radius: float, along: str = "x") -> tuple:
    """(Ixx, Iyy, Izz, 0, 0, 0) of a solid cylinder along axis `along` ("x" or "z") about its centre."""
    across, own = mass * (3 * radius**2 + length**2) / 12, mass * radius**2 / 2
    return (own, across, across, 0, 0, 0) if along == "x" else (across, across, own, 0, 0, 0)
