"""URDF reader: the serial chain from a base link to a tip link as a `Robot`.

Mapping onto `symdyn.model.robot` (URDF joint frame = child link frame):

- revolute and continuous joints become revolute links, prismatic joints prismatic links, planar
  joints planar links (the plane normal to the axis, Pinocchio's `JointModelPlanar` for axis z),
  floating joints free-flyers (a floating joint from the root link is a floating base); joint
  frame {i} is the child link frame of moving joint i, `axis` the URDF axis (normalized);
- a moving joint with `<mimic joint multiplier offset>` follows its leader, q = multiplier q_leader +
  offset (`symdyn.model.robot.Mimic`; chains of mimic joints are resolved to the independent leader):
  on the chain, with its leader on the chain, it stays a link and the robot's coordinates are the
  other joints; a mimic joint off the chain whose leader is on it (the Panda's second finger) is
  a branch: a link whose parent is the chain link it hangs from, so the robot is a tree, ordered
  so that the tip's link stays last (a branch below the tip's link is refused: choose a tip below
  it); a mimic joint of a locked joint (off the chain, or a mimic of one) is locked with it, at
  q = offset. `<mimic>` in a fixed joint means nothing and is ignored, as urdfdom does; a mimic
  joint whose leader is not defined in the file (Alex's Psyonic hands name `index_q1` for
  `Left_index_q1`) is an independent joint, with one `ModelWarning` per such joint of the model, as
  Pinocchio reads it (its mimic-aware reader refuses the file);
- `X_tree_i` = (fixed transforms from the previous moving link down to the joint's parent link) *
  joint origin;
- fixed joints are merged, and so is everything hanging off the chain (a gripper's fingers,
  sensors, links below the tip): off-chain joints are locked at zero. Their inertias are combined
  into the link they hang from with the parallel-axis theorem (Craig 6.25); `com` and `inertia`
  are given directly in the joint frame (`X_body` = identity);
- `<dynamics damping friction>` give viscous and (symmetric) Coulomb friction, `<limit lower upper>`
  the position limits (metadata);
- each link's inertial data are checked: mass >= 0, inertia positive semi-definite and within
  the triangle inequality (`symdyn.model.robot.check_inertia`; `allow_nonphysical` loads a tensor
  outside the triangle inequality as given, with one `ModelWarning` per link); a link without `<inertial>` is massless,
  as in urdfdom and Pinocchio, and a moving link without it (a kinematics-only URDF, a massless
  link between two joints) is reported by one `symdyn.model.robot.ModelWarning` listing them all, or
  refused with `strict`;
- the tool frame is the tip link frame in the last moving link's frame;
- gravity is the world's: (0, 0, -9.81) in the root link frame (URDF has no world; the root
  stands for it), expressed in the base link frame. For a base below the root it is rotated by the
  root -> base transform with the joints above the base taken at zero;
- convention "urdf", URDF names kept raw.

Trees. With several `tips` (`--tip` repeated) the robot keeps every moving joint on the paths from
the base to the tips, and with `all_joints` (`--all-joints`) every moving joint below the base;
the rest is locked and merged as for a chain. The links are ordered depth-first from the base with
siblings in the order of their joint names: urdfdom keeps the joints in a map sorted by name, so
this is Pinocchio's order, and vectors map one to one. The tool frame is on the first tip; each
further tip is a named frame (f_tip takes one wrench per tip, six entries each, in this order) called
by its link name (`Robot.frames`). A single tip keeps the chain order below (mimic branches
before the chain goes on, the tip's link last).

By default the base is the root link and the tip the single terminal moving link (extended to the
single leaf of its fixed subtree if it has exactly one, such as xArm's `link_eef`). When several
moving branches end in different leaves (Panda's fingers), the error lists the candidate tips.
Floating and planar joints below the base are refused (a base below them models the part they
carry). An empty `<robot>` (an unexpanded xacro stub) says it has no links; a file with `xacro:`
elements is a xacro file (`symdyn.io.xacro_files` expands `.xacro` files).

Magnitudes. Every number read (origins, axes, masses, inertias, damping, friction) must satisfy
|x| <= `MAX_MAGNITUDE` (1e6, SI units: metres, radians, kilograms, kg m^2); no real robot comes
close, and huge values only make the arithmetic and the generated code meaningless. Joint limits
beyond it (sdformat writes +-1e16 for "no limit") mean no limits.

Exactness. URDF numbers are decimal strings. Integers are kept exact, other values become SymPy
Floats (rationals from long decimals make SymPy slow), and values close to exact ones are snapped:

- angles (origin rpy) within `tolerance` (default 1e-6 rad) of a multiple of pi/2 become that exact
  multiple, so such rotations have exact 0 / +-1 entries (rpy written as 1.5707963 or
  1.57079632679 snaps; xArm's 1.5708, 3.7e-6 away, does not unless `tolerance` is raised:
  `symdyn.load(..., angle_tolerance=1e-5)`, `--angle-tolerance 1e-5`);
- axis components within `tolerance` of 0 or +-1 become exactly 0 or +-1;
- with a `rotation_tolerance` (default 0: off; at most `MAX_ROTATION_TOLERANCE`, 1e-6), the entries
  of each joint origin's rotation within it of 0 or +-1 become exactly that, after the angles' own
  snap: what Pinocchio users do to `model.jointPlacements` (xArm's 1.5708 gives entries of
  0.99999999999326, 6.7e-12 from 1, which become 1, and -3.7e-6, which stays). The rotation is then
  orthonormal to within twice the tolerance, and the robot moves by that much;
- lengths, masses and inertia entries within `zero_tolerance` (default 1e-12, SI units) of 0
  become exact zeros (CAD noise such as 2.6e-13 m).

Nothing further from an exact value is changed.

Untrusted input. The file is parsed with the standard library's expat parser (`xml.parsers.expat`,
the parser behind `xml.etree`) with handlers that abort on any document type declaration, entity
declaration or external entity reference (so no entity expansion, no external or network access:
defusedxml's approach without the dependency), a size limit (`MAX_BYTES`), a nesting limit
(`MAX_DEPTH`) and numbers checked to be short and finite. (defusedxml is not a dependency; lxml
would add one and resolves entities unless told not to.) Every problem raises
`symdyn.model.robot.ModelError` naming the file and the element, e.g. "ur5.urdf: joint 'elbow_joint'".
Files with more than `MAX_LINKS` links are refused (real robots have a few hundred at most).
"""

