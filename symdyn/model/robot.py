"""The robot description: links, joints, inertial, friction and rotor data (immutable).

A robot is a tree of links, each with a parent index (-1 for the base) and a joint that moves it
relative to its parent. Link i carries a joint frame {i}; its placement in the parent's joint frame
is

    ^{p}_{i}T(q_i) = X_tree_i * Motion_i(q_i + offset_i)

where `Motion` is a rotation about (revolute) or a translation along (prismatic) `axis`, written
in {i}. The axis is normally a unit vector; a longer one scales the joint variable, as a screw axis
with |w| != 1 does in the Modern Robotics library (rotation by |w| q about w / |w|). The inertial data (mass, centre of mass, inertia about the centre of mass) are kept in
the frame they were published in, placed in {i} by the constant transform `X_body` (identity for
modified DH and screw axes; the distal DH frame for standard DH), so that
`with_symbolic_inertia` can give them their textbook names.

Named frames (`Frame`) are fixed to links: the tool frame (`Robot.tool`, on the last link or on
`Robot.tool_link`) and any others in `Robot.frames` (a tree's further tips). The tool frame is
"tool" inside symdyn (`frame("tool")`); the exports publish it under `Robot.tool_name` when the
source names it (a URDF's tip link), `Robot.tip_names`.

Mimic joints (`Mimic`, in `Robot.mimic`) follow another link's joint, q_f = multiplier q_l + offset
(a gripper's second finger). The independent joints are the robot's coordinates (`coordinates`,
`dof`); `links` keeps every moving link. `unconstrained()` is the same robot with every joint free,
which the recursions run on; `mimic_map()` gives q_links = G q + b (and qd_links = G qd: on a
floating base, G of q and G of qd differ in the free-flyer's block, 7 and 6 coordinates).

Every parameter may be a Python number, a SymPy number or a SymPy expression; `with_symbolic_inertia`
makes its symbols through `symdyn.model.parameters`. The model is data: it imports no builder, reader or
algorithm.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Iterable

import sympy as sp

from . import joints, parameters
from .inertia import parallel_axis
from ..programs.matrix import Matrix
from .joints import JOINT_TYPES, PRISMATIC, REVOLUTE, axis_norm  # noqa: F401 - the joint type names, re-exported

__all__ = [
    "ModelError",
    "ModelWarning",
    "Undefined",
    "Mimic",
    "Loop",
    "LOOP_TYPES",
    "Link",
    "Frame",
    "Payload",
    "Robot",
    "to_sympy",
    "inertia_matrix",
    "check_inertia",
    "NONPHYSICAL_HINT",
    "joint_model",
]


class ModelError(ValueError):
    """A robot description that cannot be used; `where` names the element, `problem` the fault."""

    def __init__(self, where: str, problem: str):
        self.where = where
        self.problem = problem
        super().__init__(f"{where}: {problem}" if where else problem)


class ModelWarning(UserWarning):
    """A description that is used, but not as written (a link without inertial data taken as
    massless); `where` and `problem` as in `ModelError`. The command line prints one line per
    warning, and refuses with `--strict`."""

    def __init__(self, where: str, problem: str):
        self.where = where
        self.problem = problem
        super().__init__(f"{where}: {problem}" if where else problem)


class Undefined(ModelError):
    """A term that this model does not have, known when the term is built (forward dynamics when a
    joint moves no mass: M(q) is singular everywhere). The exporters leave such terms out."""


def to_sympy(value, where: str = ""):
    """A parameter as a SymPy object: ints stay Integers, floats become Floats, expressions pass."""
    if isinstance(value, sp.Basic):
        return value
    if isinstance(value, bool):
        raise ModelError(where, f"expected a number, got {value!r}")
    if isinstance(value, int):
        return sp.Integer(value)
    if isinstance(value, float):
        if value != value or value in (float("inf"), float("-inf")):
            raise ModelError(where, f"expected a finite number, got {value!r}")
        return sp.Float(value)
    try:
        import fractions

        if isinstance(value, fractions.Fraction):
            return sp.Rational(value.numerator, value.denominator)
    except ImportError:  # pragma: no cover
        pass
    if hasattr(value, "item"):  # numpy scalar
        return to_sympy(value.item(), where)
    raise ModelError(where, f"expected a number or a SymPy expression, got {value!r}")


def _vector(values, n: int, where: str) -> sp.ImmutableMatrix:
    values = list(values)
    if len(values) != n:
        raise ModelError(where, f"expected {n} values, got {len(values)}")
    return sp.ImmutableMatrix([to_sympy(v, where) for v in values])


def _shape(value) -> tuple:
    """The shape of nested sequences or an array, () for anything else."""
    import numpy as np

    try:
        return np.shape(np.asarray(value, dtype=object)) if not isinstance(value, (str, bytes)) else ()
    except (TypeError, ValueError):
        return ()


def inertia_matrix(Ixx, Iyy, Izz, Ixy=0, Iyz=0, Ixz=0) -> sp.ImmutableMatrix:
    """The symmetric 3x3 inertia tensor from its six entries (order of Corke's toolbox)."""
    return sp.ImmutableMatrix([[Ixx, Ixy, Ixz], [Ixy, Iyy, Iyz], [Ixz, Iyz, Izz]])


NONPHYSICAL_HINT = "load it as given with --allow-nonphysical (Python: allow_nonphysical=True)"


def check_inertia(mass, inertia: sp.Matrix, where: str, tolerance: float = 1e-9, triangle: bool = True,
                  allow_nonphysical: bool = False, strict: bool = False) -> None:
    """Reject a non-physical rigid body: negative mass, a tensor that is not symmetric positive
    semi-definite, or (with `triangle`) principal moments that violate the triangle inequality
    I1 + I2 >= I3. Symbolic entries are not checked. Links check without `triangle`: published
    models lump rotor inertia into one moment (the PUMA's link 1); the readers of user files check
    with it, and with `allow_nonphysical` a triangle violation is one `ModelWarning` (the tensor
    is used as given, as Pinocchio does), which `strict` refuses; the other faults stay errors."""
    if mass.is_number and float(mass) < 0:
        raise ModelError(where, f"negative mass {float(mass)!r}")  # as the file wrote it, not SymPy's 15 digits
    if not all(e.is_number for e in inertia):
        return
    import numpy as np

    I = np.array(inertia.evalf(), dtype=float)
    if not np.allclose(I, I.T):
        raise ModelError(where, "inertia tensor is not symmetric")
    moments = np.linalg.eigvalsh(I)
    scale = max(1.0, float(np.max(np.abs(moments))))
    if moments[0] < -tolerance * scale:
        raise ModelError(where, f"inertia tensor is not positive semi-definite (principal moments {moments.tolist()})")
    a, b, c = sorted(moments)
    if triangle and a + b < c - tolerance * scale:
        problem = f"principal moments {a:g}, {b:g}, {c:g} violate the triangle inequality"
        if not allow_nonphysical:
            raise ModelError(where, f"{problem}; {NONPHYSICAL_HINT}")
        if strict:
            raise ModelError(where, f"{problem}: refused by --strict (without it, --allow-nonphysical loads it as given)")
        import warnings

        warnings.warn(ModelWarning(where, f"{problem}: loaded as given"), stacklevel=3)


def joint_model(joint: str, where: str) -> joints.JointModel:
    """The joint model of a joint type name; an unknown name is a `ModelError` at `where`."""
    if joint not in JOINT_TYPES:
        raise ModelError(where, f"unknown joint type {joint!r} (expected one of {', '.join(JOINT_TYPES)})")
    return joints.model(joint)


@dataclass(frozen=True)
class Link:
    """One link and the joint that moves it (see the module docstring for the frames)."""

    name: str
    parent: int
    joint: str = REVOLUTE
    joint_name: str = ""
    X_tree: sp.ImmutableMatrix = field(default_factory=lambda: sp.ImmutableMatrix(sp.eye(4)))
    axis: sp.ImmutableMatrix = field(default_factory=lambda: sp.ImmutableMatrix([0, 0, 1]))
    offset: sp.Expr = sp.Integer(0)
    mass: sp.Expr = sp.Integer(0)
    com: sp.ImmutableMatrix = field(default_factory=lambda: sp.ImmutableMatrix([0, 0, 0]))
    inertia: sp.ImmutableMatrix = field(default_factory=lambda: sp.ImmutableMatrix(sp.zeros(3)))
    X_body: sp.ImmutableMatrix = field(default_factory=lambda: sp.ImmutableMatrix(sp.eye(4)))
    viscous: sp.Expr = sp.Integer(0)
    coulomb_pos: sp.Expr = sp.Integer(0)
    coulomb_neg: sp.Expr = sp.Integer(0)
    motor_inertia: sp.Expr = sp.Integer(0)
    gear_ratio: sp.Expr = sp.Integer(1)
    limits: tuple = ()
    axis2: sp.ImmutableMatrix = field(default_factory=lambda: sp.ImmutableMatrix([0, 1, 0]))  # a universal joint's second axis
    pitch: sp.Expr = sp.Integer(0)  # a helical joint's translation per radian
    actuated: bool = True  # a motor drives the joint (a closed chain's passive joints: False)
    # an elastic joint (Spong 1987): a spring of `stiffness` (and `spring_damping`) between the link and
    # its motor, whose angle theta is a state of its own (`symdyn.algorithms.elastic`)
    elastic: bool = False
    stiffness: sp.Expr = sp.Integer(0)
    spring_damping: sp.Expr = sp.Integer(0)
    # an elastic joint's rotor as a body on the parent link, turning at thetad (Spong's model with the
    # rotor's kinetic coupling), of mass `rotor_mass`
    rotor_coupling: bool = False
    rotor_mass: sp.Expr = sp.Integer(0)

    def __post_init__(self):
        where = f"link {self.name!r}"
        joint_model(self.joint, where)
        conv = object.__setattr__
        conv(self, "X_tree", sp.ImmutableMatrix(self.X_tree))
        conv(self, "X_body", sp.ImmutableMatrix(self.X_body))
        conv(self, "axis", _vector(self.axis, 3, where + " axis"))
        conv(self, "axis2", _vector(self.axis2, 3, where + " second axis"))
        conv(self, "com", _vector(self.com, 3, where + " centre of mass"))
        inertia = self.inertia
        if not isinstance(inertia, (sp.MatrixBase, Matrix)):
            values = [to_sympy(v, where + " inertia") for v in inertia]
            if len(values) != 6:
                raise ModelError(where, "inertia needs six entries (Ixx, Iyy, Izz, Ixy, Iyz, Ixz)")
            inertia = inertia_matrix(*values)
        conv(self, "inertia", sp.ImmutableMatrix(inertia))
        for name in ("offset", "mass", "viscous", "coulomb_pos", "coulomb_neg", "motor_inertia", "gear_ratio", "pitch",
                     "stiffness", "spring_damping", "rotor_mass"):
            conv(self, name, to_sympy(getattr(self, name), f"{where} {name}"))
        if all(a == 0 for a in self.axis):
            raise ModelError(where, "joint axis is the zero vector")
        model = self.joint_model
        if model.two_axes:
            cross = sp.Matrix(self.axis).cross(sp.Matrix(self.axis2))
            if all(sp.simplify(c) == 0 for c in cross):
                raise ModelError(where, f"the {self.joint} joint's two axes are parallel")
        if self.joint == "planar" and sum(1 for a in self.axis if a != 0) != 1:
            raise ModelError(where, "a planar joint's axis (the plane's normal) must be a coordinate axis of its frame")
        if model.nq > 1 and self.offset != 0:
            raise ModelError(where, f"a {self.joint} joint takes no offset")
        check_inertia(self.mass, self.inertia, where, triangle=False)
        if self.elastic:
            if model.nv != 1:
                raise ModelError(where, f"a {self.joint} joint cannot be elastic (one-coordinate joints can)")
            if self.stiffness.is_number and not float(self.stiffness) > 0:
                raise ModelError(where, f"an elastic joint needs a positive stiffness, got {sp.sstr(self.stiffness)}")
            if self.spring_damping.is_number and float(self.spring_damping) < 0:
                raise ModelError(where, f"negative spring damping {sp.sstr(self.spring_damping)}")
        elif not (self.stiffness.is_zero and self.spring_damping.is_zero):
            raise ModelError(where, "stiffness and spring damping belong to elastic joints (elastic = true)")
        if (self.rotor_coupling or not self.rotor_mass.is_zero) and not self.elastic:
            raise ModelError(where, "a coupled rotor belongs to an elastic joint (a rigid joint's: Robot.with_exact_rotors)")
        if self.rotor_mass.is_number and float(self.rotor_mass) < 0:
            raise ModelError(where, f"negative rotor mass {sp.sstr(self.rotor_mass)}")

    @property
    def joint_model(self) -> joints.JointModel:
        """The model of the joint type (`symdyn.model.joints`)."""
        return joints.model(self.joint)

    def replace(self, **changes) -> "Link":
        return dataclasses.replace(self, **changes)


TOOL = "tool"  # the name of the frame `Robot.tool`


@dataclass(frozen=True)
class Frame:
    """A named frame fixed to link `link` (an index into `robot.links`): its `pose` in the link's
    joint frame."""

    name: str
    link: int
    pose: sp.ImmutableMatrix = field(default_factory=lambda: sp.ImmutableMatrix(sp.eye(4)))

    def __post_init__(self):
        pose = sp.ImmutableMatrix(self.pose)
        if pose.shape != (4, 4):
            raise ModelError(f"frame {self.name!r}", f"the pose must be a 4x4 transform, got shape {pose.shape}")
        object.__setattr__(self, "pose", pose)


@dataclass(frozen=True)
class Mimic:
    """The joint of link `joint` follows the joint of link `leader` (indices into `Robot.links`):
    q_joint = multiplier q_leader + offset (URDF `<mimic>`). The leader is independent."""

    joint: int
    leader: int
    multiplier: sp.Expr = sp.Integer(1)
    offset: sp.Expr = sp.Integer(0)

    def __post_init__(self):
        where = f"mimic joint {self.joint}"
        object.__setattr__(self, "multiplier", to_sympy(self.multiplier, where))
        object.__setattr__(self, "offset", to_sympy(self.offset, where))


@dataclass(frozen=True)
class Payload:
    """A rigid body held by the frame `frame` (the tool by default): its mass m, first moment
    h = m c and inertia J about the frame's origin, in the frame (the barycentric parameters the
    dynamics are linear in, Khalil & Dombre 14.2). `Robot.with_payload` makes one from a centre of
    mass and an inertia about it, or from ten symbols (`symdyn.model.parameters.payload`)."""

    frame: str = "tool"
    mass: sp.Expr = sp.Integer(0)
    first_moment: sp.ImmutableMatrix = field(default_factory=lambda: sp.ImmutableMatrix([0, 0, 0]))
    inertia: sp.ImmutableMatrix = field(default_factory=lambda: sp.ImmutableMatrix(sp.zeros(3)))

    def __post_init__(self):
        where = f"payload on frame {self.frame!r}"
        object.__setattr__(self, "mass", to_sympy(self.mass, where + " mass"))
        object.__setattr__(self, "first_moment", _vector(self.first_moment, 3, where + " first moment"))
        inertia = sp.ImmutableMatrix(self.inertia)
        if inertia.shape != (3, 3) or inertia != inertia.T:
            raise ModelError(where, "the inertia must be a symmetric 3x3 matrix")
        object.__setattr__(self, "inertia", inertia)

    def symbols(self) -> set:
        return set(self.mass.free_symbols) | set(self.first_moment.free_symbols) | set(self.inertia.free_symbols)

    def substitute(self, sub) -> "Payload":
        return dataclasses.replace(self, mass=sub(self.mass), first_moment=sub(self.first_moment), inertia=sub(self.inertia))


#: the loop types and their numbers of equations (`Loop`)
LOOP_TYPES = {"point": 3, "revolute": 5, "weld": 6}


@dataclass(frozen=True)
class Loop:
    """A closed kinematic loop: the frame at `a_pose` on link `a` (an index into `Robot.links`) is
    held to the frame at `b_pose` on link `b` (-1: the base) by a ball joint (`type` "point": their
    origins coincide, 3 equations), a hinge ("revolute": and `axis`, the same in both frames, stays
    aligned, 5) or a weld ("weld": the frames coincide, 6). The joints of the tree are the
    spanning tree; the loop adds phi(q) = 0 (`symdyn.algorithms.loops`)."""

    name: str
    type: str
    a: int
    b: int
    a_pose: sp.ImmutableMatrix = field(default_factory=lambda: sp.ImmutableMatrix(sp.eye(4)))
    b_pose: sp.ImmutableMatrix = field(default_factory=lambda: sp.ImmutableMatrix(sp.eye(4)))
    axis: sp.ImmutableMatrix = field(default_factory=lambda: sp.ImmutableMatrix([0, 0, 1]))

    def __post_init__(self):
        where = f"loop {self.name!r}"
        if self.type not in LOOP_TYPES:
            raise ModelError(where, f"unknown loop type {self.type!r} (expected one of {', '.join(LOOP_TYPES)})")
        for key in ("a_pose", "b_pose"):
            pose = sp.ImmutableMatrix(getattr(self, key))
            if pose.shape != (4, 4):
                raise ModelError(where, f"{key} must be a 4x4 transform, got shape {pose.shape}")
            object.__setattr__(self, key, pose)
        object.__setattr__(self, "axis", _vector(self.axis, 3, where + " axis"))
        if all(x == 0 for x in self.axis):
            raise ModelError(where, "the hinge axis is the zero vector")
        if self.a == self.b:
            raise ModelError(where, "closes between a link and itself")

    @property
    def size(self) -> int:
        """The number of its equations."""
        return LOOP_TYPES[self.type]


@dataclass(frozen=True)
class Robot:
    """A robot: links in topological order (parents first), gravity in the base frame, named frames.

    `tool` is the pose of the tool frame in the joint frame of link `tool_index` (`tool_link`,
    default the last link; a tree's first tip). `frames` are further named frames on any links
    (`frame(name)` finds either; a tree's further tips). Each of the `tips` (the tool, then
    `frames`) takes a tip wrench, given in its frame and acting on its link. `convention`
    and `table` record where the kinematics came from ("dh", "mdh", "poe", "urdf"). `mimic` lists
    the joints that follow others; the robot's coordinates are the other joints.
    """

    name: str
    links: tuple[Link, ...]
    gravity: sp.ImmutableMatrix = field(default_factory=lambda: sp.ImmutableMatrix([0, 0, sp.Float(-9.81)]))
    tool: sp.ImmutableMatrix = field(default_factory=lambda: sp.ImmutableMatrix(sp.eye(4)))
    convention: str = ""
    table: tuple = ()
    source: str = ""
    frames: tuple[Frame, ...] = ()
    parameter_order: tuple[sp.Symbol, ...] = ()  # the free parameters in the order their author declared them
    mimic: tuple[Mimic, ...] = ()
    # how the reader made the model, as (what, how) lines `symdyn show` prints: ("tool frame", "tool0 (--tip)"),
    # ("links merged", ...), ("joints locked", ...); provenance only, like `source`
    provenance: tuple[tuple[str, str], ...] = ()
    tool_link: int | None = None  # the link the tool frame is on (None: the last; a tree's first tip)
    tool_name: str = ""  # the source's name of the tool frame (a URDF's tip link), published in `tip_names`; "" for "tool"
    loops: tuple[Loop, ...] = ()  # closed loops on the tree of links (its spanning tree)
    payload: Payload | None = None  # a body held by a named frame (`with_payload`)
    # the drives' coupling K (q_motor = diag(G) K q) over `drive_coordinates`; None: K = 1, one motor per joint
    transmission: sp.ImmutableMatrix | None = None

    def __post_init__(self):
        conv = object.__setattr__
        conv(self, "parameter_order", tuple(sp.Symbol(s, real=True) if isinstance(s, str) else s for s in self.parameter_order))
        conv(self, "links", tuple(self.links))
        conv(self, "mimic", tuple(self.mimic))
        conv(self, "provenance", tuple((str(k), str(v)) for k, v in self.provenance))
        conv(self, "gravity", _vector(self.gravity, 3, f"robot {self.name!r} gravity"))
        conv(self, "tool", sp.ImmutableMatrix(self.tool))
        conv(self, "frames", tuple(self.frames))
        if not self.links:
            raise ModelError(f"robot {self.name!r}", "has no moving links")
        for i, link in enumerate(self.links):
            if not -1 <= link.parent < i:
                raise ModelError(f"link {link.name!r}", f"parent index {link.parent} must precede it")
        if self.tool_link is not None and not 0 <= self.tool_link < len(self.links):
            raise ModelError(f"robot {self.name!r}", f"tool link index {self.tool_link} is not one of the {len(self.links)} links")
        if not isinstance(self.tool_name, str):
            raise ModelError(f"robot {self.name!r}", f"the tool frame's name must be a string, got {self.tool_name!r}")
        names = [TOOL] + ([self.tool_name] if self.tool_name else [])
        for frame in self.frames:
            if not isinstance(frame, Frame):
                raise ModelError(f"robot {self.name!r}", f"frames holds {frame!r}, not a Frame")
            if frame.name in names:
                raise ModelError(f"frame {frame.name!r}", "the name is taken" + (" by the tool frame" if frame.name == TOOL else ""))
            if not 0 <= frame.link < len(self.links):
                raise ModelError(f"frame {frame.name!r}", f"link index {frame.link} is not one of the {len(self.links)} links")
            names.append(frame.name)
        followers = set()
        for m in self.mimic:
            if not isinstance(m, Mimic):
                raise ModelError(f"robot {self.name!r}", f"mimic holds {m!r}, not a Mimic")
            where = f"link {self.links[m.joint].name!r}" if 0 <= m.joint < len(self.links) else f"robot {self.name!r}"
            if not (0 <= m.joint < len(self.links) and 0 <= m.leader < len(self.links)):
                raise ModelError(where, f"mimic indices {m.joint}, {m.leader} are not both links of the {len(self.links)}")
            if m.joint == m.leader or m.joint in followers:
                raise ModelError(where, "its joint follows itself or two leaders")
            followers.add(m.joint)
        for i, link in enumerate(self.links):
            if i > 0 and link.parent < 0 and self.floating:
                raise ModelError(f"link {link.name!r}", "a floating base must be the only root: its parent index is -1")
        for m in self.mimic:
            for k in (m.joint, m.leader):
                if self.links[k].joint_model.nv != 1:
                    raise ModelError(f"link {self.links[m.joint].name!r}",
                                     f"a {self.links[k].joint} joint can neither mimic nor be mimicked")
        conv(self, "loops", tuple(self.loops))
        for loop in self.loops:
            if not isinstance(loop, Loop):
                raise ModelError(f"robot {self.name!r}", f"loops holds {loop!r}, not a Loop")
            if not (0 <= loop.a < len(self.links) and -1 <= loop.b < len(self.links)):
                raise ModelError(f"loop {loop.name!r}", f"link indices {loop.a}, {loop.b} are not links of the {len(self.links)} (or -1, the base)")
        if self.loops and self.mimic:
            raise ModelError(f"robot {self.name!r}", "closed loops and mimic joints together are not supported")
        if any(m.leader in followers for m in self.mimic):
            raise ModelError(f"robot {self.name!r}", "a mimic joint's leader must be independent (resolve mimic chains first)")
        if len(followers) == len(self.links):
            raise ModelError(f"robot {self.name!r}", "has no independent joints")
        if self.transmission is not None:
            self._check_transmission()
        if any(link.elastic for link in self.links):
            for what, present in (("mimic joints", self.mimic), ("closed loops", self.loops),
                                  ("a coupled transmission", self.transmission is not None)):
                if present:
                    raise ModelError(f"robot {self.name!r}", f"elastic joints and {what} together are not supported")
        if self.payload is not None:
            if not isinstance(self.payload, Payload):
                raise ModelError(f"robot {self.name!r}", f"payload is {self.payload!r}, not a Payload")
            if self.payload.frame not in [f.name for f in self.named_frames]:
                raise ModelError(f"payload on frame {self.payload.frame!r}",
                                 f"the robot has no such frame (frames: {', '.join(f.name for f in self.named_frames)})")

    def _check_transmission(self) -> None:
        where = f"robot {self.name!r} transmission"
        try:
            K = sp.ImmutableMatrix(self.transmission)
        except (TypeError, ValueError, sp.SympifyError) as exc:
            raise ModelError(where, f"the coupling must be a square matrix of numbers or expressions ({exc})") from None
        if self.mimic:
            raise ModelError(where, "a coupled transmission and mimic joints together are not supported")
        n = len(self.drive_coordinates())
        if K.shape != (n, n):
            raise ModelError(where, f"the coupling must be {n} x {n} (one row per motor, one column per one-coordinate "
                             f"joint), got {K.shape[0]} x {K.shape[1]}")
        K = K.applyfunc(lambda x: to_sympy(x, where))
        if all(x.is_number for x in K):
            import numpy as np

            values = np.array(K.evalf(), dtype=float)
            if not np.all(np.isfinite(values)):
                raise ModelError(where, "the coupling holds a value that is not finite")
            if np.linalg.matrix_rank(values) < n:
                raise ModelError(where, "the coupling matrix is singular: the motors must determine the joints")
        object.__setattr__(self, "transmission", K)

    def elastic_coordinates(self) -> tuple[int, ...]:
        """The indices in v of the elastic joints (`Link.elastic`), whose motor angles theta are
        states beside q (`symdyn.algorithms.elastic`)."""
        start = self.coordinate_index("v")
        return tuple(start[i] for i in self.coordinates if self.links[i].elastic)

    def drive_coordinates(self) -> tuple[int, ...]:
        """The indices in v of the joints that have a drive (a motor, rotor inertia, friction): the
        one-coordinate joints (a free-flyer's or a ball joint's coordinates have none); the rows
        and columns of `transmission`."""
        start = self.coordinate_index("v")
        return tuple(start[i] for i in self.coordinates if self.links[i].joint_model.nv == 1)

    def coupling(self) -> sp.Matrix | None:
        """K over all of v (`transmission` at the drives' coordinates, the identity elsewhere):
        motor velocities diag(G) K qd; None without a coupling (K = 1)."""
        if self.transmission is None:
            return None
        K = sp.eye(self.nv)
        drives = self.drive_coordinates()
        for r, i in enumerate(drives):
            for c, j in enumerate(drives):
                K[i, j] = self.transmission[r, c]
        return K

    def _repr_html_(self) -> str:
        """What Jupyter shows: the repr and the joint table (link, joint, type, parent, axis, mass,
        centre of mass), the names escaped; `symdyn show` prints every table."""
        import html

        head = ("i", "link", "joint", "type", "parent", "axis", "mass", "centre of mass")
        rows = [(i + 1, link.name, link.joint_name or link.name, link.joint, link.parent + 1 if link.parent >= 0 else "base",
                 tuple(link.axis), link.mass, tuple(link.com)) for i, link in enumerate(self.links)]

        def cell(value) -> str:
            text = f"({', '.join(sp.sstr(v) for v in value)})" if isinstance(value, tuple) else sp.sstr(value)
            return f"<td>{html.escape(text)}</td>"

        body = "".join("<tr>" + "".join(cell(v) for v in row) + "</tr>" for row in rows)
        return (f"<p>{html.escape(repr(self))}</p><table><thead><tr>{''.join(f'<th>{h}</th>' for h in head)}</tr>"
                f"</thead><tbody>{body}</tbody></table>")

    def __repr__(self) -> str:
        kinds = "".join(link.joint_model.letter for link in self.links)
        convention = f", {self.convention}" if self.convention else ""
        p = self.parameters()
        shown = ", ".join(s.name for s in p[:6]) + (", ..." if len(p) > 6 else "")
        params = f", {len(p)} parameters ({shown})" if p else ""
        return f"<Robot {self.name!r}: {self.dof} joints {kinds}{convention}{params}>"

    @property
    def dof(self) -> int:
        """The number of independent joints (the coordinates q): every link's joint less the mimic ones."""
        return len(self.links) - len(self.mimic)

    @property
    def floating(self) -> bool:
        """Whether the root link is a free body (`floating_base`): q and v then start with its 7 and 6
        free-flyer coordinates (`symdyn.model.joints.FreeFlyer`)."""
        return self.links[0].joint == joints.FLOATING

    @property
    def multi_dof(self) -> bool:
        """Whether a joint has other than one position and one velocity coordinate (a floating base,
        a ball joint, ...): q and v are then not one entry per link (`per_link`)."""
        return any(link.joint_model.nq != 1 or link.joint_model.nv != 1 for link in self.links)

    @property
    def nq(self) -> int:
        """The size of the configuration q: `dof` (where a floating base's free-flyer counts once),
        plus 6 with a floating base (its position and quaternion take 7)."""
        return sum(self.links[i].joint_model.nq for i in self.coordinates)

    @property
    def nv(self) -> int:
        """The size of the velocity v (qd) and of the acceleration and force vectors: `dof`, plus 5
        with a floating base (its linear and angular velocity take 6)."""
        return sum(self.links[i].joint_model.nv for i in self.coordinates)

    def v_index(self) -> tuple[int, ...]:
        """Per link, the index of its first velocity coordinate (the link index without a floating base)."""
        return self._index("nv")

    def _index(self, size: str) -> tuple[int, ...]:
        out, k = [], 0
        for link in self.links:
            out.append(k)
            k += getattr(link.joint_model, size)
        return tuple(out)

    @property
    def v_parents(self) -> tuple[int, ...]:
        """Per velocity coordinate, the one before it on the path to the base (-1 for none): the
        parents of the tree of `parents` with a free-flyer's six as a chain (M's sparsity)."""
        start = self.v_index()
        out = []
        for i, link in enumerate(self.links):
            p = link.parent
            out.append(start[p] + self.links[p].joint_model.nv - 1 if p >= 0 else -1)
            out += [start[i] + k for k in range(link.joint_model.nv - 1)]
        return tuple(out)

    def per_link(self, values, kind: str = "v") -> list:
        """A flat q (`kind` "q") or v vector as one entry per link: a number for a one-DOF joint, a
        list for one of several coordinates; a vector that is already per link comes back as it is."""
        values = list(values)
        if not self.multi_dof or len(values) == len(self.links):
            return values
        out, k = [], 0
        for link in self.links:
            size = link.joint_model.nq if kind == "q" else link.joint_model.nv
            out.append(values[k] if size == 1 else values[k:k + size])
            k += size
        return out

    def with_transmission(self, matrix) -> Robot:
        """This robot with its drives coupled by K = `matrix` (a row per motor, a column per
        one-coordinate joint, `drive_coordinates`; nested lists or a matrix, numbers or SymPy
        expressions): motor angles diag(G) K q, the rotors' K^T diag(G^2 J_m) K in M and the friction
        K^T f(K qd) (`symdyn.algorithms.friction`); None for one motor per joint."""
        return self.replace(transmission=None if matrix is None else sp.Matrix(matrix))

    def with_exact_rotors(self, joints=None, mass=None, transverse=None) -> Robot:
        """This robot with the rotors of `joints` (link indices or joint names; default: every
        one-coordinate joint with a rotor inertia) as bodies (Sciavicco & Siciliano 7.5, the motors'
        model; Spong's "exact" model without the elastic joint): a rotor is a link on the joint's
        parent, coaxial with the joint at its origin, spinning at G q (a mimic joint of the joint,
        multiplier the gear ratio G), of inertia J_m about its axis, `transverse` across it
        (default J_m / 2, a disc's) and mass `mass` (default 0; a mapping by joint name gives
        each its own). Its angular velocity w_parent + G qd a couples with the links' (the
        gyroscopic terms G J_m qd a.w_parent that the diagonal approximation G^2 J_m, today's
        default, leaves out); the joint's own rotor inertia moves to the body. Each rotor link is
        named after its joint (`<link>_rotor`) and placed right after its parent. An elastic
        joint's rotor turns at its motor's thetad instead: it is coupled (`Link.rotor_coupling`,
        `symdyn.algorithms.elastic`), as a body of the same shape."""
        if self.transmission is not None:
            raise ModelError(f"robot {self.name!r}", "exact rotors with a coupled transmission are not supported")
        names = {link.joint_name or link.name: i for i, link in enumerate(self.links)}
        followers = {m.joint for m in self.mimic}
        if joints is None:
            chosen = [i for i, link in enumerate(self.links) if link.joint_model.nv == 1 and not link.motor_inertia.is_zero
                      and i not in followers]
            if not chosen:
                raise ModelError(f"robot {self.name!r}", "no joint has a rotor inertia (motor_inertia) to make an exact rotor of")
        else:
            chosen = []
            for j in joints:
                if isinstance(j, str) and j not in names:
                    raise ModelError(f"robot {self.name!r}", f"no joint named {j!r} for an exact rotor")
                i = names[j] if isinstance(j, str) else int(j)
                if not (0 <= i < len(self.links)) or self.links[i].joint_model.nv != 1 or i in followers:
                    raise ModelError(f"robot {self.name!r}", f"joint {j!r} has no rotor (a one-coordinate, independent joint has)")
                chosen.append(i)
        elastic = [i for i in chosen if self.links[i].elastic]  # their rotors turn at thetad: `Link.rotor_coupling`
        if elastic and transverse is not None:
            raise ModelError(f"robot {self.name!r}", "an elastic joint's coupled rotor takes J_m / 2 across its axis")
        if any(link.elastic for link in self.links) and len(elastic) < len(chosen):
            raise ModelError(f"robot {self.name!r}", "exact rotors on rigid joints (mimic rotor links) of a robot with elastic "
                             "joints are not supported; take them on the elastic joints alone (joints=[...])")
        links = list(self.links)
        for i in elastic:  # a mass not given keeps the one the joint has (a file's rotor_mass)
            key = links[i].joint_name or links[i].name
            given = mass.get(key) if isinstance(mass, dict) else mass
            links[i] = links[i].replace(rotor_coupling=True, rotor_mass=links[i].rotor_mass if given is None else given)
        robot, rotors = self.replace(links=tuple(links))._with_rotor_links([i for i in chosen if i not in elastic], mass,
                                                                          transverse, mimic=True)
        bodies = [robot.links[k].name for k in rotors.values()] + [f"{self.links[i].name}'s motor (coupled)" for i in elastic]
        return robot.replace(provenance=self.provenance + (("rotors", f"exact, as bodies: {', '.join(bodies)}"),))

    def _with_rotor_links(self, chosen, mass=0, transverse=None, mimic: bool = True) -> tuple[Robot, dict[int, int]]:
        """(robot, rotors): this robot with a rotor link for each joint of `chosen` (link indices)
        on the joint's parent, coaxial with it at its origin, placed right after the parent (the
        subtrees stay contiguous), of inertia J_m about its axis, `transverse` (default J_m / 2)
        across it and mass `mass` (mappings by joint name give each its own); with `mimic` the
        rotor turns at G q (a mimic joint) and the joint's own rotor inertia moves to it, else its
        joint is a coordinate of its own (an elastic joint's motor angle, `symdyn.algorithms.elastic`).
        `rotors` maps each chosen link index to its rotor's new index."""
        rotors: dict[int, list] = {}  # by the parent's index: (joint link index, rotor link)
        for i in sorted(set(chosen)):
            link = self.links[i]
            key = link.joint_name or link.name
            given = mass.get(key) if isinstance(mass, dict) else mass
            m = to_sympy(0 if given is None else given, f"link {link.name!r} rotor mass")
            Jm = link.motor_inertia
            It = Jm / 2 if transverse is None else to_sympy(transverse.get(key, Jm / 2) if isinstance(transverse, dict) else transverse,
                                                             f"link {link.name!r} rotor inertia")
            a = sp.Matrix(link.axis) / axis_norm(link.axis)
            inertia = sp.ImmutableMatrix(It * (sp.eye(3) - a * a.T) + Jm * a * a.T)
            rotor = Link(f"{link.name}_rotor", link.parent, REVOLUTE, joint_name=f"{key}_rotor", X_tree=link.X_tree,
                         axis=tuple(link.axis), mass=m, inertia=inertia)
            rotors.setdefault(link.parent, []).append((i, rotor))
        order: list = [("rotor", r) for r in rotors.get(-1, [])]
        for i in range(len(self.links)):
            order.append(("link", i))
            order += [("rotor", r) for r in rotors.get(i, [])]
        new = {i: k for k, (kind, i) in enumerate(order) if kind == "link"}
        remap = lambda i: -1 if i < 0 else new[i]  # noqa: E731
        links, placed = [], {}
        followers = [dataclasses.replace(m, joint=new[m.joint], leader=new[m.leader]) for m in self.mimic]
        for k, (kind, item) in enumerate(order):
            if kind == "link":
                link = self.links[item]
                links.append(link.replace(parent=remap(link.parent),
                                          **({"motor_inertia": sp.Integer(0)} if mimic and item in set(chosen) else {})))
            else:
                i, rotor = item
                links.append(rotor.replace(parent=remap(rotor.parent)))
                placed[i] = k
                if mimic:
                    followers.append(Mimic(k, new[i], self.links[i].gear_ratio))
        robot = self.replace(links=tuple(links), mimic=tuple(followers), tool_link=new[self.tool_index],
                             frames=tuple(dataclasses.replace(f, link=new[f.link]) for f in self.frames),
                             loops=tuple(dataclasses.replace(c, a=remap(c.a), b=remap(c.b)) for c in self.loops))
        return robot, placed

    def floating_base(self, name: str = "base", mass=0, com=(0, 0, 0), inertia=None, gravity=None) -> Robot:
        """This robot on a free body called `name` (mass, centre of mass, inertia about it, in its
        frame), which becomes link 0 with a free-flyer joint (`symdyn.model.joints.FreeFlyer`); the links'
        parent -1 becomes the body, gravity is the world's (default: this robot's, now in the
        world frame the free-flyer is placed in)."""
        if self.floating:
            raise ModelError(f"robot {self.name!r}", "already has a floating base")
        base = Link(name, -1, joints.FLOATING, joint_name="root_joint", mass=mass, com=tuple(com),
                    inertia=sp.zeros(3) if inertia is None else inertia)
        links = (base,) + tuple(link.replace(parent=link.parent + 1) for link in self.links)
        frames = tuple(dataclasses.replace(f, link=f.link + 1) for f in self.frames)
        mimic = tuple(dataclasses.replace(m, joint=m.joint + 1, leader=m.leader + 1) for m in self.mimic)
        loops = tuple(dataclasses.replace(c, a=c.a + 1, b=c.b + 1) for c in self.loops)  # the base is now link 0
        return self.replace(links=links, frames=frames, mimic=mimic, loops=loops, gravity=self.gravity if gravity is None else gravity,
                            tool_link=None if self.tool_link is None else self.tool_link + 1)

    def without_floating_base(self) -> Robot:
        """The inverse of `floating_base`: the links on a fixed base (the free body's data dropped)."""
        if not self.floating:
            return self
        if any(f.link == 0 for f in self.frames) or self.tool_link == 0 or any(c.a == 0 for c in self.loops):
            raise ModelError(f"robot {self.name!r}", "a frame on the floating base has no place on a fixed one")
        links = tuple(link.replace(parent=link.parent - 1) for link in self.links[1:])
        frames = tuple(dataclasses.replace(f, link=f.link - 1) for f in self.frames)
        loops = tuple(dataclasses.replace(c, a=c.a - 1, b=max(c.b - 1, -1)) for c in self.loops)
        return self.replace(links=links, frames=frames, loops=loops, tool_link=None if self.tool_link is None else self.tool_link - 1)

    @property
    def coordinates(self) -> tuple[int, ...]:
        """The indices of the links whose joints are the coordinates q1..qn, in link order."""
        followers = {m.joint for m in self.mimic}
        return tuple(i for i in range(len(self.links)) if i not in followers)

    def passive_velocities(self) -> list[int]:
        """The indices in v of the passive joints' velocities (`Link.actuated` false: a closed
        chain's joints without a motor)."""
        start = self.coordinate_index("v")
        return [start[i] + k for i in self.coordinates if not self.links[i].actuated
                for k in range(self.links[i].joint_model.nv)]

    @property
    def coordinate_links(self) -> tuple[Link, ...]:
        """The links of the coordinates: their joint names name the inputs of every function."""
        return tuple(self.links[i] for i in self.coordinates)

    @property
    def joint_names(self) -> tuple[str, ...]:
        """The joints of the coordinates in order, named as the model file names them (verbatim: a
        URDF's `joint_0.0` stays so; `joint1`, ... where the source names none): the exports'
        `JOINTS` and the manifest's `joints`, to map by name onto Pinocchio's `model.names` or a ROS
        `JointState`. Identifiers (C enums, C++ constants) are these made valid."""
        return tuple(link.joint_name or f"joint{k + 1}" for k, link in enumerate(self.coordinate_links))

    def unconstrained(self) -> "Robot":
        """The robot with every joint free (no mimic joints): what the recursions run on."""
        return self.replace(mimic=()) if self.mimic else self

    def coordinate_index(self, kind: str = "q") -> dict[int, int]:
        """Per coordinate (a link index of `coordinates`), the index of its first entry in q (`kind`
        "q") or in qd ("v"): c3 = cos(q3) names the cosine of the coordinate at index 2 of q."""
        size, out, k = "nq" if kind == "q" else "nv", {}, 0
        for i in self.coordinates:
            out[i] = k
            k += getattr(self.links[i].joint_model, size)
        return out

    def mimic_map(self, kind: str = "q") -> tuple[sp.Matrix, sp.Matrix]:
        """(G, b) with q_links = G q + b (`kind` "q": G is nq of every link x nq) or qd_links = G qd
        (`kind` "v": nv of every link x nv, b zero). Without a floating base both are len(links) x
        dof; a floating base's seven (six) coordinates map to themselves, the quaternion untouched
        (a mimic joint and its leader have one coordinate each)."""
        if kind not in ("q", "v"):
            raise ValueError(f"kind must be 'q' or 'v', not {kind!r}")
        size = "nq" if kind == "q" else "nv"
        rows = self._index(size)
        column = self.coordinate_index(kind)
        G = sp.zeros(rows[-1] + getattr(self.links[-1].joint_model, size), getattr(self, size))
        b = sp.zeros(G.rows, 1)
        for i, c in column.items():
            for j in range(getattr(self.links[i].joint_model, size)):
                G[rows[i] + j, c + j] = 1
        for m in self.mimic:
            G[rows[m.joint], column[m.leader]] = m.multiplier
            if kind == "q":
                b[rows[m.joint]] = m.offset
        return G, b

    @property
    def tool_index(self) -> int:
        """The index of the link the tool frame is on."""
        return len(self.links) - 1 if self.tool_link is None else self.tool_link

    @property
    def parents(self) -> tuple[int, ...]:
        return tuple(link.parent for link in self.links)

    def is_chain(self) -> bool:
        return all(link.parent == i - 1 for i, link in enumerate(self.links))

    def replace(self, **changes) -> "Robot":
        return dataclasses.replace(self, **changes)

    # -- frames ------------------------------------------------------------------------------
    @property
    def named_frames(self) -> tuple[Frame, ...]:
        """The tool frame ("tool", on link `tool_index`) and then `frames`."""
        return (Frame(TOOL, self.tool_index, self.tool),) + self.frames

    @property
    def tips(self) -> tuple[Frame, ...]:
        """The frames a tip wrench acts on, in the order of f_tip (six entries each): the named
        frames, the tool first (a URDF tree's tips in `--tip` order, a legged robot's feet)."""
        return self.named_frames

    @property
    def tip_names(self) -> tuple[str, ...]:
        """The tips' names as the exports publish them (`TIPS`, the tip enum), in `tips` order: the
        tool frame's `tool_name` (a URDF's tip link, Pinocchio's frame name) or "tool", then the
        frames' names."""
        return (self.tool_name or TOOL,) + tuple(f.name for f in self.frames)

    def frame(self, name: str) -> Frame:
        """The frame called `name` ("tool" is `tool` on link `tool_index`)."""
        for frame in self.named_frames:
            if frame.name == name:
                return frame
        raise KeyError(f"robot {self.name!r} has no frame {name!r} (frames: {', '.join(f.name for f in self.named_frames)})")

    def with_frame(self, name: str, link: int | str, pose=None) -> "Robot":
        """This robot with one more named frame at `pose` (default: the origin) in the joint frame of
        `link`, an index into `links` or a link name."""
        if isinstance(link, str):
            matches = [i for i, l in enumerate(self.links) if l.name == link]
            if not matches:
                raise ModelError(f"frame {name!r}", f"no link named {link!r}")
            link = matches[0]
        frame = Frame(name, link) if pose is None else Frame(name, link, pose)
        return self.replace(frames=self.frames + (frame,))

    # -- symbols -----------------------------------------------------------------------------
    def joint_symbols(self) -> tuple[tuple[sp.Symbol, ...], tuple[sp.Symbol, ...], tuple[sp.Symbol, ...]]:
        """The symbols q1..qn, qd1..qdn, qdd1..qddn (q1..q_nq and qd1..qd_nv with a floating base)."""
        n = range(1, self.nv + 1)
        return (
            tuple(sp.Symbol(f"q{i}", real=True) for i in range(1, self.nq + 1)),
            tuple(sp.Symbol(f"qd{i}", real=True) for i in n),
            tuple(sp.Symbol(f"qdd{i}", real=True) for i in n),
        )

    def parameters(self) -> tuple[sp.Symbol, ...]:
        """The free symbols of the model (inertial, friction, length parameters), in the order of
        `parameter_order` (as a description file's `[parameters] symbols` declares them), then
        symdyn's own parameter symbols (`symdyn.model.parameters`) link by link: lengths, the standard
        parameters XX XY XZ YY YZ ZZ, MX MY MZ, m (or m, cx cy cz, Ixx ... about the centre of
        mass), then the drive parameters (Ia, Fv/fv, Fc/fc, Fo, Jm); then any others by name."""
        symbols: set[sp.Symbol] = set(self.gravity.free_symbols) | set(self.tool.free_symbols)
        for frame in self.frames:
            symbols |= frame.pose.free_symbols
        for loop in self.loops:
            symbols |= loop.a_pose.free_symbols | loop.b_pose.free_symbols
        if self.payload is not None:
            symbols |= self.payload.symbols()
        if self.transmission is not None:
            symbols |= self.transmission.free_symbols
        for link in self.links:
            for f in dataclasses.fields(link)[2:]:  # the fields themselves (astuple deep-copies them)
                value = getattr(link, f.name)
                if isinstance(value, sp.Basic):
                    symbols |= value.free_symbols
        for m in self.mimic:  # a gear ratio that an exact rotor follows
            symbols |= m.multiplier.free_symbols | m.offset.free_symbols
        declared = [s for s in self.parameter_order if s in symbols]
        return tuple(declared) + tuple(sorted(symbols - set(declared), key=_parameter_key))

    def with_symbolic_inertia(self, friction: bool = False, rotor: bool = False, about: str = "origin") -> "Robot":
        """All inertial parameters as symbols with textbook names, in the frame the data were
        published in: with `about="com"`, `m1`, `cx1`, `cy1`, `cz1` (centre of mass) and `Ixx1`,
        `Iyy1`, `Izz1`, `Ixy1`, `Iyz1`, `Ixz1` (inertia about it); with `about="origin"`, the
        barycentric parameters that the dynamics are linear in (Khalil & Dombre 14.2): `m1`, first
        moments `MX1`, `MY1`, `MZ1` and inertia about the frame origin `XX1`, `XY1`, `XZ1`, `YY1`,
        `YZ1`, `ZZ1`. With `friction`, also `fv1` (viscous) and `fc1` (Coulomb, symmetric); with
        `rotor`, `Jm1` (gear ratios keep their values)."""
        if about not in ("com", "origin"):
            raise ValueError(f"about must be 'com' or 'origin', not {about!r}")
        links = []
        for i, link in enumerate(self.links):
            m = parameters.mass(i)
            if about == "com":
                com = sp.Matrix(parameters.center_of_mass(i))
                inertia = inertia_matrix(*parameters.inertia_about_com(i))
            else:
                MS = sp.Matrix(parameters.first_moment(i))
                com = MS / m
                XX, XY, XZ, YY, YZ, ZZ = parameters.inertia_about_origin(i)
                inertia = parallel_axis(-1 / m, MS, inertia_matrix(XX, YY, ZZ, XY, YZ, XZ))  # J - m (c.c 1 - c c^T)
            changes = dict(mass=m, com=tuple(com), inertia=sp.ImmutableMatrix(inertia))
            if friction:
                fv, fc = parameters.friction(i)
                changes.update(viscous=fv, coulomb_pos=fc, coulomb_neg=-fc)
            if rotor:
                changes.update(motor_inertia=parameters.rotor_inertia(i))
            links.append(link.replace(**changes))
        return self.replace(links=tuple(links))

    def with_payload(self, mass=None, com=(0, 0, 0), inertia=None, frame: str = TOOL, symbolic: bool = False,
                     allow_nonphysical: bool = False) -> "Robot":
        """This robot holding a payload in frame `frame` (default the tool frame): `mass`, centre of
        mass `com` and inertia about it (Ixx, Iyy, Izz, Ixy, Iyz, Ixz, or a 3x3 matrix; default
        zero: a point mass), all in that frame, numbers or SymPy expressions; with `symbolic`, ten
        parameter symbols instead (`symdyn.model.parameters.payload`: mL, MXL, MYL, MZL, XXL, XYL,
        XZL, YYL, YZL, ZZL, the barycentric parameters about the frame's origin), which become
        inputs p of every function, so that one generated controller takes the payload at run
        time. The payload is a body fixed to the frame's link (Corke's `payload`); it replaces any
        earlier one, and mass 0 removes it. A non-physical inertia is an error (`check_inertia`;
        with `allow_nonphysical`, a triangle violation is a warning)."""
        where = f"payload on frame {frame!r}"  # an unknown frame is refused by the robot (`__post_init__`)
        if symbolic:
            if mass is not None:
                raise ValueError("a symbolic payload takes no mass, centre of mass or inertia")
            symbols = parameters.payload()
            J = symbols[4:]
            payload = Payload(frame, symbols[0], symbols[1:4],
                              sp.ImmutableMatrix([[J[0], J[1], J[2]], [J[1], J[3], J[4]], [J[2], J[4], J[5]]]))
            return self.replace(payload=payload)
        if mass is None:
            raise ValueError("with_payload needs a mass (or symbolic=True)")
        m = to_sympy(mass, where + " mass")
        c = _vector(com, 3, where + " centre of mass")
        if inertia is None:
            I_C = sp.zeros(3)
        elif isinstance(inertia, (sp.MatrixBase, Matrix)) or _shape(inertia) == (3, 3):  # a matrix (NumPy, nested lists)
            I_C = sp.Matrix(3, 3, [to_sympy(v, where + " inertia") for row in inertia for v in row]) \
                if not isinstance(inertia, (sp.MatrixBase, Matrix)) else sp.Matrix(inertia)
        else:
            values = [to_sympy(v, where + " inertia") for v in inertia]
            if len(values) != 6:
                raise ModelError(where, "inertia needs six entries (Ixx, Iyy, Izz, Ixy, Iyz, Ixz)")
            I_C = sp.Matrix(inertia_matrix(*values))
        check_inertia(m, I_C, where, allow_nonphysical=allow_nonphysical)
        if m.is_zero:
            return self.replace(payload=None)
        J = sp.Matrix(parallel_axis(m, c, I_C).applyfunc(sp.expand))
        return self.replace(payload=Payload(frame, m, tuple(m * x for x in c), sp.ImmutableMatrix(J)))

    def substitute(self, values: dict) -> "Robot":
        """Replace free parameters by values (a dict symbol-or-name -> value)."""
        table = {(sp.Symbol(k, real=True) if isinstance(k, str) else k): to_sympy(v, str(k)) for k, v in values.items()}

        def sub(x):
            return x.xreplace(table) if isinstance(x, sp.Basic) else x

        links = []
        for link in self.links:
            changes = {f.name: sub(getattr(link, f.name)) for f in dataclasses.fields(link) if isinstance(getattr(link, f.name), sp.Basic)}
            links.append(link.replace(**changes))
        frames = tuple(dataclasses.replace(f, pose=sub(f.pose)) for f in self.frames)
        loops = tuple(dataclasses.replace(c, a_pose=sub(c.a_pose), b_pose=sub(c.b_pose)) for c in self.loops)
        order: list[sp.Symbol] = []  # a renamed parameter keeps its declared place
        for s in self.parameter_order:
            order += [x for x in natural_sorted(sp.sympify(sub(s)).free_symbols) if x not in order]
        payload = None if self.payload is None else self.payload.substitute(sub)
        mimic = tuple(dataclasses.replace(m, multiplier=sub(m.multiplier), offset=sub(m.offset)) for m in self.mimic)
        transmission = None if self.transmission is None else sub(self.transmission)
        return self.replace(links=tuple(links), gravity=sub(self.gravity), tool=sub(self.tool), frames=frames, loops=loops,
                            parameter_order=tuple(order), payload=payload,
                            transmission=transmission, mimic=mimic)


# the order of symdyn's own parameters within a link (`Robot.parameters`)
_KIND_ORDER = (parameters.LENGTH, parameters.INERTIA_ORIGIN, parameters.FIRST_MOMENT, parameters.MASS, parameters.COM,
               parameters.INERTIA_COM, parameters.ARMATURE, parameters.VISCOUS, parameters.COULOMB, parameters.OFFSET,
               parameters.ROTOR)


def _parameter_key(symbol: sp.Symbol):
    record = parameters.metadata(symbol)
    if record is not None and record.link is None and symbol.name in parameters.PAYLOAD_NAMES:
        return (0, 1 << 30, parameters.PAYLOAD_NAMES.index(symbol.name), ())  # after the links
    if record is None or record.link is None or record.kind not in _KIND_ORDER:
        return (1, 0, 0, _natural_key(symbol))
    return (0, record.link, _KIND_ORDER.index(record.kind), _natural_key(symbol))


def _natural_key(symbol: sp.Symbol):
    import re

    parts = re.split(r"(\d+)", symbol.name)
    return tuple((0, int(p)) if p.isdigit() else (1, p) for p in parts)


def natural_sorted(symbols: Iterable[sp.Symbol]) -> list[sp.Symbol]:
    """Symbols sorted as people read them: m2 before m10."""
    return sorted(symbols, key=_natural_key)

