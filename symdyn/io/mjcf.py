"""MJCF models (MuJoCo's XML), compiled by MuJoCo itself and read from the compiled `mujoco.MjModel`.

MuJoCo's compiler resolves defaults, `childclass`, `include`, `frame`, `inertiafromgeom`, angle units
and Euler sequences exactly as MuJoCo does; this reader takes the result, so a model means to symdyn
what it means to MuJoCo. It needs the `mujoco` package (`pip install 'symdyn[mujoco]'`). Before MuJoCo
sees the file, the XML is parsed by the same guarded parser as URDF files (no DTD, no entities) and
every `include` is checked to stay inside the model's folder.

What maps (MuJoCo's compiled arrays -> `symdyn.model.robot`):

    body tree (body_parentid, body_pos, body_quat)   links, in MuJoCo's body order (q in qpos order)
    hinge / slide joint (jnt_pos, jnt_axis)          revolute / prismatic, joint frame {i} at the anchor
                                                      with the body's axes; offset -qpos0 (`ref`)
    ball joint                                       spherical, q = quaternion (x, y, z, w) (MuJoCo: w x y z)
    free joint of the base body                      the free-flyer (Pinocchio's convention: q = (p, x y z w),
                                                      v = (linear, angular) both in the body frame; MuJoCo's
                                                      linear velocity is in the world frame)
    several joints in one body                       a chain of joint frames (massless but the last)
    a body without joints                            merged into its parent's link
    body_mass, body_ipos, body_iquat, body_inertia   mass, centre of mass, inertia (principal axes to a tensor)
    dof_armature (+ gear^2 actuator armature)        rotor inertia G^2 Jm (G: a single actuator's gear)
    dof_damping (+ gear^2 actuator damping)          viscous friction
    dof_frictionloss                                 symmetric Coulomb friction
    jnt_range (limited joints)                       limits
    equality connect / weld (bodies or sites)        closed loops: point / weld (`symdyn.model.robot.Loop`)
    equality joint, linear polycoef                  a mimic joint (y - y0 = a0 + a1 (x - x0)); with no
                                                      second joint: locked at y0 + a0
    actuators (gear, ctrlrange)                      listed in the provenance (`symdyn show`); the
                                                      functions stay in joint torques
    opt.gravity                                      gravity (in the base body's frame)

Left out, one warning line each: tendons, flexes, joint stiffness (springs), gravity compensation,
quadratic joint equalities, inactive equalities, free bodies other than the base. The dynamics are
then of the model without them. Contacts are not part of tau = M qdd + V + G + F.

`base` is a body (default the world); `tips` are bodies or sites: the paths from the base to them
are kept, every other joint is locked at qpos0 (MuJoCo's reference configuration). Without tips every
joint below the base is kept (the model as MuJoCo simulates it); a single chain then takes its last
body as the tool frame.
"""

from __future__ import annotations

import contextlib
import os
import warnings
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np
import sympy as sp

from ..model.joints import PRISMATIC, REVOLUTE, SPHERICAL
from ..model.robot import Frame, Link, Loop, Mimic, ModelError, ModelWarning, Robot
from .files import read_bounded
from .urdf import MAX_BYTES, _parse_xml

__all__ = ["read_mjcf", "is_mjcf", "compile_model", "captured_warnings", "joint_names", "EXTENSION", "INSTALL_HINT"]

EXTENSION = ".xml"
INSTALL_HINT = "reading MJCF needs MuJoCo: pip install 'symdyn[mujoco]'"

EXACT = 1e-12  # compiled numbers this close to 0 or +-1 are taken as exact (MuJoCo's double rounding of pi/2 turns)

# MuJoCo's joint types (mjtJoint) and the symdyn joint each becomes
_FREE, _BALL, _SLIDE, _HINGE = 0, 1, 2, 3
_JOINTS = {_BALL: SPHERICAL, _SLIDE: PRISMATIC, _HINGE: REVOLUTE}


def is_mjcf(source) -> bool:
    """`model.xml` (any case)."""
    return os.path.splitext(os.fspath(source))[1].lower() == EXTENSION


def _mujoco():
    try:
        import mujoco
    except ImportError:
        return None
    return mujoco


