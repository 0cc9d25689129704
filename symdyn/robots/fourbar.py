"""A planar four-bar linkage (crank-rocker): the textbook closed chain (Norton, Design of Machinery,
ch. 4 and 11; Waldron & Kinzel 3.2), written in the "frames" description convention.

Ground pivots O2 = (0, 0) and O4 = (d, 0) in the base's x-y plane, gravity along -y; the crank
(length a) turns about O2, the coupler (b) hangs from the crank's end, the rocker (c) turns about
O4; a point loop joins the coupler's end to the rocker's end. The spanning tree is crank-coupler
and rocker, all hinges about z. The crank is actuated, the coupler and rocker joints are passive.
Slender bars of uniform density: the centre of mass at mid-length, I = m L^2 / 12 across the bar.
Grashof: a + b <= c + d, so the crank turns fully.
"""

from ..io.description import parse_description

DESCRIPTION = ("planar four-bar crank-rocker, textbook parameters (a = 0.1, b = 0.3, c = 0.25, d = 0.3 m; slender bars), "
               "a closed chain with one point loop (Norton, Design of Machinery, ch. 4)")

A, B, C, D = 0.1, 0.3, 0.25, 0.3  # crank, coupler, rocker, ground (m)
MASSES = (0.2, 0.6, 0.5)  # crank, coupler, rocker (kg)


def _bar(mass: float, length: float) -> str:
    i = mass * length**2 / 12
    return f"mass = {mass!r}\ncom = [{length / 2!r}, 0, 0]\ninertia = [1e-06, {i!r}, {i!r}, 0, 0, 0]\n"


TOML = f'''name = "fourbar"
convention = "frames"
source = "{DESCRIPTION}"
gravity = [0, -9.81, 0]

[tool]
link = "coupler"
xyz = [{B / 2!r}, 0.05, 0]   # a coupler point, off the bar: its curve is the four-bar's output

[[joint]]
name = "crank"
parent = "base"
{_bar(MASSES[0], A)}
[[joint]]
name = "coupler"
parent = "crank"
xyz = [{A!r}, 0, 0]
actuated = false
{_bar(MASSES[1], B)}
[[joint]]
name = "rocker"
parent = "base"
xyz = [{D!r}, 0, 0]
actuated = false
{_bar(MASSES[2], C)}
[[loop]]
name = "pin"
type = "point"
a = "coupler"
a_xyz = [{B!r}, 0, 0]
b = "rocker"
b_xyz = [{C!r}, 0, 0]
'''


def build():
    return parse_description(TOML, filename="fourbar.toml")
