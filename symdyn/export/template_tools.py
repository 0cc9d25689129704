"""What `symdyn templates` does: list the targets' templates, copy a target's as a starting point."""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import jinja2.meta

from ..model.robot import ModelError
from .targets import TARGETS, user_targets
from .templating import environment, template_dir, user_dir

__all__ = ["shipped_templates", "imported", "listing", "copy_target"]


def shipped_templates(target: str) -> list[str]:
    """The shipped templates of a built-in target, relative names ("c/dynamics.h.jinja"), sorted."""
    folder = template_dir() / TARGETS[target].template_folder
    return sorted(p.relative_to(template_dir()).as_posix() for p in folder.rglob("*.jinja") if p.is_file())


def imported(names: list[str]) -> list[str]:
    """The templates `names` import or include, and theirs in turn (not `names` themselves), sorted."""
    env = environment()
    seen, todo = set(names), list(names)
    while todo:
        source = env.loader.get_source(env, todo.pop())[0]
        for name in jinja2.meta.find_referenced_templates(env.parse(source)):
            if name is not None and name not in seen:
                seen.add(name)
                todo.append(name)
    return sorted(seen - set(names))


def listing(templates: str | os.PathLike | None = None) -> list[str]:
    """The lines of `symdyn templates --list`."""
    folder = user_dir(templates)
    lines = [f"shipped templates: {template_dir()}"]
    for name, target in TARGETS.items():
        own = shipped_templates(name)
        lines.append(f"{name:8} {target.description}")
        for t in own:
            mark = "  (overridden by %s)" % (folder / t) if folder is not None and (folder / t).is_file() else ""
            lines.append(f"           {t}{mark}")
        uses = imported(own)
        if uses:
            lines.append(f"           imports {', '.join(uses)}")
    if folder is not None:
        from .user import template_files

        lines.append(f"your templates: {folder}")
        for t in sorted(p.relative_to(folder).as_posix() for p in folder.glob("_macros/*.jinja")):
            if (template_dir() / t).is_file():
                lines.append(f"           {t}  (overrides the shipped one)")
        users = user_targets(folder)
        for name in users:
            files = template_files(folder / name)
            lines.append(f"{name:8} user target, {len(files)} templates")
            lines.extend(f"           {name}/{t}" for t in files)
        if not users:
            lines.append("           (no targets of its own: add a folder DIR/<name>/ of *.jinja files)")
    return lines


def copy_target(target: str, folder: str | os.PathLike) -> list[str]:
    """Copy the shipped templates of `target` and the macros they import into `folder` (created
    if needed), relative names kept; `ModelError` and nothing copied when a file is in the way."""
    if target not in TARGETS:
        raise ModelError("--copy", f"unknown target {target!r}; choose from {', '.join(TARGETS)}")
    own = shipped_templates(target)
    names = own + imported(own)
    out = Path(folder)
    if out.exists() and not out.is_dir():
        raise ModelError(str(out), "exists and is not a folder")
    clash = [n for n in names if (out / n).exists()]
    if clash:
        raise ModelError(str(out / clash[0]), "exists: nothing was copied (choose a new folder or remove it)")
    try:
        for n in names:
            (out / n).parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(template_dir() / n, out / n)
    except OSError as exc:
        raise ModelError(str(out), f"cannot copy the templates ({exc.strerror or exc})") from None
    return names
