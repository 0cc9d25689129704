"""CasADi export: functions equal Pinocchio and the programs, derivatives, the generated module,
serialized files, CasADi's own C code."""

from __future__ import annotations

import shutil
import subprocess
import sys
import types
from pathlib import Path

import casadi as ca
import numpy as np
import pytest
import sympy as sp

import symdyn
from casadi_pinocchio_helpers import PinocchioOracle, ur5_like
from symdyn.model import spatial
from symdyn.export import casadi_export
from symdyn.dynamics.registry import TREE_FUNCTIONS as FUNCTIONS  # a robot without loops
from symdyn.export.casadi_export import (
    OUTPUT_NAMES,
    CasadiCodePrinter,
    SXBuilder,
    export,
    to_casadi,
    user_programs,
)
from symdyn.export.manifest import model_hash
from symdyn.model.robot import Link, Robot
from symdyn.programs import ir
from symdyn.programs.program import Program

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="module")
def arm():
    """The UR5-like arm with friction, rotor inertia and a tool, its terms, functions and oracle."""
    robot = ur5_like(7, friction=True, rotor=True, tool=True)
    dynamics = symdyn.derive(robot)
    functions = to_casadi(dynamics)
    oracle = PinocchioOracle(robot, dynamics.base_parameters.columns)
    return types.SimpleNamespace(robot=robot, dynamics=dynamics, functions=functions, oracle=oracle)


@pytest.fixture(scope="module")
def planar():
    dynamics = symdyn.derive(symdyn.load("planar2r"))
    return types.SimpleNamespace(dynamics=dynamics, functions=to_casadi(dynamics))


def states(seed: int, n: int, count: int = 5):
    rng = np.random.default_rng(seed)
    for _ in range(count):
        sizes = (("q", n), ("qd", n), ("qdd", n), ("tau", n), ("f_tip", 6))
        yield {name: rng.uniform(-2, 2, size) for name, size in sizes}


def call(f: ca.Function, state: dict) -> np.ndarray:
    return np.array(f(*[state[name] for name in f.name_in()])).squeeze()


def assert_close(actual, expected, rtol=1e-12):
    actual, expected = np.asarray(actual, float), np.asarray(expected, float)
    assert actual.shape == expected.shape
    scale = max(1.0, float(np.max(np.abs(expected))))
    assert np.max(np.abs(actual - expected)) <= rtol * scale, (actual, expected)


# -- signatures -------------------------------------------------------------------------------------


