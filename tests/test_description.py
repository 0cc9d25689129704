"""Description files (TOML) and the safe expression parser."""

from __future__ import annotations

import pathlib
import textwrap

import numpy as np
import pytest
import sympy as sp

import symdyn
from symdyn.model.builders import DH, from_dh
from symdyn.io import load_source, parse_description, parse_expression, read_description
from symdyn.model.robot import ModelError

from cli_helpers import run_symdyn
from conftest import evaluate

EXAMPLE = pathlib.Path(__file__).resolve().parent.parent / "examples" / "planar2r.toml"


def numeric_inputs(program, rng) -> dict:
    return {name: rng.uniform(0.3, 1.7, len(symbols)) for name, symbols in program.inputs}


def test_the_example_file_gives_the_programs_of_the_bundled_planar_arm():
    ours, bundled = symdyn.derive(read_description(EXAMPLE)), symdyn.derive(symdyn.load("planar2r"))
    assert [s.name for s in ours.parameters] == ["l1", "l2", "m1", "m2", "g"]  # as [parameters] symbols declares them
    rng = np.random.default_rng(5)
    for term in symdyn.TERMS:
        a, b = ours[term], bundled[term]
        assert [(k, [s.name for s in v]) for k, v in a.inputs] == [(k, [s.name for s in v]) for k, v in b.inputs]
        for _ in range(3):
            inputs = numeric_inputs(a, rng)
            assert np.allclose(evaluate(a, **inputs), evaluate(b, **inputs), rtol=1e-13, atol=1e-13), term
    inputs = numeric_inputs(ours.tau, rng)
    wrong = symdyn.derive(read_description(EXAMPLE).substitute({"l2": 1.0}), terms=("gravity_vector",)).G
    assert not np.allclose(evaluate(ours.G, q=inputs["q"], p=inputs["p"]), evaluate(wrong, q=inputs["q"], p=[inputs["p"][i] for i in (0, 1, 3, 4)]))


def test_load_source_reads_description_files():
    robot = load_source(str(EXAMPLE))
    assert robot.name == "planar2r" and robot.convention == "mdh" and robot.dof == 2
    with pytest.raises(ModelError, match="planar2r.toml: tip applies to URDF files only"):
        load_source(str(EXAMPLE), tip="link2")


PUMA_LIKE = """
    name = "three"
    convention = "dh"
    gravity = [0, 0, -9.81]

    [parameters]
    symbols = ["m3"]
    l1 = 0.5
    l2 = "2 * l1"

    [tool]
    xyz = [0, 0, 0.1]
    rpy = [0, "pi/2", 0]

    [[joint]]
    d = "l1"
    alpha = "pi/2"
    mass = 2.5
    com = [0, -0.1, 0.02]
    inertia = [0.02, 0.03, 0.025, 0, 0.001, 0]
    viscous = 0.001
    coulomb = [0.4, -0.43]
    motor_inertia = 2e-4
    gear_ratio = -62.6
    limits = ["-pi", "pi"]

    [[joint]]
    a = "l2"
    mass = 1.5
    com = ["-l2/2", 0, 0]
    inertia = [0.01, 0.1, 0.1, 0, 0, 0]
    coulomb = 0.2

    [[joint]]
    type = "prismatic"
    alpha = "-pi/2"
    theta = "pi/2"
    d = 0.05
    mass = "m3"
    com = [0, 0, -0.05]
"""


def test_dh_tables_match_the_builder():
    robot = parse_description(textwrap.dedent(PUMA_LIKE), filename="three.toml")
    m3 = sp.Symbol("m3", real=True)
    rows = [
        DH(d=0.5, alpha=sp.pi / 2, mass=2.5, com=(0, -0.1, 0.02), inertia=(0.02, 0.03, 0.025, 0, 0.001, 0),
           viscous=0.001, coulomb=(0.4, -0.43), motor_inertia=2e-4, gear_ratio=-62.6, limits=(-sp.pi, sp.pi)),
        DH(a=1.0, mass=1.5, com=(-0.5, 0, 0), inertia=(0.01, 0.1, 0.1, 0, 0, 0), coulomb=0.2),
        DH(joint="prismatic", alpha=-sp.pi / 2, theta=sp.pi / 2, d=0.05, mass=m3, com=(0, 0, -0.05)),
    ]
    tool = sp.Matrix([[0, 0, 1, 0], [0, 1, 0, 0], [-1, 0, 0, 0.1], [0, 0, 0, 1]])
    expected = from_dh(rows, name="three", tool=tool)
    assert robot.parameters() == (m3,)
    assert robot.gravity == expected.gravity
    assert robot.tool == expected.tool
    for ours, theirs in zip(robot.links, expected.links):
        for key in ("joint", "X_tree", "X_body", "offset", "mass", "com", "inertia", "viscous", "coulomb_pos", "coulomb_neg", "motor_inertia", "gear_ratio", "limits"):
            a, b = getattr(ours, key), getattr(theirs, key)
            assert a == b or sp.simplify(sp.Matrix([a]) - sp.Matrix([b])) == sp.zeros(*sp.Matrix([a]).shape), (ours.name, key, a, b)
    assert robot.links[0].X_body[:3, :3] == sp.Matrix([[1, 0, 0], [0, 0, -1], [0, 1, 0]])  # exact alpha = pi/2
    assert robot.links[0].coulomb_pos == pytest.approx(62.6 * 0.4)


