"""The PUMA 560 in Craig's modified DH with the Armstrong, Khatib and Burdick parameters.

Source: B. Armstrong, O. Khatib, J. Burdick, "The explicit dynamic model and inertial parameters of
the PUMA 560 arm", ICRA 1986, as encoded in Corke's Robotics Toolbox for MATLAB
(`models/mdl_puma560akb.m`): modified DH rows, masses, centres of mass and inertias in the AKB
frames, motor inertia Jm and gear ratio G. The file gives no friction.
"""

import sympy as sp

from ..model.builders import DH, from_mdh

DESCRIPTION = "PUMA 560, modified DH, Armstrong, Khatib & Burdick 1986 parameters (mdl_puma560akb.m)"


def build():
    pi = sp.pi
    rows = [
        DH(alpha=0, a=0, d=0, mass=0, com=(0, 0, 0), inertia=(0, 0, 0.35, 0, 0, 0), motor_inertia=291e-6, gear_ratio=-62.6111),
        DH(alpha=-pi / 2, a=0, d=0.2435, mass=17.4, com=(0.068, 0.006, -0.016), inertia=(0.13, 0.524, 0.539, 0, 0, 0),
           motor_inertia=409e-6, gear_ratio=107.815),
        DH(alpha=0, a=0.4318, d=-0.0934, mass=4.8, com=(0, -0.070, 0.014), inertia=(0.066, 0.0125, 0.066, 0, 0, 0),
           motor_inertia=299e-6, gear_ratio=-53.7063),
        DH(alpha=pi / 2, a=-0.0203, d=0.4331, mass=0.82, com=(0, 0, -0.019), inertia=(1.8e-3, 1.8e-3, 1.3e-3, 0, 0, 0),
           motor_inertia=35e-6, gear_ratio=76.0364),
        DH(alpha=-pi / 2, a=0, d=0, mass=0.34, com=(0, 0, 0), inertia=(0.3e-3, 0.3e-3, 0.4e-3, 0, 0, 0), motor_inertia=35e-6, gear_ratio=71.923),
        DH(alpha=pi / 2, a=0, d=0, mass=0.09, com=(0, 0, 0.032), inertia=(0.15e-3, 0.15e-3, 0.04e-3, 0, 0, 0), motor_inertia=35e-6, gear_ratio=76.686),
    ]
    return from_mdh(rows, name="puma560_mdh", source=DESCRIPTION)