from __future__ import annotations

import math
import os
import re
import warnings
import xml.etree.ElementTree as ET
import xml.parsers.expat
from dataclasses import dataclass, field
from typing import Sequence

import sympy as sp

from ..model import spatial
from ..model.builders import DEFAULT_GRAVITY
from ..model.inertia import in_frame, parallel_axis
from ..model.joints import FLOATING, PRISMATIC, REVOLUTE
from .files import MAX_MAGNITUDE, check_magnitude, read_bounded
from ..model.robot import TOOL, Frame, Link, Mimic, ModelError, ModelWarning, Robot, check_inertia, inertia_matrix

__all__ = ["read_urdf", "parse_urdf", "snapped", "TOLERANCE", "ZERO_TOLERANCE", "MAX_BYTES", "MAX_DEPTH", "MAX_LINKS", "MAX_MAGNITUDE"]

TOLERANCE = 1e-6
MAX_ANGLE_TOLERANCE = 1e-3  # radians: the largest snapping tolerance `symdyn.load` accepts
MAX_ROTATION_TOLERANCE = 1e-6  # the largest rotation-entry tolerance: a larger one would bend the rotations
ZERO_TOLERANCE = 1e-12
MAX_BYTES = 16 * 1024 * 1024
MAX_DEPTH = 64
MAX_LINKS = 1000
MAX_NUMBER_LENGTH = 64

MOVING = {"revolute": REVOLUTE, "continuous": REVOLUTE, "prismatic": PRISMATIC, "planar": "planar", "floating": FLOATING}
KNOWN_TYPES = set(MOVING) | {"fixed"}
_NUMBER = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?\Z")


# -- reading XML safely --------------------------------------------------------------------------
def _parse_xml(data: bytes | str, filename: str) -> ET.Element:
    """The document element, parsed by expat with DTDs, entities and deep nesting refused."""
    if len(data) > MAX_BYTES:
        raise ModelError(filename, f"file larger than {MAX_BYTES} bytes")
    builder = ET.TreeBuilder()
    parser = xml.parsers.expat.ParserCreate()
    depth = 0

    class Refused(Exception):
        pass

    def refuse(what):
        def handler(*args):
            raise Refused(what)

        return handler

    def start(tag, attrs):
        nonlocal depth
        depth += 1
        if depth > MAX_DEPTH:
            raise Refused(f"elements nested deeper than {MAX_DEPTH} levels")
        builder.start(tag, attrs)

    def end(tag):
        nonlocal depth
        depth -= 1
        builder.end(tag)

    parser.StartDoctypeDeclHandler = refuse("document type declarations (DOCTYPE) are not allowed")
    parser.EntityDeclHandler = refuse("entity declarations are not allowed")
    parser.UnparsedEntityDeclHandler = refuse("entity declarations are not allowed")
    parser.ExternalEntityRefHandler = refuse("external entities are not allowed")
    parser.SetParamEntityParsing(xml.parsers.expat.XML_PARAM_ENTITY_PARSING_NEVER)
    parser.StartElementHandler = start
    parser.EndElementHandler = end
    parser.CharacterDataHandler = builder.data
    try:
        parser.Parse(data, True)
    except Refused as exc:
        raise ModelError(filename, f"refused: {exc}") from None
    except (xml.parsers.expat.ExpatError, ValueError, LookupError) as exc:
        raise ModelError(filename, f"malformed XML: {exc}") from None
    return builder.close()


# -- numbers and transforms ----------------------------------------------------------------------
def _numbers(text, count: int, where: str, what: str, unbounded: bool = False) -> list[float]:
    """`count` finite numbers, each within `MAX_MAGNITUDE` unless `unbounded`."""
    if text is None:
        raise ModelError(where, f"{what}: missing (expected {count} number{'s' if count > 1 else ''})")
    tokens = text.split()
    if len(tokens) != count:
        raise ModelError(where, f"{what}: expected {count} numbers, got {text!r}")
    values = []
    for token in tokens:
        if len(token) > MAX_NUMBER_LENGTH:
            raise ModelError(where, f"{what}: {token[:20]}... is longer than {MAX_NUMBER_LENGTH} characters")
        if not _NUMBER.match(token):
            raise ModelError(where, f"{what}: {token!r} is not a number")
        value = float(token)
        if not math.isfinite(value):
            raise ModelError(where, f"{what}: {token[:MAX_NUMBER_LENGTH]!r} is too large")
        values.append(value if unbounded else check_magnitude(value, where, what))
    return values


