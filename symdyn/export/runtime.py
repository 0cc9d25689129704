"""The generated functions in Python without writing files: the NumPy module (and the JAX and
PyTorch ones) rendered and executed in memory (`numpy_module`, `python_module`), and the C compiled
with the system compiler and loaded through ctypes (`compiled`), all cached. `Dynamics.numpy()`,
`jax()`, `torch()` and `compiled()` call these.

The compiled module has the NumPy module's names and signatures (same constants, same functions,
same broadcasting of leading batch axes) and returns the same shapes. A batch runs in one C loop (a
small shim compiled with the generated source), so a call costs one ctypes crossing whatever the
batch size. ctypes rather than cffi: it is in the standard library, and the generated API is plain
`double *` arrays, which is all ctypes has to marshal (NumPy hands over its buffers without copying).

The shared library goes to a cache folder (`$SYMDYN_CACHE`, else `$XDG_CACHE_HOME/symdyn`, else
`~/.cache/symdyn`) named by the model hash (`symdyn.export.manifest.model_hash`) and a digest of the
generated source, so a changed model, derivation or template never loads a stale library.
"""

from __future__ import annotations

import ctypes
import hashlib
import math
import os
import shutil
import subprocess
import tempfile
import types
from pathlib import Path

import numpy

__all__ = ["CompilerNotFound", "numpy_module", "python_module", "compiled", "cache_dir", "find_compiler"]

COMPILERS = ("cc", "gcc", "clang")


class CompilerNotFound(RuntimeError):
    """No C compiler on this system (set $CC, or install gcc or clang)."""


def _cached(dynamics, key, build):
    if key not in dynamics._built:
        dynamics._built[key] = build()
    return dynamics._built[key]


def numpy_module(dynamics) -> types.ModuleType:
    """The generated NumPy module of `dynamics` as a module object (rendered once per `Dynamics`)."""
    return python_module(dynamics, "numpy")


FRAMEWORKS = {"numpy": ("numpy_code", "numpy"), "jax": ("jax_code", "jax"), "torch": ("torch_code", "torch")}


def python_module(dynamics, target: str) -> types.ModuleType:
    """The generated module of one of the Python targets (numpy, jax, torch) of `dynamics` as a
    module object (rendered once per `Dynamics`); ImportError naming the extra when the framework
    is not installed."""
    import importlib

    exporter, framework = FRAMEWORKS[target]

    def build():
        try:
            importlib.import_module(framework)
        except ImportError as error:
            raise ImportError(f"the {target} target needs {framework}: pip install 'symdyn[{target}]'") from error
        ((file, source),) = importlib.import_module(f"{__package__}.{exporter}").export(dynamics).items()
        module = types.ModuleType(file.removesuffix(".py"))
        module.__file__ = f"<symdyn {file}>"
        exec(compile(source, module.__file__, "exec"), module.__dict__)  # noqa: S102 - code we generated
        return module

    return _cached(dynamics, f"{target}_module", build)


def cache_dir() -> Path:
    if os.environ.get("SYMDYN_CACHE"):
        return Path(os.environ["SYMDYN_CACHE"])
    return Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "symdyn"


def find_compiler() -> str | None:
    """$CC if set, else the first of cc, gcc, clang on the PATH (None without one)."""
    if os.environ.get("CC"):
        return shutil.which(os.environ["CC"].split()[0]) and os.environ["CC"]
    return next((cc for cc in COMPILERS if shutil.which(cc)), None)


def _shim(prefix: str, header: str, functions) -> str:
    """C loops over a batch: `symdyn_batch_<name>(count, inputs..., output)`, each input either
    `count` rows of its size or NULL (the tip wrench)."""
    lines = [f'#include "{header}"', "#include <stddef.h>", ""]
    for fn in functions:
        args = [a["name"] for a in fn["inputs"]]
        size = fn["output"]["rows"] * fn["output"]["cols"]
        params = "".join(f"const double *{a}, " for a in args)
        lines.append(f"void symdyn_batch_{fn['term']}(long count, {params}double *out) {{")
        lines.append("    for (long k = 0; k < count; ++k) {")
        call = ", ".join(f"{a} ? {a} + k * {s} : NULL" for a, s in ((a["name"], a["size"]) for a in fn["inputs"]))
        lines.append(f"        {fn['name']}({call}, out + k * {size});")
        lines += ["    }", "}", ""]
    return "\n".join(lines)


def _build_library(files: dict[str, str], shim: str, folder: Path, compiler: str) -> Path:
    """Compile the generated source and the shim into `folder/lib.so` (atomically: written under a
    temporary name in the same folder, then renamed)."""
    library = folder / "libsymdyn.so"
    if library.exists():
        return library
    folder.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(dir=folder) as work:
        work = Path(work)
        for name, text in files.items():
            (work / name).write_text(text)
        (work / "batch.c").write_text(shim)
        # the scalar functions and the shim (its own loop); the _batch source is not needed here
        sources = [str(work / name) for name in files if name.endswith(".c") and not name.endswith("_batch.c")]
        sources += [str(work / "batch.c")]
        target = work / "libsymdyn.so"
        run = subprocess.run([*compiler.split(), "-std=c99", "-O2", "-shared", "-fPIC", *sources, "-o", str(target), "-lm"],
                             capture_output=True, text=True)
        if run.returncode != 0:
            raise RuntimeError(f"{compiler} failed on the generated C: {run.stderr.strip()}")
        os.replace(target, library)
    return library


