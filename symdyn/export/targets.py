"""The output targets of `symdyn generate --target`: one `Target` each, in `TARGETS` order.

A target names the exporter module that renders it (imported only when the target is used, so
reading this registry does not import casadi) and its folder under `templates/`. A new target is
one more entry in `_DECLARED`. A user's templates folder (`--templates DIR`) adds targets of its
own: every folder `DIR/<name>/` that is not a built-in target's is a user target, rendered whole by
`symdyn.export.user` with the shared context (`target(name, templates)`, `user_targets`).
"""

from __future__ import annotations

import importlib
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from ..model.robot import ModelError

__all__ = ["Target", "TARGETS", "USER_MODULE", "target", "user_targets"]

USER_MODULE = "symdyn.export.user"  # the renderer of a user's target folder


@dataclass(frozen=True)
class Target:
    name: str
    description: str
    module: str  # dotted path of the exporter module, imported on first use
    template_folder: str  # its templates, relative to the templates folder

    @property
    def export(self) -> Callable[..., dict[str, str | bytes]]:
        """The exporter's `export(dynamics, name, templates)` -> {relative file name: text or bytes}."""
        return importlib.import_module(self.module).export

    @property
    def user(self) -> bool:
        """A target of a user's templates folder (not built in)."""
        return self.module == USER_MODULE

    def render(self, dynamics, name: str | None = None, templates=None, **options) -> dict[str, str | bytes]:
        """This target's files for `dynamics`, with the user's templates folder `templates` laid
        over the shipped templates when given; `options` go to the exporter."""
        if self.user:
            return self.export(dynamics, name, templates, target=self.name, **options)
        return self.export(dynamics, name, templates, **options)


_DECLARED = (
    Target("c", "C99 header and source, no dependencies", "symdyn.export.c", "c"),
    Target("numpy", "a Python module on NumPy, batched", "symdyn.export.numpy_code", "numpy"),
    Target("casadi", "a CasADi module and serialized .casadi functions", "symdyn.export.casadi_export", "casadi"),
    Target("latex", "a LaTeX report and fragments for \\input{}", "symdyn.export.latex", "latex"),
    Target("cpp", "a header-only C++17 file on Eigen, templated on the scalar", "symdyn.export.cpp", "cpp"),
    Target("matlab", "MATLAB/Octave function files, vectorised over samples", "symdyn.export.matlab", "matlab"),
    Target("jax", "a Python module on jax.numpy: batched, jit, vmap and grad", "symdyn.export.jax_code", "jax"),
    Target("torch", "a Python module on PyTorch: batched, any device, autograd", "symdyn.export.torch_code", "torch"),
)

TARGETS: dict[str, Target] = {t.name: t for t in _DECLARED}


def user_targets(templates: str | os.PathLike | None) -> dict[str, Target]:
    """The targets of a user's templates folder: each subfolder whose name is an identifier that
    is not a built-in target's and does not start with `_` (`_macros/` holds macros)."""
    if templates is None:
        return {}
    from .templating import user_dir

    folder = user_dir(templates)
    found = {}
    for sub in sorted(p for p in folder.iterdir() if p.is_dir()):
        if sub.name in TARGETS or sub.name.startswith((".", "_")) or not sub.name.isidentifier():
            continue
        found[sub.name] = Target(sub.name, f"user templates in {Path(templates) / sub.name}", USER_MODULE, sub.name)
    return found


def target(name: str, templates: str | os.PathLike | None = None) -> Target:
    """The target called `name`, built in or of the user's templates folder `templates`;
    `ModelError` naming --target if there is none."""
    if name in TARGETS:
        return TARGETS[name]
    users = user_targets(templates)
    if name in users:
        return users[name]
    known = ", ".join([*TARGETS, *users])
    hint = f" (or a folder {Path(templates) / name} of templates)" if templates is not None else " (or --templates DIR with DIR/" + name + "/)"
    raise ModelError("--target", f"unknown target {name!r}; choose from {known}{hint}")