def _check_includes(path: str, root: str, seen: set, filename: str) -> None:
    """Parse `path` with the guarded XML parser and follow its `include`s, each of which must stay
    inside `root` (the main file's folder)."""
    _, data = read_bounded(path, MAX_BYTES)
    where = filename if os.path.abspath(path) == os.path.abspath(os.path.join(root, filename)) else f"{filename}: {os.path.relpath(path, root)}"
    element = _parse_xml(data, where)
    if not seen:
        if element.tag != "mujoco":
            raise ModelError(filename, f"the document element is <{element.tag}>, not <mujoco>: not an MJCF file")
    for include in element.iter("include"):
        target = include.get("file")
        if not target:
            raise ModelError(where, "<include> without a file attribute")
        resolved = os.path.realpath(os.path.join(root, target))
        if os.path.isabs(target) or os.path.commonpath([resolved, os.path.realpath(root)]) != os.path.realpath(root):
            raise ModelError(where, f"<include file={target!r}> escapes the model's folder")
        if resolved in seen:
            continue
        seen.add(resolved)
        if not os.path.isfile(resolved):
            raise ModelError(where, f"<include file={target!r}>: no such file")
        _check_includes(resolved, root, seen, filename)


def compile_model(path: str | os.PathLike):
    """MuJoCo's compiled model of the MJCF file at `path` (after the checks of the module docstring);
    whatever MuJoCo refuses is one `ModelError` with MuJoCo's message on one line."""
    path = os.fspath(path)
    filename = os.path.basename(path)
    mujoco = _mujoco()
    if mujoco is None:
        raise ModelError(filename, INSTALL_HINT)
    if not os.path.isfile(path):
        read_bounded(path, 0)  # the one-line "cannot read"
    _check_includes(path, os.path.dirname(os.path.abspath(path)), set(), filename)
    with captured_warnings() as messages:
        try:
            model = mujoco.MjModel.from_xml_path(path)
        except Exception as exc:  # MuJoCo raises ValueError with a multi-line message
            message = " ".join(str(exc).split())
            for prefix in ("XML Error: ", "Error: "):
                message = message.removeprefix(prefix)
            raise ModelError(filename, f"MuJoCo refuses it: {message[:300]}") from None
    for message in dict.fromkeys(messages):
        warnings.warn(ModelWarning(filename, f"MuJoCo warns: {' '.join(message.split())}"), stacklevel=3)
    return model


@contextlib.contextmanager
def captured_warnings():
    """MuJoCo's warnings while inside, collected in the list it yields instead of printed and
    appended to a MUJOCO_LOG.TXT in the working folder (MuJoCo's default)."""
    mujoco = _mujoco()
    messages: list[str] = []
    previous = mujoco.get_mju_user_warning()
    mujoco.set_mju_user_warning(messages.append)
    try:
        yield messages
    finally:
        mujoco.set_mju_user_warning(previous)


def _name(m, kind: str, index: int) -> str:
    """The compiled model's name of object `index` of `kind` ("body", "jnt", "site", ...), "" if unnamed."""
    address = getattr(m, f"name_{kind}adr")[index]
    names = m.names
    return names[address:names.index(b"\0", address)].decode("utf-8", "replace")


def _unique(names: list[str], fallback: str) -> list[str]:
    """The names, the unnamed ones (and clashes) called `fallback` + index."""
    taken = {n for n in names if n}
    out = []
    for i, n in enumerate(names):
        if not n:
            n = f"{fallback}{i}"
            while n in taken:
                n += "_"
            taken.add(n)
        out.append(n)
    return out


def joint_names(m) -> list[str]:
    """The name of each joint of the compiled model `m`: its MJCF name, or `joint<id>` if it has none
    (the names the robot's joints get, by which the oracle finds them)."""
    return _unique([_name(m, "jnt", j) for j in range(m.njnt)], "joint")


def body_names(m) -> list[str]:
    """The name of each body: its MJCF name (the world's is "world"), or `body<id>`."""
    return _unique([_name(m, "body", b) for b in range(m.nbody)], "body")


# ---- numbers: the compiled doubles, 0 and +-1 exact -------------------------------------------------

def _snap(x: np.ndarray) -> np.ndarray:
    x = np.array(x, dtype=float)
    for value in (0.0, 1.0, -1.0):
        x[np.abs(x - value) < EXACT] = value
    return x


