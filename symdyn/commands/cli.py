"""The command line: `symdyn generate | list | show | report | check | templates | identify` (also `python -m symdyn`).

This module assembles the parser from the command modules (`symdyn.commands`, one per command) and
holds what they share on the command line: the source and output options, the progress reporter,
and the mapping of errors to exit statuses.

Exit status: 0 success, 1 an internal error (a short message and a hint to rerun with --debug), 2
bad input (one line naming the file, the element or key, and the problem; no traceback unless
--debug; also what --strict refuses), 3 a failed check of `symdyn check`, 130 interrupted. Input
that is used, but not as written (a URDF link without inertial data, taken as massless; functions
left out because M(q) is singular), gives one "symdyn: warning:" line each on stderr. Output folders are replaced only when every file is
complete (`symdyn.export.pipeline.write_folder`): an error or Ctrl-C leaves the previous output as it was.
Progress (stage, joint, elapsed time) goes to stderr on a terminal only; --verbose adds one line per
finished stage with its time, --quiet silences both and the summary.
"""

from __future__ import annotations

import argparse
import math
import contextlib
import keyword
import os
import re
import sys
import textwrap
import time
import traceback
from typing import Callable, NoReturn, Sequence

from .. import __version__
from ..model.robot import ModelError

DEFAULT_ROBOT = "puma560"

EXAMPLES = """examples:
  symdyn list
  symdyn generate puma560 --out puma560_symdyn
  symdyn generate arm.urdf --tip tool0 --target c,numpy --out arm_out
  symdyn COMMAND --help

exit status: 0 success, 1 internal error, 2 bad input (or refused by --strict), 3 a failed check
(symdyn check), 130 interrupted"""

IDENTIFIER = re.compile(r"[A-Za-z][A-Za-z0-9_]*\Z")


class UsageError(Exception):
    """A bad option: one line, status 2."""


class _Parser(argparse.ArgumentParser):
    def __init__(self, *args, **kwargs):
        kwargs.setdefault("formatter_class", argparse.RawDescriptionHelpFormatter)  # keeps the examples' lines
        if kwargs.get("description"):
            kwargs["description"] = textwrap.fill(kwargs["description"], 88)
        super().__init__(*args, **kwargs)

    def error(self, message):  # one line, not usage + message
        raise UsageError(f"{self.prog}: {message}")


class Progress:
    """Progress on stderr: on a terminal one self-overwriting line (stage, detail such as the
    column of M being derived, elapsed time); with `verbose` one line per finished stage with its
    time, terminal or not; nothing at all with `quiet`."""

    def __init__(self, quiet: bool = False, verbose: bool = False, stream=None):
        self.stream = stream or sys.stderr
        self.live = not quiet and _isatty(self.stream)
        self.verbose = verbose and not quiet
        self.start = self.last = time.perf_counter()
        self.stage: str | None = None

    def __call__(self, stage: str) -> None:
        """Begin `stage` (ending the previous one)."""
        now = time.perf_counter()
        if self.verbose and self.stage is not None:
            self._line(f"  {self.stage}: {now - self.last:.2f} s")
        self.stage, self.last = stage, now
        self._show(stage)

    def detail(self, text: str) -> None:
        """Show how far the current stage is, without ending it."""
        self._show(f"{self.stage}: {text}" if self.stage else text)

    def derivation(self) -> Callable[[str], None]:
        """The `progress` callback for `symdyn.dynamics.terms.derive`: a term name begins a stage,
        "mass_matrix (column 3/6)" is a detail."""

        def report(message: str) -> None:
            term, _, detail = message.partition(" ")
            if detail and self.stage == f"deriving {term}":
                self.detail(detail.strip("()"))
            else:
                self(f"deriving {term}")

        return report

    def done(self) -> None:
        if self.stage is not None:
            self("done")
        self.clear()

    def clear(self) -> None:
        if self.live:
            print("\r\033[K", end="", file=self.stream, flush=True)

    def _show(self, text: str) -> None:
        if self.live:
            elapsed = time.perf_counter() - self.start
            print(f"\r\033[K{text} ... {elapsed:.1f} s", end="", file=self.stream, flush=True)

    def _line(self, text: str) -> None:
        self.clear()
        print(text, file=self.stream, flush=True)


