"""python -m symdyn: the command line."""

from .commands.cli import console

console()
