"""The PUMA 560 in standard DH with Corke's dynamic parameters.

Source: P. Corke and B. Armstrong-Helouvry, "A search for consensus among model parameters reported
for the PUMA 560 robot", ICRA 1994, as encoded in Corke's Robotics Toolbox
(`roboticstoolbox/models/DH/Puma560.py`, `mdl_puma560.m`): link masses, centres of mass and inertias
about them in the DH link frames, motor inertia Jm, gear ratio G, motor-side viscous B and Coulomb
friction Tc (level for positive, negative speed). The joint sees G^2 Jm, G^2 B and |G| Tc. The base
height d1 = 0 as in `mdl_puma560.m` (it does not enter the dynamics).
"""

import sympy as sp

from ..model.builders import DH, from_dh

DESCRIPTION = "PUMA 560, standard DH, Corke & Armstrong-Helouvry 1994 parameters (Robotics Toolbox)"

deg = sp.pi / 180


def build():
    pi = sp.pi
    rows = [
        DH(d=0, a=0, alpha=pi / 2, mass=0, com=(0, 0, 0), inertia=(0, 0.35, 0, 0, 0, 0),
           motor_inertia=200e-6, gear_ratio=-62.6111, viscous=1.48e-3, coulomb=(0.395, -0.435), limits=(-160 * deg, 160 * deg)),
        DH(d=0, a=0.4318, alpha=0, mass=17.4, com=(-0.3638, 0.006, 0.2275), inertia=(0.13, 0.524, 0.539, 0, 0, 0),
           motor_inertia=200e-6, gear_ratio=107.815, viscous=0.817e-3, coulomb=(0.126, -0.071), limits=(-45 * deg, 225 * deg)),
        DH(d=0.15005, a=0.0203, alpha=-pi / 2, mass=4.8, com=(-0.0203, -0.0141, 0.070), inertia=(0.066, 0.086, 0.0125, 0, 0, 0),
           motor_inertia=200e-6, gear_ratio=-53.7063, viscous=1.38e-3, coulomb=(0.132, -0.105), limits=(-225 * deg, 45 * deg)),
        DH(d=0.4318, a=0, alpha=pi / 2, mass=0.82, com=(0, 0.019, 0), inertia=(1.8e-3, 1.3e-3, 1.8e-3, 0, 0, 0),
           motor_inertia=33e-6, gear_ratio=76.0364, viscous=71.2e-6, coulomb=(11.2e-3, -16.9e-3), limits=(-110 * deg, 170 * deg)),
        DH(d=0, a=0, alpha=-pi / 2, mass=0.34, com=(0, 0, 0), inertia=(0.3e-3, 0.4e-3, 0.3e-3, 0, 0, 0),
           motor_inertia=33e-6, gear_ratio=71.923, viscous=82.6e-6, coulomb=(9.26e-3, -14.5e-3), limits=(-100 * deg, 100 * deg)),
        DH(d=0, a=0, alpha=0, mass=0.09, com=(0, 0, 0.032), inertia=(0.15e-3, 0.15e-3, 0.04e-3, 0, 0, 0),
           motor_inertia=33e-6, gear_ratio=76.686, viscous=36.7e-6, coulomb=(3.96e-3, -10.5e-3), limits=(-266 * deg, 266 * deg)),
    ]
    return from_dh(rows, name="puma560", source=DESCRIPTION)
