"""Independent numeric oracles: the same robot as a Pinocchio model (optional dependency `pin`).

Used by the tests and by `symdyn check`. Pinocchio has no joint offsets, so an offset is folded into
the joint placement (theta = q + offset is a fixed rotation after the placement). Friction and rotor
inertia are not modelled there: compare against the rigid-body part.
"""

from __future__ import annotations

import numpy as np
import sympy as sp

from ..model.inertia import body_in_joint_frame
from ..model.joints import PRISMATIC, REVOLUTE
from ..algorithms.kinematics import JointTransforms
from ..model.robot import Robot

__all__ = ["to_pinocchio", "pinocchio_terms", "pinocchio_constraint_dynamics"]

_PINOCCHIO_JOINTS = {REVOLUTE: "JointModelRevoluteUnaligned", PRISMATIC: "JointModelPrismaticUnaligned"}


def _joint(pin, link):
    """The Pinocchio joint model of a link's joint (the same q and v; unit axes for the joints of
    several coordinates and the helical one)."""
    def unit(axis):
        a = _numeric(axis).ravel()
        return a / np.linalg.norm(a)

    kind = link.joint
    if kind in _PINOCCHIO_JOINTS:
        return getattr(pin, _PINOCCHIO_JOINTS[kind])(_numeric(link.axis).ravel())
    if kind == "helical":
        return pin.JointModelHelicalUnaligned(unit(link.axis), float(_numeric(sp.Matrix([link.pitch]))[0, 0]))
    if kind == "cylindrical":
        joint = pin.JointModelComposite(2)
        joint.addJoint(pin.JointModelRevoluteUnaligned(unit(link.axis)))
        joint.addJoint(pin.JointModelPrismaticUnaligned(unit(link.axis)))
        return joint
    if kind == "universal":
        return pin.JointModelUniversal(unit(link.axis), unit(link.axis2))
    if kind == "planar" and not np.allclose(unit(link.axis), [0, 0, 1]):
        raise ValueError(f"link {link.name!r}: Pinocchio's planar joint moves in its frame's x-y plane (axis z)")
    return getattr(pin, {"spherical_zyx": "JointModelSphericalZYX", "translation": "JointModelTranslation",
                         "planar": "JointModelPlanar", "spherical": "JointModelSpherical",
                         "floating": "JointModelFreeFlyer"}[kind])()


def _numeric(M) -> np.ndarray:
    M = sp.Matrix(M)
    if M.free_symbols:
        raise ValueError(f"the model still has free symbols {sorted(map(str, M.free_symbols))}: substitute values first")
    return np.array(M.evalf(17), dtype=float)


def to_pinocchio(robot: Robot, armature: bool = False):
    """A `pinocchio.Model` of a numeric robot: one unaligned joint per link, placed by X_tree, and
    an operational frame per named frame (`robot.named_frames`: "tool" at `robot.tool` on the last
    link, then `robot.frames`); a floating base's root is a `JointModelFreeFlyer` (the same q, v).
    With `armature`, the rotor inertia G^2 Jm becomes Pinocchio's `armature` (added to M's diagonal
    by crba, rnea, aba; zero on the free-flyer's six)."""
    import pinocchio as pin

    if not _depth_first(robot.parents):
        raise ValueError("Pinocchio needs the links of a tree in depth-first order (each subtree contiguous)")
    model = pin.Model()
    model.gravity.linear = _numeric(robot.gravity).ravel()
    ids = []
    at_zero = JointTransforms(robot, [link.joint_model.neutral() if link.joint_model.nq > 1 else 0 for link in robot.links])
    for i, link in enumerate(robot.links):
        joint = _joint(pin, link)  # placement * motion(q) = X_tree * motion(q + offset), Motion(offset) at q = 0
        T = _numeric(sp.Matrix(link.X_tree) * at_zero.joint_motion(i))
        placement = pin.SE3(T[:3, :3], T[:3, 3])
        parent = 0 if link.parent < 0 else ids[link.parent]
        jid = model.addJoint(parent, joint, placement, f"j{i + 1}")
        # placement * motion(q) = X_tree * motion(q + offset): the frames coincide with symdyn's
        m, c, I = body_in_joint_frame(link)
        mass = float(_numeric(sp.Matrix([m]))[0, 0])
        model.appendBodyToJoint(jid, pin.Inertia(mass, _numeric(c).ravel(), _numeric(I)), pin.SE3.Identity())
        ids.append(jid)
    if armature:
        model.armature = np.array([float(_numeric(sp.Matrix([l.gear_ratio**2 * l.motor_inertia]))[0, 0]) if l.joint_model.nv == 1 else 0.0
                                   for l in robot.links for _ in range(l.joint_model.nv)])
    for frame in robot.named_frames:
        T = _numeric(frame.pose)
        model.addFrame(pin.Frame(frame.name, ids[frame.link], pin.SE3(T[:3, :3], T[:3, 3]), pin.FrameType.OP_FRAME))
    return model