def test_names_and_argument_order(arm, planar):
    signatures = {
        "inverse_dynamics": ["q", "qd", "qdd", "f_tip"],
        "tip_wrench": ["q", "f_tip"],
        "mass_matrix": ["q"],
        "coriolis_vector": ["q", "qd"],
        "coriolis_matrix": ["q", "qd"],
        "gravity_vector": ["q"],
        "friction": ["qd"],
        "forward_dynamics": ["q", "qd", "tau", "f_tip"],
        "inverse_dynamics_derivatives": ["q", "qd", "qdd"],
        "forward_dynamics_derivatives": ["q", "qd", "tau"],
        "coriolis_b": ["q"],
        "kinetic_energy": ["q", "qd"],
        "potential_energy": ["q"],
        "centrifugal_c": ["q"],
        "regressor": ["q", "qd", "qdd"],
        "base_regressor": ["q", "qd", "qdd"],
        "forward_kinematics": ["q"],
        "link_poses": ["q"],
        "tip_poses": ["q"],
        "jacobian": ["q"],
        "tool_jacobian": ["q"],
        "tip_jacobians": ["q"],
        "jacobian_dot_qd": ["q", "qd"],
        "centre_of_mass": ["q"],
        "com_jacobian": ["q"],
        "centroidal_momentum_matrix": ["q"],
        "task_inertia": ["q"],
        "task_bias": ["q", "qd"],
    }
    assert list(arm.functions) == list(FUNCTIONS)
    for name, f in arm.functions.items():
        assert f.name() == name
        assert f.name_in() == signatures[name]
        assert f.name_out() == [OUTPUT_NAMES[name]]
    sizes = {"q": 2, "qd": 2, "qdd": 2, "tau": 2, "f_tip": 6, "p": 5}
    for name, f in planar.functions.items():  # symbolic model: the parameters come last, as p
        assert f.name_in() == signatures[name] + ["p"]
        assert [f.size_in(k) for k in range(f.n_in())] == [(sizes[g], 1) for g in f.name_in()]
    assert arm.functions["mass_matrix"].size_out(0) == (6, 6)
    assert arm.functions["coriolis_matrix"].size_out(0) == (6, 6)
    assert arm.functions["inverse_dynamics"].size_out(0) == (6, 1)
    shapes = {"forward_kinematics": (4, 4), "link_poses": (24, 4), "jacobian": (6, 6), "tool_jacobian": (6, 6),
              "jacobian_dot_qd": (6, 1), "task_inertia": (6, 6), "task_bias": (6, 1)}
    for name, shape in shapes.items():
        assert arm.functions[name].size_out(0) == shape, name
    planar_shapes = {"forward_kinematics": (4, 4), "link_poses": (8, 4), "jacobian": (6, 2), "task_inertia": (2, 2), "task_bias": (2, 1)}
    for name, shape in planar_shapes.items():  # the planar arm controls vx, vy
        assert planar.functions[name].size_out(0) == shape, name


def test_a_derivation_of_a_few_terms_exports_those():
    dynamics = symdyn.derive(symdyn.load("planar2r"), ["mass_matrix", "gravity_vector"])
    assert list(to_casadi(dynamics)) == ["mass_matrix", "gravity_vector"]
    files = export(dynamics)
    assert sorted(files) == ["planar2r_casadi.py", "planar2r_gravity_vector.casadi", "planar2r_mass_matrix.casadi"]
    module = load_module(files["planar2r_casadi.py"])
    assert module.FUNCTIONS == ("mass_matrix", "gravity_vector") and not hasattr(module, "BASE_PARAMETERS")
    assert list(to_casadi(symdyn.derive(symdyn.load("planar2r"), "tau"))) == ["inverse_dynamics", "tip_wrench"]


def test_coulomb_switch_is_checked(planar):
    with pytest.raises(ValueError, match="coulomb"):
        to_casadi(planar.dynamics, coulomb="tanh")


# -- values -----------------------------------------------------------------------------------------


@pytest.mark.parametrize("name", FUNCTIONS)
def test_equals_pinocchio(arm, name):
    f = arm.functions[name]
    for state in states(1, arm.robot.dof):
        expected = np.squeeze(getattr(arm.oracle, name)(*[state[k] for k in f.name_in()]))  # as `call` squeezes
        assert_close(call(f, state), expected, arm.oracle.tolerance(name, state["q"]))


@pytest.mark.parametrize("name", FUNCTIONS)
def test_equals_program_evaluator(arm, name):
    program = user_programs(arm.dynamics)[name]
    evaluate = program.evaluator()
    for state in states(2, arm.robot.dof):
        expected = np.array(evaluate(*[state[k] for k, _ in program.inputs]), dtype=float).squeeze()
        assert_close(call(arm.functions[name], state), expected)


