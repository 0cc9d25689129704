"""Reading an untrusted model file: bounded in size, plausible numbers, errors as one `ModelError`
naming the file (and the element)."""

from __future__ import annotations

import os

from ..model.robot import ModelError

__all__ = ["read_bounded", "check_magnitude", "MAX_MAGNITUDE"]

MAX_MAGNITUDE = 1e6  # SI units: no plausible robot has a larger length, mass, inertia or friction


def read_bounded(path: str | os.PathLike, max_bytes: int) -> tuple[str, bytes]:
    """The file's base name (for the messages about its content, which reach generated files: no
    absolute paths) and at most `max_bytes + 1` bytes, so that the parser can tell an oversized
    file from one at the limit. A file that cannot be read is named as given (its folder is often
    the mistake)."""
    filename = os.path.basename(os.fspath(path))
    try:
        with open(path, "rb") as file:
            return filename, file.read(max_bytes + 1)
    except OSError as exc:
        raise ModelError(os.fspath(path), f"cannot read: {exc.strerror or exc}") from None


def check_magnitude(x: float, where: str, what: str) -> float:
    """`x`, if |x| <= `MAX_MAGNITUDE`; else `ModelError(where, ...)` naming `what` (if given)."""
    if not abs(x) <= MAX_MAGNITUDE:
        raise ModelError(where, f"{what + ': ' if what else ''}{x:.6g} is too large (|x| <= 1e6 in SI units)")
    return x