def _right_angles(angle: float) -> tuple[int, float]:
    """(k, |angle - k pi/2|) for the multiple k pi/2 nearest to `angle`."""
    k = round(angle / (math.pi / 2))
    return k, abs(angle - k * math.pi / 2)


@dataclass(frozen=True)
class _Exactness:
    tolerance: float
    zero_tolerance: float
    rotation_tolerance: float = 0.0
    # how far from k pi/2 the angles read were: those taken as exact, those kept (within MAX_ANGLE_TOLERANCE)
    snapped: list = field(default_factory=list)
    kept: list = field(default_factory=list)
    entries: list = field(default_factory=list)  # the joint-rotation entries taken as exact: their residues

    def quantity(self, x: float) -> sp.Expr:
        """A length, mass or inertia entry: exact zero near 0, exact integer, else a Float."""
        if abs(x) <= self.zero_tolerance:
            return sp.Integer(0)
        if x == int(x) and abs(x) < 2**53:
            return sp.Integer(int(x))
        return sp.Float(x)

    def direction(self, x: float) -> sp.Expr:
        """An axis component: exact 0 or +-1 within the tolerance."""
        for exact in (0, 1, -1):
            if abs(x - exact) <= self.tolerance:
                return sp.Integer(exact)
        return sp.Float(x)

    def cos_sin(self, angle: float) -> tuple[sp.Expr, sp.Expr]:
        """Cosine and sine, exact when the angle is within the tolerance of a multiple of pi/2."""
        k, off = _right_angles(angle)
        if off <= self.tolerance:
            if off:
                self.snapped.append(off)
            return [(1, 0), (0, 1), (-1, 0), (0, -1)][k % 4]
        if off <= MAX_ANGLE_TOLERANCE:
            self.kept.append(off)
        return sp.Float(math.cos(angle)), sp.Float(math.sin(angle))

    def rotation_entry(self, x: sp.Expr) -> sp.Expr:
        """A joint origin's rotation entry: exact 0 or +-1 within `rotation_tolerance`."""
        if isinstance(x, sp.Float):
            for exact in (0, 1, -1):
                off = abs(float(x) - exact)
                if off <= self.rotation_tolerance:
                    if off:
                        self.entries.append(off)
                    return sp.Integer(exact)
        return x

    def origin(self, element, where: str, what: str, joint: bool = False) -> sp.Matrix:
        """The 4x4 transform of an `<origin xyz rpy>` (identity when absent): R = Rz(y) Ry(p) Rx(r),
        a `joint` origin's entries snapped by `rotation_entry` when there is a rotation tolerance."""
        if element is None:
            return sp.eye(4)
        xyz = _numbers(element.get("xyz", "0 0 0"), 3, where, f"{what} xyz")
        rpy = _numbers(element.get("rpy", "0 0 0"), 3, where, f"{what} rpy")
        R = spatial.rpy(*rpy, cos_sin=self.cos_sin)
        if joint and self.rotation_tolerance:
            R = R.applyfunc(self.rotation_entry)
        return sp.Matrix(spatial.transform(R, [self.quantity(x) for x in xyz]))


# -- the document as links and joints ------------------------------------------------------------
@dataclass
class _Body:
    """Rigid-body data: mass, centre of mass and inertia about it, in some frame."""

    mass: sp.Expr
    com: sp.Matrix
    inertia: sp.Matrix

    def moved(self, T: sp.Matrix) -> "_Body":
        return _Body(self.mass, *(sp.Matrix(x) for x in in_frame(T, self.com, self.inertia)))

    def is_zero(self) -> bool:
        return self.mass == 0 and all(e == 0 for e in self.inertia)


@dataclass
class _UrdfJoint:
    name: str
    type: str
    parent: str
    child: str
    origin: sp.Matrix
    element: ET.Element
    where: str
    mimic: tuple | None = None  # (leader joint name, multiplier, offset) of a moving joint
    children: list = field(default_factory=list)


def _combine(bodies: list[_Body]) -> _Body:
    """One body from several in the same frame (parallel-axis theorem, Craig 6.25)."""
    bodies = [b for b in bodies if not b.is_zero()]
    if not bodies:
        return _Body(sp.Integer(0), sp.zeros(3, 1), sp.zeros(3, 3))
    if len(bodies) == 1:
        return bodies[0]
    mass = sum((b.mass for b in bodies), sp.Integer(0))
    if mass == 0:
        return _Body(mass, sp.zeros(3, 1), sum((b.inertia for b in bodies), sp.zeros(3, 3)))
    com = sum((b.mass * b.com for b in bodies), sp.zeros(3, 1)) / mass
    inertia = sp.zeros(3, 3)
    for b in bodies:
        inertia += parallel_axis(b.mass, b.com - com, b.inertia)
    return _Body(mass, com, inertia)