def test_planar_arm_closed_form(planar):
    """Craig's two-link closed form (REFERENCE), with the parameters as the input p."""
    m1, m2, l1, l2, g = 1.3, 0.7, 0.9, 0.6, 9.81
    p = dict(zip(("l1", "l2", "m1", "m2", "g"), (l1, l2, m1, m2, g)))  # the declared order
    assert [s.name for s in planar.dynamics.parameters] == list(p)
    for state in states(3, 2):
        (q1, q2), (qd1, qd2), (qdd1, qdd2) = state["q"], state["qd"], state["qdd"]
        s2, c2, c1, c12 = np.sin(q2), np.cos(q2), np.cos(q1), np.cos(q1 + q2)
        tau1 = (
            m2 * l2**2 * (qdd1 + qdd2) + m2 * l1 * l2 * c2 * (2 * qdd1 + qdd2) + (m1 + m2) * l1**2 * qdd1
            - m2 * l1 * l2 * s2 * qd2**2 - 2 * m2 * l1 * l2 * s2 * qd1 * qd2
            + m2 * l2 * g * c12 + (m1 + m2) * l1 * g * c1
        )
        tau2 = m2 * l1 * l2 * c2 * qdd1 + m2 * l1 * l2 * s2 * qd1**2 + m2 * l2 * g * c12 + m2 * l2**2 * (qdd1 + qdd2)
        tau = call(planar.functions["inverse_dynamics"], {**state, "f_tip": np.zeros(6), "p": list(p.values())})
        assert_close(tau, [tau1, tau2])


def test_forward_dynamics_inverts_inverse_dynamics(arm):
    ID, FD = arm.functions["inverse_dynamics"], arm.functions["forward_dynamics"]
    for state in states(4, arm.robot.dof):
        tau = call(ID, state)
        assert_close(call(FD, {**state, "tau": tau}), state["qdd"], rtol=1e-10)


def test_forward_dynamics_on_a_branched_tree():
    """A branched tree (two branches off the first link, so M has zeros) solves as well."""
    up, down = spatial.transform(spatial.rot_x(sp.pi / 2)), spatial.transform(spatial.rot_x(-sp.pi / 2))
    inertia = (0.01, 0.02, 0.02, 0.001, 0, 0)
    links = (
        Link("a", -1, X_tree=spatial.trans(0, 0, 0.1), mass=1, com=(0.1, 0, 0.02), inertia=inertia),
        Link("b", 0, X_tree=up * spatial.trans(0.3, 0, 0), mass=2, com=(0.1, 0.05, 0), inertia=inertia),
        Link("c", 0, "prismatic", X_tree=down * spatial.trans(-0.3, 0, 0), mass=1.5, com=(0, 0, 0.1), inertia=inertia),
        Link("d", 2, X_tree=spatial.trans(0.2, 0, 0), mass=0.5, com=(0.1, 0, 0), inertia=(0.01, 0.01, 0.01, 0, 0, 0)),
    )
    functions = to_casadi(symdyn.derive(Robot("tree", links)))
    for state in states(5, 4):
        tau = call(functions["inverse_dynamics"], state)
        assert_close(call(functions["forward_dynamics"], {**state, "tau": tau}), state["qdd"], rtol=1e-10)
        M = call(functions["mass_matrix"], state)
        assert M[1, 2] == M[1, 3] == 0  # links on different branches do not couple


# -- derivatives ------------------------------------------------------------------------------------


def test_jacobian_of_inverse_dynamics_against_finite_differences(arm):
    ID = arm.functions["inverse_dynamics"]
    q, qd, qdd, f_tip = ID.sx_in()
    J = ca.Function("J", ID.sx_in(), [ca.jacobian(ID(q, qd, qdd, f_tip), ca.vertcat(q, qd))], ID.name_in(), ["J"])
    h = 1e-6
    for state in states(6, arm.robot.dof, count=3):
        analytic = call(J, state)
        for k, group in enumerate(("q", "qd")):
            for j in range(arm.robot.dof):
                plus, minus = {**state, group: state[group].copy()}, {**state, group: state[group].copy()}
                plus[group][j] += h
                minus[group][j] -= h
                column = (call(ID, plus) - call(ID, minus)) / (2 * h)
                assert_close(analytic[:, 6 * k + j], column, rtol=1e-7)


