"""The Python API as a newcomer meets it: `symdyn.load` of any SOURCE, terms called with NumPy
arrays, parameters in the declared order and by name, forgiving term names, short reprs."""

from __future__ import annotations

import pathlib
import textwrap

import numpy as np
import pytest
import sympy as sp

import symdyn
from symdyn.export import numpy_code
from urdf_paths import robot_file

EXAMPLE = pathlib.Path(__file__).resolve().parent.parent / "examples" / "planar2r.toml"
VALUES = {"l1": 0.9, "l2": 0.6, "m1": 1.3, "m2": 0.7, "g": 9.81}


@pytest.fixture(scope="module")
def planar():
    return symdyn.derive(symdyn.load("planar2r"))


def craig_mass_matrix(q2, l1, l2, m1, m2, g):
    """Craig's closed form (6.60) of the two-link arm's mass matrix."""
    c2 = np.cos(q2)
    m11 = l2**2 * m2 + 2 * l1 * l2 * m2 * c2 + l1**2 * (m1 + m2)
    m12 = l2**2 * m2 + l1 * l2 * m2 * c2
    return np.array([[m11, m12], [m12, l2**2 * m2 + 0 * c2]])


# -- load -----------------------------------------------------------------------------------------

def test_load_takes_a_bundled_name_a_toml_path_and_a_urdf_path(tmp_path):
    assert symdyn.load("ur5").dof == 6
    assert symdyn.load(EXAMPLE).name == "planar2r" and symdyn.load(str(EXAMPLE)).dof == 2
    urdf = robot_file("ur_description/urdf/ur5_robot.urdf")
    robot = symdyn.load(urdf, tip="tool0")
    assert robot.dof == 6 and robot.links[0].mass > 0
    assert symdyn.load(str(urdf), base="base_link", tip="wrist_3_link").dof == 6


def test_load_refuses_tip_for_a_bundled_robot_and_names_the_choices():
    with pytest.raises(symdyn.ModelError, match="URDF files only"):
        symdyn.load("puma560", tip="tool0")
    with pytest.raises(symdyn.ModelError, match="choose from planar2r, puma560"):
        symdyn.load("puma")


# -- numbers out ------------------------------------------------------------------------------------

def test_terms_are_callable_with_arrays(planar):
    q = np.array([0.3, -0.4])
    M = planar.M(q, VALUES)
    assert isinstance(M, np.ndarray) and M.shape == (2, 2)
    np.testing.assert_allclose(M, craig_mass_matrix(q[1], **VALUES))
    p = [VALUES[s.name] for s in planar.parameters]
    np.testing.assert_allclose(planar.M(q, p), M)
    np.testing.assert_allclose(planar.M(q=q, p=VALUES), M)
    G = planar.G(q, VALUES)
    assert G.shape == (2,)
    qd, qdd = np.array([0.5, 1.0]), np.array([-0.2, 0.3])
    tau = planar.tau(q, qd, qdd, VALUES)
    F = planar.F(qd, VALUES) if "p" in dict(planar.F.inputs) else planar.F(qd)
    np.testing.assert_allclose(tau, M @ qdd + planar.V(q, qd, VALUES) + G + F)


@pytest.mark.parametrize("q", [np.zeros(4), np.zeros((5, 4)), np.zeros(2), 0.0])
def test_a_call_with_the_wrong_size_says_so_as_the_generated_module_does(q):
    """mr3link has 3 joints: 4 or 2 entries (or a scalar) are refused, never broadcast or cut."""
    dynamics = symdyn.derive(symdyn.load("mr3link"), ["mass_matrix"])
    with pytest.raises(ValueError, match=r"mass_matrix\(q\): q must have shape \(\.\.\., 3\), got"):
        dynamics.M(q)
    assert dynamics.M(np.zeros((5, 3))).shape == (5, 3, 3)


