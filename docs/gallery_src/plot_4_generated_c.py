"""
Generated C, compiled and called
================================

``symdyn generate planar2r --target c`` writes C99 with no dependency but ``math.h``. Here the
mass matrix function is printed, then the whole file compiled by the system compiler and called
(``dynamics.compiled()``), next to the NumPy module.
"""

import numpy as np

import symdyn
from symdyn.export import c

robot = symdyn.load("planar2r").substitute({"l1": 0.5, "l2": 0.4, "m1": 2.0, "m2": 1.0, "g": 9.81})
dynamics = symdyn.derive(robot, ["M", "G", "tau"])
source = c.export(dynamics)["planar2r_dynamics.c"]
start = source.index("void planar2r_mass_matrix(")
print(source[start:source.index("\n}\n", start) + 3])

# %%
compiled = dynamics.compiled()
q = np.array([0.3, -0.7])
print(compiled.mass_matrix(q))
print(np.abs(compiled.mass_matrix(q) - dynamics.numpy().mass_matrix(q)).max())
