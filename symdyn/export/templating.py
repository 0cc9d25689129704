"""The single Jinja environment of symdyn (StrictUndefined, trim_blocks, lstrip_blocks,
keep_trailing_newline), loading from the templates shipped in the wheel (`symdyn/templates`) or,
in a source checkout or editable install, from the repository's `templates/` folder.

A user's templates folder (`symdyn generate --templates DIR`, `templates=` in Python) is laid over
the shipped one: a `ChoiceLoader` looks in the user's folder first and falls back to the shipped
templates, so a file of the same relative name (`c/dynamics.h.jinja`, `_macros/c.jinja`) replaces
the shipped one and a folder of new templates (`DIR/mytarget/`) is a target of its own
(`symdyn.export.user`). With a user's folder in play, any error of Jinja (a syntax error, an
undefined variable, a missing template, an exception raised while rendering) becomes one
`ModelError`: the template file, the line and Jinja's message. Three filters print the model's
names (verbatim, untrusted): `py_string` and `c_string` as string literals of Python and of C or
C++, `comment` as one line safe inside any target's comment.
"""

from __future__ import annotations

import functools
import hashlib
import os
from pathlib import Path

import jinja2

from ..model.robot import ModelError
from .printing import c_string, comment_text, python_string

__all__ = ["template_dir", "user_dir", "environment", "render", "check_templates", "folder_hash"]


def template_dir() -> Path:
    """Where the templates are: inside the installed package, else beside the source tree."""
    packaged = Path(__file__).resolve().parent.parent / "templates"
    if packaged.is_dir():
        return packaged
    source = Path(__file__).resolve().parent.parent.parent / "templates"
    if source.is_dir():
        return source
    raise FileNotFoundError("symdyn's templates folder is missing from this installation")


def user_dir(templates: str | os.PathLike | None) -> Path | None:
    """A user's templates folder as a `Path`, checked to be a folder (`ModelError` naming
    --templates otherwise); None stays None."""
    if templates is None:
        return None
    folder = Path(templates)
    if not folder.is_dir():
        raise ModelError(f"--templates {folder}", "no such folder" if not folder.exists() else "is not a folder")
    return folder


def _bytecode_cache() -> jinja2.BytecodeCache | None:
    """Jinja's cache of compiled templates in the user's private temporary folder (its default:
    created 0700, refused unless the user's own), so that a run does not compile the same
    templates again (a quarter of a second of every `generate`); keyed by each template's source,
    so an edited template is compiled afresh. None, and templates compiled per run, where no
    such folder can be made."""
    try:
        return jinja2.FileSystemBytecodeCache(pattern="__symdyn_jinja_%s.cache")
    except (OSError, RuntimeError):
        return None


@functools.lru_cache(maxsize=8)
def _environment(user: str | None) -> jinja2.Environment:
    shipped = jinja2.FileSystemLoader(str(template_dir()))
    loader = shipped if user is None else jinja2.ChoiceLoader([jinja2.FileSystemLoader(user), shipped])
    env = jinja2.Environment(
        loader=loader,
        undefined=jinja2.StrictUndefined,
        trim_blocks=True,
        lstrip_blocks=True,
        keep_trailing_newline=True,
        autoescape=False,
        bytecode_cache=_bytecode_cache(),
    )
    # the model file's names, verbatim, as literals of the target's language or inside its comments
    env.filters.update(py_string=python_string, c_string=c_string, comment=comment_text)
    return env


def environment(templates: str | os.PathLike | None = None) -> jinja2.Environment:
    """The environment: the shipped templates, behind the user's folder `templates` when given."""
    folder = user_dir(templates)
    return _environment(None if folder is None else str(folder))


def render(template: str, templates: str | os.PathLike | None = None, **context) -> str:
    """Render `template` (a path under templates/, e.g. "c/dynamics.h.jinja"), looked up first in
    the user's folder `templates` when given."""
    if templates is None:
        return environment().get_template(template).render(**context)
    try:
        return environment(templates).get_template(template).render(**context)
    except jinja2.TemplateError as exc:
        raise _template_error(exc, template, templates) from None
    except ModelError:
        raise
    except Exception as exc:  # noqa: BLE001 - a user's template may raise anything while rendering
        raise _template_error(exc, template, templates) from None


def check_templates(templates: str | os.PathLike | None) -> None:
    """Compile every `*.jinja` of a user's templates folder: `ModelError` (file, line, Jinja's
    message) at the first syntax error, before any work is done."""
    folder = user_dir(templates)
    if folder is None:
        return
    env = environment(folder)
    for path in sorted(folder.rglob("*.jinja")):
        name = path.relative_to(folder).as_posix()
        try:
            env.get_template(name)
        except jinja2.TemplateError as exc:
            raise _template_error(exc, name, folder) from None


def _template_error(exc: BaseException, template: str, templates) -> ModelError:
    """"DIR/c/dynamics.h.jinja:12: Jinja's message" for an error of a template."""
    filename, line = template, None
    if isinstance(exc, jinja2.TemplateSyntaxError):
        filename, line = exc.filename or exc.name or template, exc.lineno
    else:
        # Jinja rewrites the traceback so that the frames of templates carry their file and line;
        # the innermost one is where the error happened
        tb = exc.__traceback__
        while tb is not None:
            if _shown(tb.tb_frame.f_code.co_filename, templates) is not None:
                filename, line = tb.tb_frame.f_code.co_filename, tb.tb_lineno
            tb = tb.tb_next
    if isinstance(exc, jinja2.TemplateNotFound):
        message = f"template {exc.name!r} not found in {templates} nor among the shipped templates"
    else:
        message = " ".join(str(getattr(exc, "message", None) or exc).split()) or type(exc).__name__
        if not isinstance(exc, jinja2.TemplateError):
            message = f"{type(exc).__name__}: {message}"
    where = (_shown(filename, templates) or filename) + (f":{line}" if line else "")
    return ModelError(where, message)


def _shown(filename: str, templates) -> str | None:
    """A template file as the user knows it: under their folder as they gave it, or a shipped
    template by its relative name; None for a file that is neither."""
    path = Path(filename).resolve()
    try:
        return str(Path(templates) / path.relative_to(Path(templates).resolve()))
    except ValueError:
        pass
    try:
        return f"shipped template {path.relative_to(template_dir().resolve()).as_posix()}"
    except ValueError:
        return None


def folder_hash(folder: str | os.PathLike) -> str:
    """SHA-256 of a folder's content: of the lines "<sha256 of the file>  <relative path>" (as
    `sha256sum` prints them), one per file, sorted by path (POSIX separators)."""
    root = Path(folder)
    lines = []
    for path in sorted(root.rglob("*"), key=lambda p: p.relative_to(root).as_posix()):
        if path.is_file():
            digest = hashlib.sha256(path.read_bytes()).hexdigest()
            lines.append(f"{digest}  {path.relative_to(root).as_posix()}\n")
    return hashlib.sha256("".join(lines).encode("utf-8")).hexdigest()