def test_calls_batch_over_leading_axes(planar):
    rng = np.random.default_rng(1)
    q = rng.uniform(-1, 1, (4, 3, 2))
    M = planar.M(q, VALUES)
    assert M.shape == (4, 3, 2, 2)
    np.testing.assert_allclose(M[2, 1], planar.M(q[2, 1], VALUES))
    masses = {**VALUES, "m2": np.array([0.7, 1.0, 2.0])}  # a parameter swept along the batch
    assert planar.G(q, masses).shape == (4, 3, 2)
    np.testing.assert_allclose(planar.G(q[0, 2], {**VALUES, "m2": 2.0}), planar.G(q, masses)[0, 2])


def test_a_numeric_robot_needs_no_p():
    ur5 = symdyn.derive(symdyn.load("ur5"), "M")
    M = ur5.M(np.zeros(6))
    assert M.shape == (6, 6) and np.allclose(M, M.T) and np.all(np.linalg.eigvalsh(M) > 0)
    assert ur5.M(np.zeros((5, 6))).shape == (5, 6, 6)


def test_bad_calls_say_what_is_wrong(planar):
    q = np.zeros(2)
    with pytest.raises(ValueError, match=r"unknown mass; missing m1 \(the parameters are l1, l2, m1, m2, g\)"):
        planar.M(q, {k: v for k, v in VALUES.items() if k != "m1"} | {"mass": 1.0})
    with pytest.raises(TypeError, match=r"mass_matrix\(q, p\) is missing p"):
        planar.M(q)
    with pytest.raises(TypeError, match="takes 2 arguments, got 3"):
        planar.M(q, VALUES, q)


def test_the_evaluator_is_built_once(planar):
    planar.M(np.zeros(2), VALUES)
    first = planar.M._numpy
    planar.M(np.ones(2), VALUES)
    assert planar.M._numpy is first


def test_operations_and_inlined_still_work(planar):
    assert planar.M.operations()["mul"] > 0
    M = planar.M.inlined().xreplace(planar.trig)
    l2, m2 = sp.symbols("l2 m2", real=True)
    assert sp.factor(M[1, 1]) == l2**2 * m2


# -- parameters ------------------------------------------------------------------------------------

def test_declared_parameters_keep_their_order():
    text = textwrap.dedent("""\
        convention = "mdh"
        gravity = [0, "-g", 0]
        [parameters]
        symbols = ["m2", "l1", "g", "m1"]
        [[joint]]
        mass = "m1"
        com = ["l1", 0, 0]
        [[joint]]
        a = "l1"
        mass = "m2"
        com = [1, 0, 0]
        """)
    robot = symdyn.io.parse_description(text, filename="arm.toml")
    assert [s.name for s in robot.parameters()] == ["m2", "l1", "g", "m1"]
    dynamics = symdyn.derive(robot, "M")
    assert [s.name for s in dict(dynamics.M.inputs)["p"]] == ["m2", "l1", "g", "m1"]
    assert [s.name for s in symdyn.load(EXAMPLE).parameters()] == ["l1", "l2", "m1", "m2", "g"]
    assert [s.name for s in symdyn.load("planar2r").parameters()] == ["l1", "l2", "m1", "m2", "g"]


def test_symbolic_inertia_comes_link_by_link_in_the_standard_order():
    robot = symdyn.load("ur5").with_symbolic_inertia(friction=True)
    names = [s.name for s in robot.parameters()]
    assert len(names) == 6 * 12 and names[:24] == ["XX1", "XY1", "XZ1", "YY1", "YZ1", "ZZ1", "MX1", "MY1", "MZ1", "m1", "fv1", "fc1",
                     "XX2", "XY2", "XZ2", "YY2", "YZ2", "ZZ2", "MX2", "MY2", "MZ2", "m2", "fv2", "fc2"]


