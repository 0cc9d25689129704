"""The 3-link (UR5-like) example robot of the Modern Robotics library, in screw-axis form.

Source: K. Lynch and F. Park, Modern Robotics, and the `modern_robotics` Python package
(`core.py`, docstring of `InverseDynamics`): home poses M_{i-1,i} of the centre-of-mass frames,
spatial inertias G_i, space-frame screw axes S_i and g = (0, 0, -9.8), verbatim (including the
-0.089 in Slist). Joint 1's screw axis there is (1, 0, 1, 0, 1, 0): |w| = sqrt(2), which the
library reads as a rotation by sqrt(2) q1 about (1, 0, 1) / sqrt(2); symdyn does the same.
"""

from ..model.builders import from_poe

DESCRIPTION = "3-link UR5-like arm, parameters of the Modern Robotics library (InverseDynamics docstring)"


def build():
    M01 = [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0.089159], [0, 0, 0, 1]]
    M12 = [[0, 0, 1, 0.28], [0, 1, 0, 0.13585], [-1, 0, 0, 0], [0, 0, 0, 1]]
    M23 = [[1, 0, 0, 0], [0, 1, 0, -0.1197], [0, 0, 1, 0.395], [0, 0, 0, 1]]
    M34 = [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0.14225], [0, 0, 0, 1]]
    diag = lambda *d: [[d[r] if r == c else 0 for c in range(6)] for r in range(6)]  # noqa: E731
    G1 = diag(0.010267, 0.010267, 0.00666, 3.7, 3.7, 3.7)
    G2 = diag(0.22689, 0.22689, 0.0151074, 8.393, 8.393, 8.393)
    G3 = diag(0.0494433, 0.0494433, 0.004095, 2.275, 2.275, 2.275)
    S = [[1, 0, 1, 0, 1, 0], [0, 1, 0, -0.089, 0, 0], [0, 1, 0, -0.089, 0, 0.425]]
    Slist = [[S[j][i] for j in range(3)] for i in range(6)]
    return from_poe([M01, M12, M23, M34], [G1, G2, G3], Slist, gravity=(0, 0, -9.8), name="mr3link", source=DESCRIPTION)