class _Document:
    """Links and joints of one URDF file, checked as a tree."""

    def __init__(self, root: ET.Element, filename: str, exact: _Exactness, allow_nonphysical: bool = False,
                 strict: bool = False):
        self.filename = filename
        self.allow_nonphysical = allow_nonphysical
        self.strict = strict
        self.exact = exact
        if root.tag != "robot":
            raise ModelError(filename, f"the document element is <{root.tag}>, expected <robot>")
        self.name = root.get("name") or re.sub(r"(\.urdf)?(\.xacro)?\Z", "", filename, flags=re.IGNORECASE)
        for element in root.iter():
            if isinstance(element.tag, str) and element.tag.startswith("xacro:"):
                raise ModelError(filename, f"<{element.tag}> found: this is a xacro file; name it .xacro (or "
                                 ".urdf.xacro) so that symdyn expands it (needs the xacro extra: pip install "
                                 "'symdyn[xacro]'), or expand it first with `xacro FILE > FILE.urdf`")
        self.links: dict[str, ET.Element] = {}
        if len(root.findall("link")) > MAX_LINKS:
            raise ModelError(filename, f"refused: more than {MAX_LINKS} links")
        for element in root.findall("link"):
            name = element.get("name")
            if not name:
                raise ModelError(filename, "a <link> has no name")
            if name in self.links:
                raise ModelError(self.link_where(name), "defined twice")
            self.links[name] = element
        self.joints: dict[str, _UrdfJoint] = {}
        self._below: dict[str, list[_UrdfJoint]] = {}
        self.parent_joint: dict[str, _UrdfJoint] = {}
        for element in root.findall("joint"):
            joint = self._joint(element)
            if joint.name in self.joints:
                raise ModelError(joint.where, "defined twice")
            self.joints[joint.name] = joint
            if joint.child in self.parent_joint:
                other = self.parent_joint[joint.child].name
                raise ModelError(joint.where, f"link {joint.child!r} already has parent joint {other!r}: closed kinematic loops are not supported")
            self.parent_joint[joint.child] = joint
        for joint in self.joints.values():
            self._below.setdefault(joint.parent, []).append(joint)
        # mimic joints whose leader is not in the file: independent joints (`_parse` warns)
        self.broken_mimic = {j.name: j.mimic[0] for j in self.joints.values()
                             if j.mimic is not None and j.mimic[0] not in self.joints}
        if not self.links:
            raise ModelError(f"{filename}: robot {self.name!r}", "has no links (an empty <robot>, such as an "
                             "unexpanded xacro stub)")
        roots = [name for name in self.links if name not in self.parent_joint]
        if len(roots) != 1:
            problem = "no root link (every link has a parent): closed kinematic loop" if not roots else f"several root links ({', '.join(roots)}): not one tree"
            raise ModelError(filename, problem)
        self.root = roots[0]
        reached = {link for link, _ in self.walk(self.root)}
        loose = [name for name in self.links if name not in reached]
        if loose:
            raise ModelError(self.link_where(loose[0]), "not connected to the root link: closed kinematic loop")

    def link_where(self, name: str) -> str:
        return f"{self.filename}: link {name!r}"

    def leader(self, joint: _UrdfJoint) -> tuple[_UrdfJoint, float, float] | None:
        """The independent joint that `joint` follows, with (multiplier, offset) of q = multiplier
        q_leader + offset, mimic chains resolved; None for an independent joint (a mimic joint whose
        leader is not defined is one: `broken_mimic`)."""
        if joint.mimic is None or joint.name in self.broken_mimic:
            return None
        multiplier, offset = 1.0, 0.0
        seen = [joint.name]
        current = joint
        while current.mimic is not None and current.name not in self.broken_mimic:
            name, m, o = current.mimic
            leader = self.joints[name]
            if leader.type not in MOVING:
                raise ModelError(current.where, f"<mimic> follows joint {name!r}, which is {leader.type}: only a moving joint can lead")
            if leader.name in seen:
                raise ModelError(current.where, f"mimic joints follow each other in a loop ({' -> '.join(seen + [leader.name])})")
            seen.append(leader.name)
            # q = m q_leader + o with q_leader = multiplier' q_next + offset' further down
            multiplier, offset = multiplier * m, offset + multiplier * o
            current = leader
        return current, multiplier, offset

    def joints_below(self, link: str) -> list[_UrdfJoint]:
        return self._below.get(link, [])

    def walk(self, start: str, by_name: bool = False):
        """(link, joint into it) for `start` and all links below it, parents first, depth-first:
        the children of a link in the file's order, or with `by_name` in the order of their joint
        names (urdfdom keeps the joints in a map sorted by name, so this is Pinocchio's order)."""
        stack = [(start, None)]
        while stack:
            link, joint = stack.pop()
            yield link, joint
            below = self.joints_below(link)
            if by_name:
                below = sorted(below, key=lambda j: j.name.encode("utf-8"))
            stack.extend((j.child, j) for j in reversed(below))

    def _joint(self, element: ET.Element) -> _UrdfJoint:
        name = element.get("name")
        if not name:
            raise ModelError(self.filename, "a <joint> has no name")
        where = f"{self.filename}: joint {name!r}"
        kind = element.get("type")
        if kind not in KNOWN_TYPES:
            raise ModelError(where, f"unknown joint type {kind!r} (expected one of {', '.join(sorted(KNOWN_TYPES))})")
        ends = []
        for tag in ("parent", "child"):
            e = element.find(tag)
            link = e.get("link") if e is not None else None
            if not link:
                raise ModelError(where, f"missing <{tag} link=...>")
            if link not in self.links:
                raise ModelError(where, f"{tag} link {link!r} is not defined")
            ends.append(link)
        origin = self.exact.origin(element.find("origin"), where, "origin", joint=True)
        mimic = element.find("mimic") if kind in MOVING else None  # urdfdom ignores it on other joints
        if mimic is not None:
            if not mimic.get("joint"):
                raise ModelError(where, "<mimic> has no joint attribute")
            (multiplier,) = _numbers(mimic.get("multiplier", "1"), 1, where, "mimic multiplier")
            (offset,) = _numbers(mimic.get("offset", "0"), 1, where, "mimic offset")
            mimic = (mimic.get("joint"), multiplier, offset)
        return _UrdfJoint(name, kind, ends[0], ends[1], origin, element, where, mimic)

    def has_inertial(self, link: str) -> bool:
        return self.links[link].find("inertial") is not None

    def body(self, link: str) -> _Body:
        """The link's inertial data in its own frame (a massless body when absent)."""
        where = self.link_where(link)
        inertial = self.links[link].find("inertial")
        if inertial is None:
            return _Body(sp.Integer(0), sp.zeros(3, 1), sp.zeros(3, 3))
        mass_element, inertia_element = inertial.find("mass"), inertial.find("inertia")
        if mass_element is None or inertia_element is None:
            raise ModelError(where, "<inertial> needs <mass> and <inertia>")
        (mass,) = _numbers(mass_element.get("value"), 1, where, "inertial mass")
        entries = []
        for key in ("ixx", "iyy", "izz", "ixy", "iyz", "ixz"):
            if inertia_element.get(key) is None:
                raise ModelError(where, f"<inertia> has no {key}")
            entries.append(_numbers(inertia_element.get(key), 1, where, f"inertia {key}")[0])
        q = self.exact.quantity
        m, I = q(mass), inertia_matrix(*(q(x) for x in entries))
        check_inertia(m, I, where, allow_nonphysical=self.allow_nonphysical, strict=self.strict)
        T = self.exact.origin(inertial.find("origin"), where, "inertial origin")
        return _Body(m, sp.zeros(3, 1), I).moved(T)

    def axis(self, joint: _UrdfJoint) -> sp.Matrix:
        e = joint.element.find("axis")
        values = _numbers(e.get("xyz", "1 0 0") if e is not None else "1 0 0", 3, joint.where, "axis xyz")
        norm = math.sqrt(sum(v * v for v in values))
        if norm < 1e-9:
            raise ModelError(joint.where, "axis xyz is the zero vector")
        axis = [self.exact.direction(v / norm) for v in values]
        if any(isinstance(a, sp.Float) for a in axis):  # renormalize what is not exact
            norm = math.sqrt(sum(float(a) ** 2 for a in axis))
            axis = [a if a == 0 else sp.Float(float(a) / norm) for a in axis]
        return sp.Matrix(axis)

    def locked_motion(self, joint: _UrdfJoint, value: float) -> sp.Matrix:
        """The transform of moving joint `joint` held at q = `value` (identity at 0)."""
        if value == 0:
            return sp.eye(4)
        axis = self.axis(joint)
        if MOVING[joint.type] == PRISMATIC:
            return sp.Matrix(spatial.transform(sp.eye(3), axis * self.exact.quantity(value)))
        c, s = self.exact.cos_sin(value)
        return sp.Matrix(spatial.transform(spatial.rot_axis(axis, c, s), sp.zeros(3, 1)))

    def dynamics(self, joint: _UrdfJoint) -> dict:
        e = joint.element.find("dynamics")
        out = {}
        for key, attribute in (("viscous", "damping"), ("coulomb", "friction")):
            text = e.get(attribute) if e is not None else None
            value = _numbers(text, 1, joint.where, f"dynamics {attribute}")[0] if text is not None else 0.0
            if value < 0:
                raise ModelError(joint.where, f"dynamics {attribute} {value} is negative")
            out[key] = self.exact.quantity(value)
        return {"viscous": out["viscous"], "coulomb_pos": out["coulomb"], "coulomb_neg": -out["coulomb"]}

    def limits(self, joint: _UrdfJoint) -> tuple:
        e = joint.element.find("limit")
        if e is None or joint.type == "continuous" or e.get("lower") is None or e.get("upper") is None:
            return ()
        lower = _numbers(e.get("lower"), 1, joint.where, "limit lower", unbounded=True)[0]
        upper = _numbers(e.get("upper"), 1, joint.where, "limit upper", unbounded=True)[0]
        if max(abs(lower), abs(upper)) > MAX_MAGNITUDE:  # sdformat writes +-1e16 for "no limit"
            return ()
        return (lower, upper)

    # -- the chain -------------------------------------------------------------------------------
    def path(self, base: str, tip: str) -> list[_UrdfJoint]:
        """The joints from `base` down to `tip`."""
        joints = []
        link = tip
        while link != base:
            joint = self.parent_joint.get(link)
            if joint is None:
                raise ModelError(self.link_where(tip), f"is not below the base link {base!r} (choose a --tip below "
                                 "it, or another --base)")
            joints.append(joint)
            link = joint.parent
        return joints[::-1]

    def gravity(self, base: str) -> tuple:
        """The world's gravity, (0, 0, -9.81) in the root link frame, in the `base` link frame: rotated
        by the transform from the root to `base` with the joints between them at zero."""
        if base == self.root:
            return DEFAULT_GRAVITY
        T = sp.eye(4)
        for joint in self.path(self.root, base):
            T = T * joint.origin
        return tuple(T[:3, :3].T * sp.Matrix(DEFAULT_GRAVITY))

    def default_tip(self, base: str) -> str:
        moving_below: dict[str, bool] = {}
        order = list(self.walk(base))
        for link, _ in reversed(order):
            moving_below[link] = any(j.type in MOVING or moving_below[j.child] for j in self.joints_below(link))
        terminal = [link for link, joint in order if joint is not None and joint.type in MOVING and not moving_below[link]]
        if not terminal:
            if base == self.root:
                raise ModelError(f"{self.filename}: robot {self.name!r}", "has no moving joints: nothing to derive")
            raise ModelError(self.link_where(base), "no moving joints below the base link (choose another --base)")
        if len(terminal) > 1:
            on_path = set()
            for link, joint in order:
                if joint is not None and (joint.type in MOVING or joint.parent in on_path):
                    on_path.add(link)
            candidates = [link for link, _ in order if link in on_path and not self.joints_below(link)]
            raise ModelError(
                f"{self.filename}: robot {self.name!r}",
                f"the tree has several leaves ({', '.join(candidates)}); choose one with --tip LINK, several with "
                "--tip repeated (a tree), or keep every joint with --all-joints (Python: symdyn.load(path, tip=LINK), "
                "tips=[...], all_joints=True)",
            )
        tip = terminal[0]
        leaves = [link for link, _ in self.walk(tip) if not self.joints_below(link)]
        return leaves[0] if len(leaves) == 1 else tip


