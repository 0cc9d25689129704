"""Forward kinematics: the tool pose, every tip's (`Robot.tips`) and every joint frame's in the base
frame, from the joint transforms of the recursion (`symdyn.algorithms.kinematics.JointTransforms.pose`):

    ^{0}T_i = ^{0}T_p X_tree_i Motion_i(q_i + offset_i),    ^{0}T_tool = ^{0}T_n T_tool

(Craig 3.6, the link transformations concatenated; the same sines and cosines as every other
term). Each entry of R and p is a named intermediate, so a chain shares its prefixes.
"""

from __future__ import annotations

from ..model import spatial
from ..programs.matrix import Matrix

__all__ = ["tool_pose", "forward_kinematics", "tip_poses", "link_poses"]


def tool_pose(d, kin) -> tuple[Matrix, Matrix]:
    """^{0}R and ^{0}P of the tool frame (`Robot.tool` on the last link)."""
    frame = d.robot.frame("tool")
    return kin.frame_pose(frame.link, frame.pose)


def forward_kinematics(d):
    """T(q): the tool frame in the base frame, 4 x 4."""
    record = d.recorder()
    R, p = tool_pose(d, d.kinematics(record))
    return d.program("forward_kinematics", record, spatial.transform(R, p))


def tip_poses(d):
    """^{0}T_k(q) of every tip k (`Robot.tips`, the tool first), stacked: rows 4k..4k+3 (4 ntips x 4)."""
    record = d.recorder()
    kin = d.kinematics(record)
    return d.program("tip_poses", record,
                     Matrix.vstack(*[spatial.transform(*kin.frame_pose(f.link, f.pose)) for f in d.robot.tips]))


def link_poses(d):
    """^{0}T_i(q) of every joint frame {i}, stacked: rows 4i..4i+3 hold ^{0}T_i (4n x 4, n links;
    a floating base's own pose, from q's position and quaternion, first)."""
    record = d.recorder()
    kin = d.kinematics(record)
    poses = [spatial.transform(*kin.pose(i)) for i in range(len(d.robot.links))]
    return d.program("link_poses", record, Matrix.vstack(*poses))