def test_jacobian_with_respect_to_qdd_is_the_mass_matrix(arm):
    ID, M = arm.functions["inverse_dynamics"], arm.functions["mass_matrix"]
    q, qd, qdd, f_tip = ID.sx_in()
    dtau = ca.Function("dtau_dqdd", ID.sx_in(), [ca.jacobian(ID(q, qd, qdd, f_tip), qdd)], ID.name_in(), ["dtau"])
    for state in states(7, arm.robot.dof):
        assert_close(call(dtau, state), call(M, state))


def test_forward_dynamics_stays_differentiable(arm):
    """d qdd / d tau = M^-1 from AD through the factorization."""
    FD, M = arm.functions["forward_dynamics"], arm.functions["mass_matrix"]
    q, qd, tau, f_tip = FD.sx_in()
    dqdd = ca.Function("dqdd_dtau", FD.sx_in(), [ca.jacobian(FD(q, qd, tau, f_tip), tau)], FD.name_in(), ["dqdd"])
    for state in states(8, arm.robot.dof, count=3):
        assert_close(call(dqdd, state) @ call(M, state), np.eye(arm.robot.dof), rtol=1e-10)


def test_smooth_coulomb_friction(arm):
    eps = 0.02
    smooth = to_casadi(arm.dynamics, coulomb="smooth", eps=eps)
    links = arm.robot.links
    b = np.array([float(link.viscous) for link in links])
    odd = np.array([float(link.coulomb_pos - link.coulomb_neg) / 2 for link in links])
    even = np.array([float(link.coulomb_pos + link.coulomb_neg) / 2 for link in links])
    for state in states(9, arm.robot.dof):
        s = np.tanh(state["qd"] / eps)
        assert_close(call(smooth["friction"], state), b * state["qd"] + odd * s + even * s**2)
        # the smooth variant reaches inverse dynamics too
        exact = {name: call(arm.functions[name], state) for name in ("inverse_dynamics", "friction")}
        expected = exact["inverse_dynamics"] - exact["friction"] + call(smooth["friction"], state)
        assert_close(call(smooth["inverse_dynamics"], state), expected)
    qd = ca.SX.sym("qd", 6)
    slope = ca.Function("dF", [qd], [ca.jacobian(smooth["friction"](qd), qd)])(np.zeros(6))
    assert_close(np.diag(np.array(slope)), b + odd / eps)


# -- the lowering -----------------------------------------------------------------------------------


def _lowered(expr, *symbols):
    """`expr` (SymPy) as a node of a new IR graph whose inputs are `symbols`, and those inputs."""
    g = ir.Graph()
    nodes = {s: g.input(s.name) for s in symbols}
    return g.node(ir.from_sympy(expr, g, nodes)), nodes


def test_printer_folds_signs_and_shared_coefficients():
    a, b, c = sp.symbols("a b c", real=True)
    printer = CasadiCodePrinter()
    cases = {
        a - b: "a - b",
        -a - b: "-(a + b)",
        sp.Float(0.5) * a + sp.Float(0.5) * b - c: "(a + b)*0.5 - c",
        -sp.Float(0.25) * a * b + sp.Float(0.25) * c: "(c - a*b)*0.25",
        2 * a / (b * c**2): "a/(b*c**2)*2.0",
        -a**2: "-a**2",
        sp.cos(a) * sp.sign(b): "ca.cos(a)*_sign(b)",
        sp.sqrt(2) * a: "a*1.4142135623730951",  # an irrational constant is a factor of the monomial
    }
    for expr, text in cases.items():
        assert printer.doprint(_lowered(expr, a, b, c)[0]) == text, expr