def parse_urdf(
    data: bytes | str,
    *,
    filename: str = "robot.urdf",
    base: str | None = None,
    tip: str | None = None,
    tips: Sequence[str] | None = None,
    all_joints: bool = False,
    tolerance: float = TOLERANCE,
    zero_tolerance: float = ZERO_TOLERANCE,
    strict: bool = False,
    allow_nonphysical: bool = False,
    floating: bool = False,
    rotation_tolerance: float = 0.0,
) -> Robot:
    """The chain from `base` to `tip` of the URDF text `data` (see the module docstring), or the
    tree of the paths from `base` to each of `tips`, or with `all_joints` every moving joint below
    `base` (the section "Trees" of the module docstring); `strict`
    refuses what is otherwise only a `ModelWarning` (moving links without inertial data);
    `allow_nonphysical` loads inertias that violate the triangle inequality as given, with one
    `ModelWarning` per link. With `floating` the base link (with what is fixed to it) is a free
    body on Pinocchio's free-flyer (`Robot.floating_base`), gravity (0, 0, -9.81) in the world.
    `rotation_tolerance` snaps the joint origins' rotation entries (the module docstring, "Exactness")."""
    robot = _parse(data, filename, base, tip, tips, all_joints, _Exactness(tolerance, zero_tolerance, rotation_tolerance),
                   strict, allow_nonphysical, floating)
    return robot


