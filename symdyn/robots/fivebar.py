"""A planar five-bar linkage: the two-degree-of-freedom parallel arm (the DexTAR and the textbook
R-RR-R-R mechanism; Merlet, Parallel Robots, ch. 2), written in the "frames" description convention.

Two actuated cranks turn about base pivots 0.25 m apart (x axis), two distal bars join at the
end effector, where a point loop closes the chain (the point's out-of-plane row is dependent and
dropped: two independent loop rows, two degrees of freedom). Gravity along -y (the arm in a
vertical plane). Slender bars of uniform density; q = 0 is an assembled configuration.
"""

from __future__ import annotations

import numpy as np

from ..io.description import parse_description
from .mechanisms import joint, loop, rod_inertia

DESCRIPTION = ("planar five-bar parallel arm, representative parameters (base 0.25 m, cranks 0.2 m, distal bars "
               "0.3 m; slender bars), two actuated cranks, one point loop (Merlet, Parallel Robots, ch. 2)")

BASE, CRANK, DISTAL = 0.25, 0.2, 0.3
CRANK_MASS, DISTAL_MASS = 0.4, 0.5
HOME = np.radians(100.0), np.radians(80.0)  # the cranks' angles at q = 0 (the left one leaning outward)


def _text() -> str:
    pivots = [np.zeros(3), np.array([BASE, 0.0, 0.0])]
    elbows = [p + CRANK * np.array([np.cos(a), np.sin(a), 0.0]) for p, a in zip(pivots, HOME)]
    # the end effector above the middle: both distal bars reach it
    half = (elbows[1] - elbows[0]) / 2
    middle = elbows[0] + half
    up = np.array([-half[1], half[0], 0.0]) / np.linalg.norm(half)
    tip = middle + up * np.sqrt(DISTAL**2 - half @ half)
    text = ['name = "fivebar"', 'convention = "frames"', f'source = "{DESCRIPTION}"', "gravity = [0, -9.81, 0]", "",
            "[tool]", 'link = "distal1"', f"xyz = [{DISTAL!r}, 0, 0]", ""]
    tables = []
    for k, (pivot, angle, elbow) in enumerate(zip(pivots, HOME, elbows), start=1):
        c, s = np.cos(angle), np.sin(angle)
        tables.append(joint(f"crank{k}", "base", "revolute", pivot, np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]]),
                            mass=CRANK_MASS, com=(CRANK / 2, 0, 0), inertia=rod_inertia(CRANK_MASS, CRANK, 0.01)))
        d = tip - elbow
        turn = np.arctan2(d[1], d[0]) - angle  # the distal bar along d at q = 0
        c, s = np.cos(turn), np.sin(turn)
        tables.append(joint(f"distal{k}", f"crank{k}", "revolute", (CRANK, 0, 0), np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]]),
                            actuated=False, mass=DISTAL_MASS, com=(DISTAL / 2, 0, 0), inertia=rod_inertia(DISTAL_MASS, DISTAL, 0.01)))
    return "\n".join(text) + "\n" + "".join(tables) + loop("tip", "distal1", (DISTAL, 0, 0), "distal2", (DISTAL, 0, 0))


def build():
    return parse_description(_text(), filename="fivebar.toml")
