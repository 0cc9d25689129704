"""xacro files: expanded to URDF text by the `xacro` package (the optional extra `symdyn[xacro]`).

`expand(path, {"name": "value"})` runs xacro's own processor on the file, with the arguments of
`<xacro:arg>` set as `name:=value` would on xacro's command line, and returns the URDF text, which
the URDF reader then parses like any other file (with its limits: no DOCTYPE, no entities).

xacro is a macro language with Python expressions and `<xacro:include>`: expand only files you
trust, as you would run them. `$(find PKG)` looks packages up in a ROS installation
(`ament_index_python`, which is not on the package index): without ROS, such a file is refused
with one line saying so; expand it where ROS is installed (`xacro FILE > FILE.urdf`).
"""

from __future__ import annotations

import contextlib
import io
import os
import re

from ..model.robot import ModelError

__all__ = ["EXTENSION", "HINT", "expand", "is_xacro"]

EXTENSION = ".xacro"
HINT = "pip install 'symdyn[xacro]' (or pip install xacro)"


def is_xacro(path) -> bool:
    """`arm.xacro` and `arm.urdf.xacro`."""
    return os.fspath(path).lower().endswith(EXTENSION)


def expand(path: str | os.PathLike, arguments: dict[str, str] | None = None) -> str:
    """The URDF text of the xacro file `path`, with `arguments` for its `<xacro:arg>`s."""
    filename = os.path.basename(os.fspath(path))
    try:
        import xacro
    except ImportError:
        raise ModelError(filename, f"expanding a xacro file needs the xacro package: {HINT}") from None
    if not os.path.isfile(path):
        raise ModelError(filename, "cannot read: no such file")
    try:
        with contextlib.redirect_stderr(io.StringIO()):  # xacro's own notes ("redefining global symbol")
            document = xacro.process_file(os.fspath(path), mappings=dict(arguments or {}), verbosity=0)
    except Exception as exc:  # noqa: BLE001 - xacro raises its own and Python's errors for a bad file
        missing = _missing_module(exc)
        if missing:  # $(find PKG) without ROS
            raise ModelError(filename, f"xacro needs ROS to expand it ({missing} is not installed: $(find PKG) looks "
                             "packages up in a ROS installation); expand it there with `xacro FILE > FILE.urdf`") from None
        message = " ".join(str(exc).split()) or type(exc).__name__
        raise ModelError(filename, f"xacro could not expand it: {message}") from None
    finally:
        _reset(xacro)
    return document.toxml()


def _missing_module(exc: BaseException) -> str | None:
    """The module whose absence made xacro fail (it wraps the ImportError of `$(find)` in its own)."""
    seen = set()
    while exc is not None and id(exc) not in seen:
        seen.add(id(exc))
        if isinstance(exc, ImportError):
            return exc.name or str(exc)
        match = re.search(r"No module named '([\w.]+)'", str(exc))
        if match:
            return match.group(1)
        exc = exc.__cause__ or exc.__context__
    return None


def _reset(xacro) -> None:
    """xacro keeps the files it is processing in module state: clear it for the next file."""
    for name in ("filestack", "macrostack", "all_includes"):
        value = getattr(xacro, name, None)
        if isinstance(value, list):
            value.clear()