def _parse(data, filename, base, tip, tips, all_joints, exact, strict, allow_nonphysical, floating) -> Robot:
    doc = _Document(_parse_xml(data, filename), filename, exact, allow_nonphysical, strict)
    base = doc.root if base is None else base
    tips = ([tip] if tip is not None else []) + list(tips or [])
    given_tips = list(tips)
    for role, link in [("base", base)] + [("tip", t) for t in tips]:
        if link not in doc.links:
            raise ModelError(filename, f"{role} link {link!r} is not defined (links: {', '.join(doc.links)})")
    if len(set(tips)) < len(tips):
        raise ModelError(filename, f"a tip link is given twice ({', '.join(tips)})")
    tree = all_joints or len(tips) > 1
    if not tips and not all_joints:
        tips = [doc.default_tip(base)]
    paths = [doc.path(base, t) for t in tips]
    on_path = {j.name for path in paths for j in path}
    if all_joints:
        on_path |= {joint.name for _, joint in doc.walk(base) if joint is not None}
    leaders = {}  # the mimic joints below the base: (independent leader, multiplier, offset)
    for _, joint in doc.walk(base):
        if joint is not None and joint.mimic is not None and joint.name not in doc.broken_mimic:
            try:
                leaders[joint.name] = doc.leader(joint)
            except ModelError:
                if joint.name in on_path:
                    raise
                # off the chain a mimic joint with a bad reference (a fixed leader, a loop) is locked
                # at zero, as every joint off the chain is

    def free(joint: _UrdfJoint) -> bool:
        """A moving joint of the chain: on the path, and not a mimic joint of a locked joint."""
        return joint.type in MOVING and joint.name in on_path and (joint.name not in leaders or leaders[joint.name][0].name in on_path)

    for t, path in zip(tips, paths):
        if not any(free(j) for j in path):
            raise ModelError(filename, f"no moving joints between base {base!r} and tip {t!r}")
    chain_names = {j.name for _, j in doc.walk(base) if j is not None and free(j)}
    if not chain_names:
        raise ModelError(f"{filename}: robot {doc.name!r}", "has no moving joints below the base: nothing to derive")
    for name, missing in doc.broken_mimic.items():
        if name in chain_names:
            warnings.warn(ModelWarning(doc.joints[name].where, f"<mimic> follows joint {missing!r}, which is not "
                                       "defined: loaded as an independent joint (as Pinocchio reads it)"), stacklevel=3)

    # every link below the base: the body it belongs to (a chain link, or a branch: a mimic joint
    # off the chain whose leader is on it) and its pose in that body's frame
    body_of: dict[str, int] = {base: -1}
    pose: dict[str, sp.Matrix] = {base: sp.eye(4)}
    bodies: list[_UrdfJoint] = []  # the joint of each body
    parent_body: list[int] = []
    X_tree: list[sp.Matrix] = []
    parts: list[list[_Body]] = []
    massless: list[str] = []
    merged: dict[str, list[str]] = {}  # the links merged into each body (fixed or locked joints)
    locked: list[str] = []
    base_parts: list[_Body] = [doc.body(base)] if floating else []  # the floating base's body: its link and what is fixed to it
    for link, joint in doc.walk(base, by_name=tree):
        if joint is None:
            continue
        branch = joint.name in leaders and leaders[joint.name][0].name in chain_names
        if joint.name in chain_names or branch:
            body_of[link] = len(bodies)
            bodies.append(joint)
            parent_body.append(body_of[joint.parent])
            X_tree.append(pose[joint.parent] * joint.origin)
            parts.append([])
            pose[link] = sp.eye(4)
            if not doc.has_inertial(link):
                massless.append(link)
        else:  # fixed, or off the chain and locked: at zero, a mimic joint of a locked one at its offset
            value = leaders[joint.name][2] if joint.name in leaders else 0.0
            body_of[link] = body_of[joint.parent]
            pose[link] = pose[joint.parent] * joint.origin * doc.locked_motion(joint, value)
            merged.setdefault(bodies[body_of[link]].child if body_of[link] >= 0 else base, []).append(link)
            if joint.type in MOVING:
                locked.append(joint.name if value == 0 else f"{joint.name} (at {value:g})")
        k = body_of[link]
        if k >= 0:
            parts[k].append(doc.body(link).moved(pose[link]))
        elif floating:
            base_parts.append(doc.body(link).moved(pose[link]))
    if massless:
        names = ", ".join(repr(name) for name in massless)
        where = f"{filename}: link{'s' if len(massless) > 1 else ''} {names}"
        if strict:
            raise ModelError(where, "no <inertial> data: refused in strict mode (without --strict such a link is "
                             "taken as massless)")
        warnings.warn(ModelWarning(where, "no <inertial> data: taken as massless"), stacklevel=2)

    provenance = (
        ("links merged", "; ".join(f"{', '.join(parts)} into {body}" for body, parts in merged.items()) or "none"),
        ("joints locked", (", ".join(locked) + (" (off the paths to the tips, at zero)" if tree else " (off the chain, at zero)")) if locked else "none"),
    ) + _angles(doc.exact)
    if floating:
        body = _combine(base_parts)
        provenance += (("base", f"{base}, floating (free-flyer q = (p, quaternion x y z w), v = (v, w) in the base frame)"),)

        def float_it(robot: Robot) -> Robot:
            try:
                return robot.floating_base(base, body.mass, tuple(body.com), body.inertia, gravity=(0, 0, sp.Float(-9.81)))
            except ModelError as exc:  # named by the file (a floating base with mimic joints)
                raise ModelError(f"{filename}: {exc.where}", exc.problem) from None
    else:
        def float_it(robot: Robot) -> Robot:
            return robot
    if tree:
        tool = ("tool frame", f"{tips[0]} (the first --tip)" if tips else "the base (--all-joints without --tip)")
        return float_it(_tree_robot(doc, base, tips, bodies, parent_body, X_tree, parts, pose, body_of, leaders,
                                    (tool,) + provenance))
    tip = tips[0]
    last = [j for j in paths[0] if free(j)][-1].child
    # links in depth-first order, each body's branches before the chain goes on, so that the tip's
    # link comes last (the tool frame is on the last link)
    children: dict[int, list[int]] = {}
    for k, p in enumerate(parent_body):
        children.setdefault(p, []).append(k)
    order: list[int] = []
    stack = [-1]
    while stack:
        k = stack.pop()
        if k >= 0:
            order.append(k)
        below = children.get(k, [])
        visit = [c for c in below if bodies[c].name not in chain_names] + [c for c in below if bodies[c].name in chain_names]
        stack.extend(reversed(visit))
    tip_body = body_of[tip]
    if order[-1] != tip_body:
        hanging = bodies[order[-1]]
        raise ModelError(hanging.where, f"follows chain joint {leaders[hanging.name][0].name!r} (<mimic>) and hangs "
                         f"below the tip link {tip!r}: the tool frame must be on the last link; choose a --tip below it")
    links, mimic = _links(doc, order, bodies, parent_body, X_tree, parts, leaders)
    return float_it(Robot(
        name=doc.name,
        links=links,
        gravity=doc.gravity(base),
        tool=pose[tip],
        tool_name=tip,
        convention="urdf",
        source=f"URDF {filename}, chain {base} -> {tip}",
        mimic=mimic,
        provenance=(("tool frame", _tool_choice(doc, last, tip, given_tips[0] if given_tips else None)),) + provenance,
    ))


