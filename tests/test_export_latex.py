"""LaTeX export: compiles without overfull boxes, reads back to the terms it came from, escapes names."""

from __future__ import annotations

import functools
import re
import shutil
import subprocess

import numpy as np
import pytest
import sympy as sp

import symdyn
from symdyn.export import latex
from symdyn.export import pdf
from symdyn.export.latex import Typesetter, escape, export, latex_name
from symdyn.export.pdf import LatexError, compile_pdf
from symdyn.closed_forms.simplify import closed_forms

TERMS = ("mass_matrix", "coriolis_vector", "gravity_vector", "friction")
BUNDLED = [pytest.param(name, marks=pytest.mark.slow) if name in ("panda", "dual_puma560", "solo12") else name
           for name in symdyn.robots.NAMES]
needs_pdflatex = pytest.mark.skipif(shutil.which("pdflatex") is None, reason="pdflatex is not installed")


@functools.lru_cache(maxsize=None)
def derived(name: str):
    return symdyn.derive(symdyn.load(name), terms=TERMS)


@pytest.fixture(scope="module")
def planar2r():
    return derived("planar2r")


@pytest.fixture(scope="module")
def puma560():
    return derived("puma560")


def overfull(log: str) -> list[str]:
    return re.findall(r"Overfull \\hbox.*", log)


def compile_files(files: dict[str, str], main: str, tmp_path) -> str:
    for filename, text in files.items():
        (tmp_path / filename).write_text(text)
    document = compile_pdf(tmp_path / main)
    assert document.exists() and document.stat().st_size > 1000
    return document.with_suffix(".log").read_text()


# -- a tiny parser for the printed subset (the oracle of the round trip) ---------------------


def parse(text: str, names: dict[str, sp.Symbol]) -> sp.Expr:
    """Parse the LaTeX symdyn prints: sums, juxtaposed and \\cdot products, ^{n}, numbers,
    \\frac{p}{q}, sized parentheses, \\operatorname{sgn}, \\lvert..\\rvert and the symbols `names`."""
    fixed = [
        (r"\\operatorname\{sgn\}", "sgn"), (r"\\(?:bigl|Bigl|biggl)\(|\(", "("), (r"\\(?:bigr|Bigr|biggr)\)|\)", ")"),
        (r"\\lvert", "|("), (r"\\rvert", ")|"), (r"\\cdot", "*"), (r"\\pi", "pi"), (r"\\sqrt\{(\d+)\}", "sqrt"),
        (r"\\frac\{(\d+)\}\{(\d+)\}", "frac"), (r"\^\{(-?\d+)\}", "pow"), (r"\d+(?:\.\d+)?", "num"), (r"[+-]", "op"),
    ]
    symbols = sorted(names, key=len, reverse=True)
    tokens, i = [], 0
    while i < len(text):
        if text[i].isspace():
            i += 1
            continue
        for latex_text in symbols:
            if text.startswith(latex_text, i):
                tokens.append(("sym", names[latex_text]))
                i += len(latex_text)
                break
        else:
            for pattern, kind in fixed:
                m = re.compile(pattern).match(text, i)
                if m:
                    tokens.append((kind, m))
                    i = m.end()
                    break
            else:
                raise ValueError(f"cannot parse at {text[i:i + 40]!r}")
    position = [0]

    def peek():
        return tokens[position[0]] if position[0] < len(tokens) else (None, None)

    def take():
        position[0] += 1
        return tokens[position[0] - 1]

    def expr():
        sign = 1
        if peek()[0] == "op":
            sign = -1 if take()[1].group(0) == "-" else 1
        total = sign * term()
        while peek()[0] == "op":
            sign = -1 if take()[1].group(0) == "-" else 1
            total += sign * term()
        return total

    def term():
        product = factor()
        while peek()[0] not in (None, "op", ")", ")|"):
            if peek()[0] == "*":
                take()
            product *= factor()
        return product

    def factor():
        base = primary()
        while peek()[0] == "pow":
            base = base ** int(take()[1].group(1))
        return base

    def primary():
        kind, value = take()
        if kind == "sym":
            return value
        if kind == "num":
            text = value.group(0)
            return sp.Float(text, 30) if "." in text else sp.Integer(text)
        if kind == "frac":
            return sp.Rational(int(value.group(1)), int(value.group(2)))
        if kind == "sqrt":
            return sp.sqrt(int(value.group(1)))
        if kind == "pi":
            return sp.pi
        if kind in ("(", "|("):
            inner = expr()
            assert take()[0] == (")" if kind == "(" else ")|")
            return inner if kind == "(" else sp.Abs(inner)
        if kind == "sgn":
            return sp.sign(primary())
        raise ValueError(f"unexpected {kind}")

    result = expr()
    assert position[0] == len(tokens), "trailing tokens"
    return result


