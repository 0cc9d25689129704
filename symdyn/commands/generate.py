"""`symdyn generate`: derive the terms and write the chosen targets into one folder."""

from __future__ import annotations

import time

from .cli import Progress, UsageError, add_output_flags, add_source, add_terms
from ..export.targets import TARGETS
from .common import check_defined, robot_and_folder, wrote
from .show import check_tolerance, percent

NAME = "generate"
HELP = "derive the terms and write code for a robot"
DESCRIPTION = ("Derive M, V, G, F, C, the tip-wrench term, the inverse dynamics and the kinematics of the tool (or "
               "only the --terms chosen), and write the chosen targets into one folder (replaced only when every file "
               "is complete).")
EXAMPLES = """examples:
  symdyn generate puma560 --out puma560_symdyn
  symdyn generate arm.urdf --tip tool0 --target c,numpy --out arm_out
  symdyn generate arm.toml --symbolic-inertia --target casadi
  symdyn generate ur5 --templates my_templates --target c,mytarget
  symdyn generate puma560 --terms M,V,G --target c
  symdyn generate arm.urdf.xacro --xacro-arg prefix:=left_ --tip left_tool0

--templates DIR lays a folder of your templates over the shipped ones (same relative names win) and
makes each DIR/<name>/ a target of its own; see docs/templates.md and `symdyn templates --list`.
A function the model does not have (forward dynamics when a joint moves no mass, so that M(q) is
singular) is left out of every target with one warning line; --strict refuses instead (status 2)."""


def add_arguments(parser) -> None:
    add_source(parser)
    parser.add_argument("--target", metavar="LIST", default=",".join(TARGETS),
                        help=f"comma-separated: {', '.join(TARGETS)} (default: all)")
    parser.add_argument("-o", "--out", metavar="DIR", help="output folder (default: ./<name>_symdyn)")
    add_terms(parser, "write")
    parser.add_argument("--templates", metavar="DIR",
                        help="a folder of your templates, searched before the shipped ones; DIR/<name>/ is a target")
    parser.add_argument("--approximate", metavar="PERCENT", type=percent, default=0.0,
                        help="M, V, G, F (and tau where it pays) without the terms below PERCENT (1%%) of each entry's "
                        "largest: fewer operations, the error bound in the comments and the manifest (numeric models)")
    add_output_flags(parser)


def run(args) -> int:
    from ..export.templating import check_templates
    from ..export.pipeline import generate_files, write_folder
    from ..dynamics.terms import derive

    targets = _targets(args.target, args.templates)
    check_templates(args.templates)  # a syntax error shows before the derivation, not after
    robot, name, out = robot_and_folder(args, "symdyn")
    check_tolerance(args, robot, "approximate")
    progress = Progress(args.quiet, args.verbose)
    start = time.perf_counter()
    dynamics = derive(robot, args.terms, progress=progress.derivation())
    if args.approximate:
        from ..closed_forms.approximation import approximate

        progress("approximating")
        dynamics = approximate(dynamics, args.approximate)
    check_defined(dynamics, args)
    derived = time.perf_counter() - start
    files = generate_files(dynamics, targets, name, progress=lambda target: progress(f"writing {target}"),
                           templates=args.templates)
    write_folder(files, out)
    progress.done()
    if not args.quiet:
        names = [s.name for s in dynamics.parameters]
        parameters = ", ".join(names[:12]) + (f", ... ({len(names)} in all)" if len(names) > 12 else "") if names else "none"
        print(f"{robot.name}: {robot.dof} joints, free parameters: {parameters}; derived in {derived:.1f} s")
        if args.terms:
            print(f"functions: {', '.join(dynamics.defined())} (the --terms and what they require)")
        print("\n".join(_term_table(dynamics)))
        print(wrote(files, out, time.perf_counter() - start, every=args.verbose))
    return 0


def _targets(text: str, templates: str | None = None) -> list[str]:
    """The --target list: known names (built in, or folders of --templates DIR), each once, in
    the order given."""
    from ..export.targets import user_targets

    known = [*TARGETS, *user_targets(templates)]
    targets = [t.strip() for t in text.split(",") if t.strip()]
    unknown = [t for t in targets if t not in known]
    if unknown or not targets:
        hint = "" if templates else "; a target of your own needs --templates DIR with DIR/<name>/"
        raise UsageError(f"symdyn generate: --target: unknown target {', '.join(unknown) or repr(text)} "
                         f"(choose from {', '.join(known)}{hint})")
    return list(dict.fromkeys(targets))


def _term_table(dynamics) -> list[str]:
    lines = [f"  {'term':18} {'size':>5} {'intermediates':>13} {'mul':>7} {'add':>7} {'fn':>5} {'time':>8}"]
    for term, program in dynamics.programs.items():
        ops = program.operations()
        size = f"{program.shape[0]}x{program.shape[1]}"
        lines.append(f"  {term:18} {size:>5} {program.intermediates:13} {ops['mul']:7} {ops['add']:7} {ops['fn']:5} "
                     f"{dynamics.seconds[term]:6.2f} s")
    return lines