def _links(doc: _Document, order, bodies, parent_body, X_tree, parts, leaders) -> tuple[tuple, tuple]:
    """The links of the bodies in `order` (indices into `bodies`) and the mimic joints among them."""
    position = {k: i for i, k in enumerate(order)}
    links = []
    for k in order:
        joint, body = bodies[k], _combine(parts[k])
        links.append(
            Link(
                name=joint.child,
                parent=position[parent_body[k]] if parent_body[k] >= 0 else -1,
                joint=MOVING[joint.type],
                joint_name=joint.name,
                X_tree=X_tree[k],
                axis=doc.axis(joint),
                mass=body.mass,
                com=tuple(body.com),
                inertia=body.inertia,
                limits=doc.limits(joint),
                **doc.dynamics(joint),
            )
        )
    index = {link.joint_name: i for i, link in enumerate(links)}
    mimic = []
    for i, link in enumerate(links):
        if link.joint_name in leaders:
            leader, multiplier, offset = leaders[link.joint_name]
            mimic.append(Mimic(i, index[leader.name], _exact_number(multiplier), _exact_number(offset)))
    return tuple(links), tuple(mimic)


def _tree_robot(doc: _Document, base: str, tips: list[str], bodies, parent_body, X_tree, parts, pose, body_of,
                leaders, provenance) -> Robot:
    """The tree of several tips (or of every moving joint): the bodies in the order the walk met
    them, depth-first from the base with siblings by joint name (Pinocchio's order);
    the tool frame on the first tip, a named frame on each further tip (called by its link)."""
    links, mimic = _links(doc, list(range(len(bodies))), bodies, parent_body, X_tree, parts, leaders)
    first = tips[0] if tips else None
    frames = tuple(Frame(t if t != TOOL else f"{t}_link", body_of[t], pose[t]) for t in tips[1:])
    ends = ", ".join(tips) if tips else "every moving joint"
    return Robot(
        name=doc.name,
        links=links,
        gravity=doc.gravity(base),
        tool=pose[first] if first else sp.eye(4),
        convention="urdf",
        source=f"URDF {doc.filename}, tree {base} -> {ends}",
        mimic=mimic,
        frames=frames,
        tool_link=body_of[first] if first else None,
        tool_name=first or "",
        provenance=provenance,
    )