def entries_of(fragment: str) -> dict[str, str]:
    """label -> right-hand side of every entry in the align* of a term fragment."""
    body = "\n".join(re.findall(r"\\begin\{align\*\}\n(.*?)\n\\end\{align\*\}", fragment, re.S))
    out: dict[str, str] = {}
    label = None
    for line in body.split("\n") if body else []:
        line = re.sub(r"\s*\\\\(\[[^\]]*\])?$", "", line)
        if line.startswith("&\\quad"):
            out[label] += " " + line[len("&\\quad"):]
        else:
            label, rhs = line.split("&=", 1)
            label = label.strip()
            out[label] = rhs
    return out


def check_round_trip(dynamics, files, stem, forms, seed=3):
    """Every printed entry, parsed back, equals the program it came from at random states."""
    rng = np.random.default_rng(seed)
    definitions = {}
    for form in forms.values():
        definitions.update(form.definitions if form is not None else {})
    for term, letter in (("mass_matrix", "M"), ("coriolis_vector", "V"), ("gravity_vector", "G"), ("friction", "F")):
        form, program = forms[term], dynamics.programs[term]
        if form is None:  # over the budget: printed as its program
            assert "sequence of intermediate variables" in files[f"{stem}_{letter}.tex"]
            continue
        printed = entries_of(files[f"{stem}_{letter}.tex"])
        symbols = form.entries.free_symbols | set(definitions)
        names = {latex_name(s.name)[0]: s for s in symbols}
        evaluate = program.evaluator()
        params = {"m1": 1.3, "m2": 0.7, "l1": 0.9, "l2": 0.4, "g": 9.81}
        count = 0
        for (i, j) in form.positions():
            comma = "," if max(form.shape) > 9 else ""  # M_{1,1} beyond nine joints
            label = f"{letter}_{{{i + 1}{comma}{j + 1}}}" if form.shape[1] > 1 else f"{letter}_{{{i + 1}}}"
            if form.entries[i, j] == 0:
                assert label not in printed
                continue
            expr = parse(printed[label], names).xreplace(definitions)
            f = sp.lambdify(program.input_symbols(), expr, modules=[{"sign": np.sign}, "math"])
            for _ in range(3):
                groups = [[params[s.name] for s in syms] if g == "p" else list(rng.uniform(-2, 2, len(syms))) for g, syms in program.inputs]
                expected = evaluate(*groups)[i][j]
                got = float(f(*[x for g in groups for x in g]))
                assert abs(got - expected) <= 1e-9 * max(1.0, abs(expected)), (term, label)
            count += 1
        assert count == sum(1 for i, j in form.positions() if form.entries[i, j] != 0)


# -- tests --------------------------------------------------------------------------------------


@pytest.mark.parametrize("layout", ["terms", "nested"])
@pytest.mark.parametrize("robot", BUNDLED)
def test_printed_entries_read_back_to_the_terms(robot, layout):
    """Both layouts of every bundled robot, parsed back from the LaTeX, are the programs."""
    dynamics = derived(robot)
    forms = closed_forms(dynamics, TERMS, layout=layout, budget=3000)
    files = export(dynamics, digits=17, forms=forms)
    check_round_trip(dynamics, files, robot, forms)


def test_reading_layout_is_the_books(puma560):
    """M11 of the PUMA 560 as the books write it: the constant, then the terms by largest
    magnitude, each trigonometric monomial once, 4 digits; V grouped by velocity products."""
    files = export(puma560)
    printed = entries_of(files["puma560_M.tex"])
    assert printed["M_{11}"].startswith(" 2.338 + 1.602 c_{2}^{2} - 0.7698 c_{2} s_{23} + 0.3239 s_{23}^{2} - 0.02255 c_{23} s_{23}")
    V1 = entries_of(files["puma560_V.tex"])["V_{1}"]
    assert V1.startswith(" \\dot{q}_{1} \\dot{q}_{2} \\bigl( - 0.008348 - 3.204 c_{2} s_{2}")
    assert V1.index("\\dot{q}_{1} \\dot{q}_{3} \\bigl(") < V1.index("\\dot{q}_{2}^{2} \\bigl(")
    operations = files["puma560_operations.tex"]
    assert "$M$ & 99 & 309 & 229 & " in operations  # terms, operations as a sum of terms and nested


