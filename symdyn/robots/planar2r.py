"""The planar two-link arm of Craig's worked example (Introduction to Robotics, ch. 6).

Point masses m1, m2 at the distal ends of links of lengths l1, l2, parallel joint axes, gravity g
along -Y_0. Modified DH: row 2 has a_1 = l1. All parameters are symbols, p = (l1, l2, m1, m2, g).
"""

import sympy as sp

from ..model.builders import DH, from_mdh

DESCRIPTION = "planar two-link arm, point masses, symbolic parameters l1, l2, m1, m2, g (Craig, Introduction to Robotics, ch. 6 example)"


def build():
    m1, m2, l1, l2, g = sp.symbols("m1 m2 l1 l2 g", real=True)
    rows = [
        DH(a=0, alpha=0, d=0, theta=0, mass=m1, com=(l1, 0, 0)),
        DH(a=l1, alpha=0, d=0, theta=0, mass=m2, com=(l2, 0, 0)),
    ]
    robot = from_mdh(rows, name="planar2r", gravity=(0, -g, 0), tool=sp.Matrix([[1, 0, 0, l2], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]), source=DESCRIPTION)
    return robot.replace(parameter_order=(l1, l2, m1, m2, g))  # p = (l1, l2, m1, m2, g), as examples/planar2r.toml declares
