"""Two PUMA 560 arms on one fixed base: a tree of two six-joint branches.

Source: each arm is `puma560_mdh`, Craig's modified DH with the parameters of B. Armstrong,
O. Khatib, J. Burdick, "The explicit dynamic model and inertial parameters of the PUMA 560 arm",
ICRA 1986 (as in Corke's `mdl_puma560akb.m`). The mounting is symdyn's: the two shoulder axes
vertical and parallel, 1 m apart along the base x axis (a0 = -0.5 m and +0.5 m in the first rows).
The joints are left_joint1..6 and right_joint1..6 (depth-first, Pinocchio's order). The tool
frame is on the left arm's flange, the frame "right_tool" on the right arm's: f_tip = (the left
tool's wrench, the right tool's), six entries each. The 72 entries
of M between the arms are exact zeros (80 of 144 with the PUMA's own).
"""

import dataclasses

from ..model.builders import BASE, from_mdh
from ..model.robot import Frame
from . import puma560_mdh

DESCRIPTION = "two PUMA 560 arms 1 m apart on one base (a tree), Armstrong, Khatib & Burdick 1986 parameters"


def build():
    arm = puma560_mdh.build().table
    rows = []
    for side, a0 in (("left", -0.5), ("right", 0.5)):
        for i, row in enumerate(arm, start=1):
            changes = dict(name=f"{side}_link{i}")
            if i == 1:
                changes.update(a=a0, parent=BASE)
            rows.append(dataclasses.replace(row, **changes))
    robot = from_mdh(rows, name="dual_puma560", source=DESCRIPTION)
    links = tuple(link.replace(joint_name=link.name.replace("link", "joint")) for link in robot.links)
    return robot.replace(links=links, tool_link=5, frames=(Frame("right_tool", 11),))
