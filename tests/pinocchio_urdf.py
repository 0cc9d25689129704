"""Pinocchio on a URDF file, at symdyn's coordinates: the oracle of the URDF tests and the sweep.

`snapped_copy` writes the file with the rpy angles symdyn snaps to k pi/2 written as the nearest
double, so that both read the same kinematics; `pinocchio_terms` evaluates Pinocchio's M, V, G
and tau there with the joints matched by name (`symdyn.check.checks.urdf_model`: every joint off the
chain locked at zero, mimic joints through Pinocchio's mimic model).
"""

from __future__ import annotations


import numpy as np

from symdyn.check.checks import JointMap, urdf_model
from urdf_paths import snapped_copy  # noqa: F401 - the one copy, for the sweep and the URDF tests


def relative_error(a, b) -> float:
    a, b = np.asarray(a, float), np.asarray(b, float)
    return float(np.max(np.abs(a - b)) / max(1.0, float(np.max(np.abs(b)))))


def snap_placements(model, tolerance: float) -> None:
    """Set every joint placement's rotation entry within `tolerance` of 0 or +-1 to that value, in
    place: what Pinocchio users do with rounded URDF angles (and bench/c/pin_model.hpp)."""
    import pinocchio as pin

    for j in range(1, model.njoints):
        placement = model.jointPlacements[j]
        R = placement.rotation.copy()
        for exact in (0.0, 1.0, -1.0):
            R[np.abs(R - exact) <= tolerance] = exact
        model.jointPlacements[j] = pin.SE3(R, placement.translation)


def pinocchio_terms(path, chain, coordinates, q, qd, qdd, mimic: bool = False, snap: float = 0.0) -> dict:
    """Pinocchio's M, V, G and tau (no friction, no rotor inertia) of the URDF at `path` for the
    joints `chain` (names; every other joint locked at zero), at the state (q, qd, qdd) of the
    joints `coordinates` (names, in symdyn's order); `mimic` uses Pinocchio's mimic model; `snap`
    snaps the joint placements' rotation entries (`snap_placements`)."""
    import pinocchio as pin

    model, ids = urdf_model(path, chain, coordinates, mimic)
    if snap:
        snap_placements(model, snap)
    joints = JointMap(model, ids)
    assert joints.ok, f"the joints {coordinates} do not map onto Pinocchio's {list(model.names)}"
    data = model.createData()
    P = joints.P
    config, v, a = joints.position(q), P @ np.asarray(qd, float), P @ np.asarray(qdd, float)
    M = pin.crba(model, data, config)
    M = np.triu(M) + np.triu(M, 1).T
    G = pin.computeGeneralizedGravity(model, data, config).copy()
    V = pin.nonLinearEffects(model, data, config, v) - G
    tau = pin.rnea(model, data, config, v, a).copy()
    return {"M": P.T @ M @ P, "V": P.T @ V, "G": P.T @ G, "tau": P.T @ tau}


def robot_terms(robot, path, q, qd, qdd, snap: float = 0.0) -> dict:
    """`pinocchio_terms` for the chain of the symdyn `robot` read from `path`."""
    return pinocchio_terms(path, [link.joint_name for link in robot.links],
                           [link.joint_name for link in robot.coordinate_links], q, qd, qdd, bool(robot.mimic), snap)


def reduced_pinocchio(pin, path, robot):
    """Pinocchio's model of the URDF at `path` with every joint off `robot`'s chain locked at zero,
    its joints in symdyn's order."""
    model = pin.buildModelFromUrdf(str(path))
    names = [link.joint_name for link in robot.links]
    if [model.names[i] for i in range(1, model.njoints)] != names:
        model = pin.buildReducedModel(model, [i for i in range(1, model.njoints) if model.names[i] not in names],
                                      pin.neutral(model))
    assert [model.names[i] for i in range(1, model.njoints)] == names
    assert all(model.joints[i].nq == 1 for i in range(1, model.njoints))
    return model


def pinocchio_tips(pin, model, q, frames, f_tip) -> dict:
    """Pinocchio's side of the tip wrenches at q for the frames named `frames` (symdyn's tip
    order) and f_tip (six per tip, each the wrench tip k exerts on the environment, in its frame):
    `J` the LOCAL frame Jacobians stacked (getFrameJacobian), `T` the poses stacked (oMf),
    `tau_tip` = sum_k J_k^T f_k, and `fext` the external forces on the joints that the wrenches
    mean (-f_k moved to the joint frame), for rnea and aba."""
    data = model.createData()
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    ids = [model.getFrameId(name) for name in frames]
    J = np.vstack([pin.getFrameJacobian(model, data, i, pin.LOCAL) for i in ids])
    T = np.vstack([data.oMf[i].homogeneous for i in ids])
    fext = [pin.Force.Zero() for _ in range(model.njoints)]
    for i, f in zip(ids, np.reshape(f_tip, (-1, 6))):
        frame = model.frames[i]
        fext[frame.parentJoint] = fext[frame.parentJoint] - frame.placement.act(pin.Force(f[:3], f[3:]))
    return {"J": J, "T": T, "tau_tip": J.T @ np.asarray(f_tip, float), "fext": fext}