def _tool_choice(doc: _Document, last: str, tip: str, given: str | None) -> str:
    """How the tool frame was chosen: `tip`'s frame, the tip link given or the default (the last
    moving link `last`, or the single leaf of its fixed subtree), and the other fixed frames below
    `last` that could be the tool, with how to pick one."""
    fixed, stack = [], [last]
    while stack:
        for joint in doc.joints_below(stack.pop()):
            if joint.type == "fixed":
                fixed.append(joint.child)
                stack.append(joint.child)
    if given is not None:
        return f"{tip} (--tip)" + (f", fixed below the last moving link {last}" if tip != last else "")
    if tip != last:
        return f"{tip}, the single fixed leaf below the last moving link {last} (--tip LINK chooses another)"
    if fixed:
        return (f"{tip}, the last moving link: {len(fixed)} fixed frame{'s' if len(fixed) > 1 else ''} below it "
                f"({', '.join(fixed)}) could be the tool; --tip LINK (tip=LINK in Python) takes one")
    return f"{tip}, the last moving link"


def snapped(text: str, tolerance: float = TOLERANCE) -> str:
    """The URDF `text` with every origin rpy angle and axis component that the reader takes as exact
    (within `tolerance` of k pi/2, of 0 or +-1) written as that value (k pi/2 to 17 digits), so that
    another reader sees the robot symdyn derives (Pinocchio in `symdyn check`). Nothing else changes."""
    exact = _Exactness(tolerance, ZERO_TOLERANCE)

    def rewrite(match, snap) -> str:
        values = []
        for token in match.group(2).split():
            try:
                values.append(snap(float(token)) or token)
            except ValueError:  # not a number: left for the other reader to judge
                values.append(token)
        return match.group(1) + " ".join(values) + match.group(3)

    def angle(x: float) -> str | None:
        k, off = _right_angles(x)
        return repr(k * math.pi / 2) if 0 < off <= tolerance else None  # exact ones kept

    def component(x: float) -> str | None:
        value = exact.direction(x)
        return str(value) if isinstance(value, sp.Integer) and x != value else None

    text = re.sub(r'(\brpy\s*=\s*")([^"]*)(")', lambda m: rewrite(m, angle), text)
    return re.sub(r'(<axis\b[^>]*?\bxyz\s*=\s*")([^"]*)(")', lambda m: rewrite(m, component), text)


def _angles(exact: _Exactness) -> tuple[tuple[str, str], ...]:
    """The provenance line of the origin angles near a multiple of pi/2: how many were taken as
    exact, how many kept as written (and the `--angle-tolerance` that would take them)."""
    said = []
    if exact.snapped:
        said.append(f"{len(exact.snapped)} within {max(exact.snapped):.2g} rad of a multiple of pi/2 taken as exact")
    if exact.kept:
        enough = 10 ** math.ceil(math.log10(max(exact.kept)))
        said.append(f"{len(exact.kept)} within {max(exact.kept):.2g} rad of a multiple of pi/2 kept as written "
                    f"(--angle-tolerance {enough:g} takes them as exact)")
    rotations = ((("rotations", f"{len(exact.entries)} joint-rotation entries within {max(exact.entries):.2g} of 0 or +-1 "
                   f"taken as exact (--rotation-tolerance {exact.rotation_tolerance:g})"),) if exact.entries else ())
    return ((("angles", "; ".join(said)),) if said else ()) + rotations


def _exact_number(x: float) -> sp.Expr:
    """An integer as an exact Integer (multipliers of +-1, offsets of 0), else a Float."""
    return sp.Integer(int(x)) if x == int(x) and abs(x) < 2**53 else sp.Float(x)


def read_urdf(
    path: str | os.PathLike,
    *,
    base: str | None = None,
    tip: str | None = None,
    tips: Sequence[str] | None = None,
    all_joints: bool = False,
    tolerance: float = TOLERANCE,
    zero_tolerance: float = ZERO_TOLERANCE,
    strict: bool = False,
    allow_nonphysical: bool = False,
    floating: bool = False,
    rotation_tolerance: float = 0.0,
) -> Robot:
    """The chain from `base` (default: the root link) to `tip` (default: the single leaf) of the
    URDF file `path`, or the tree to `tips` or of `all_joints`; see the module docstring for the
    mapping, the snapping tolerances, `strict`, `allow_nonphysical`, `floating` and the safety limits."""
    filename, data = read_bounded(path, MAX_BYTES)
    return parse_urdf(data, filename=filename, base=base, tip=tip, tips=tips, all_joints=all_joints, tolerance=tolerance,
                      zero_tolerance=zero_tolerance, strict=strict, allow_nonphysical=allow_nonphysical,
                      floating=floating, rotation_tolerance=rotation_tolerance)
