"""`symdyn report`: the latex target of `symdyn generate`, compiled to PDF when pdflatex is installed."""

from __future__ import annotations

import time

from .cli import Progress, add_output_flags, add_source, add_terms
from .common import robot_and_folder, wrote
from .show import add_reading_flags, check_tolerance

NAME = "report"
HELP = "the LaTeX report (and its PDF when pdflatex is installed)"
DESCRIPTION = ("The equations of motion as a LaTeX report and fragments for \\input{}, compiled to PDF when pdflatex "
               "is installed.")
EXAMPLES = """examples:
  symdyn report planar2r --out planar2r_report
  symdyn report arm.toml --no-pdf
  symdyn report puma560 --terms M,G --no-pdf
  symdyn report puma560_mdh --tolerance 1%"""


def add_arguments(parser) -> None:
    add_source(parser)
    parser.add_argument("-o", "--out", metavar="DIR", help="output folder (default: ./<name>_report)")
    parser.add_argument("--no-pdf", action="store_true", help="write the .tex files only")
    add_terms(parser, "print (default: M, V, G, F, T, J)")
    parser.add_argument("--base-parameters", action="store_true",
                        help="write M, V, G, F in the base parameters (the default with --symbolic-inertia)")
    parser.add_argument("--configuration-space", action="store_true",
                        help="V in Craig's form B(q) [qd qd] + C(q) [qd^2] (Craig 6.60)")
    add_reading_flags(parser)
    parser.add_argument("--templates", metavar="DIR", help="a folder of your templates (latex/, _macros/), searched "
                        "before the shipped ones")
    add_output_flags(parser)


def run(args) -> int:
    import shutil

    from ..export.templating import check_templates
    from ..export.pipeline import generate_files, write_folder
    from ..dynamics.terms import derive

    check_templates(args.templates)
    robot, name, out = robot_and_folder(args, "report")
    check_tolerance(args, robot)
    progress = Progress(args.quiet, args.verbose)
    start = time.perf_counter()
    base = args.base_parameters or args.symbolic_inertia
    terms = _terms(args)
    dynamics = derive(robot, terms if args.terms else None, parameters="base" if base else "model",
                      progress=progress.derivation())
    latex = {"terms": terms, "layout": args.layout, "tolerance": args.tolerance, "digits": args.digits}
    files = generate_files(dynamics, ["latex"], name, progress=lambda target: progress("closed forms and LaTeX"),
                           templates=args.templates, options={"latex": latex})
    files["manifest.json"] = files.pop("manifest.json")  # listed after the .tex files
    note = ""
    if not args.no_pdf:
        if shutil.which("pdflatex"):
            progress("pdflatex")
            pdf_name, pdf = _pdf(files)
            files[pdf_name] = pdf
            note = f" (with {pdf_name})"
        else:
            note = " (pdflatex not found: .tex only)"
    write_folder(files, out)
    progress.done()
    if not args.quiet:
        print(wrote(files, out, time.perf_counter() - start, note))
    return 0


def _terms(args) -> tuple[str, ...]:
    """The terms the report prints: M, V, G, F, T, J and the derivatives where short (or the
    --terms), with V as B and C in Craig's configuration-space form."""
    from ..export.latex import LATEX_TERMS
    from ..dynamics.registry import configuration_space

    terms = args.terms or LATEX_TERMS
    return configuration_space(terms) if args.configuration_space else tuple(terms)


def _pdf(files: dict[str, bytes]) -> tuple[str, bytes]:
    """The name and bytes of the PDF of the `*_report.tex` in `files`."""
    import tempfile
    from pathlib import Path

    from ..export.pdf import compile_pdf

    (report,) = [k for k in files if k.endswith("_report.tex")]
    with tempfile.TemporaryDirectory(prefix="symdyn-report-") as tmp:
        Path(tmp, report).write_bytes(files[report])
        pdf = compile_pdf(Path(tmp, report))
        return pdf.name, pdf.read_bytes()
