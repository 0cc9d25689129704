"""What is formed once per robot: `per_robot` caches a function of a robot (and further hashable
arguments) by value, since a `Robot` is a frozen dataclass of SymPy values; a robot that cannot be
hashed (a field holding a list) is computed anew each time."""

from __future__ import annotations

import functools

__all__ = ["per_robot"]


def per_robot(function):
    """`function(robot, *args)`, cached (the last 32 argument tuples)."""
    cached = functools.lru_cache(maxsize=32)(function)

    @functools.wraps(function)
    def call(robot, *args):
        try:
            hash(robot)
        except TypeError:
            return function(robot, *args)
        return cached(robot, *args)

    return call