def test_approximate_report_reads_back_within_its_bounds(tmp_path):
    """At 1 %, the printed entries (4 digits) are within their printed bounds of the programs: the
    terms left out and the rounding of the printed coefficients."""
    dynamics = derived("puma560_mdh")
    forms = closed_forms(dynamics, TERMS, tolerance=0.01)
    files = export(dynamics, digits=4, forms=forms, tolerance=0.01)
    M = files["puma560_mdh_M.tex"]
    assert "Leaving out the small terms keeps 49 of its 99 terms; no entry is off by more than 0.071." in M
    assert "(\\lvert\\varepsilon\\rvert \\le 0.071\\ \\mathrm{kg}\\,\\mathrm{m}^2)" in M
    printed = {label: re.sub(r"\\quad \(\\lvert\\varepsilon.*$", "", rhs)
               for label, rhs in entries_of(M).items()}
    bound = re.compile(r"\\le ([0-9.]+ \\cdot 10\^\{-?\d+\}|10\^\{-?\d+\}|[0-9.]+)")
    bounds = {label: float(parse(m[1], {})) for label, rhs in entries_of(M).items() if (m := bound.search(rhs))}
    form, program = forms["mass_matrix"], dynamics.programs["mass_matrix"]
    names = {latex_name(s.name)[0]: s for s in form.entries.free_symbols}
    evaluate = program.evaluator()
    rng = np.random.default_rng(2)
    lo, hi = (np.array([link.limits[k] if link.limits else (-np.pi, np.pi)[k] for link in dynamics.robot.links])
              for k in (0, 1))
    for label, rhs in printed.items():
        i, j = int(label[3]) - 1, int(label[4]) - 1
        f = sp.lambdify(dynamics.q, parse(rhs, names).xreplace(dict(form.definitions)), "math")
        for _ in range(20):
            q = rng.uniform(lo, hi)
            assert abs(f(*q) - evaluate(list(q))[i][j]) <= bounds.get(label, 1e-9)
    assert len(bounds) > 10 and min(bounds.values()) < 1e-5  # also the rounding alone
    assert "$M$ & 99 / 49 &" in files["puma560_mdh_operations.tex"]


