"""The manifest of a robot's generated files: versions, model hash and operation counts.

The model hash is the SHA-256 of a canonical text of the robot description (every field of the
robot and its links, SymPy values by `srepr`), so it changes exactly when the model does. The JSON
has sorted keys and no timestamps or paths: the same input gives the same bytes.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json

import sympy as sp

from .. import __version__
from .printing import identifier, once_per_object

__all__ = ["canonical_text", "model_hash", "manifest"]

_IGNORED = ("table", "source", "provenance")  # provenance only: the links carry everything they define
_LISTS = ("links", "frames", "mimic", "loops")  # one line per field of each element
_OPTIONAL = ("frames", "parameter_order", "mimic", "tool_link", "tool_name", "loops", "payload", "transmission")  # fields added later: left out while empty, so earlier models keep their hash
_OPTIONAL_ITEM = ("axis2", "pitch", "actuated", "elastic", "stiffness", "spring_damping", "rotor_coupling", "rotor_mass")  # a link's fields added later: left out at their defaults, likewise


def _default(f):
    return f.default_factory() if f.default_factory is not dataclasses.MISSING else f.default


def _canonical(value) -> str:
    if isinstance(value, sp.Basic):
        return sp.srepr(value)
    if isinstance(value, (tuple, list)):
        return "(" + ", ".join(_canonical(v) for v in value) + ")"
    if dataclasses.is_dataclass(value):  # a payload: its fields in order
        return "(" + ", ".join(f"{f.name}={_canonical(getattr(value, f.name))}" for f in dataclasses.fields(value)) + ")"
    return repr(value)


def canonical_text(robot) -> str:
    """One `key=value` line per field of the robot and of each link and frame, in declaration order."""
    lines = []
    for f in dataclasses.fields(robot):
        if f.name in _IGNORED or (f.name in _OPTIONAL and getattr(robot, f.name) in (None, (), "")):
            continue
        if f.name in _LISTS:
            for i, item in enumerate(getattr(robot, f.name)):
                for g in dataclasses.fields(item):
                    if g.name in _OPTIONAL_ITEM and getattr(item, g.name) == _default(g):
                        continue
                    lines.append(f"{f.name}[{i}].{g.name}={_canonical(getattr(item, g.name))}")
        else:
            lines.append(f"{f.name}={_canonical(getattr(robot, f.name))}")
    return "\n".join(lines) + "\n"


@once_per_object
def model_hash(robot) -> str:
    """The SHA-256 of `canonical_text(robot)` (once per robot object: every target prints it)."""
    return hashlib.sha256(canonical_text(robot).encode("utf-8")).hexdigest()


def _casadi_version() -> str:
    import casadi

    return casadi.__version__


def _number(x):
    return float(x) if x.is_number else sp.sstr(x)


def manifest(dynamics, templates=None) -> str:
    """`manifest.json` of `dynamics`: symdyn and SymPy versions, model hash, joints, tips (the order
    of f_tip, `Robot.tip_names`), parameters, the exported functions in order (`functions`: all, or
    the terms a derivation was asked for and what they require) and the operation count of each,
    the base parameters (name, expression in the standard parameters, value when numeric; left out
    without the regressor), the functions the model does not have under "omitted" with the reason,
    and, with a user's templates folder, its content hash (`templates_sha256`, `templating.folder_hash`)."""
    robot = dynamics.robot
    from .context import exported, has_base_parameters

    names = exported(dynamics)
    operations = {name: dynamics.program(name).operations() for name in names}
    omitted = {name: str(exc) for name, exc in dynamics.undefined().items()}
    data = {
        "robot": robot.name,
        "identifier": identifier(robot.name, "robot").lower(),
        "dof": robot.dof,
        "joints": list(robot.joint_names),
        "tips": list(robot.tip_names),
        "parameters": [s.name for s in dynamics.parameters],
        "model_sha256": model_hash(robot),
        "functions": list(names),
        "operations": operations,
        "symdyn": __version__,
        "sympy": sp.__version__,
        "casadi": _casadi_version(),
    }
    if has_base_parameters(dynamics):
        base = dynamics.base_parameters
        data["base_parameters"] = [
            {"name": b.name, "expression": sp.sstr(e), **({"value": float(v)} if v.is_number else {})}
            for b, e, v in zip(base.symbols, base.expressions, base.values)
        ]
    if templates is not None:
        from .templating import folder_hash

        data["templates_sha256"] = folder_hash(templates)
    if omitted:
        data["omitted"] = omitted
    approximate = {name: dynamics.program(name).metadata for name in names if "bounds" in dynamics.program(name).metadata}
    if approximate:  # symdyn.closed_forms.approximation: the tolerance and every entry's bound
        data["approximate"] = {
            "tolerance": next(iter(approximate.values()))["tolerance"],
            "bounds": {name: m["bounds"] for name, m in approximate.items()},
            "note": "bound on |approximate - exact| per entry, over the joint limits, per unit joint velocity and acceleration",
        }
    if robot.mimic:
        data["mimic"] = {robot.links[m.joint].joint_name or robot.links[m.joint].name:
                         {"leader": robot.links[m.leader].joint_name or robot.links[m.leader].name,
                          "multiplier": _number(m.multiplier), "offset": _number(m.offset)} for m in robot.mimic}
    return json.dumps(data, sort_keys=True, indent=2) + "\n"
