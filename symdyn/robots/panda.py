"""The Franka Emika Panda in Craig's modified DH with identified physical parameters.

Sources: kinematics from Franka Emika's documentation (modified DH, 7 joints; the flange is 0.107 m
along Z_7); dynamics from C. Gaz, M. Cognetti, A. Oliva, P. Robuffo Giordano, A. De Luca, "Dynamic
Identification of the Franka Emika Panda Robot With Retrieval of Feasible Parameters Using
Penalty-Based Optimization", IEEE RA-L 2019, Supplementary Tables VIII-IX, as in the authors'
`FrankaEmikaPandaDynModel/matlab/ConvertDynPars2VREP/DynPars2VREP.m` (masses, centres of mass in
frame {i}, inertias about them with axes parallel to {i}). Gravity 9.80665 m/s^2 as there. Their
friction model is a sigmoid, not viscous plus Coulomb, and is left out.
"""

import sympy as sp

from ..model.builders import DH, from_mdh

DESCRIPTION = "Franka Emika Panda, modified DH, Gaz et al. 2019 identified parameters"


def build():
    pi = sp.pi
    rows = [
        DH(alpha=0, a=0, d=0.333, mass=4.970684, com=(3.875e-3, 2.081e-3, 0),
           inertia=(0.70337, 0.70661, 0.009117, -1.39e-4, 0.019169, 0.006772), limits=(-2.8973, 2.8973)),
        DH(alpha=-pi / 2, a=0, d=0, mass=0.646926, com=(-3.141e-3, -2.872e-2, 3.495e-3),
           inertia=(7.962e-3, 2.811e-2, 2.5995e-2, -3.925e-3, 7.04e-4, 1.0254e-2), limits=(-1.7628, 1.7628)),
        DH(alpha=pi / 2, a=0, d=0.316, mass=3.228604, com=(2.7518e-2, 3.9252e-2, -6.6502e-2),
           inertia=(3.7242e-2, 3.6155e-2, 1.083e-2, -4.761e-3, -1.2805e-2, -1.1396e-2), limits=(-2.8973, 2.8973)),
        DH(alpha=pi / 2, a=0.0825, d=0, mass=3.587895, com=(-5.317e-2, 1.04419e-1, 2.7454e-2),
           inertia=(2.5853e-2, 1.9552e-2, 2.8323e-2, 7.796e-3, 8.641e-3, -1.332e-3), limits=(-3.0718, -0.0698)),
        DH(alpha=-pi / 2, a=-0.0825, d=0.384, mass=1.225946, com=(-1.1953e-2, 4.1065e-2, -3.8437e-2),
           inertia=(3.5549e-2, 2.9474e-2, 8.627e-3, -2.117e-3, 2.29e-4, -4.037e-3), limits=(-2.8973, 2.8973)),
        DH(alpha=pi / 2, a=0, d=0, mass=1.666555, com=(6.0149e-2, -1.4117e-2, -1.0517e-2),
           inertia=(1.964e-3, 4.354e-3, 5.433e-3, 1.09e-4, 3.41e-4, -1.158e-3), limits=(-0.0175, 3.7525)),
        DH(alpha=pi / 2, a=0.088, d=0, mass=0.735522, com=(1.0517e-2, -4.252e-3, 6.1597e-2),
           inertia=(1.2516e-2, 1.0027e-2, 4.815e-3, -4.28e-4, -7.41e-4, -1.196e-3), limits=(-2.8973, 2.8973)),
    ]
    flange = sp.Matrix([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, sp.Float(0.107)], [0, 0, 0, 1]])
    return from_mdh(rows, name="panda", gravity=(0, 0, sp.Float(-9.80665)), tool=flange, source=DESCRIPTION)