def test_the_numpy_module_takes_p_by_name(planar):
    module: dict = {}
    exec(numpy_code.export(planar)["planar2r_dynamics.py"], module)  # noqa: S102 - our own output
    assert module["PARAMETERS"] == ("l1", "l2", "m1", "m2", "g")
    q = np.array([[0.3, -0.4], [0.1, 0.2]])
    p = [VALUES[k] for k in module["PARAMETERS"]]
    np.testing.assert_allclose(module["mass_matrix"](q, VALUES), module["mass_matrix"](q, p))
    np.testing.assert_allclose(module["mass_matrix"](q, VALUES), planar.M(q, VALUES))
    with pytest.raises(ValueError, match=r"p: unknown L1; missing l1"):
        module["mass_matrix"](q, {("L1" if k == "l1" else k): v for k, v in VALUES.items()})


# -- term names -------------------------------------------------------------------------------------

def test_terms_by_name_letter_or_string():
    robot = symdyn.load("planar2r")
    assert list(symdyn.derive(robot, "mass_matrix").programs) == ["mass_matrix"]
    assert list(symdyn.derive(robot, ["M", "G"]).programs) == ["mass_matrix", "gravity_vector"]
    assert list(symdyn.derive(robot, "M,tau").programs) == ["mass_matrix", "inverse_dynamics", "tip_wrench"]
    assert symdyn.derive(robot, "G")["G"] is not None


def test_term_mistakes_name_the_choices():
    robot = symdyn.load("planar2r")
    with pytest.raises(ValueError, match=r"unknown term 'mass_matrx'; did you mean 'mass_matrix'\? \(choose from .*mass_matrix \(M\)"):
        symdyn.derive(robot, "mass_matrx")
    with pytest.raises(ValueError, match=r"mass_matrix \(M\) was not derived: derive\(\) was run with gravity_vector"):
        symdyn.derive(robot, ["gravity_vector"]).M
    with pytest.raises(ValueError, match="unknown method 'newton'; choose from 'craig', 'modern_robotics'"):
        symdyn.derive(robot, method="newton")
    with pytest.raises(ValueError, match=r"the letter 'T' names several terms \(kinetic_energy, forward_kinematics\): name one"):
        symdyn.derive(robot, "T")


# -- reprs ----------------------------------------------------------------------------------------

def test_short_reprs(planar):
    assert repr(symdyn.load("planar2r")) == "<Robot 'planar2r': 2 joints RR, mdh, 5 parameters (l1, l2, m1, m2, g)>"
    assert repr(symdyn.load("stanford")).startswith("<Robot 'stanford': 6 joints RRPRRR")
    text = repr(planar)
    assert text.startswith("<Dynamics of 'planar2r', 2 joints, p: 5, method 'craig': tau 2x1 (") and "M 2x2 (" in text
    assert len(text) < 600  # one short entry per derived term
    assert repr(planar.M).startswith("<Program mass_matrix(q, p) -> 2x2: ")


def test_derive_says_which_stages_took_long_on_stderr_unless_silenced(monkeypatch, capsys):
    from symdyn.dynamics import terms

    monkeypatch.setattr(terms._SlowStages, "LONG", 0.0)  # every stage counts as long
    symdyn.derive(symdyn.load("planar2r"), "M,G")
    lines = capsys.readouterr().err.splitlines()
    assert [line.split(" in ")[0] for line in lines] == ["symdyn: derived mass_matrix", "symdyn: derived gravity_vector"]
    assert all(line.endswith(" s") for line in lines)
    symdyn.derive(symdyn.load("planar2r"), "M,G", progress=True)  # the default, said
    assert len(capsys.readouterr().err.splitlines()) == 2
    symdyn.derive(symdyn.load("planar2r"), "M", parameters="base")
    assert capsys.readouterr().err.splitlines()[0].startswith("symdyn: derived base parameters in ")
    symdyn.derive(symdyn.load("planar2r"), "M,G", progress=False)
    stages = []
    symdyn.derive(symdyn.load("planar2r"), "M,G", progress=stages.append)
    assert capsys.readouterr().err == "" and stages[:1] == ["mass_matrix"]