def _isatty(stream) -> bool:
    try:
        return stream.isatty()
    except (AttributeError, ValueError):
        return False


# -- options shared by the commands -----------------------------------------------------------

def _name(text: str) -> str:
    if not IDENTIFIER.match(text) or keyword.iskeyword(text):
        raise argparse.ArgumentTypeError(f"{text!r} is not a valid name (letters, digits and _, "
                                         "starting with a letter)")
    return text


def _xacro_arg(text: str) -> tuple[str, str]:
    name, sep, value = text.partition(":=")
    if not sep or not name.strip():
        raise argparse.ArgumentTypeError(f"expected NAME:=VALUE, got {text!r}")
    return name.strip(), value


def whole_number(smallest: int, what: str):
    """An argparse type: a whole number >= `smallest`."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
        if value < smallest:
            raise argparse.ArgumentTypeError(f"expected {what}, got {value}")
        return value

    return parse


def add_source(p: argparse.ArgumentParser) -> None:
    """The robot to work on: a name or file, the chain's ends, symbolic parameters, its name."""
    p.add_argument("source", nargs="?", default=None,
                   help="a bundled robot name (see `symdyn list`), a .urdf, an MJCF .xml or a .toml description file "
                   f"(default: {DEFAULT_ROBOT})")
    p.add_argument("--base", metavar="LINK", help="URDF: the chain's base link (default: the root); MJCF: a body "
                   "(default: the world; a body with a free joint floats)")
    p.add_argument("--tip", metavar="LINK", action="append",
                   help="URDF: a tip link (default: the single leaf); MJCF: a body or a site (default: every joint); "
                   "repeat it for a tree (--tip left --tip right): "
                   "the model keeps every moving joint on the paths from the base to the tips, the tool frame is on the first")
    p.add_argument("--all-joints", action="store_true", help="URDF: keep every moving joint below the base (a tree); "
                   "MJCF files keep them all by default")
    p.add_argument("--angle-tolerance", metavar="RAD", type=float,
                   help="URDF: take origin angles within RAD of a multiple of pi/2, and axis components within RAD of "
                   "0 or +-1, as exact (default 1e-6; at most 1e-3): a file's 1.5708 for pi/2 then gives exact zeros, "
                   "shorter programs and closed forms, at the price of the file's 3.7e-6 rad")
    p.add_argument("--rotation-tolerance", metavar="X", type=float,
                   help="URDF: take each joint origin's rotation entries within X of 0 or +-1 as exact (default off; "
                   "at most 1e-6), as Pinocchio users snap model.jointPlacements: the 0.99999999999326 of a 1.5708 "
                   "twist becomes 1, the robot moves by less than X")
    p.add_argument("--floating", action="store_true",
                   help="the base is a free body on Pinocchio's free-flyer: q = (p, quaternion x y z w, joints) of size "
                   "n + 7, qd = (linear, angular velocity in the base frame, joints) of size n + 6")
    p.add_argument("--symbolic-inertia", action="store_true",
                   help="make every inertial parameter a symbol: the standard parameters the dynamics are linear in "
                   "(m1, MX1, XX1, ...), or with --inertia-about com the centre-of-mass form (m1, cx1, Ixx1, ...)")
    p.add_argument("--inertia-about", choices=("origin", "com"), default="origin",
                   help="with --symbolic-inertia: inertia about the joint-frame origin (default) or the centre of mass")
    p.add_argument("--symbolic-lengths", action="store_true",
                   help="make every non-zero length between successive joint frames a symbol (DH a2, d3, ...; URDF and "
                   "PoE placements px1, py1, pz1, ...); the tool offset and the centres of mass, given in their link's own "
                   "frame, keep their values (--symbolic-inertia makes the centres of mass symbols)")
    p.add_argument("--payload", metavar="M,CX,CY,CZ[,IXX,IYY,IZZ,IXY,IYZ,IXZ]", type=payload_values,
                   help="a payload held by the tool frame (--payload-frame: another named frame): its mass, centre of "
                   "mass and inertia about it, in that frame (SI units; without the inertia a point mass); 'symbolic': "
                   "ten parameters mL, MXL, MYL, MZL, XXL, XYL, XZL, YYL, YZL, ZZL (first moment and inertia about the "
                   "frame's origin), inputs p of every function, so that one controller takes the payload at run time")
    p.add_argument("--rotor", choices=("diagonal", "exact"), default="diagonal",
                   help="the rotors: 'diagonal' (default) adds G^2 Jm to M's diagonal; 'exact' makes each rotor a body "
                   "on its joint's parent, coaxial with the joint and spinning at G q, so that its gyroscopic coupling "
                   "with the links enters M and V (Sciavicco-Siciliano's model; massless, inertia Jm/2 across the axis)")
    p.add_argument("--payload-frame", metavar="FRAME", default="tool",
                   help="the named frame that holds --payload (default: the tool frame)")
    p.add_argument("--name", type=_name, help="the robot's name in the generated files and their names")
    p.add_argument("--strict", action="store_true",
                   help="refuse what is otherwise a warning: URDF links without <inertial> (else massless), a "
                   "singular M(q) (else the functions that need M^-1 are left out)")
    p.add_argument("--allow-nonphysical", action="store_true",
                   help="load inertias whose principal moments violate the triangle inequality as given, one warning "
                   "per link (negative masses and tensors that are not positive semi-definite stay errors)")
    p.add_argument("--xacro-arg", metavar="NAME:=VALUE", action="append", type=_xacro_arg, default=[],
                   help="xacro files: set <xacro:arg name> (repeatable); .xacro files need the xacro extra")


