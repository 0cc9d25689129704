"""`symdyn show`: the model as read, as tables; with --terms also M, V, G, F (or the terms named) in closed form."""

from __future__ import annotations

from ..cli import add_source, term_list
from .common import load_robot

NAME = "show"
HELP = "the model as read, before generating"
DESCRIPTION = "The model as tables: joints, inertial data, friction and rotor data, gravity."
EXAMPLES = """examples:
  symdyn show puma560
  symdyn show arm.urdf --base base_link --tip tool0
  symdyn show puma560 --terms            (M, V, G, F, T and J in closed form)
  symdyn show planar2r --terms M,G"""


def add_arguments(parser) -> None:
    add_source(parser)
    parser.add_argument("--terms", metavar="LIST", nargs="?", const=(), type=term_list,
                        help="also derive and print terms in closed form: M, V, G, F, T and J, or the LIST given "
                        "(letters or names, M,G or mass_matrix,...)")
    parser.add_argument("--base-parameters", action="store_true",
                        help="with --terms: write them in the base parameters (the default with --symbolic-inertia)")
    parser.add_argument("--configuration-space", action="store_true",
                        help="with --terms: V in Craig's form B(q) [qd qd] + C(q) [qd^2] (Craig 6.60)")


def run(args) -> int:
    from ..show import model_table, terms_text

    robot = load_robot(args)
    print(model_table(robot), end="")
    if args.terms is not None:
        from ..registry import CLOSED_FORM_TERMS, configuration_space
        from ..terms import derive

        base = args.base_parameters or args.symbolic_inertia
        terms = args.terms or CLOSED_FORM_TERMS
        terms = configuration_space(terms) if args.configuration_space else terms
        print()
        print(terms_text(derive(robot, terms, parameters="base" if base else "model"), terms), end="")
    return 0
