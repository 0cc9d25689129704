"""`symdyn check`: numerical self-checks of the generated functions, and Pinocchio when installed."""

from __future__ import annotations

import os
import tempfile

from .cli import Progress, add_output_flags, add_source, whole_number
from .common import check_defined, load_robot

NAME = "check"
HELP = "numerical self-checks of the generated functions"
DESCRIPTION = ("Check the generated NumPy functions on random states (symmetry, positive definiteness, V = C qd, "
               "Mdot - 2C skew, inverse vs forward dynamics) and against Pinocchio when it is installed (on the "
               "URDF itself for URDF input).")
EXAMPLES = """examples:
  symdyn check panda
  symdyn check arm.urdf --samples 100

exit status: 0 when every check passes (or is skipped), 3 when one fails, 2 bad input, 1 an internal error"""

FAILED = 3  # the exit status of a failed check: distinct from an internal error (1) and bad input (2)


def add_arguments(parser) -> None:
    add_source(parser)
    parser.add_argument("--samples", type=whole_number(1, "a positive number"), default=20,
                        help="random states to check (default 20)")
    parser.add_argument("--seed", type=whole_number(0, "zero or a positive number"), default=0,
                        help="seed of the random states (default 0)")
    add_output_flags(parser)


def run(args) -> int:
    from ..check.checks import CHECKED_FLOATING_TERMS, run_checks
    from ..dynamics.terms import derive
    from ..io.mjcf import is_mjcf

    robot = load_robot(args)
    progress = Progress(args.quiet, args.verbose)
    dynamics = derive(robot, CHECKED_FLOATING_TERMS if robot.floating else None, progress=progress.derivation())
    check_defined(dynamics, args)
    urdf = args.source if os.path.splitext(args.source)[1].lower() == ".urdf" else None
    with tempfile.TemporaryDirectory() as scratch:
        if urdf is not None:  # Pinocchio reads the file with the angles symdyn takes as exact written so
            from ..io.urdf import TOLERANCE, snapped

            tolerance = TOLERANCE if args.angle_tolerance is None else args.angle_tolerance
            with open(urdf, "rb") as file:
                text = file.read().decode("utf-8", "surrogateescape")  # bytes the reader accepted, kept as they are
            exact = snapped(text, tolerance)
            if exact != text:
                urdf = os.path.join(scratch, os.path.basename(urdf))
                with open(urdf, "wb") as file:
                    file.write(exact.encode("utf-8", "surrogateescape"))
        mjcf = args.source if is_mjcf(args.source) else None
        results = run_checks(dynamics, samples=args.samples, seed=args.seed, urdf=urdf, base=args.base, progress=progress,
                             mjcf=mjcf)
    progress.done()
    failed = [r for r in results if not r.passed]
    width = max(len(r.name) for r in results)
    for r in results:
        if not args.quiet or not r.passed:
            print(f"{r.status}  {r.name:{width}}  {r.detail}")
    if not args.quiet:
        skipped = sum(r.skipped for r in results)
        ran = len(results) - skipped
        print(f"{ran - len(failed)} of {ran} checks passed" + (f", {skipped} skipped" if skipped else ""))
    return 0 if not failed else FAILED