def test_files_names_and_determinism(planar2r, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    first = export(planar2r)
    assert list(tmp_path.iterdir()) == []  # export never writes
    assert set(first) == {f"planar2r_{k}.tex" for k in ("report", "M", "V", "G", "F", "parameters", "abbreviations", "operations")}
    assert export(planar2r) == first
    report = first["planar2r_report.tex"]
    for fragment in ("M", "V", "G", "abbreviations", "parameters", "operations"):
        assert first[f"planar2r_{fragment}.tex"] in report  # the report is made of the fragments
    M = first["planar2r_M.tex"]
    assert "M_{11} &= l_{1}^{2} ( m_{1} + m_{2} ) + m_{2} l_{2}^{2} + 2 m_{2} l_{1} l_{2} c_{2}" in M  # constant first
    assert "M_{21}" not in M  # the upper triangle only
    assert "\\tau = M(q)\\ddot{q} + V(q, \\dot{q}) + G(q) + F(\\dot{q})" in report
    assert "c_{12} = \\cos(q_{1} + q_{2})" in first["planar2r_abbreviations.tex"]


def test_digits_and_theta(puma560):
    files = export(puma560, digits=3, angle="theta")
    V = files["puma560_V.tex"]
    assert "\\dot{\\theta}_{1}" in V and "q_{" not in V
    numbers = re.findall(r"(?<![_{\d])\d+\.\d+", "".join(files[f"puma560_{k}.tex"] for k in "MVG"))
    assert numbers and all(len(n.replace(".", "").lstrip("0")) <= 3 for n in numbers)


def test_name_map():
    assert [latex_name(n)[0] for n in ("m1", "cx1", "Ixx1", "l1", "qd1", "qdd2", "q3", "f_tip1", "c23", "s10_11", "x12", "fv2", "Jm1")] == [
        "m_{1}", "c_{x,1}", "I_{xx,1}", "l_{1}", "\\dot{q}_{1}", "\\ddot{q}_{2}", "q_{3}", "f_{\\mathrm{tip},1}", "c_{23}",
        "s_{10,11}", "x_{12}", "f_{v,2}", "J_{m,1}"]
    assert latex_name("qd1", angle="theta")[0] == "\\dot{\\theta}_{1}"
    assert latex_name("odd_name")[0] == "\\mathrm{odd\\_name}"


def test_escape_makes_names_inert():
    hostile = "a_b#c%d&e\\input{x}~^$"
    text = escape(hostile)
    assert "\\input" not in text.replace("\\textbackslash{}input", "")
    for ch in "#%&$":
        assert f"\\{ch}" in text
    assert re.search(r"(?<!\\)[#%&$]", text) is None
    assert "\n" not in escape("line\nbreak")


def test_long_sums_break_and_read_back():
    x = sp.symbols("x1:40", real=True)
    q = sp.symbols("qd1:4", real=True)
    expr = sp.Add(*(sp.Float(1.0 + k / 7) * x[k] * q[k % 3] for k in range(39))) * (x[0] - x[1]) + x[2] * sp.Add(*x[3:30])
    setter = Typesetter(digits=17, motion=q, width=300)
    lines = setter.entry("y", 6, expr)
    assert len(lines) > 5
    rhs = " ".join(line.split("&=", 1)[1] if "&=" in line else line[len("&\\quad"):] for line in lines)
    names = {latex_name(s.name)[0]: s for s in expr.free_symbols}
    difference = sp.Poly(sp.expand(parse(rhs, names) - expr), *sorted(expr.free_symbols, key=str))
    assert max((abs(c) for c in difference.coeffs()), default=0) < 1e-14



@needs_pdflatex
@pytest.mark.parametrize("robot", BUNDLED)
def test_report_compiles_without_overfull_boxes(robot, tmp_path):
    files = export(derived(robot))
    assert f"The parameters of {escape(robot)}." in files[f"{robot}_parameters.tex"]
    log = compile_files(files, f"{robot}_report.tex", tmp_path)
    assert overfull(log) == []
    if shutil.which("pdftoppm"):
        subprocess.run(["pdftoppm", "-png", "-r", "40", "-f", "1", "-l", "1", str(tmp_path / f"{robot}_report.pdf"), str(tmp_path / "page")], check=True)
        pages = list(tmp_path.glob("page*.png"))
        assert len(pages) == 1 and pages[0].stat().st_size > 2000


@needs_pdflatex
@pytest.mark.parametrize("layout", ["terms", "nested"])
def test_approximate_report_compiles_without_overfull_boxes(layout, tmp_path):
    files = export(derived("puma560_mdh"), tolerance=0.05, layout=layout)
    assert "\\lvert\\varepsilon\\rvert \\le" in files["puma560_mdh_V.tex"]
    assert overfull(compile_files(files, "puma560_mdh_report.tex", tmp_path)) == []


@needs_pdflatex
def test_fragments_fit_a_default_article(puma560, tmp_path):
    """The fragments \\input into a plain `article` (345 pt text width, letter paper)."""
    files = export(puma560)
    fragments = [k for k in files if not k.endswith("_report.tex")]
    document = (
        "\\documentclass{article}\n\\usepackage{amsmath,booktabs,graphicx}\n\\begin{document}\n"
        + "".join(f"\\input{{{name}}}\n" for name in sorted(fragments))
        + "\\end{document}\n"
    )
    for name, text in files.items():
        (tmp_path / name).write_text(text)
    (tmp_path / "main.tex").write_text(document)
    # compile_pdf copies only the main file: run pdflatex here with the fragments beside it
    result = subprocess.run(["pdflatex", "-halt-on-error", "-interaction=nonstopmode", "main.tex"], cwd=tmp_path,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, check=False)
    log = (tmp_path / "main.log").read_text(errors="replace")
    assert result.returncode == 0, log[-3000:]
    assert overfull(log) == []


@needs_pdflatex
def test_hostile_names_compile_and_stay_text(tmp_path):
    evil = "evil_bot#1 %&$~^{}\\input{/etc/passwd}\\def\\x{}"
    rows = [symdyn.DH(alpha=sp.pi / 2, mass=1.0, com=(0, 0, 0.1), inertia=(0.01, 0.01, 0.01, 0, 0, 0), name=evil + "_link1"),
            symdyn.DH(a=0.3, mass=0.5, com=(0.15, 0, 0), inertia=(0.001, 0.002, 0.002, 0, 0, 0), name="w" * 120)]
    robot = symdyn.from_dh(rows, name=evil, source="from " + evil)
    files = export(symdyn.derive(robot, terms=TERMS))
    assert all(re.fullmatch(r"[A-Za-z0-9_-]+\.tex", name) for name in files)
    report = next(text for name, text in files.items() if name.endswith("_report.tex"))
    assert "\\input{/etc" not in report and "\\def\\x" not in report
    main = next(name for name in files if name.endswith("_report.tex"))
    log = compile_files(files, main, tmp_path)
    assert overfull(log) == []


@needs_pdflatex
def test_seven_joint_arm_with_program_presentation(tmp_path):
    dynamics = symdyn.derive(symdyn.load("panda"), terms=("mass_matrix", "gravity_vector", "friction"))
    files = export(dynamics, terms=("mass_matrix", "gravity_vector", "friction"), max_ops=2000)
    M = files["panda_M.tex"]
    assert "intermediate variables" in M and "x_{" in M  # M too long: printed as its program
    log = compile_files(files, "panda_report.tex", tmp_path)
    assert overfull(log) == []


@needs_pdflatex
def test_pdf_is_reproducible(planar2r, tmp_path):
    files = export(planar2r)
    pdfs = []
    for folder in ("a", "b"):
        (tmp_path / folder).mkdir()
        compile_files(files, "planar2r_report.tex", tmp_path / folder)
        pdfs.append((tmp_path / folder / "planar2r_report.pdf").read_bytes())
    assert pdfs[0] == pdfs[1]


@needs_pdflatex
def test_compile_error_raises_with_log(tmp_path):
    bad = tmp_path / "bad.tex"
    bad.write_text("\\documentclass{article}\\begin{document}\\undefinedcommand\\end{document}\n")
    with pytest.raises(LatexError) as info:
        compile_pdf(bad)
    assert "Undefined control sequence" in info.value.log


def test_module_documents_its_terms():
    assert set(latex.LATEX_TERMS) <= set(latex.LETTERS)


def test_compile_pdf_lives_in_the_pdf_module():
    assert pdf.compile_pdf.__module__ == "symdyn.export.pdf"
    assert not hasattr(latex, "compile_pdf")  # typesetting and running TeX are apart


def test_tables_are_those_of_the_model(puma560):
    """The report's tables are `symdyn.closed_forms.tables` rendered: every column header and the URDF-style
    joint table's origin rpy."""
    from symdyn.closed_forms import tables

    text = export(puma560)["puma560_parameters.tex"]
    for table in tables.model_tables(puma560.robot):
        assert " & ".join(c.tex for c in table.columns) in text
    assert "1 & revolute & $q_{1}$ & $0$ & $0$ & $\\frac{\\pi}{2}$" in text
    robot = symdyn.load("mr3link")
    assert robot.convention not in ("dh", "mdh")
    text = export(symdyn.derive(robot, terms=("gravity_vector",)), terms=("gravity_vector",))["mr3link_parameters.tex"]
    assert "origin $rpy$" in text and "parent" in text


# -- the derivatives where short (the 2R arm's dtau/dq, dtau/dqd) ---------------------------------


@pytest.fixture(scope="module")
def planar2r_with_tau():
    return symdyn.derive(symdyn.load("planar2r"), terms=("inverse_dynamics", *TERMS))


def test_the_2r_arm_prints_dtau_in_closed_form_equal_to_the_numeric_derivative_of_tau(planar2r_with_tau):
    """Every printed dtau_i/dq_j and dtau_i/dqd_j, parsed back, is the central difference of the
    inverse dynamics (and the derivative program); dqdd/dx is not printed (M^-1 is no polynomial)."""
    dynamics = planar2r_with_tau
    files = export(dynamics, digits=17)
    assert "planar2r_dqdd.tex" not in files
    fragment = files["planar2r_dtau.tex"]
    assert "printed as closed form" in fragment and "intermediate variables" not in fragment
    form = closed_forms(dynamics, ["inverse_dynamics_derivatives"], budget=latex.DERIVATIVE_OPS)["inverse_dynamics_derivatives"]
    printed = entries_of(fragment)
    names = {latex_name(s.name)[0]: s for s in form.entries.free_symbols | {s for s, _ in form.definitions}}
    definitions = dict(form.definitions)
    tau, dtau = dynamics.programs["inverse_dynamics"].evaluator(), dynamics.program("inverse_dynamics_derivatives").evaluator()
    params = {"m1": 1.3, "m2": 0.7, "l1": 0.9, "l2": 0.4, "g": 9.81}
    p = [params[s.name] for s in dict(dynamics.programs["inverse_dynamics"].inputs)["p"]]
    rng, h = np.random.default_rng(4), 1e-6
    q, qd, qdd = rng.uniform(-2, 2, (3, 2))
    labels = [f"\\partial \\tau_{{{i}}} / \\partial {x}_{{{j}}}" for i in (1, 2) for x in ("q", "\\dot{q}") for j in (1, 2)]
    assert set(printed) | {"\\partial \\tau_{2} / \\partial \\dot{q}_{2}"} == set(labels)  # the one zero entry
    assert "The other entries are zero: $\\partial \\tau_{2} / \\partial \\dot{q}_{2} = 0$." in fragment
    symbols = [s for _, group in dynamics.programs["inverse_dynamics"].inputs for s in group]
    values = dict(zip(symbols, [*q, *qd, *qdd, *p]))
    exact = np.asarray(dtau(q, qd, qdd, p), float)
    for label, rhs in printed.items():
        i, j = int(label[len("\\partial \\tau_{")]) - 1, int(label[-2]) - 1
        by_velocity = "dot" in label
        got = float(parse(rhs, names).xreplace(definitions).subs(values))
        step = np.zeros((2, 2))
        step[int(by_velocity), j] = h
        plus = np.asarray(tau(q + step[0], qd + step[1], qdd, p), float).ravel()[i]
        minus = np.asarray(tau(q - step[0], qd - step[1], qdd, p), float).ravel()[i]
        assert abs(got - (plus - minus) / (2 * h)) < 1e-7 * max(1.0, abs(got)), label
        assert abs(got - exact[i, j + 2 * by_velocity]) < 1e-12 * max(1.0, abs(got)), label


def test_derivatives_over_the_budget_are_left_out_early(monkeypatch):
    """With a budget of 40 operations the 2R arm's M (19), V (18) and G (11) fit, but 2 ops(V) +
    2 ops(M) + ops(G) = 85 does not: dtau is left out without trying its closed form or building
    its program (as the PUMA 560's with the default budget: V alone has 1602)."""
    dynamics = symdyn.derive(symdyn.load("planar2r"), terms=("inverse_dynamics", *TERMS))
    forms = closed_forms(dynamics, TERMS, budget=40, compare=True)
    assert [forms[t].total_ops for t in TERMS[:3]] == [19, 18, 11]
    tried = []
    monkeypatch.setattr(latex, "closed_forms", lambda d, terms, **options: tried.extend(terms) or {})
    files = export(dynamics, forms=forms, max_ops=40)
    assert not any("dtau" in name or "dqdd" in name for name in files) and "planar2r_M.tex" in files
    assert tried == [] and "inverse_dynamics_derivatives" not in dynamics._built


@needs_pdflatex
def test_the_2r_report_with_dtau_compiles_without_overfull_boxes(planar2r_with_tau, tmp_path):
    files = export(planar2r_with_tau)
    assert "\\input" not in files["planar2r_report.tex"] and "\\partial \\tau_{1} / \\partial q_{1}" in files["planar2r_report.tex"]
    assert overfull(compile_files(files, "planar2r_report.tex", tmp_path)) == []


@pytest.mark.parametrize("value", [
    sp.Float(-1.40291293137712) + sp.pi,  # the Stewart platform's table angles: no fraction, nsimplify not asked
    sp.Float(3.14159) + sp.pi,
    sp.Float(1.5707963267949) + sp.pi,  # 3/2 pi to the digits given
    sp.Float("1.5708", 5) + sp.pi,  # a 5-digit float: nsimplify's tolerance is 1e-5, so 3/2 as well
    sp.Float("0.3333333333333", 13) * sp.pi + sp.pi,
    sp.Float(0.123456789) * sp.pi,  # no pi left in the ratio: nsimplify's rational of the float
    sp.sqrt(2) * sp.pi,
    sp.Rational(2, 3) * sp.pi,
])
def test_pi_ratio_is_rational_exactly_where_nsimplify_finds_a_rational(value):
    """The tables' pi fractions: `_pi_ratio` skips nsimplify where it cannot find a rational; the
    verdict (and the rational) must be nsimplify's own."""
    ratio = value / sp.pi
    want = ratio if ratio.is_Rational else sp.nsimplify(ratio)
    got = latex._pi_ratio.__wrapped__(value)
    assert got.is_Rational == want.is_Rational
    if want.is_Rational:
        assert got == want