def _depth_first(parents) -> bool:
    """Every subtree a contiguous run of indices, as Pinocchio's algorithms assume."""
    last = list(range(len(parents)))  # the last index in each link's subtree
    for i in reversed(range(len(parents))):
        if parents[i] >= 0:
            last[parents[i]] = max(last[parents[i]], last[i])
    return all(_inside(parents, j, i) for i in range(len(parents)) for j in range(i + 1, last[i] + 1))


def _inside(parents, j: int, i: int) -> bool:
    """Link j lies in the subtree of link i."""
    while j >= 0 and j != i:
        j = parents[j]
    return j == i


def pinocchio_terms(model, q, qd, qdd) -> dict[str, np.ndarray]:
    """M, V, G, C and tau from Pinocchio's rnea, crba, nonLinearEffects, computeGeneralizedGravity
    and computeCoriolisMatrix (V = nle - g, REFERENCE oracles)."""
    import pinocchio as pin

    data = model.createData()
    q, qd, qdd = (np.asarray(x, dtype=float) for x in (q, qd, qdd))
    tau = pin.rnea(model, data, q, qd, qdd).copy()
    M = pin.crba(model, data, q).copy()
    M = np.triu(M) + np.triu(M, 1).T
    G = pin.computeGeneralizedGravity(model, data, q).copy()
    V = pin.nonLinearEffects(model, data, q, qd).copy() - G
    C = pin.computeCoriolisMatrix(model, data, q, qd).copy()
    return {"tau": tau, "M": M, "G": G, "V": V, "C": C}


def pinocchio_constraint_dynamics(robot: Robot, model, q, qd, tau) -> np.ndarray:
    """qdd of the closed chain from Pinocchio's `constraintDynamics` (after `initConstraintDynamics`)
    on `model` (`to_pinocchio`): a point loop as a `RigidConstraintModel` CONTACT_3D between the
    two closing frames, a weld as CONTACT_6D, a revolute loop as two CONTACT_3D points on the hinge
    axis (6 rows of rank 5: Pinocchio's proximal solver takes the redundant row); LOCAL frames."""
    import pinocchio as pin

    models = pin.StdVec_RigidConstraintModel()

    def add(kind, loop, offset):
        ends = []
        for link, pose in ((loop.a, loop.a_pose), (loop.b, loop.b_pose)):
            T = _numeric(sp.Matrix(pose) * sp.Matrix([[1, 0, 0, offset[0]], [0, 1, 0, offset[1]], [0, 0, 1, offset[2]], [0, 0, 0, 1]]))
            ends += [0 if link < 0 else link + 1, pin.SE3(T[:3, :3], T[:3, 3])]
        models.append(pin.RigidConstraintModel(kind, model, *ends, pin.ReferenceFrame.LOCAL))

    for loop in robot.loops:
        if loop.type == "weld":
            add(pin.ContactType.CONTACT_6D, loop, (0, 0, 0))
        else:
            add(pin.ContactType.CONTACT_3D, loop, (0, 0, 0))
        if loop.type == "revolute":
            u = _numeric(loop.axis).ravel()
            add(pin.ContactType.CONTACT_3D, loop, tuple(0.1 * u / np.linalg.norm(u)))
    datas = pin.StdVec_RigidConstraintData()
    for m in models:
        datas.append(m.createData())
    data = model.createData()
    pin.initConstraintDynamics(model, data, models, datas)
    settings = pin.ProximalSettings(1e-14, 1e-10, 200)
    return pin.constraintDynamics(model, data, np.asarray(q, float), np.asarray(qd, float), np.asarray(tau, float),
                                  models, datas, settings).copy()