def test_builder_and_printer_make_the_same_graph():
    """Awkward expressions through both paths: the SX built directly equals the SX of the printed
    source (after CasADi's common sub-expression elimination), and both equal SymPy's value."""
    a, b = sp.symbols("a b", real=True)
    expressions = [
        -a - b - 3,
        sp.Rational(1, 3) * a - sp.Rational(1, 3) * b**2 + a * b / 7,
        1 / a - 2 / b**2 + sp.sqrt(a**2 + 1) * sp.Abs(b),
        (a + b) ** 3 - sp.exp(-a) + sp.tan(b) / (a * b),
        sp.Float(-1.5) + a * sp.sign(b) + b**-1,
        sp.atan(a) * sp.asin(b / 4) - sp.cosh(a) / sp.sqrt(b**2),
    ]
    x = ca.SX.sym("x", 2)
    point = {a: 0.7, b: -1.3}
    for expr in expressions:
        node, nodes = _lowered(expr, a, b)
        builder = SXBuilder({nodes[a].index: x[0], nodes[b].index: x[1]})
        direct = ca.Function("f", [x], [ca.cse(ca.SX(builder.value(node)))])
        printed = eval(CasadiCodePrinter().doprint(node), {"ca": ca, "_sign": ca.sign, "a": x[0], "b": x[1]})  # noqa: S307
        replayed = ca.Function("f", [x], [ca.cse(ca.SX(printed))])
        assert casadi_export.serialize(direct) == casadi_export.serialize(replayed), expr
        assert float(direct([0.7, -1.3])) == pytest.approx(float(expr.subs(point)), rel=1e-14)


def test_unknown_functions_and_symbols_are_refused():
    a, b = sp.symbols("a b", real=True)
    node, nodes = _lowered(a + b, a, b)
    builder = SXBuilder({nodes[a].index: ca.SX.sym("a")})
    with pytest.raises(ValueError, match="neither an input"):
        builder.value(node)
    program = Program("f", (("q", (a,)),), (), sp.ImmutableMatrix([sp.besselj(0, a)]))
    with pytest.raises(NotImplementedError, match="cannot lower"):
        casadi_export.function(program, "y")


def test_program_with_numeric_entries_and_a_single_input():
    a = sp.Symbol("a", real=True)
    x0 = sp.Symbol("x0", real=True)
    outputs = sp.ImmutableMatrix([[x0, 0], [sp.Rational(1, 4), -x0]])
    program = Program("example", (("q", (a,)),), ((x0, sp.sin(a) ** 2),), outputs)
    f = casadi_export.function(program, "A")
    assert f.name_out() == ["A"] and f.size_out(0) == (2, 2)
    assert_close(np.array(f(0.3)), [[np.sin(0.3) ** 2, 0], [0.25, -np.sin(0.3) ** 2]])


# -- the generated module and the serialized functions ------------------------------------------------


def load_module(source: str) -> types.ModuleType:
    module = types.ModuleType("generated_casadi")
    exec(compile(source, "generated_casadi.py", "exec"), module.__dict__)  # noqa: S102 - our own output
    return module


@pytest.mark.parametrize("coulomb", ["sign", pytest.param("smooth", marks=pytest.mark.slow)])
def test_generated_module_rebuilds_the_same_functions(arm, coulomb):
    files = export(arm.dynamics, coulomb=coulomb)
    assert sorted(files) == sorted(["ur5_like_casadi.py", "ur5_like_base_parameters.casadi"]
                                   + [f"ur5_like_{name}.casadi" for name in FUNCTIONS])
    source = files["ur5_like_casadi.py"]
    imports = [line for line in source.splitlines() if line.startswith(("import ", "from "))]
    assert imports == ["import casadi as ca"]
    assert "do not edit" in source and "casadi/module.py.jinja" in source and model_hash(arm.robot) in source
    module = load_module(source)
    assert module.FUNCTIONS == FUNCTIONS and module.DOF == 6 and module.PARAMETERS == ()
    rebuilt = module.functions()  # defaults: the switch given to export
    direct = to_casadi(arm.dynamics, coulomb=coulomb)
    for name in FUNCTIONS:
        saved = files[f"ur5_like_{name}.casadi"]
        assert casadi_export.serialize(rebuilt[name]) == saved == casadi_export.serialize(direct[name])
        assert f"{direct[name].n_instructions()} CasADi instructions" in source
    beta = module.base_parameters()
    assert casadi_export.serialize(beta) == files["ur5_like_base_parameters.casadi"]
    base = arm.dynamics.base_parameters
    assert module.BASE_PARAMETERS == tuple(s.name for s in base.symbols)
    values = np.array(beta([float(v) for v in base.standard_values])).ravel()
    assert np.allclose(values, [float(v) for v in base.values], rtol=1e-12, atol=1e-12)


