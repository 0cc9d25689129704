"""Readers: URDF, xacro, MJCF (through MuJoCo's compiler) and TOML description files and bundled robot
names, all giving a `Robot`; they never evaluate code.

`load_source("arm.urdf", tip="tool0")`, `load_source("arm.xml")`, `load_source("arm.toml")` or
`load_source("puma560")`. Every problem with the input raises `symdyn.model.robot.ModelError`
naming the file and the element.
"""

from __future__ import annotations

import os
from typing import Sequence

from ..model.robot import ModelError, Robot
from .description import parse_description, read_description
from .expressions import parse_expression
from .mjcf import is_mjcf, read_mjcf
from .urdf import MAX_ANGLE_TOLERANCE, MAX_ROTATION_TOLERANCE, parse_urdf, read_urdf
from .xacro_files import expand, is_xacro

__all__ = ["load", "load_source", "read_urdf", "parse_urdf", "read_mjcf", "read_description", "parse_description", "parse_expression"]


def load_source(source: str | os.PathLike, *, base: str | None = None, tip: str | None = None,
                tips: Sequence[str] | None = None, all_joints: bool = False, strict: bool = False,
                allow_nonphysical: bool = False, xacro_args: dict[str, str] | None = None,
                floating: bool = False, angle_tolerance: float | None = None,
                rotation_tolerance: float | None = None) -> Robot:
    """A robot from a `.urdf` file (the joints from `base` to `tip`, or to each of `tips`, or with
    `all_joints` every moving joint; `strict` refuses what would only be warned about;
    `allow_nonphysical` loads inertias outside the triangle inequality as given, with a warning
    per link), an MJCF `.xml` file (`symdyn.io.mjcf`: every joint below the `base` body, or the
    paths to `tips`, bodies or sites; MuJoCo's compiler checks the inertias), a `.xacro` file (expanded first with `xacro_args`, `symdyn.io.xacro_files`), a
    `.toml` description file, or the name of a bundled robot (`symdyn.robots.load`): the command
    line's SOURCE. URDF angles (origin rpy) and axis components within `angle_tolerance` (radians;
    default `symdyn.io.urdf.TOLERANCE`, 1e-6) of an exact value (a multiple of pi/2; 0 or +-1) are
    taken as exact (`symdyn.io.urdf`, "Exactness"); `rotation_tolerance` (default off, at most 1e-6)
    takes the joint origins' rotation entries within it of 0 or +-1 as exact, as Pinocchio users
    snap `model.jointPlacements`. With `floating`, the base is a free body on Pinocchio's free-flyer
    (`symdyn.model.robot.Robot.floating_base`; q of size nq = n + 7, v of size nv = n + 6). This is
    `symdyn.load`."""
    extension = os.path.splitext(os.fspath(source))[1].lower()
    if xacro_args and not is_xacro(source):
        raise ModelError(os.path.basename(source), "xacro arguments apply to .xacro files only")
    if tip is not None and tips:
        raise ModelError(os.path.basename(os.fspath(source)), "give tip or tips, not both")
    tips = [tip] if tip is not None else list(tips or [])
    urdf = dict(base=base, tips=tips or None, all_joints=all_joints, strict=strict, allow_nonphysical=allow_nonphysical,
                floating=floating)
    if angle_tolerance is not None:
        urdf["tolerance"] = check_angle_tolerance(angle_tolerance, os.path.basename(os.fspath(source)))
    if rotation_tolerance is not None:
        urdf["rotation_tolerance"] = check_rotation_tolerance(rotation_tolerance, os.path.basename(os.fspath(source)))
    if is_xacro(source):
        text = expand(source, xacro_args)
        return parse_urdf(text, filename=os.path.basename(source), **urdf)
    if extension == ".urdf":
        return read_urdf(source, **urdf)
    if is_mjcf(source):
        for name, value in (("angle_tolerance", angle_tolerance), ("rotation_tolerance", rotation_tolerance)):
            if value is not None:
                raise ModelError(os.path.basename(source), f"{name} applies to URDF files only (MuJoCo compiles the angles)")
        return read_mjcf(source, base=base, tips=tips, strict=strict, floating=floating)
    chosen = [name for name, value in (("base", base), ("tip", tips or None), ("all_joints", all_joints or None),
                                       ("angle_tolerance", angle_tolerance), ("rotation_tolerance", rotation_tolerance))
              if value is not None]
    if extension == ".toml":
        if chosen:
            raise ModelError(os.path.basename(source), f"{' and '.join(chosen)} {'apply' if len(chosen) > 1 else 'applies'} to URDF files only")
        return read_description(source, allow_nonphysical=allow_nonphysical, floating=floating)
    if extension:
        raise ModelError(os.path.basename(source), "unknown file type: expected a .urdf, .xacro, .xml (MJCF) or .toml file or a bundled robot name")
    from .. import robots

    if chosen:
        raise ModelError(f"robot {source!r}", f"{' and '.join(chosen)} {'apply' if len(chosen) > 1 else 'applies'} to URDF files only")
    robot = robots.load(source)
    return robot.floating_base() if floating and not robot.floating else robot


load = load_source


def check_angle_tolerance(value: float, where: str) -> float:
    """`angle_tolerance` as a float in [0, MAX_ANGLE_TOLERANCE] radians, else a `ModelError`."""
    return _tolerance("angle_tolerance", value, MAX_ANGLE_TOLERANCE, where, " rad", "a number of radians")


def check_rotation_tolerance(value: float, where: str) -> float:
    """`rotation_tolerance` as a float in [0, MAX_ROTATION_TOLERANCE], else a `ModelError`."""
    return _tolerance("rotation_tolerance", value, MAX_ROTATION_TOLERANCE, where, "", "a number")


def _tolerance(name: str, value, largest: float, where: str, unit: str, kind: str) -> float:
    try:
        value = float(value)
    except (TypeError, ValueError):
        raise ModelError(where, f"{name} must be {kind}, got {value!r}") from None
    if not 0 <= value <= largest:
        raise ModelError(where, f"{name} {value:g}{unit} is outside [0, {largest:g}]{unit} (a larger "
                         "tolerance would change the robot, not round its file's numbers)")
    return value
