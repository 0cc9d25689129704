"""The Stanford arm (standard DH, joint 3 prismatic).

Source: Corke's Robotics Toolbox for Python (`roboticstoolbox/models/DH/Stanford.py`, version 1.5),
kinematics from Stanford AIM-177 (Fig. 2.3), dynamics from R. Paul, "Robot Manipulators", 1981,
Tables 6.5 and 6.6. Gear ratios are 1, so Jm acts as reflected rotor inertia. Some centres of mass
in the toolbox table look like unit slips (e.g. r3 = (0, 0, -6.447) m); they are kept verbatim so
that the model matches the toolbox's numbers.
"""

import sympy as sp

from ..model.builders import DH, from_dh

DESCRIPTION = "Stanford arm, standard DH, prismatic joint 3, Paul 1981 parameters via the Robotics Toolbox"

deg = sp.pi / 180
inch = sp.Rational(254, 10000)


def build():
    pi = sp.pi
    rows = [
        DH(d=0.412, a=0, alpha=-pi / 2, mass=9.29, com=(0, 0.0175, -0.1105), inertia=(0.276, 0.255, 0.071, 0, 0, 0),
           motor_inertia=0.953, limits=(-170 * deg, 170 * deg)),
        DH(d=0.154, a=0, alpha=pi / 2, mass=5.01, com=(0, -1.054, 0), inertia=(0.108, 0.018, 0.100, 0, 0, 0),
           motor_inertia=2.193, limits=(-170 * deg, 170 * deg)),
        DH(theta=-pi / 2, d=0, a=0.0203, alpha=0, joint="prismatic", mass=4.25, com=(0, 0, -6.447), inertia=(2.51, 2.51, 0.006, 0, 0, 0),
           motor_inertia=0.782, limits=(12 * inch, 50 * inch)),
        DH(d=0, a=0, alpha=-pi / 2, mass=1.08, com=(0, 0.092, -0.054), inertia=(0.002, 0.001, 0.001, 0, 0, 0),
           motor_inertia=0.106, limits=(-170 * deg, 170 * deg)),
        DH(d=0, a=0, alpha=pi / 2, mass=0.630, com=(0, 0.566, 0.003), inertia=(0.003, 0.0004, 0, 0, 0, 0),
           motor_inertia=0.097, limits=(-90 * deg, 90 * deg)),
        DH(d=0, a=0, alpha=0, mass=0.51, com=(0, 0, 1.554), inertia=(0.013, 0.013, 0.0003, 0, 0, 0),
           motor_inertia=0.020, limits=(-170 * deg, 170 * deg)),
    ]
    return from_dh(rows, name="stanford", source=DESCRIPTION)