def test_serialized_files_load_with_casadi(planar, tmp_path):
    files = export(planar.dynamics)
    module = load_module(files["planar2r_casadi.py"])
    assert module.PARAMETERS == ("l1", "l2", "m1", "m2", "g")
    for name in FUNCTIONS:
        path = tmp_path / f"{name}.casadi"
        path.write_bytes(files[f"planar2r_{name}.casadi"])
        loaded = ca.Function.load(str(path))
        assert loaded.name_in() == planar.functions[name].name_in()
        for state in states(10, 2, count=2):
            state["p"] = [9.81, 0.9, 0.6, 1.3, 0.7]
            assert_close(call(loaded, state), call(planar.functions[name], state))


def test_export_is_deterministic_across_processes():
    """Byte-identical files, whatever the hash seed: module text and serialized functions."""
    script = (
        "import hashlib, symdyn\n"
        "from symdyn.export.casadi_export import export\n"
        "files = export(symdyn.derive(symdyn.load('planar2r')))\n"
        "h = hashlib.sha256()\n"
        "for k in sorted(files):\n"
        "    v = files[k]\n"
        "    h.update(k.encode() + (v if isinstance(v, bytes) else v.encode()))\n"
        "print(h.hexdigest())\n"
    )
    digests = set()
    for seed in ("0", "12345"):
        env = {"PYTHONHASHSEED": seed, "PYTHONPATH": str(ROOT), "PATH": ""}
        run = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, env=env, check=True)
        digests.add(run.stdout.strip())
    assert len(digests) == 1


def test_names_that_would_clash_in_the_module_are_renamed():
    """Parameters named like the module's own names (ca, p, lambda) get other identifiers."""
    names = {"m1": "ca", "m2": "p", "l1": "lambda"}
    robot = symdyn.load("planar2r").substitute({k: sp.Symbol(v, real=True) for k, v in names.items()})
    dynamics = symdyn.derive(robot)
    files = export(dynamics)
    module = load_module(files["planar2r_casadi.py"])
    assert module.PARAMETERS == ("lambda_", "l2", "ca_", "p_", "g")  # renamed parameters keep their places
    rebuilt, direct = module.functions(), to_casadi(dynamics)
    for name in FUNCTIONS:
        assert casadi_export.serialize(rebuilt[name]) == casadi_export.serialize(direct[name])


def test_determinism_within_a_process(planar):
    assert export(planar.dynamics) == export(planar.dynamics)


# -- CasADi's C code ----------------------------------------------------------------------------------


@pytest.mark.skipif(shutil.which("gcc") is None, reason="needs gcc")
def test_casadi_generated_c_compiles_and_agrees(arm, tmp_path):
    generator = ca.CodeGenerator("ur5_like_casadi.c", {"with_header": True})
    for f in arm.functions.values():
        generator.add(f)
    source = tmp_path / "ur5_like_casadi.c"
    source.write_text(generator.dump())
    library = tmp_path / "libur5_like_casadi.so"
    flags = ["-std=c99", "-Wall", "-Wextra", "-Werror", "-Wno-unused-parameter", "-O1", "-fPIC", "-shared"]
    subprocess.run(["gcc", *flags, str(source), "-o", str(library), "-lm"], check=True, capture_output=True, text=True)
    for name, f in arm.functions.items():
        compiled = ca.external(name, str(library))
        for state in states(11, arm.robot.dof, count=2):
            assert_close(call(compiled, state), call(f, state), rtol=1e-13)
