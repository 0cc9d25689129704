"""A Gough-Stewart platform, 6-UPS: six legs, each a universal joint on the base, an actuated
prismatic joint (the leg's extension) and a ball joint on the moving platform.

The spanning tree: the six legs, and the platform on the first leg's end by a ball joint; five
point loops close the other legs' ends on the platform (15 equations, six degrees of freedom,
every passive velocity determined by the six extensions). Joints in pairs on a base circle of
radius 0.5 m and a platform circle of radius 0.3 m (30 degrees apart within a pair), 0.6 m high
at q = 0 (every extension zero, the platform's quaternion the identity), where the loops are
closed; legs of a cylinder (1.5 kg) and a rod (0.8 kg), a 10 kg platform. Representative numbers,
not a particular machine's published data.
"""

from __future__ import annotations

import numpy as np

from ..io.description import parse_description
from .mechanisms import frame_along_z, joint, loop, rod_inertia

DESCRIPTION = ("Gough-Stewart platform 6-UPS (representative parameters: base radius 0.5 m, platform 0.3 m, "
               "0.6 m high; 10 kg platform); 5 point loops")

BASE_RADIUS, PLATFORM_RADIUS, HEIGHT, PAIR = 0.5, 0.3, 0.6, np.radians(30.0)
CYLINDER_MASS, ROD_MASS, PLATFORM_MASS, LENGTH = 1.5, 0.8, 10.0, 0.4


def _points(radius: float, shift: float) -> list[np.ndarray]:
    angles = [2 * np.pi * k / 3 + shift + s * PAIR / 2 for k in range(3) for s in (-1, 1)]
    return [radius * np.array([np.cos(a), np.sin(a), 0.0]) for a in angles]


def _text() -> str:
    base = _points(BASE_RADIUS, 0.0)
    top = _points(PLATFORM_RADIUS, np.pi / 3)
    top = [top[(k - 1) % 6] + np.array([0, 0, HEIGHT]) for k in range(6)]  # each base joint to the nearest joint of the next pair
    text = ['name = "stewart"', 'convention = "frames"', f'source = "{DESCRIPTION}"', "gravity = [0, 0, -9.81]", "",
            "[tool]", 'link = "platform"', "xyz = [0, 0, 0]", ""]
    tables = []
    for k in range(6):
        leg = top[k] - base[k]
        R = frame_along_z(leg, base[k])  # z along the leg, x outward
        tables.append(joint(f"cylinder{k + 1}", "base", "universal", base[k], R, axes=((1, 0, 0), (0, 1, 0)),
                            actuated=False, mass=CYLINDER_MASS, com=(0, 0, LENGTH / 2),
                            inertia=rod_inertia(CYLINDER_MASS, LENGTH, 0.04, "z")))
        tables.append(joint(f"rod{k + 1}", f"cylinder{k + 1}", "prismatic", (0, 0, np.linalg.norm(leg)), axis=(0, 0, 1),
                            mass=ROD_MASS, com=(0, 0, -LENGTH / 2), inertia=rod_inertia(ROD_MASS, LENGTH, 0.02, "z")))
        if k == 0:  # the platform on the first leg's end, world-aligned at q = 0, its centre of mass at the circle's centre
            tables.append(joint("platform", "rod1", "spherical", (0, 0, 0), R.T, actuated=False, mass=PLATFORM_MASS,
                                com=np.array([0, 0, HEIGHT]) - top[0], inertia=(0.25, 0.25, 0.45, 0, 0, 0)))
    loops = [loop(f"leg{k + 1}", "platform", top[k] - top[0], f"rod{k + 1}", (0, 0, 0)) for k in range(1, 6)]
    return "\n".join(text) + "\n" + "".join(tables) + "".join(loops)


def build():
    return parse_description(_text(), filename="stewart.toml")