def _wrapper_source(fn, dof: int, has_p: bool) -> str:
    """A Python function with the NumPy module's signature that calls the batch loop once."""
    groups = [a["name"] for a in fn["inputs"]]
    plain = [g for g in groups if g != "p" and not (g == "f_tip" and fn["tip"])]
    signature = plain + (["f_tip=None"] if fn["tip"] else []) + (["p=None"] if has_p and fn["tip"] else ["p"] if has_p else [])
    rows, cols = fn["output"]["rows"], fn["output"]["cols"]
    shape = f"({rows}, {cols})" if cols > 1 else f"({rows},)"
    sizes = {a["name"]: a["size"] for a in fn["inputs"]}
    body = [f"def {fn['term']}({', '.join(signature)}):"]
    if has_p:
        body.append(f"    _need(p, {fn['term']!r})")
    body.append(f"    pointers, arrays, batch = _prepare(({', '.join(groups)},), {tuple(sizes[g] for g in groups)!r}, {tuple(groups)!r})")
    body.append(f"    out = _numpy.empty(batch + {shape})")
    body.append(f"    _lib.symdyn_batch_{fn['term']}(_count(batch), *pointers, out.ctypes.data)")
    body.append("    return out")
    return "\n".join(body) + "\n"


def _prepare(values, sizes, names):
    """The addresses of the inputs as C-contiguous float64 arrays of one batch shape (broadcast only
    when the shapes differ; None stays a NULL pointer), the arrays (to keep them alive during the
    call) and the batch shape."""
    arrays, batch, same = [], None, True
    for x, size, name in zip(values, sizes, names):
        if x is None:
            arrays.append(None)
            continue
        x = numpy.asarray(x, dtype=numpy.float64)
        if x.ndim == 0 or x.shape[-1] != size:
            raise ValueError(f"{name} must have shape (..., {size}), got {x.shape}")
        if batch is None:
            batch = x.shape[:-1]
        elif x.shape[:-1] != batch:
            same = False
        arrays.append(x)
    if not same:
        batch = numpy.broadcast_shapes(*(a.shape[:-1] for a in arrays if a is not None))
        arrays = [None if a is None else numpy.broadcast_to(a, batch + a.shape[-1:]) for a in arrays]
    arrays = [a if a is None or a.flags.c_contiguous else numpy.ascontiguousarray(a) for a in arrays]
    return [None if a is None else a.ctypes.data for a in arrays], arrays, batch


def compiled(dynamics, compiler: str | None = None) -> types.ModuleType:
    """The C functions of `dynamics` compiled with the system compiler (`find_compiler`, or
    `compiler`) and loaded through ctypes, as a module with the NumPy module's names, signatures and
    result shapes (cached per `Dynamics`, and on disk by the model hash)."""

    def build():
        from . import c
        from .manifest import model_hash

        cc = compiler or find_compiler()
        if not cc:
            raise CompilerNotFound("no C compiler found: set $CC or install gcc or clang "
                                   "(dynamics.numpy() needs none)")
        context = c.context(dynamics)
        files = c.rendered(context)
        header = next(name for name in files if name.endswith(".h"))
        shim = _shim(context["prefix"], header, context["functions"])
        digest = hashlib.sha256("\0".join([cc, shim, *files.values()]).encode()).hexdigest()
        folder = cache_dir() / f"{model_hash(dynamics.robot)[:16]}-{digest[:16]}"
        library = ctypes.CDLL(str(_build_library(files, shim, folder, cc)))
        reference = numpy_module(dynamics)
        module = types.ModuleType(f"{reference.__name__}_compiled")
        module.__file__ = str(folder / "libsymdyn.so")
        module.__dict__.update({k: v for k, v in vars(reference).items() if k.isupper()})
        module.__dict__.update(_numpy=numpy, _lib=library, _prepare=_prepare, _count=math.prod,
                               _need=getattr(reference, "_need", None))
        has_p = bool(dynamics.parameters)
        for fn in context["functions"]:
            f = getattr(library, f"symdyn_batch_{fn['term']}")
            f.restype = None
            f.argtypes = [ctypes.c_long] + [ctypes.c_void_p] * (len(fn["inputs"]) + 1)
            exec(compile(_wrapper_source(fn, len(dynamics.q), has_p), module.__file__, "exec"), module.__dict__)  # noqa: S102
            getattr(module, fn["term"]).__doc__ = getattr(reference, fn["term"]).__doc__
        return module

    return _cached(dynamics, ("compiled", compiler), build)
