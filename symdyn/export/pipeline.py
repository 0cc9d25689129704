"""The one pipeline that writes files: description -> terms -> exporters -> an output folder.

`generate_files` renders every requested target in memory; `write_folder` puts them in place
atomically (a temporary folder beside the target, moved in only when every file is complete, the
previous folder kept until then); `regenerate` rebuilds `generated/` for the bundled robots.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import signal
import tempfile
import threading
from pathlib import Path
from typing import Callable, Iterable

from . import targets as _targets
from ..model.robot import ModelError, Robot
from ..dynamics.terms import Dynamics, derive
from ..programs.collector import paused

__all__ = ["TARGETS", "GENERATED_TARGETS", "generate_files", "check_writable", "write_folder", "regenerate",
           "generated_dir"]

TARGETS = tuple(_targets.TARGETS)  # the names, in order (`symdyn.export.targets` declares them)
GENERATED_TARGETS = ("c", "numpy", "casadi", "latex", "cpp", "matlab", "jax", "torch")


@paused()
def generate_files(dynamics: Dynamics, targets: Iterable[str] = TARGETS, name: str | None = None,
                   progress: Callable[[str], None] | None = None,
                   templates: str | os.PathLike | None = None, options: dict | None = None) -> dict[str, bytes]:
    """Every file of the requested targets plus `manifest.json`, as bytes by relative name: with
    several targets each in a folder of its own (`c/`, `numpy/`, ..., a user target's name), the
    manifest at the top; a single target's files flat beside the manifest, as that target's users
    build against them (`gcc -Iout out/ur5_dynamics.c`).

    `templates` is a user's templates folder, laid over the shipped templates (same relative
    names win) and holding targets of its own (`DIR/<target>/`); the manifest then records its
    content hash. A broken template raises `ModelError` (file, line, Jinja's message) before
    anything is written. `options` maps a target to keyword arguments of its exporter (the
    LaTeX report's terms)."""
    from .manifest import manifest

    chosen = [_targets.target(t, templates) for t in targets]  # every name checked before any work
    files: dict[str, bytes] = {}
    written_by: dict[str, str] = {"manifest.json": "the manifest"}
    folders = len(chosen) > 1
    for target in chosen:
        if progress:
            progress(target.name)
        rendered = target.render(dynamics, name, templates, **(options or {}).get(target.name, {}))
        for file_name, content in ((f"{target.name}/{f}" if folders else f, c) for f, c in rendered.items()):
            if file_name in written_by:
                raise ModelError(f"--target {target.name}", f"writes {file_name}, which {written_by[file_name]} writes too")
            written_by[file_name] = f"target {target.name}"
            files[file_name] = content if isinstance(content, bytes) else content.encode("utf-8")
    files["manifest.json"] = manifest(dynamics, templates).encode("utf-8")
    return dict(sorted(files.items()))


#: The files that mark a folder as symdyn's: the manifest of generated code, the result of `identify`.
RECORDS = ("manifest.json", "identified.json")


def is_output_folder(folder: Path) -> bool:
    """A folder symdyn wrote: it holds a `RECORDS` file naming symdyn's version."""
    import json

    for record in RECORDS:
        try:
            if "symdyn" in json.loads((folder / record).read_text(encoding="utf-8")):
                return True
        except (OSError, ValueError, TypeError):
            continue
    return False


def check_writable(out_dir: str | os.PathLike) -> None:
    """Raise `ModelError` now if `write_folder(..., out_dir)` could not create or replace `out_dir`
    (a file in the way, a parent that is not a folder, no write permission); writes nothing."""
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise ModelError(str(out), "exists and is not a folder")
    if out.is_dir():
        here = Path.cwd().resolve()
        if out.resolve() == here or out.resolve() in here.parents:
            raise ModelError(str(out), "is the current folder or contains it: choose a new or empty folder")
        if any(out.iterdir()) and not is_output_folder(out):
            raise ModelError(str(out), "exists and is not a symdyn output folder (no symdyn manifest.json or identified.json): "
                             "choose a new or empty folder, nothing was replaced")
    ancestor = out.parent if str(out.parent) else Path(".")
    while not ancestor.exists() and ancestor != ancestor.parent:
        ancestor = ancestor.parent
    if not ancestor.is_dir():
        raise ModelError(str(out), f"cannot write the output folder ({ancestor} is not a folder)")
    if not os.access(ancestor, os.W_OK | os.X_OK):
        raise ModelError(str(out), f"cannot write the output folder (no write permission in {ancestor})")


@contextlib.contextmanager
def _uninterrupted():
    """Hold back Ctrl-C (SIGINT) for the few renames that swap folders, then deliver it."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    caught = []
    previous = signal.signal(signal.SIGINT, lambda signum, frame: caught.append(signum))
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)
    if caught:
        raise KeyboardInterrupt


def write_folder(files: dict[str, bytes], out_dir: str | os.PathLike) -> Path:
    """Write `files` into `out_dir`, replacing it only once every file is complete.

    The files go to a temporary folder beside `out_dir`; then the old folder (if any) is moved
    aside, the new one moved in, and the old one removed, with Ctrl-C held back during the swap.
    An interruption or an error before the swap leaves the previous output untouched and no
    temporary folder behind."""
    out = Path(out_dir)
    parent = out.parent if str(out.parent) else Path(".")
    check_writable(out)
    try:
        parent.mkdir(parents=True, exist_ok=True)
        staging = Path(tempfile.mkdtemp(prefix=f".{out.name}.", suffix=".tmp", dir=parent))
    except OSError as exc:
        raise ModelError(str(out), f"cannot write the output folder ({exc.strerror or exc})") from None
    try:
        for relative, content in files.items():
            path = staging / relative
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_bytes(content)
        os.chmod(staging, 0o755)
        with _uninterrupted():
            backup = None
            if out.exists():
                backup = Path(tempfile.mkdtemp(prefix=f".{out.name}.", suffix=".old", dir=parent))
                os.rmdir(backup)
                os.rename(out, backup)
            try:
                os.rename(staging, out)
            except BaseException:
                if backup is not None:
                    os.rename(backup, out)
                raise
            if backup is not None:
                shutil.rmtree(backup, ignore_errors=True)
    except OSError as exc:
        shutil.rmtree(staging, ignore_errors=True)
        raise ModelError(str(out), f"cannot write the output folder ({exc.strerror or exc})") from None
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
    return out


def generated_dir() -> Path:
    """The repository's `generated/` folder (beside `symdyn/` in a source checkout)."""
    return Path(__file__).resolve().parents[2] / "generated"


def bundled_files(name: str, targets: Iterable[str] = GENERATED_TARGETS) -> dict[str, bytes]:
    """The checked-in files of one bundled robot."""
    from .. import robots

    robot: Robot = robots.load(name)
    return generate_files(derive(robot, progress=False), targets, name)


def regenerate(root: str | os.PathLike | None = None, names: Iterable[str] | None = None) -> list[Path]:
    """Rebuild `generated/<robot>/` for the bundled robots (all, or `names`)."""
    from .. import robots

    root = Path(root) if root is not None else generated_dir()
    written = []
    for name in names or robots.NAMES:
        written.append(write_folder(bundled_files(name), root / name))
    return written


def _main() -> int:
    """python -m symdyn.export.pipeline [ROOT [ROBOT ...]]: regenerate generated/ (or ROOT/<robot>/,
    of every bundled robot or the ROBOTs)."""
    import sys

    try:
        for path in regenerate(sys.argv[1] if len(sys.argv) > 1 else None, sys.argv[2:] or None):
            print(f"wrote {path}")
    except ModelError as exc:  # an unknown robot: one line
        print(f"symdyn.export.pipeline: error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    from ..programs.collector import whole_process

    whole_process(_main)
