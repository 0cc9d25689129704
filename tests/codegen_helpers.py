"""Helpers of the code-generation tests: compile generated C and call it through ctypes, load a
generated NumPy module, compare to round-off, draw states."""

from __future__ import annotations

import ctypes
import functools
import re
import shutil
import subprocess
import types
from pathlib import Path

import numpy as np

COMPILERS = [cc for cc in ("gcc", "clang") if shutil.which(cc)]
STRICT = ["-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic"]
CXX_COMPILERS = [cxx for cxx in ("g++", "clang++") if shutil.which(cxx)]
CXX_STRICT = ["-std=c++17", "-Wall", "-Wextra", "-Werror", "-pedantic"]
RTOL = 1e-12


def eigen_include() -> Path | None:
    """Debian's Eigen 3 headers (libeigen3-dev), or None when they are not installed."""
    for folder in (Path("/usr/include/eigen3"), Path("/usr/local/include/eigen3")):
        if (folder / "Eigen" / "Core").is_file():
            return folder
    return None


def assert_close(actual, expected, rtol: float = RTOL, what: str = "") -> None:
    """|actual - expected|_max <= rtol * |expected|_max (relative to the result's size), plus a
    few ulps of 1 for results that are all zero."""
    actual, expected = np.asarray(actual, float), np.asarray(expected, float)
    assert actual.shape == expected.shape, f"{what}: shape {actual.shape} != {expected.shape}"
    error = float(np.max(np.abs(actual - expected), initial=0.0))
    scale = float(np.max(np.abs(expected), initial=0.0))
    assert error <= rtol * scale + 1e-14, f"{what}: error {error:.3g} at scale {scale:.3g}"


def inputs_of(name: str) -> tuple[str, ...]:
    """The arguments of exported function `name` before p (f_tip where it takes one)."""
    import symdyn

    term = symdyn.dynamics.registry.term(name)
    return term.inputs + (("f_tip",) if term.tip else ())


def outside_strings(text: str) -> str:
    """`text` without its C, C++ or Python double-quoted string literals (where a model's names
    stand verbatim, escaped): what must hold no hostile name."""
    return re.sub(r'"(?:[^"\\\n]|\\.)*"', '""', text)


def write(files: dict[str, str], folder: Path) -> None:
    for name, text in files.items():
        (folder / name).write_text(text)


def compile_shared(files: dict[str, str], folder: Path, cc: str = "gcc", flags=("-O2",)) -> Path:
    """Write the generated files to `folder` and build a shared library from the .c file of the
    scalar functions (not the _batch one)."""
    write(files, folder)
    source = next(folder / name for name in files if name.endswith(".c") and not name.endswith("_batch.c"))
    library = folder / f"lib{source.stem}_{cc}.so"
    run = subprocess.run([cc, *STRICT, *flags, "-shared", "-fPIC", str(source), "-o", str(library), "-lm"], capture_output=True, text=True)
    assert run.returncode == 0 and not run.stderr, run.stderr
    return library


def c_tip_names(files: dict[str, str], prefix: str, enums: list[str], folder: Path, cc: str = "gcc") -> list[str]:
    """What a C program including the generated header (compiled strict) prints: the names of
    `<PREFIX>_TIP_NAMES` at the indices of the tip enums `enums`, after checking the count
    `<PREFIX>_NUM_TIPS` against both."""
    write(files, folder)
    header, P = next(name for name in files if name.endswith(".h")), prefix.upper()
    lines = "".join(f'    puts(names[{e}]);\n' for e in enums)
    (folder / "tips.c").write_text(
        f'#include <stdio.h>\n#include "{header}"\n'
        f"static const char *names[] = {P}_TIP_NAMES;\n"
        f"int main(void) {{\n    if (sizeof names / sizeof *names != {P}_NUM_TIPS || {P}_NUM_TIPS != {len(enums)}) return 1;\n"
        f"{lines}    return 0;\n}}\n")
    run = subprocess.run([cc, *STRICT, str(folder / "tips.c"), "-o", str(folder / "tips")], capture_output=True, text=True)
    assert run.returncode == 0 and not run.stderr, run.stderr
    out = subprocess.run([str(folder / "tips")], capture_output=True, text=True)
    assert out.returncode == 0, "the tip count differs"
    return out.stdout.splitlines()


class CLibrary:
    """Call the generated functions with numpy arrays (None for NULL): `lib("mass_matrix", q,
    cols=6)` returns M as 6 x 6, `lib("jacobian", q, rows=6, cols=n)` J. The output starts as NaN, so an entry left unwritten shows."""

    def __init__(self, path: Path, prefix: str, dof: int):
        self.lib = ctypes.CDLL(str(path))
        self.prefix = prefix
        self.n = dof

    def __call__(self, name: str, *inputs, cols: int = 1, rows: int | None = None, shape: tuple[int, int] | None = None):
        """The output is `shape` (rows, cols), or `rows` (default the number of joints: M, tau; T: 4,
        J: 6) by `cols`; a matrix comes back 2-D."""
        rows, cols = shape if shape is not None else (self.n if rows is None else rows, cols)
        f = getattr(self.lib, f"{self.prefix}_{name}")
        f.restype = None
        out = np.full(rows * cols, np.nan)
        args = [None if x is None else np.ascontiguousarray(x, dtype=np.float64) for x in inputs]
        pointer = ctypes.POINTER(ctypes.c_double)
        f.argtypes = [pointer] * (len(args) + 1)
        f(*[None if a is None else a.ctypes.data_as(pointer) for a in args], out.ctypes.data_as(pointer))
        return out.reshape(rows, cols) if cols > 1 else out


def load_module(files: dict[str, str]) -> types.ModuleType:
    """The generated NumPy module, executed from its text."""
    (name, text), = files.items()
    module = types.ModuleType(name.removesuffix(".py"))
    exec(compile(text, name, "exec"), module.__dict__)  # noqa: S102 - our own generated code
    return module


def states(rng: np.random.Generator, n: int, count: int, nq: int | None = None, ntips: int = 1):
    """`count` random (q, qd, qdd, tau, f_tip) tuples; q of size `nq` (a floating base's, its
    quaternion normalized) when given, else `n`; f_tip of 6 entries per tip."""
    for _ in range(count):
        q = rng.uniform(-np.pi, np.pi, n if nq is None else nq)
        if nq is not None and nq != n:
            q[3:7] /= np.linalg.norm(q[3:7])
        yield (q, rng.normal(size=n) * 2, rng.normal(size=n) * 3, rng.normal(size=n) * 10, rng.normal(size=6 * ntips) * 5)


@functools.lru_cache(maxsize=None)
def derived(name: str):
    """Derived dynamics shared by the code-generation tests: "planar2r" (symbolic parameters) and
    "ur5_like" (numeric, with friction, rotor inertia and a tool offset)."""
    import symdyn
    from casadi_pinocchio_helpers import ur5_like

    robot = symdyn.load("planar2r") if name == "planar2r" else ur5_like(0, friction=True, rotor=True, tool=True)
    return symdyn.derive(robot)


def dearer(counts: dict, ceiling: dict) -> list[str]:
    """The functions of `counts` (a manifest's "operations") that cost more than `ceiling` records:
    mul + add, or function calls, each compared."""
    return [f"{f}: {c['mul'] + c['add']} mul+add, {c['fn']} fn (recorded {ceiling[f]['mul'] + ceiling[f]['add']}, "
            f"{ceiling[f]['fn']})" for f, c in counts.items()
            if f in ceiling and (c["mul"] + c["add"] > ceiling[f]["mul"] + ceiling[f]["add"] or c["fn"] > ceiling[f]["fn"])]