MR_THREE_LINK = """
    # Modern Robotics' 3-link UR5-like example (InverseDynamics docstring)
    convention = "poe"
    gravity = [0, 0, -9.8]

    [tool]
    xyz = [0, 0, 0.14225]

    [[joint]]
    screw = [1, 0, 1, 0, 1, 0]     # sic: |w| = sqrt(2) scales the joint variable, as in the library
    home = { xyz = [0, 0, 0.089159] }
    mass = 3.7
    inertia = [0.010267, 0.010267, 0.00666, 0, 0, 0]

    [[joint]]
    screw = [0, 1, 0, -0.089, 0, 0]
    home = { matrix = [[0, 0, 1, 0.28], [0, 1, 0, 0.13585], [-1, 0, 0, 0], [0, 0, 0, 1]] }
    mass = 8.393
    inertia = [0.22689, 0.22689, 0.0151074, 0, 0, 0]

    [[joint]]
    screw = [0, 1, 0, -0.089, 0, 0.425]
    home = { xyz = [0, -0.1197, 0.395] }
    mass = 2.275
    inertia = [0.0494433, 0.0494433, 0.004095, 0, 0, 0]
"""


def test_screw_axes_match_modern_robotics_and_the_bundled_example():
    mr = pytest.importorskip("modern_robotics")
    robot = parse_description(textwrap.dedent(MR_THREE_LINK), filename="mr3.toml")
    assert [link.joint for link in robot.links] == ["revolute"] * 3
    d = symdyn.derive(robot, terms=("inverse_dynamics", "tip_wrench"))
    bundled = symdyn.derive(symdyn.load("mr3link"), terms=("inverse_dynamics", "tip_wrench"))
    q, qd, qdd = np.array([0.1, 0.1, 0.1]), np.array([0.1, 0.2, 0.3]), np.array([2, 1.5, 1])
    Mlist = [np.array(m, dtype=float) for m in robot.table[0]]
    Glist = [np.array(g, dtype=float) for g in robot.table[1]]
    Slist = np.array(robot.table[2], dtype=float)

    def tau(Ftip):  # Modern Robotics' Ftip is (moment, force); symdyn's f_tip is (force, moment)
        return evaluate(d.tau, q=q, qd=qd, qdd=qdd).ravel() + evaluate(d["tip_wrench"], q=q, f_tip=np.r_[Ftip[3:], Ftip[:3]]).ravel()

    assert np.allclose(tau(np.ones(6)), [74.69616155, -33.06766016, -3.23057314], atol=1e-7)  # the docstring's example
    Ftip = np.array([0.5, -1.0, 2.0, 3.0, -0.7, 1.3])
    expected = mr.InverseDynamics(q, qd, qdd, np.array([0, 0, -9.8]), Ftip, Mlist, Glist, Slist)
    assert np.allclose(tau(Ftip), expected, atol=1e-10)
    assert not np.allclose(tau(np.r_[Ftip[3:], Ftip[:3]]), expected, atol=1e-3)  # the order matters
    rng = np.random.default_rng(2)
    for term in ("inverse_dynamics", "tip_wrench"):
        inputs = numeric_inputs(d[term], rng)
        assert np.allclose(evaluate(d[term], **inputs), evaluate(bundled[term], **inputs), rtol=1e-12, atol=1e-12)


def test_screw_joint_types_are_checked_and_friction_applies():
    text = textwrap.dedent(MR_THREE_LINK).replace("mass = 2.275", 'mass = 2.275\ntype = "prismatic"')
    with pytest.raises(ModelError, match="mr3.toml: joint\\[3\\].type: prismatic does not match the screw axis"):
        parse_description(text, filename="mr3.toml")
    text = textwrap.dedent(MR_THREE_LINK).replace("mass = 2.275", "mass = 2.275\nviscous = 0.5\ncoulomb = [0.3, -0.2]\ngear_ratio = 2\nmotor_inertia = 0.01")
    link = parse_description(text, filename="mr3.toml").links[2]
    assert (link.viscous, link.coulomb_pos, link.coulomb_neg, link.motor_inertia, link.gear_ratio) == (2.0, 0.6, -0.4, 0.01, 2)


