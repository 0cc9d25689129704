"""What several commands share: the robot the source options describe, the name its files are
called by, its output folder, and the summary of the files written."""

from __future__ import annotations

import keyword
import os
import sys
import warnings

from .cli import IDENTIFIER
from ..model.robot import ModelError, ModelWarning


def warn(message: str) -> None:
    """One warning line on stderr."""
    print(f"symdyn: warning: {' '.join(str(message).split())}", file=sys.stderr)


def load_robot(args):
    """The robot of the source options (`symdyn.commands.cli.add_source`); what the reader warns about is
    printed, one line each (`--strict` has made the reader refuse it)."""
    from .. import io

    if os.path.isdir(args.source):
        raise ModelError(args.source, "is a folder, not a bundled robot name, a .urdf, .xacro, .xml (MJCF) or .toml file")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", ModelWarning)
        robot = io.load_source(args.source, base=args.base, tips=args.tip, all_joints=args.all_joints,
                               strict=args.strict, allow_nonphysical=args.allow_nonphysical,
                               floating=getattr(args, "floating", False),
                               angle_tolerance=getattr(args, "angle_tolerance", None),
                               rotation_tolerance=getattr(args, "rotation_tolerance", None),
                               xacro_args=dict(args.xacro_arg) or None)
    for w in caught:
        if isinstance(w.message, ModelWarning):
            warn(f"{w.message} (--strict refuses)")
        else:
            warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
    if args.symbolic_inertia:
        robot = robot.with_symbolic_inertia(about=args.inertia_about)
    if args.symbolic_lengths:
        from ..model.builders import symbolic_lengths

        robot = symbolic_lengths(robot)
    if getattr(args, "rotor", "diagonal") == "exact":
        robot = robot.with_exact_rotors()
    payload = getattr(args, "payload", None)
    if payload == "symbolic":
        robot = robot.with_payload(frame=args.payload_frame, symbolic=True)
    elif payload is not None:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", ModelWarning)
            robot = robot.with_payload(payload[0], payload[1:4], payload[4:] or None, frame=args.payload_frame,
                                       allow_nonphysical=args.allow_nonphysical)
        for w in caught:
            warn(w.message)
    if args.name:
        robot = robot.replace(name=args.name)
    return robot


def check_defined(dynamics, args) -> None:
    """The exported functions the model does not have (forward dynamics of a singular M): one
    warning line per reason naming what is left out, or, with `--strict`, a refusal."""
    reasons: dict[str, list[str]] = {}
    errors = {}
    for name, exc in dynamics.undefined().items():
        reasons.setdefault(str(exc), []).append(name)
        errors[str(exc)] = exc
    source = os.path.basename(args.source) if os.path.splitext(args.source)[1] else f"robot {args.source!r}"
    for text, names in reasons.items():
        exc = errors[text]
        where = f"{source}: {exc.where}"
        if args.strict:
            raise ModelError(where, f"{exc.problem}: refused by --strict (without it, {', '.join(names)} "
                             f"{'is' if len(names) == 1 else 'are'} left out and the rest is written)")
        warn(f"{where}: {exc.problem}; left out: {', '.join(names)} (--strict refuses)")


def file_name(robot) -> str:
    """The name the files are called by: the robot's, made a valid identifier if it is not one
    (a URDF's robot name may be "my-arm")."""
    from ..export.printing import identifier

    name = robot.name if IDENTIFIER.match(robot.name) else identifier(robot.name, "robot")
    return f"{name}_robot" if keyword.iskeyword(name) else name


def robot_and_folder(args, suffix: str):
    """The robot, its file name and the output folder (`--out`, default `<name>_<suffix>`),
    checked writable before any derivation starts."""
    from ..export.pipeline import check_writable

    robot = load_robot(args)
    name = file_name(robot)
    out = args.out or f"{name}_{suffix}"
    check_writable(out)
    return robot, name, out


def wrote(files, out: str, seconds: float, note: str = "", every: bool = False) -> str:
    """The summary line: "wrote 3 files to out/ in 1.2 s: casadi/ (8 files), a.c, a.h" (many files
    by kind unless `every`: `_listing`)."""
    count = f"{len(files)} file" + ("" if len(files) == 1 else "s")
    return f"wrote {count} to {out.rstrip(os.sep) + os.sep} in {seconds:.1f} s{note}: {_listing(files, every)}"


LISTED = 8  # more entries than this are summarized by kind (`symdyn generate --verbose` lists them all)


def _listing(files, every: bool = False) -> str:
    """The top-level entries of `files`, a subfolder once with its count ("c/ (3 files)"); beyond
    `LISTED` loose files their count per file type: "18 .m, 18 .casadi, ..."; with `every`, every
    file by its path ("c/ur5_dynamics.c, ...")."""
    if every:
        return ", ".join(files)
    folders: dict[str, int] = {}
    entries = []
    for name in files:
        head, sep, _ = name.partition("/")
        if sep:
            if head not in folders:
                entries.append(head)
            folders[head] = folders.get(head, 0) + 1
        else:
            entries.append(name)
    loose = [e for e in entries if e not in folders]
    if len(loose) > LISTED:
        kinds: dict[str, int] = {}
        for e in loose:
            kind = os.path.splitext(e)[1] or e
            kinds[kind] = kinds.get(kind, 0) + 1
        ranked = sorted(kinds.items(), key=lambda kv: (-kv[1], kv[0]))
        summary = [f"{n} {kind}" if kind.startswith(".") else kind for kind, n in ranked]
        return ", ".join([_folder(e, folders[e]) for e in entries if e in folders] + summary) + " (--verbose lists them)"
    return ", ".join(_folder(e, folders[e]) if e in folders else e for e in entries)


def _folder(name: str, count: int) -> str:
    return f"{name}/ ({count} file{'' if count == 1 else 's'})"


def figure_files(figure, stem: str, dpi: int) -> dict[str, bytes]:
    """`stem`.png and `stem`.svg of a matplotlib figure, the same bytes for the same figure: no date
    or software stamp, the SVG's ids salted by a constant (matplotlib salts them at random)."""
    import io

    import matplotlib

    out = {}
    with matplotlib.rc_context({"svg.hashsalt": "symdyn"}):
        for ext in ("png", "svg"):
            buffer = io.BytesIO()
            figure.savefig(buffer, format=ext, dpi=dpi, metadata={"Date": None} if ext == "svg" else {"Software": None})
            out[f"{stem}.{ext}"] = buffer.getvalue()
    return out


def coordinate_units(robot) -> tuple[list[str], list[tuple[str, str]]]:
    """Per entry of q its unit; per entry of v the units of the velocity and of the force or torque
    (`JointModel.q_units`, `v_units`; a floating base: position m, quaternion 1, linear m/s and N,
    angular rad/s and N m)."""
    q_units, v_units = [], []
    for link in robot.coordinate_links:
        q_units += link.joint_model.q_units
        v_units += link.joint_model.v_units
    return q_units, v_units
