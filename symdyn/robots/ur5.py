"""The Universal Robots UR5 (CB3) in standard DH.

Sources: Universal Robots, "DH parameters for calculations of kinematics and dynamics" (UR5 row:
DH table, link masses, centres of mass in the DH frames). UR publishes no inertia tensors; the
principal moments here are the ROS `ur_description` values (also in example-robot-data's
`ur5_robot.urdf`), with each link's long axis mapped onto the DH frame's axes. The forearm mass is
2.275 kg as in ur_description (UR's page and the Robotics Toolbox list 2.33).

This is not the parameter set of ur_description's `ur5_robot.urdf` (example-robot-data): that file
puts every centre of mass on its link's axis (upper arm 0.28 m, forearm 0.25 m along it, the wrists
at their joint origins), so the two models' M(q) differ (diagonal at q = 0: 3.93, 3.80, 0.96, ...
here, 4.38, 3.97, 0.84, ... from the URDF). To match a controller or simulator that reads the URDF,
load the URDF itself: `symdyn.load("ur5_robot.urdf", tip="tool0")`.
"""

import sympy as sp

from ..model.builders import DH, from_dh

DESCRIPTION = ("UR5 (CB3), standard DH, UR's published parameters (masses, centres of mass; inertias from ROS "
               "ur_description), not those of the ur_description URDF")


def build():
    pi = sp.pi
    rows = [
        DH(d=0.089159, a=0, alpha=pi / 2, mass=3.7, com=(0, -0.02561, 0.00193),
           inertia=(0.010267495893, 0.00666, 0.010267495893, 0, 0, 0), limits=(-2 * pi, 2 * pi)),
        DH(d=0, a=-0.425, alpha=0, mass=8.393, com=(0.2125, 0, 0.11336),
           inertia=(0.0151074, 0.22689067591, 0.22689067591, 0, 0, 0), limits=(-2 * pi, 2 * pi)),
        DH(d=0, a=-0.39225, alpha=0, mass=2.275, com=(0.15, 0, 0.0265),
           inertia=(0.004095, 0.049443313556, 0.049443313556, 0, 0, 0), limits=(-pi, pi)),
        DH(d=0.10915, a=0, alpha=pi / 2, mass=1.219, com=(0, -0.0018, 0.01634),
           inertia=(0.111172755531, 0.21942, 0.111172755531, 0, 0, 0), limits=(-2 * pi, 2 * pi)),
        DH(d=0.09465, a=0, alpha=-pi / 2, mass=1.219, com=(0, 0.0018, 0.01634),
           inertia=(0.111172755531, 0.21942, 0.111172755531, 0, 0, 0), limits=(-2 * pi, 2 * pi)),
        DH(d=0.0823, a=0, alpha=0, mass=0.1879, com=(0, 0, -0.001159),
           inertia=(0.0171364731454, 0.0171364731454, 0.033822, 0, 0, 0), limits=(-2 * pi, 2 * pi)),
    ]
    return from_dh(rows, name="ur5", source=DESCRIPTION)
