"""`symdyn list`: the bundled robots, one a line (a module named `listing`: `list` is a builtin)."""

from __future__ import annotations

NAME = "list"
HELP = "the bundled robots"
DESCRIPTION = ("The bundled robots, one a line: joints, convention, and the parameter set with its source (a URDF "
               "of the same arm may carry another set: the bundled ur5 is UR's published one, not ur_description's).")
EXAMPLES = """example:
  symdyn list"""
DEBUG_OPTION = False  # no options at all, as before


def add_arguments(parser) -> None:
    """No options."""


def run(args) -> int:
    from .. import robots

    for name in robots.NAMES:
        robot = robots.load(name)
        print(f"{name:12} {robot.dof} joints  {robot.convention:4}  {robots.describe(name)}")
    return 0