def document(joint: str = "a = 0", parameters: str = 'symbols = ["l1"]', top: str = 'convention = "mdh"') -> str:
    return f"{top}\n[parameters]\n{parameters}\n[[joint]]\nmass = 1\n[[joint]]\n{joint}\n"


@pytest.mark.parametrize(
    "text, message",
    [
        (document('alpha = "pj"'), "arm.toml: joint[2].alpha: unknown name 'pj'"),
        (document('d = "__import__(\'os\').system(\'true\')"'), "arm.toml: joint[2].d: unknown name '__import__'"),
        (document('a = "l1 ^ 2"'), "arm.toml: joint[2].a: unexpected character '^'"),
        (document('a = "l1 ** 100"'), "arm.toml: joint[2].a: exponents must be integers"),
        (document('a = "1/0"'), "arm.toml: joint[2].a: division by zero"),
        (document("a = inf"), "arm.toml: joint[2].a: expected a finite number"),
        (document("a = true"), "arm.toml: joint[2].a: expected a number or an expression string"),
        (document("alhpa = 0"), "arm.toml: joint[2].alhpa: unknown key"),
        (document('type = "spherical"'), "arm.toml: joint[2].type: expected 'revolute', 'prismatic', got 'spherical' (a spherical joint needs convention = \"frames\")"),
        (document("com = [1, 2]"), "arm.toml: joint[2].com: expected a list of 3 values"),
        (document("coulomb = [1, 2, 3]"), "arm.toml: joint[2].coulomb: expected a list of 2 values"),
        (document("inertia = [0.1, 0.1, 0.3, 0, 0, 0]\nmass = 1"), "arm.toml: joint[2]: principal moments 0.1, 0.1, 0.3 violate the triangle inequality"),
        (document("inertia = [0.1, 0.1, 0.1, 0, 0, 0]\nmass = -1"), "arm.toml: joint[2]: negative mass"),
        (document(parameters='symbols = ["q1"]'), "arm.toml: parameters.symbols[0]: 'q1' is a reserved name"),
        (document(parameters='symbols = ["pi"]'), "arm.toml: parameters.symbols[0]: 'pi' is a reserved name"),
        (document(parameters='symbols = ["l1", "l1"]'), "arm.toml: parameters.symbols[1]: parameter 'l1' is declared twice"),
        (document(parameters='symbols = ["a b"]'), "arm.toml: parameters.symbols[0]: 'a b' is not a valid parameter name"),
        (document(parameters='l2 = "l3 + 1"'), "arm.toml: parameters.l2: unknown name 'l3'"),
        (document(top='convention = "euler"'), "arm.toml: convention: expected one of dh, mdh, poe"),
        (document(top='convention = "dh"\ncolour = "red"'), "arm.toml: colour: unknown key"),
        ('convention = "dh"', "arm.toml: joint: expected one or more [[joint]] tables"),
        ("convention = ", "arm.toml: invalid TOML"),
        ("a = " + "[" * 5000 + "]" * 5000, "arm.toml: invalid TOML"),
        (document(top='convention = "mdh"\ntool = { xyz = [0, 0] }'), "arm.toml: tool.xyz: expected a list of 3 values"),
        (document(top='convention = "mdh"\ngravity = [0, 0, "-g"]'), "arm.toml: gravity[2]: unknown name 'g'"),
        (document("a = 1e7"), "arm.toml: joint[2].a: 1e+07 is too large (|x| <= 1e6 in SI units)"),
        (document("mass = 10000001"), "arm.toml: joint[2].mass: 1e+07 is too large"),
        (document('d = "-2*10**6"'), "arm.toml: joint[2].d: -2e+06 is too large"),
        (document(top='convention = "mdh"\ngravity = [0, 0, -1e9]'), "arm.toml: gravity[2]: -1e+09 is too large"),
        (document(top='convention = "mdh"\ntool = { xyz = [0, 0, 0], rpy = [0, 0, 1e8] }'), "arm.toml: tool.rpy[2]: 1e+08 is too large"),
        (document(parameters='symbols = ["l1"]\nl2 = 3e6'), "arm.toml: parameters.l2: 3e+06 is too large"),
        (document('mass = "sqrt(-1)"'), "arm.toml: joint[2].mass: I is not a real number"),
    ],
)
def test_bad_files_name_the_file_the_table_and_the_key(text, message):
    with pytest.raises(ModelError) as info:
        parse_description(text, filename="arm.toml")
    assert str(info.value).startswith(message), str(info.value)


