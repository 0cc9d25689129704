"""A user's target: every template under `DIR/<target>/` of a user's templates folder, rendered
with the shared context (`symdyn generate --templates DIR --target <target>`).

The rule, also in docs/templates.md:

- every file whose name ends in `.jinja`, in `DIR/<target>/` and its subfolders, is rendered; a file
  or folder whose name starts with `_` or `.` is not (keep `{% include %}`d parts and macros there);
  other files are ignored;
- the output file is the template's path relative to `DIR/<target>/` without `.jinja`, with
  `{robot}` replaced by the robot's identifier (`{robot}_wrapper.h.jinja` -> `ur5_wrapper.h`), in
  the target's folder of the output when several targets are generated (`symdyn.export.pipeline`);
- the context is the C target's (`symdyn.export.c.context`: function names prefixed with the
  robot's identifier, the code printed as C99 expressions) plus `robot`, `target`, `source`,
  `joint_names`, `parameter_names`, `template_name`, and `contexts`, the other code targets'
  contexts (`contexts.cpp`, `contexts.numpy`, `contexts.matlab`), each built when first used.

Templates are looked up in the user's folder first and then among the shipped ones, so
`{% import "_macros/c.jinja" as c %}` reaches the shipped C macros.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

from ..model.robot import ModelError
from . import c
from .printing import Namer
from .templating import render, user_dir

__all__ = ["export", "template_files", "output_name"]

PLACEHOLDER = "{robot}"
CODE_TARGETS = ("c", "cpp", "numpy", "matlab")


def template_files(folder: Path) -> list[str]:
    """The templates a user target renders: `*.jinja` under `folder`, relative POSIX paths, sorted,
    none under a name starting with `_` or `.`."""
    found = []
    for path in folder.rglob("*.jinja"):
        relative = path.relative_to(folder)
        if path.is_file() and not any(part.startswith(("_", ".")) for part in relative.parts):
            found.append(relative.as_posix())
    return sorted(found)


def output_name(template: str, robot: str) -> str:
    """The file a template writes: its relative path without `.jinja`, `{robot}` replaced."""
    return template.removesuffix(".jinja").replace(PLACEHOLDER, robot)


class _Contexts(Mapping):
    """The code targets' contexts by name, each computed on first use (`contexts.cpp.functions`)."""

    def __init__(self, dynamics, name):
        self._dynamics, self._name, self._built = dynamics, name, {}

    def __getitem__(self, key):
        if key not in CODE_TARGETS:
            raise KeyError(key)
        if key not in self._built:
            import importlib

            module = {"numpy": "numpy_code"}.get(key, key)
            self._built[key] = importlib.import_module(f"symdyn.export.{module}").context(self._dynamics, self._name)
        return self._built[key]

    def __getattr__(self, key):
        try:
            return self[key]
        except KeyError:
            raise AttributeError(key) from None

    def __iter__(self):
        return iter(CODE_TARGETS)

    def __len__(self):
        return len(CODE_TARGETS)


def export(dynamics, name: str | None = None, templates=None, *, target: str) -> dict[str, str]:
    """The files of the user target `target` of the templates folder `templates` (file name -> text)."""
    folder = user_dir(templates)
    if folder is None:
        raise ModelError("--target", f"{target!r} is a user target: it needs --templates DIR")
    root = folder / target
    templates_found = template_files(root) if root.is_dir() else []
    if not templates_found:
        raise ModelError(f"--templates {root}", "holds no templates to render (files named *.jinja)")
    values = c.context(dynamics, name)
    joints, parameters = Namer(), Namer()
    robot = dynamics.robot
    values.update(
        robot=values["prefix"],
        target=target,
        source=c.file_names(values["prefix"])[1],
        joint_names=[joints(i, link.joint_name or f"joint{i + 1}", "joint") for i, link in enumerate(robot.links)],
        parameter_names=[parameters(s, s.name, "p") for s in dynamics.parameters],
        contexts=_Contexts(dynamics, name),
    )
    files = {}
    for relative in templates_found:
        template = f"{target}/{relative}"
        files[output_name(relative, values["prefix"])] = render(template, templates, template_name=template, **values)
    return files
