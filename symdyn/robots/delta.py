"""A Delta robot (Clavel's parallel arm): three actuated arms on a triangle of the base, each
driving a parallelogram of two rods to the moving platform, which stays parallel to the base.

Each rod is a U-S rod: a universal joint at the arm's end and a ball joint on the platform (the
usual model of a parallelogram with spherical joints, without the rods' free spin). The spanning
tree: the three arms, their six rods, and the platform on the first rod by a ball joint; five
point loops close the other rods on the platform (15 equations, three degrees of freedom).
Dimensions and masses of the order of a light pick-and-place Delta (base radius 0.2 m, arms
0.35 m, rods 0.8 m, platform radius 0.05 m, parallelogram width 0.1 m; carbon rods): representative
numbers, not a vendor's published data. At q = 0 (the arms 30 degrees below the horizontal, the
platform's quaternion the identity) the loops are closed.
"""

from __future__ import annotations

import numpy as np

from ..io.description import parse_description
from .mechanisms import frame_of, joint, loop, rod_inertia

DESCRIPTION = ("Delta robot: three actuated arms, U-S rod parallelograms, a ball-jointed platform "
               "(representative parameters, not a vendor's: base radius 0.2 m, arms 0.35 m, rods 0.8 m); 5 point loops")

BASE_RADIUS, ARM, ROD, PLATFORM_RADIUS, WIDTH = 0.2, 0.35, 0.8, 0.05, 0.1
ARM_MASS, ROD_MASS, PLATFORM_MASS = 0.3, 0.05, 0.4
HOME = np.radians(30.0)  # the arms' angle below the horizontal at q = 0


def _text() -> str:
    down = np.array([0.0, 0.0, -1.0])
    legs = []
    for k in range(3):
        phi = 2 * np.pi * k / 3
        radial = np.array([np.cos(phi), np.sin(phi), 0.0])
        tangent = np.array([-np.sin(phi), np.cos(phi), 0.0])
        arm_dir = radial * np.cos(HOME) + down * np.sin(HOME)
        R_arm = frame_of(arm_dir, tangent)  # x along the arm, z the hinge axis (the tangent)
        elbow = BASE_RADIUS * radial + ARM * arm_dir
        legs.append((radial, tangent, R_arm, elbow))
    # the platform's height: each rod from the elbow +- w/2 t to the platform's point +- w/2 t has length ROD
    offset = (BASE_RADIUS + ARM * np.cos(HOME) - PLATFORM_RADIUS)
    height = legs[0][3][2] - np.sqrt(ROD**2 - offset**2)
    centre = np.array([0.0, 0.0, height])
    text = ['name = "delta"', 'convention = "frames"', f'source = "{DESCRIPTION}"', "gravity = [0, 0, -9.81]", "",
            "[tool]", 'link = "platform"', "xyz = [0, 0, 0]", ""]
    rod_end = {}
    tables = []
    for k, (radial, tangent, R_arm, elbow) in enumerate(legs, start=1):
        tables.append(joint(f"arm{k}", "base", "revolute", BASE_RADIUS * radial, R_arm, mass=ARM_MASS,
                            com=(ARM / 2, 0, 0), inertia=rod_inertia(ARM_MASS, ARM, 0.02)))
        for side, sign in (("a", 1), ("b", -1)):
            start = elbow + sign * WIDTH / 2 * tangent
            end = centre + PLATFORM_RADIUS * radial + sign * WIDTH / 2 * tangent
            R_rod = frame_of(end - start, tangent)
            tables.append(joint(f"rod{k}{side}", f"arm{k}", "universal", (ARM, 0, sign * WIDTH / 2), R_arm.T @ R_rod,
                                axes=((0, 0, 1), (0, 1, 0)), actuated=False, mass=ROD_MASS, com=(ROD / 2, 0, 0),
                                inertia=rod_inertia(ROD_MASS, ROD, 0.005)))
            rod_end[k, side] = (R_rod, end)
            if (k, side) == (1, "a"):  # the platform hangs from the first rod, world-aligned at q = 0
                tables.append(joint("platform", "rod1a", "spherical", (ROD, 0, 0), R_rod.T, actuated=False,
                                    mass=PLATFORM_MASS, com=(0, 0, 0), inertia=(6e-4, 6e-4, 1e-3, 0, 0, 0)))
    anchor = rod_end[1, "a"][1]
    loops = [loop(f"rod{k}{side}", "platform", rod_end[k, side][1] - anchor, f"rod{k}{side}", (ROD, 0, 0))
             for k in range(1, 4) for side in ("a", "b") if (k, side) != (1, "a")]
    return "\n".join(text) + "\n" + "".join(tables) + "".join(loops)


def build():
    return parse_description(_text(), filename="delta.toml")
