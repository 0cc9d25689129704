"""`symdyn show`: the model as read, as tables; with --terms also M, V, G, F (or the terms named) in closed form."""

from __future__ import annotations

from .cli import add_source, term_list
from .common import load_robot

NAME = "show"
HELP = "the model as read, before generating"
DESCRIPTION = "The model as tables: joints, inertial data, friction and rotor data, gravity."
EXAMPLES = """examples:
  symdyn show puma560
  symdyn show arm.urdf --base base_link --tip tool0
  symdyn show puma560 --terms            (M, V, G, F, T and J in closed form)
  symdyn show planar2r --terms M,G
  symdyn show puma560_mdh --terms --tolerance 1%"""


def add_arguments(parser) -> None:
    add_source(parser)
    parser.add_argument("--terms", metavar="LIST", nargs="?", const=(), type=term_list,
                        help="also derive and print terms in closed form: M, V, G, F, T and J, or the LIST given "
                        "(letters or names, M,G or mass_matrix,...)")
    parser.add_argument("--base-parameters", action="store_true",
                        help="with --terms: write them in the base parameters (the default with --symbolic-inertia)")
    parser.add_argument("--configuration-space", action="store_true",
                        help="with --terms: V in Craig's form B(q) [qd qd] + C(q) [qd^2] (Craig 6.60)")
    add_reading_flags(parser, "with --terms: ")


def percent(text: str) -> float:
    """A tolerance as `1%` or `0.01`: a fraction in [0, 1)."""
    import argparse

    try:
        value = float(text[:-1]) / 100 if text.endswith("%") else float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a percentage (1%) or a fraction (0.01)") from None
    if not 0 <= value < 1:
        raise argparse.ArgumentTypeError(f"{text!r} is not between 0 and 100%")
    return value


def add_reading_flags(parser, prefix: str = "") -> None:
    """--layout, --tolerance and --digits of the printed closed forms (`show --terms`, `report`)."""
    parser.add_argument("--layout", choices=("terms", "nested"), default="terms",
                        help=prefix + "each entry a sum of terms, constant and largest first (terms, the default), "
                        "or nested to minimise operations")
    parser.add_argument("--tolerance", metavar="PERCENT", type=percent, default=0.0,
                        help=prefix + "leave out the terms below PERCENT (1%%) of their entry's largest and print the "
                        "error bound of each entry (numeric models)")
    parser.add_argument("--digits", metavar="N", type=int, default=4, choices=range(1, 18),
                        help=prefix + "significant digits of the printed numbers (default 4)")


def check_tolerance(args, robot, flag: str = "tolerance") -> None:
    """A --tolerance (--approximate) needs numbers: refuse a model with free parameters in one
    line, before any output."""
    from ..model.robot import ModelError

    free = list(robot.parameters())
    if getattr(args, flag) and (free or getattr(args, "symbolic_inertia", False) or getattr(args, "base_parameters", False)):
        names = ", ".join(s.name for s in free[:6]) + (", ..." if len(free) > 6 else "")
        raise ModelError(f"--{flag}", f"needs a numeric model, this one has free parameters ({names or 'base parameters'})")


def run(args) -> int:
    from ..closed_forms.show import model_table, terms_text

    robot = load_robot(args)
    check_tolerance(args, robot)
    print(model_table(robot), end="")
    if args.terms is not None:
        from ..dynamics.registry import CLOSED_FORM_TERMS, configuration_space, for_reading
        from ..dynamics.terms import derive

        base = args.base_parameters or args.symbolic_inertia
        terms = args.terms or CLOSED_FORM_TERMS
        terms = configuration_space(terms) if args.configuration_space else terms
        terms, notes = for_reading(terms)
        dynamics = derive(robot, terms, parameters="base" if base else "model", progress=False)
        print()
        for note in notes:
            print(note)
        print(terms_text(dynamics, terms, layout=args.layout, tolerance=args.tolerance, digits=args.digits), end="")
    return 0