def test_parameter_values_substitute_and_symbols_stay():
    robot = parse_description(document('a = "l1 + l2"\nmass = "m"', parameters='symbols = ["l1", "m"]\nl2 = "pi/4"'), filename="arm.toml")
    l1, m = sp.symbols("l1 m", real=True)
    assert robot.parameters() == (l1, m)
    assert robot.links[1].X_tree[0, 3] == l1 + sp.pi / 4 and robot.links[1].mass == m


@pytest.mark.parametrize("base, position", [("9", 22), ("(9*l1)", 27)])
def test_a_tiny_file_with_runaway_powers_fails_at_once(tmp_path, base, position):
    """Without the bound SymPy computes 9**(8**10), a number of a billion digits, and never returns
    (a subprocess, so that its timeout turns a hang into a failure)."""
    path = tmp_path / "bomb.toml"
    power = f"(((((((((({base}**8)**8)**8)**8)**8)**8)**8)**8)**8)**8)"
    path.write_text(document(f'mass = "{power}"'), encoding="utf-8")
    result = run_symdyn("show", path.name, cwd=tmp_path, timeout=60)
    assert result.returncode == 2, result.stdout + result.stderr
    assert f"bomb.toml: joint[2].mass: the power at position {position} would give a number of about 489 digits" in result.stderr


def test_bounded_symbolic_parameters_stay_and_plausible_values_pass():
    robot = parse_description(document('a = "l1 * 1e6 * 1e6"\nmass = "(2*10**3)"', parameters='symbols = ["l1"]\nl2 = "1e6"'), filename="arm.toml")
    assert robot.links[1].X_tree[0, 3] == sp.Float(1e12) * sp.Symbol("l1", real=True)
    assert robot.links[1].mass == 2000


@pytest.mark.parametrize(
    "text, expected",
    [
        ("pi/2", sp.pi / 2),
        ("-l1", -sp.Symbol("l1", real=True)),
        ("a2 + 0.1", sp.Symbol("a2", real=True) + sp.Float(0.1)),
        ("-x**2", -sp.Symbol("x", real=True) ** 2),
        ("2 * (l1 - x) / 4", (sp.Symbol("l1", real=True) - sp.Symbol("x", real=True)) / 2),
        ("sqrt(2)/2", sp.sqrt(2) / 2),
        ("cos(pi) + sin(pi/2)", sp.Integer(0)),
        ("x**-2", sp.Symbol("x", real=True) ** -2),
        ("3", sp.Integer(3)),
        ("1.5e-3", sp.Float(0.0015)),
    ],
)
def test_expressions_allow_only_arithmetic(text, expected):
    names = {n: sp.Symbol(n, real=True) for n in ("l1", "a2", "x")}
    assert parse_expression(text, names, "f.toml: joint[1].a") == expected


@pytest.mark.parametrize(
    "text, problem",
    [
        ("__import__('os').system('true')", "unknown name '__import__'"),
        ("x.__class__", "unexpected character '.'"),
        ("lambda: 1", "unknown name 'lambda'"),
        ("exp(1)", "unknown name 'exp'"),
        ("x; 1", "unexpected character ';'"),
        ("2**3**2", "unexpected '**'"),
        ("x**y", "exponents must be integers"),
        ("(" * 100 + "1" + ")" * 100, "nested deeper"),
        ("-" * 100 + "1", "nested deeper"),
        ("1" * 100, "more than 40 digits"),
        ("1e400", "not finite"),
        ("x" * 2000, "longer than"),
        ("", "empty expression"),
        ("(1", "expected ')'"),
        ("1 +", "unexpected end"),
        ("(1/123456789)**8**8", "unexpected '**'"),
        ("((1/123456789)**8)**8", "would give a number of about 520 digits"),
        ("(1.5e40**8)", "would give a number of about 323 digits"),
        ("(((x**8)**8)**8)", "would give an exponent above 64"),
        ("(((x**-8)**8)**8)", "would give an exponent above 64"),
        ("1e299 * 1e299", "larger than about 1e300 or smaller than 1e-300"),
        ("1e-200 / 1e200", "larger than about 1e300 or smaller than 1e-300"),
        ("1e-320", "larger than about 1e300 or smaller than 1e-300"),
        ("*".join(["9" * 39] * 25), "larger than about 1e300"),
        ("+".join(f"1/{n}" for n in range(10**36 + 1, 10**36 + 40, 2)), "larger than about 1e300"),
    ],
)
def test_expressions_reject_everything_else(text, problem):
    with pytest.raises(ModelError) as info:
        parse_expression(text, {"x": sp.Symbol("x")}, "f.toml: joint[1].a")
    assert info.value.where == "f.toml: joint[1].a" and problem in info.value.problem
