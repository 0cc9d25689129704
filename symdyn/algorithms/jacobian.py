"""The geometric Jacobian of the tool and its time derivative along the motion, from the joint
transforms of the recursion, never by differentiating expressions.

Columns (Craig ch. 5; Siciliano et al. 3.1): with joint i's motion subspace (S_w; S_v) in its frame
(`symdyn.model.joints`: (Z; 0) revolute, (0; Z) prismatic) carried to the base, w_i = ^{0}R_i S_w and
v_i = ^{0}R_i S_v, the column of joint i is

    J_i = (v_i + w_i x (p_tool - p_i);  w_i)

for the joints that move the tool's link (zero for the others, in a tree): rows 1-3 the linear
velocity of the tool origin, rows 4-6 the angular velocity, both in base-frame axes (Pinocchio's
LOCAL_WORLD_ALIGNED). The tool Jacobian has the same rows in tool-frame axes (Pinocchio's LOCAL;
Modern Robotics' body Jacobian J_b with its two halves swapped): blockdiag(R^T, R^T) J. The tip
Jacobians stack the same for every tip (`Robot.tips`: a tree's tips, a legged robot's feet, the
contact Jacobians), so that the tip wrenches give tau_tip = sum_k J_k^T f_k.

`Jdot qd` is the tool's classical acceleration at qdd = 0, from Craig's outward recursion
(`symdyn.algorithms.rnea.outward`, gravity off, qdd = 0): the last link's w, wd and vd in its own
frame give the tool origin's acceleration vd + wd x p_t + w x (w x p_t) = vd + U p_t and the angular
acceleration wd, which ^{0}R_n turns into base-frame axes. So d/dt (J qd) = J qdd + Jdot qd.
"""

from __future__ import annotations

from ..programs.matrix import Matrix
from ..programs.program import Program, named_vector
from . import rnea

__all__ = ["tool_columns", "frame_columns", "local_columns", "jacobian", "tool_jacobian", "tip_jacobians",
           "jacobian_dot_qd", "tool_acceleration"]


def tool_columns(d, kin, record) -> tuple[Matrix, Matrix]:
    """J (6 x n, base-frame axes) of the tool frame, and the tool's ^{0}R (`frame_columns`)."""
    return frame_columns(d, kin, record, d.robot.frame("tool"))


def frame_columns(d, kin, record, frame) -> tuple[Matrix, Matrix]:
    """J (6 x n, base-frame axes) of `frame` (a `Robot` frame), and its ^{0}R; a free-flyer root
    gives six columns, its linear then angular velocity in the base body's frame (Pinocchio's)."""
    R_t, p_t = kin.frame_pose(frame.link, frame.pose)
    J = Matrix.zeros(6, d.n)
    first = d.robot.v_index()
    for i in kin.chain(frame.link):
        R_i, p_i = kin.pose(i)
        S_w, S_v = kin.subspace(i)
        for c in range(S_w.shape[1]):  # one column per velocity coordinate (six for a free-flyer)
            w = named_vector(record, R_i * S_w[:, c])
            v = named_vector(record, R_i * S_v[:, c])
            if any(x != 0 for x in w):
                v = named_vector(record, v + w.cross(named_vector(record, p_t - p_i)))
            J[:3, first[i] + c] = v
            J[3:, first[i] + c] = w
    return J, R_t


def jacobian(d):
    """J(q), 6 x n, linear rows then angular, base-frame axes."""
    record = d.recorder()
    J, _ = tool_columns(d, d.kinematics(record), record)
    return d.program("jacobian", record, J)


def local_columns(d, kin, record, frame) -> Matrix:
    """The Jacobian of `frame` in its own axes, 6 x n: ^{0}R_frame^T on both halves of each column
    of `frame_columns` (Pinocchio LOCAL)."""
    J, R_t = frame_columns(d, kin, record, frame)
    Rt = R_t.T
    out = Matrix.zeros(6, d.n)
    for i in range(d.n):
        out[:3, i] = named_vector(record, Rt * J[:3, i])
        out[3:, i] = named_vector(record, Rt * J[3:, i])
    return out


def tool_jacobian(d):
    """J(q) in tool-frame axes, 6 x n: ^{0}R_tool^T on both halves of each column."""
    record = d.recorder()
    return d.program("tool_jacobian", record, local_columns(d, d.kinematics(record), record, d.robot.frame("tool")))


def tip_jacobians(d):
    """J_k(q) of every tip k (`Robot.tips`, the tool first), each in its tip's axes, stacked
    6 ntips x n: rows 6k..6k+5 hold tip k's, so that tau_tip = J_tips^T f_tip. One kinematics on
    one recorder: the tips share their joints' poses and axes."""
    record = d.recorder()
    kin = d.kinematics(record)
    blocks = [local_columns(d, kin, record, frame) for frame in d.robot.tips]
    return d.program("tip_jacobians", record, Matrix.vstack(*blocks))


def jacobian_dot_qd(d):
    """Jdot(q, qd) qd in base-frame axes: the tool's classical acceleration at qdd = 0, in the
    robot's own frames or in the recursion's (`Derivation.dynamic`; the tool's motion is the
    same in any), whichever program is shorter."""
    candidates = [tool_acceleration(d, robot) for robot in ((d.dynamic, d.robot) if d.dynamic is not d.robot else (d.robot,))]
    return min(candidates, key=lambda p: sum(p.operations()[k] for k in ("mul", "add")))


def tool_acceleration(d, robot) -> Program:
    """The `jacobian_dot_qd` program in the frames of `robot`: `d.robot`, or `d.dynamic` (the
    task-space bias takes it there, with the recursion it shares)."""
    record = d.recorder()
    kin = d.shared_kinematics(record) if robot is d.dynamic else d.kinematics(record)
    frame = robot.frame("tool")
    motion = rnea.outward(robot, d.q, d.qd, d.zeros, kin, record, gravity=False)
    k = frame.link
    p_t = kin.constant(frame.pose[:3, 3])
    a = named_vector(record, motion.vd[k] + motion.U[k] * p_t)
    R_k, _ = kin.pose(k)
    linear = named_vector(record, R_k * a)
    angular = named_vector(record, R_k * motion.wd[k])
    return d.program("jacobian_dot_qd", record, Matrix.vstack(linear, angular))