def payload_values(text: str):
    """An argparse type: "symbolic", or 4 or 10 comma-separated numbers (m, cx, cy, cz[, Ixx, Iyy,
    Izz, Ixy, Iyz, Ixz]) as floats."""
    if text.strip() == "symbolic":
        return "symbolic"
    try:
        values = [float(v) for v in text.replace(" ", "").split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected 'symbolic' or numbers m,cx,cy,cz[,Ixx,Iyy,Izz,Ixy,Iyz,Ixz], got {text!r}") from None
    if len(values) not in (4, 10):
        raise argparse.ArgumentTypeError(f"expected 4 numbers (m,cx,cy,cz) or 10 (and Ixx,Iyy,Izz,Ixy,Iyz,Ixz), got {len(values)}")
    if not all(math.isfinite(v) for v in values):
        raise argparse.ArgumentTypeError(f"the payload's numbers must be finite, got {text!r}")
    return tuple(values)


def term_list(text: str) -> tuple[str, ...]:
    """An argparse type: terms by letter or name, comma-separated ("M,V,G", "mass_matrix,G"),
    as snake_case names (`symdyn.dynamics.registry.selection`)."""
    from ..dynamics.registry import selection
    from ..robots import NAMES

    try:
        terms = tuple(selection(text))
    except ValueError as exc:
        if text in NAMES or os.path.exists(text):  # `symdyn show --terms puma560`
            raise argparse.ArgumentTypeError(f"{text!r} is a robot, not a list of terms: name SOURCE before "
                                             f"--terms ({text} --terms)") from None
        raise argparse.ArgumentTypeError(str(exc)) from None
    if not terms:
        raise argparse.ArgumentTypeError("expected terms such as M,V,G")
    return terms


def add_terms(p: argparse.ArgumentParser, what: str, **kwargs) -> None:
    """--terms LIST: the terms to derive and `what` (plus what they require)."""
    p.add_argument("--terms", metavar="LIST", type=term_list, help=f"comma-separated letters or names (M,V,G, "
                   f"tau,qdd,J, mass_matrix, ...): derive and {what} only these, with what they require", **kwargs)


def add_output_flags(p: argparse.ArgumentParser) -> None:
    p.add_argument("--quiet", action="store_true", help="no progress and no summary")
    p.add_argument("--verbose", action="store_true", help="the time of every stage")


def build_parser() -> argparse.ArgumentParser:
    from .. import commands

    parser = _Parser(prog="symdyn", description="Closed-form robot dynamics tau = M(q) qdd + V(q, qd) + G(q) + F(qd), "
                     "exported as C, C++, NumPy, MATLAB, CasADi and LaTeX.", epilog=EXAMPLES)
    parser.add_argument("--version", action="version", version=f"symdyn {__version__}")
    parser.add_argument("--debug", action="store_true", help="show Python tracebacks")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for command in commands.modules():
        p = sub.add_parser(command.NAME, help=command.HELP, description=command.DESCRIPTION, epilog=command.EXAMPLES)
        command.add_arguments(p)
        if getattr(command, "DEBUG_OPTION", True):
            p.add_argument("--debug", action="store_true", default=argparse.SUPPRESS, help="show Python tracebacks")
        p.set_defaults(run=command.run)
    return parser


def _did_you_mean(parser: argparse.ArgumentParser, command: str | None, extra: Sequence[str]) -> str:
    """"; did you mean --target?" for the first unknown option close to one of the command's."""
    import difflib

    actions = parser._subparsers._group_actions[0].choices if parser._subparsers else {}  # noqa: SLF001 - argparse keeps them there
    options = list((actions[command] if command in actions else parser)._option_string_actions)
    for word in extra:
        close = difflib.get_close_matches(word.split("=")[0], options, n=1) if word.startswith("-") else []
        if close:
            return f"; did you mean {close[0]}?"
    return ""


def _one_line(text: str) -> str:
    return " ".join(str(text).split()) or "(no message)"


def console() -> NoReturn:
    """The `symdyn` command (and `python -m symdyn`): `main` as the whole of a process
    (`symdyn.programs.collector.whole_process`)."""
    from ..programs.collector import whole_process

    whole_process(main)


def main(argv: Sequence[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    debug = "--debug" in argv
    parser = build_parser()
    try:
        args, extra = parser.parse_known_args(argv)
        if extra:
            prog = f"symdyn {args.command}" if args.command else "symdyn"
            raise UsageError(f"{prog}: unrecognized arguments: {' '.join(extra)}{_did_you_mean(parser, args.command, extra)}")
        if getattr(args, "source", "") is None:  # the embedded default, said out loud
            args.source = DEFAULT_ROBOT
            if not getattr(args, "quiet", False):
                print(f"no SOURCE given: using the bundled {DEFAULT_ROBOT} (see `symdyn list`)", file=sys.stderr)
        if args.command is None:
            parser.print_help()
            return 0
        return args.run(args)
    except UsageError as exc:
        print(_one_line(exc), file=sys.stderr)
        return 2
    except ModelError as exc:
        if debug:
            traceback.print_exc()
        print(f"symdyn: error: {_one_line(exc)}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("\r\033[K" if _isatty(sys.stderr) else "", end="", file=sys.stderr)
        print("symdyn: interrupted (an output folder is only replaced when complete)", file=sys.stderr)
        return 130
    except BrokenPipeError:  # `symdyn list | head -1`
        with contextlib.suppress(OSError):
            os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 141
    except OSError as exc:
        if debug:
            traceback.print_exc()
        if exc.filename is None:
            return _internal_error(exc)
        print(f"symdyn: error: {exc.filename}: {_one_line(exc.strerror or exc)}", file=sys.stderr)
        return 2
    except Exception as exc:  # noqa: BLE001 - the last line of defence
        if debug:
            traceback.print_exc()
        return _internal_error(exc)


def _internal_error(exc: BaseException) -> int:
    message = _one_line(exc)[:300]
    print(f"symdyn: internal error: {type(exc).__name__}: {message} (rerun with --debug for the traceback)",
          file=sys.stderr)
    return 1

if __name__ == "__main__":
    sys.exit(main())