def _rotation(quaternion) -> np.ndarray:
    """The rotation of MuJoCo's quaternion (w, x, y, z), normalized, its near-exact entries snapped."""
    w, x, y, z = np.asarray(quaternion, dtype=float) / np.linalg.norm(quaternion)
    return _snap([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                  [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                  [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def _pose(position=(0, 0, 0), quaternion=(1, 0, 0, 0)) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = _rotation(quaternion)
    T[:3, 3] = _snap(position)
    return T


def _translation(p) -> np.ndarray:
    return _pose(p)


def _sympy(x: np.ndarray) -> sp.ImmutableMatrix:
    """A matrix of compiled doubles as SymPy numbers: exact 0 and +-1, the others Floats."""
    def number(v: float):
        return sp.Integer(int(v)) if v in (0.0, 1.0, -1.0) else sp.Float(float(v))

    x = _snap(x)
    return sp.ImmutableMatrix(x.shape[0], x.shape[1] if x.ndim > 1 else 1, [number(v) for v in x.ravel()])


def _motion(m, j: int, value: float) -> np.ndarray:
    """The transform of hinge or slide joint `j` moved `value` from qpos0, about or along its axis
    through its anchor, in its body's frame."""
    axis, anchor = np.asarray(m.jnt_axis[j], float), np.asarray(m.jnt_pos[j], float)
    T = np.eye(4)
    if m.jnt_type[j] == _SLIDE:
        T[:3, 3] = axis * value
        return T
    half = value / 2
    rotation = _rotation([np.cos(half), *(np.sin(half) * axis / np.linalg.norm(axis))])
    T[:3, :3] = rotation
    T[:3, 3] = anchor - rotation @ anchor
    return T


@dataclass
class _Part:
    """A link's accumulated rigid bodies, in its joint frame: mass, first moment, inertia about the origin."""

    mass: float = 0.0
    moment: np.ndarray = field(default_factory=lambda: np.zeros(3))
    inertia: np.ndarray = field(default_factory=lambda: np.zeros((3, 3)))

    def add(self, m, body: int, pose: np.ndarray) -> None:
        mass = float(m.body_mass[body])
        R = pose[:3, :3] @ _rotation(m.body_iquat[body])
        c = pose[:3, :3] @ np.asarray(m.body_ipos[body], float) + pose[:3, 3]
        I = R @ np.diag(m.body_inertia[body]) @ R.T
        self.mass += mass
        self.moment = self.moment + mass * c
        self.inertia = self.inertia + I + mass * (c @ c * np.eye(3) - np.outer(c, c))

    def about_com(self) -> tuple[float, np.ndarray, np.ndarray]:
        if self.mass <= 0:
            return 0.0, np.zeros(3), self.inertia
        c = self.moment / self.mass
        return self.mass, c, self.inertia - self.mass * (c @ c * np.eye(3) - np.outer(c, c))


def _sympy_inertia(I: np.ndarray, scale: float) -> sp.ImmutableMatrix:
    I = (I + I.T) / 2
    I[np.abs(I) < EXACT * max(scale, 1e-300)] = 0.0
    return _sympy(I)


def _listed(names: Sequence[str], most: int = 6) -> str:
    """`names` for a one-line message: the first `most`, then how many in all."""
    names = list(names)
    return ", ".join(names) if len(names) <= most else f"{', '.join(names[:most])}, ... ({len(names)} in all)"


def read_mjcf(path: str | os.PathLike, *, base: str | None = None, tips: Sequence[str] | None = None,
              strict: bool = False, floating: bool = False) -> Robot:
    """The robot of the MJCF file at `path` (the module docstring): the joints below body `base`
    (default the world), all of them or those on the paths to `tips` (bodies or sites); `strict`
    refuses what is otherwise a `ModelWarning` (what is left out); `floating` puts the base body on
    a free-flyer even if the file gives it no free joint."""
    path = os.fspath(path)
    m = compile_model(path)
    return _Reader(m, os.path.basename(path), strict).robot(base, list(tips or []), floating)


class _Reader:
    def __init__(self, m, filename: str, strict: bool):
        self.m, self.filename, self.strict = m, filename, strict
        self.bodies = body_names(m)
        self.joints = joint_names(m)
        self.sites = _unique([_name(m, "site", s) for s in range(m.nsite)], "site")
        self.children: dict[int, list[int]] = {}
        for b in range(1, m.nbody):
            self.children.setdefault(int(m.body_parentid[b]), []).append(b)
        self.left_out: list[str] = []

    def warn(self, what: str, problem: str) -> None:
        where = f"{self.filename}: {what}" if what else self.filename
        if self.strict:
            raise ModelError(where, f"{problem}: refused in strict mode")
        warnings.warn(ModelWarning(where, problem), stacklevel=4)

    def body_joints(self, b: int) -> list[int]:
        start, count = int(self.m.body_jntadr[b]), int(self.m.body_jntnum[b])
        return list(range(start, start + count)) if count > 0 else []

    def subtree(self, b: int) -> list[int]:
        out, stack = [], [b]
        while stack:
            k = stack.pop()
            out.append(k)
            stack.extend(reversed(self.children.get(k, [])))
        return sorted(out)  # MuJoCo's body ids are depth-first

    def ancestors(self, b: int) -> list[int]:
        out = [b]
        while out[-1] != 0:
            out.append(int(self.m.body_parentid[out[-1]]))
        return out

    def find_body(self, name: str, role: str) -> int:
        if name in self.bodies:
            return self.bodies.index(name)
        raise ModelError(self.filename, f"{role} body {name!r} is not defined (bodies: {_listed(self.bodies[1:])})")

    def tip(self, name: str) -> tuple[int, np.ndarray]:
        """The body of tip `name` (a body or a site) and the tip's pose in the body's frame."""
        if name in self.bodies:
            return self.bodies.index(name), np.eye(4)
        if name in self.sites:
            s = self.sites.index(name)
            return int(self.m.site_bodyid[s]), _pose(self.m.site_pos[s], self.m.site_quat[s])
        raise ModelError(self.filename, f"tip {name!r} is neither a body nor a site (bodies: {_listed(self.bodies[1:])})")

    def moves(self, b: int) -> bool:
        """Whether a joint is in body `b`'s subtree."""
        return any(self.body_joints(k) for k in self.subtree(b))

    def is_free(self, b: int) -> bool:
        return any(self.m.jnt_type[j] == _FREE for j in self.body_joints(b))

    def floating_body(self, base: int, tips: list[int], floating: bool) -> int | None:
        """The body on the free-flyer: the base body if it has a free joint (or with `floating`);
        below the world, the one free body of the model's moving trees (or of the tips' tree), or
        with `floating` the one moving tree; None for a fixed base (the free bodies are then left out)."""
        if base:
            return base if self.is_free(base) or floating else None
        roots = [r for r in self.children.get(0, []) if self.moves(r)]
        free = [r for r in roots if self.is_free(r)]
        if tips:
            roots = [r for r in roots if any(r in self.ancestors(t) for t in tips)]
            free = [r for r in free if r in roots]
        if floating and not free:
            if len(roots) != 1:
                raise ModelError(self.filename, "--floating: the world cannot float and the model has "
                                 f"{len(roots)} moving trees; choose the floating body with --base")
            return roots[0]
        if len(free) == 1 and len(roots) == 1:
            return free[0]
        if free and len(free) == len(roots):
            raise ModelError(self.filename, f"{len(free)} free bodies ({', '.join(self.bodies[c] for c in free)}): "
                             "choose the floating base with --base")
        return None

    def robot(self, base_name: str | None, tip_names: list[str], floating: bool) -> Robot:
        if len(set(tip_names)) < len(tip_names):
            raise ModelError(self.filename, f"a tip is given twice ({', '.join(tip_names)})")
        base = 0 if base_name is None else self.find_body(base_name, "base")
        tips = [self.tip(t) for t in tip_names]
        floating_body = self.floating_body(base, [b for b, _ in tips], floating)
        root = base if floating_body is None else floating_body
        for name, (b, _) in zip(tip_names, tips):
            if root not in self.ancestors(b) or b == root:
                raise ModelError(self.filename, f"tip {name!r} is not below the base body {self.bodies[root]!r}")
        kept = [b for b in self.subtree(root) if b != root]
        for b in [k for k in kept if self.is_free(k)]:  # free bodies below a fixed base
            self.warn(f"body {self.bodies[b]!r}", "a free body other than the base: left out, with what hangs "
                      "below it (choose it with --base to derive it)")
            gone = set(self.subtree(b))
            kept = [k for k in kept if k not in gone]
        if root != base:
            for r in self.children.get(0, []):
                if r != root and self.moves(r):
                    self.warn(f"body {self.bodies[r]!r}", "not on the floating base's tree: left out")
        # the joints kept: on the paths to the tips, or all of them
        if tips:
            on_path = {k for b, _ in tips for k in self.ancestors(b)}
            moving = {j for b in kept if b in on_path for j in self.body_joints(b)}
        else:
            moving = {j for b in kept for j in self.body_joints(b)}
        mimic_of, locked_at, loops = self.equalities(moving)
        moving -= set(locked_at)
        return self.build(root, kept, moving, floating_body, tips, tip_names, mimic_of, locked_at, loops, base)

    def equalities(self, moving: set[int]):
        """The equality constraints among the kept joints: mimic joints {joint: (leader, a1, offset)},
        locked joints {joint: value from qpos0}, and the loops (type, obj1, obj2, data, objtype)."""
        m = self.m
        mimic_of, locked_at, loops = {}, {}, []
        for e in range(m.neq):
            kind, a, b = int(m.eq_type[e]), int(m.eq_obj1id[e]), int(m.eq_obj2id[e])
            name = _name(m, "eq", e) or f"equality{e}"
            label = f"equality {name!r}"
            if not m.eq_active0[e]:
                self.warn(label, "inactive at the start: left out")
                continue
            if kind == 2:  # mjEQ_JOINT
                if a not in moving:
                    continue
                coefficients = np.asarray(m.eq_data[e][:5], float)
                if np.any(coefficients[2:] != 0):
                    self.warn(label, "a joint equality with a nonlinear polynomial: left out")
                    continue
                if b < 0:
                    locked_at[a] = coefficients[0]
                    continue
                if b not in moving:  # the leader locked at qpos0: y - y0 = a0
                    locked_at[a] = coefficients[0]
                    continue
                y0, x0 = float(m.qpos0[m.jnt_qposadr[a]]), float(m.qpos0[m.jnt_qposadr[b]])
                if m.jnt_type[a] not in (_HINGE, _SLIDE) or m.jnt_type[b] not in (_HINGE, _SLIDE):
                    self.warn(label, "a joint equality between multi-DOF joints: left out")
                    continue
                mimic_of[a] = (b, float(coefficients[1]), y0 + float(coefficients[0]) - float(coefficients[1]) * x0)
            elif kind in (0, 1):  # mjEQ_CONNECT, mjEQ_WELD
                loops.append((name, kind, a, b, np.asarray(m.eq_data[e], float), int(m.eq_objtype[e])))
            else:
                what = {3: "a tendon equality", 4: "a flex equality"}.get(kind, "an equality of this type")
                self.warn(label, f"{what}: left out, the dynamics are of the model without it")
        return mimic_of, locked_at, loops

    def build(self, root, kept, moving, floating_body, tips, tip_names, mimic_of, locked_at, loops, base) -> Robot:
        m = self.m
        links: list[dict] = []
        parts: list[_Part] = []
        joint_ids: list[int] = []
        link_of = {root: -1}  # body -> link it is fixed to (-1: the base, or the floating base)
        pose = {root: np.eye(4)}  # body frame in its link's frame
        base_part = _Part()
        if floating_body is not None:
            base_part.add(m, root, np.eye(4))
        massless, stiff, nonlinear = [], [], []
        for b in kept:
            parent = int(m.body_parentid[b])
            if parent not in link_of:
                continue  # below a body left out
            T = pose[parent] @ _pose(m.body_pos[b], m.body_quat[b])
            k = link_of[parent]
            for j in self.body_joints(b):
                if j in moving and m.jnt_type[j] != _FREE:
                    anchor = np.asarray(m.jnt_pos[j], float)
                    X_tree = T @ _translation(anchor)
                    links.append(dict(parent=k, joint=j, X_tree=X_tree))
                    parts.append(_Part())
                    joint_ids.append(j)
                    k = len(links) - 1
                    T = _translation(-anchor)
                elif m.jnt_type[j] in (_HINGE, _SLIDE) and j in locked_at:
                    T = T @ _motion(m, j, locked_at[j])
            link_of[b], pose[b] = k, T
            if k >= 0:
                parts[k].add(m, b, T)
            else:
                base_part.add(m, b, T)
        if not links:
            raise ModelError(self.filename, f"no moving joints below the base body {self.bodies[base]!r}: nothing to derive")
        names = [self.joints[j] for j in joint_ids]
        last_joint_of_body = {}
        for i, j in enumerate(joint_ids):
            last_joint_of_body[int(m.jnt_bodyid[j])] = i
        robot_links = []
        for i, (spec, part) in enumerate(zip(links, parts)):
            j = spec["joint"]
            body = int(m.jnt_bodyid[j])
            last = last_joint_of_body[body] == i
            name = self.bodies[body] if last else f"{self.bodies[body]}_{names[i]}"
            mass, com, inertia = part.about_com()
            if last and mass == 0 and m.jnt_type[j] != _FREE:
                massless.append(self.bodies[body])
            dof = int(m.jnt_dofadr[j])
            kind = int(m.jnt_type[j])
            qpos0 = float(m.qpos0[m.jnt_qposadr[j]])
            limited = bool(m.jnt_limited[j]) if hasattr(m, "jnt_limited") else False
            if float(m.jnt_stiffness[j]):
                stiff.append(names[i])
            if np.any(getattr(m, "dof_dampingpoly", np.zeros((m.nv, 1)))[dof]):
                nonlinear.append(names[i])
            frictionloss = 0.0 if self.disabled("FRICTIONLOSS") or self.disabled("CONSTRAINT") else float(m.dof_frictionloss[dof])
            rotor, gear, damping = self.drive(j)
            robot_links.append(Link(
                name=name,
                parent=spec["parent"],
                joint=_JOINTS[kind],
                joint_name=names[i],
                X_tree=_sympy(spec["X_tree"]),
                axis=tuple(_sympy(np.asarray(m.jnt_axis[j], float))) if kind != _BALL else (0, 0, 1),
                offset=_angle(-qpos0) if kind == _HINGE else _number(-qpos0) if kind == _SLIDE else 0,
                mass=sp.Float(mass) if mass else 0,
                com=tuple(_sympy(com)),
                inertia=_sympy_inertia(inertia, float(np.max(np.abs(inertia))) if inertia.any() else 1.0),
                viscous=sp.Float(damping) if damping else 0,
                coulomb_pos=sp.Float(frictionloss) if frictionloss else 0,
                coulomb_neg=sp.Float(-frictionloss) if frictionloss else 0,
                motor_inertia=sp.Float(rotor) if rotor else 0,
                gear_ratio=_number(gear),
                limits=tuple(float(x) for x in m.jnt_range[j]) if limited and kind != _BALL else (),
            ))
        driven = {int(m.actuator_trnid[a][0]) for a in range(m.nu) if m.actuator_trntype[a] == 0}
        if loops and driven:  # a closed chain's joints without an actuator are its passive joints
            robot_links = [link.replace(actuated=j in driven) for link, j in zip(robot_links, joint_ids)]
        index = {j: i for i, j in enumerate(joint_ids)}
        mimic = tuple(Mimic(index[a], index[leader], _number(multiplier), _number(offset))
                      for a, (leader, multiplier, offset) in mimic_of.items() if a in index and leader in index)
        robot_loops = tuple(self.loop(spec, link_of, pose) for spec in loops)
        robot_loops = tuple(loop for loop in robot_loops if loop is not None)
        gravity = self.gravity()
        if floating_body is None and base != 0:
            data = _data(m)
            gravity = np.asarray(data.xmat[base], float).reshape(3, 3).T @ gravity
        tool, tool_link, frames, tool_name = np.eye(4), None, (), ""
        if tips:
            for name, (b, _) in zip(tip_names, tips):
                if link_of[b] < 0:
                    raise ModelError(self.filename, f"no moving joints between the base body {self.bodies[root]!r} and tip {name!r}")
            (b, at), first = tips[0], tip_names[0]
            tool, tool_link, tool_name = pose[b] @ at, link_of[b], first
            frames = tuple(Frame(t, link_of[bt], _sympy(pose[bt] @ at_t)) for t, (bt, at_t) in zip(tip_names[1:], tips[1:]))
        else:
            chain = all(sum(1 for link in robot_links if link.parent == i) <= 1 for i in range(-1, len(robot_links)))
            if chain:
                last = len(robot_links) - 1
                leaves = [b for b in kept if link_of.get(b) == last and not any(link_of.get(c) == last for c in self.children.get(b, []))]
                tool_body = leaves[0] if len(leaves) == 1 else int(m.jnt_bodyid[joint_ids[-1]])
                tool, tool_link, tool_name = pose[tool_body], last, self.bodies[tool_body]
        if stiff:
            self.warn(f"joint{'s' if len(stiff) > 1 else ''} {_listed(stiff)}", "stiffness (springs): left out, the dynamics are of the model without them")
        if nonlinear:
            self.warn(f"joint{'s' if len(nonlinear) > 1 else ''} {_listed(nonlinear)}", "nonlinear damping (dampingpoly): left out")
        if massless:
            self.warn(f"bod{'ies' if len(massless) > 1 else 'y'} {_listed([repr(n) for n in massless])}",
                      "no mass on a moving joint: taken as massless")
        provenance = self.provenance(root, floating_body, moving, locked_at, tips, tip_names)
        try:
            return self.finished(Robot(
            name=self.model_name(),
            links=tuple(robot_links),
            gravity=tuple(_sympy(gravity)),
            tool=_sympy(tool),
            convention="mjcf",
            source=f"MJCF {self.filename}, " + (f"chain {self.bodies[root]} -> {', '.join(tip_names)}" if tips else f"every joint below {self.bodies[root]}"),
            mimic=mimic,
            frames=frames,
            tool_link=tool_link,
            tool_name=tool_name if tool_name != "tool" else "",
            provenance=provenance,
            loops=robot_loops,
            ), floating_body, base_part)
        except ModelError as exc:  # the model's own checks (loops with mimic joints, ...), named by the file
            raise ModelError(f"{self.filename}: {exc.where}", exc.problem) from None

    def finished(self, robot: Robot, floating_body: int | None, base_part: "_Part") -> Robot:
        """`robot`, on the free-flyer of `floating_body` (its joint named as in the file) if there is one."""
        m = self.m
        if floating_body is None:
            return robot
        mass, com, inertia = base_part.about_com()
        floated = robot.floating_base(self.bodies[floating_body], sp.Float(mass) if mass else 0, tuple(_sympy(com)),
                                      _sympy_inertia(inertia, float(np.max(np.abs(inertia))) if inertia.any() else 1.0),
                                      gravity=tuple(_sympy(self.gravity())))
        free_joint = [j for j in self.body_joints(floating_body) if m.jnt_type[j] == _FREE]
        name = self.joints[free_joint[0]] if free_joint else "root_joint"
        links = (floated.links[0].replace(joint_name=name),) + floated.links[1:]
        return floated.replace(links=links)

    def drive(self, j: int) -> tuple[float, float, float]:
        """(Jm, G, b) of hinge or slide joint `j`: the rotor inertia G^2 Jm = dof armature + sum of
        gear^2 armature of the actuators on the joint, and the viscous friction b = dof damping + sum of
        gear^2 damping (MuJoCo reflects actuator armature and damping through the gear); a single
        actuator's gear is kept as G, else G = 1."""
        m = self.m
        dof = int(m.jnt_dofadr[j])
        armature, damping = float(m.dof_armature[dof]), float(m.dof_damping[dof])
        drives = [(float(m.actuator_gear[a][0]), float(getattr(m, "actuator_armature", np.zeros(m.nu))[a]),
                   float(getattr(m, "actuator_damping", np.zeros(m.nu))[a]))
                  for a in range(m.nu) if m.actuator_trntype[a] == 0 and m.actuator_trnid[a][0] == j]
        reflected = sum(g * g * jm for g, jm, _ in drives)
        damping += sum(g * g * b for g, _, b in drives)
        if self.disabled("DAMPER"):
            damping = 0.0
        motors = [(g, jm) for g, jm, _ in drives if jm]
        if len(motors) == 1 and not armature and motors[0][0]:
            return motors[0][1], motors[0][0], damping
        return armature + reflected, 1.0, damping

    def disabled(self, flag: str) -> bool:
        """Whether `<option><flag>` switches `flag` (mjDSBL_<flag>: GRAVITY, DAMPER, ...) off."""
        bit = getattr(_mujoco().mjtDisableBit, f"mjDSBL_{flag}", None)
        return bit is not None and bool(int(self.m.opt.disableflags) & int(bit))

    def gravity(self) -> np.ndarray:
        """`opt.gravity` in the world frame, zero if `<flag gravity="disable"/>`."""
        return np.zeros(3) if self.disabled("GRAVITY") else np.asarray(self.m.opt.gravity, float)

    def model_name(self) -> str:
        """`<mujoco model=...>`, else the file's name without its extension."""
        names = self.m.names
        return names[:names.index(b"\0")].decode("utf-8", "replace") or os.path.splitext(self.filename)[0]

    def loop(self, spec, link_of, pose) -> Loop | None:
        """A connect or weld equality as a `Loop` between the links its bodies (or sites) are on."""
        m = self.m
        name, kind, a, b, data, objtype = spec
        if objtype == 6:  # mjOBJ_SITE
            ends = [(int(m.site_bodyid[s]), _pose(m.site_pos[s], m.site_quat[s])) for s in (a, b)]
        else:
            if kind == 0:  # connect: anchor in body1, and in body2 (the compiler's, at qpos0)
                ends = [(a, _translation(data[0:3])), (b, _translation(data[3:6]))]
            else:  # weld: body2's frame at relpose in body1, the weld point at anchor in body2
                anchor = _translation(data[0:3])
                ends = [(a, _pose(data[3:6], data[6:10]) @ anchor), (b, anchor)]
        if any(body not in link_of for body, _ in ends):
            self.warn(f"equality {name!r}", "joins a body that is left out: left out")
            return None
        (a_body, a_at), (b_body, b_at) = ends
        la, lb = link_of[a_body], link_of[b_body]
        if la == lb:
            self.warn(f"equality {name!r}", "joins two bodies fixed to each other: left out")
            return None
        if la < 0:  # the loop's first frame must be on a link
            (la, a_body, a_at), (lb, b_body, b_at) = (lb, b_body, b_at), (la, a_body, a_at)
        return Loop(name, "point" if kind == 0 else "weld", la, lb, _sympy(pose[a_body] @ a_at), _sympy(pose[b_body] @ b_at))

    def provenance(self, root, floating_body, moving, locked_at, tips, tip_names) -> tuple:
        m = self.m
        locked = [self.joints[j] + (f" (at qpos0 {locked_at[j]:+g}: a joint equality)" if locked_at.get(j) else "")
                  for j in range(m.njnt) if j not in moving and m.jnt_type[j] != _FREE and int(m.jnt_bodyid[j]) in self.subtree(root)]
        lines = [("model", "MJCF, compiled by MuJoCo (defaults, classes, includes and angles resolved)")]
        if floating_body is not None:
            lines.append(("base", f"{self.bodies[floating_body]}, floating (free-flyer q = (p, quaternion x y z w), "
                                  "v = (v, w) in the body frame; MuJoCo's qvel has v in the world frame)"))
        if locked:
            lines.append(("joints locked", ", ".join(locked) + " (the others at qpos0)"))
        actuators = []
        for a in range(m.nu):
            name = _name(m, "actuator", a) or f"actuator{a}"
            target = int(m.actuator_trnid[a][0])
            where = self.joints[target] if m.actuator_trntype[a] in (0, 1) and target >= 0 else "(not a joint)"
            low, high = m.actuator_ctrlrange[a]
            limited = f", ctrlrange [{low:g}, {high:g}]" if m.actuator_ctrllimited[a] else ""
            actuators.append(f"{name} on {where}, gear {m.actuator_gear[a][0]:g}{limited}")
        if actuators:
            lines.append(("actuators", "; ".join(actuators)))
        left_out = []
        if m.ntendon:
            left_out.append(f"{m.ntendon} tendon{'s' if m.ntendon > 1 else ''}")
            self.warn("", f"{m.ntendon} tendon{'s' if m.ntendon > 1 else ''}: left out, the dynamics are of the model without them")
        nflex = int(getattr(m, "nflex", 0))
        if nflex:
            left_out.append(f"{nflex} flex{'es' if nflex > 1 else ''}")
            self.warn("", f"{nflex} flex{'es' if nflex > 1 else ''}: left out, the dynamics are of the model without them")
        gravcomp = [self.bodies[b] for b in self.subtree(root) if getattr(m, "body_gravcomp", np.zeros(m.nbody))[b]]
        if gravcomp:
            left_out.append("gravity compensation")
            self.warn(f"bod{'ies' if len(gravcomp) > 1 else 'y'} {_listed(gravcomp)}",
                      "gravity compensation (gravcomp): left out, G is the full gravity")
        if left_out:
            lines.append(("left out", ", ".join(left_out)))
        return tuple(lines)


def _number(x: float):
    return sp.Integer(int(x)) if float(x).is_integer() else sp.Float(float(x))


def _angle(x: float):
    """An angle, exact if within `EXACT` of a multiple of pi/2 (MuJoCo's `ref` in degrees, converted)."""
    turns = round(float(x) / (np.pi / 2))
    return sp.pi * sp.Rational(turns, 2) if abs(x - turns * np.pi / 2) < EXACT else sp.Float(float(x))


def _data(m):
    mujoco = _mujoco()
    data = mujoco.MjData(m)
    with captured_warnings():
        mujoco.mj_kinematics(m, data)
    return data
