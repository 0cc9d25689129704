"""What a newcomer meets beyond the Python API (issue 19): the public tip wrench, `--terms` on
generate, show and report, messages that point the way, the parameter set of each bundled robot,
and `show` saying which tool frame it took and what it merged and locked."""

from __future__ import annotations

import importlib
import json
import re
import subprocess

import numpy as np
import pytest

import symdyn
from cli_helpers import REPO, run_symdyn
from codegen_helpers import COMPILERS, STRICT, CLibrary, assert_close, compile_shared, load_module
from symdyn.export import c, numpy_code
from urdf_paths import robot_file

UR5 = "ur_description/urdf/ur5_robot.urdf"
VALUES = {"l1": 0.9, "l2": 0.6, "m1": 1.3, "m2": 0.7, "g": 9.81}

ARM4 = """\
name = "arm4"
convention = "dh"
gravity = [0, 0, "-g"]

[parameters]
symbols = ["L1", "L2", "L3", "L4", "m", "g"]

[tool]
xyz = [0, 0, 0]

[[joint]]
d = "L1"
alpha = "pi/2"
mass = "m"

[[joint]]
a = "L2"
mass = "m"
com = ["-L2/2", 0, 0]

[[joint]]
a = "L3"
mass = "m"
com = ["-L3/2", 0, 0]

[[joint]]
a = "L4"
mass = "m"
com = ["-L4/2", 0, 0]
"""


def one_error_line(result) -> str:
    assert result.returncode == 2, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in result.stderr, result.stderr
    return lines[0]


# -- the tip wrench is public ----------------------------------------------------------------------

def test_tip_wrench_is_public_in_the_numpy_module_and_is_j_tool_transposed_f():
    planar = symdyn.derive(symdyn.load("planar2r"))
    module = planar.numpy()
    rng = np.random.default_rng(7)
    q, qd, qdd, f = rng.normal(size=2), rng.normal(size=2), rng.normal(size=2), rng.normal(size=6)
    tau_tip = module.tip_wrench(q, f, VALUES)
    assert tau_tip.shape == (2,) and "_tip_wrench" not in vars(module)
    assert_close(tau_tip, module.tool_jacobian(q, VALUES).T @ f, what="J_tool^T f")
    assert_close(module.inverse_dynamics(q, qd, qdd, f, VALUES) - module.inverse_dynamics(q, qd, qdd, p=VALUES), tau_tip,
                 what="what tau gains")
    assert module.tip_wrench(np.zeros((5, 2)), f, VALUES).shape == (5, 2)  # batched like the others
    assert_close(planar["tip_wrench"](q, f, VALUES), tau_tip, what="the term called from Python")


@pytest.mark.skipif(not COMPILERS, reason="no C compiler")
def test_tip_wrench_is_declared_in_the_header_and_the_source_has_no_copy(tmp_path):
    dynamics = symdyn.derive(symdyn.load("planar2r"), "tau")
    files = c.export(dynamics)
    header, source = files["planar2r_dynamics.h"], files["planar2r_dynamics.c"]
    assert "void planar2r_tip_wrench(const double *PLANAR2R_RESTRICT q, const double *PLANAR2R_RESTRICT f_tip," in header
    assert "static void planar2r_tip_wrench" not in source and source.count("void planar2r_tip_wrench(") == 1
    assert "planar2r_tip_wrench(q, f_tip, p, tau_tip);" in source  # inverse dynamics calls the public one
    lib = CLibrary(compile_shared(files, tmp_path), "planar2r", 2)
    q, f, p = np.array([0.3, -0.7]), np.arange(1.0, 7.0), np.array([VALUES[s.name] for s in dynamics.parameters])
    module = load_module(numpy_code.export(dynamics))
    assert_close(lib("tip_wrench", q, f, p), module.tip_wrench(q, f, p), what="C vs NumPy")
    l1, l2 = VALUES["l1"], VALUES["l2"]
    # Craig's two-link arm: the tool at l2 along X_2, f in the tool frame (force then moment)
    s2, c2 = np.sin(q[1]), np.cos(q[1])
    assert_close(lib("tip_wrench", q, f, p), [f[0] * l1 * s2 + f[1] * (l1 * c2 + l2) + f[5], f[1] * l2 + f[5]],
                 what="closed form")


# -- --terms --------------------------------------------------------------------------------------

def test_generate_with_terms_writes_only_those_functions_in_every_target(tmp_path):
    result = run_symdyn("generate", "planar2r", "--terms", "M,gravity_vector", "-o", "out", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert "functions: mass_matrix, gravity_vector" in result.stdout
    out = tmp_path / "out"
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["functions"] == ["mass_matrix", "gravity_vector"] and set(manifest["operations"]) == set(manifest["functions"])
    assert "base_parameters" not in manifest  # no regressor derived
    module = load_module({"planar2r_dynamics.py": (out / "numpy" / "planar2r_dynamics.py").read_text()})
    public = sorted(k for k, v in vars(module).items() if callable(v) and not k.startswith("_"))
    assert public == ["gravity_vector", "mass_matrix"]
    assert_close(module.mass_matrix([0.0, 0.5], VALUES), symdyn.derive(symdyn.load("planar2r"), "M").M([0.0, 0.5], VALUES))
    header = (out / "c" / "planar2r_dynamics.h").read_text()
    assert re.findall(r"^void (\w+)\(", header, re.MULTILINE) == ["planar2r_mass_matrix", "planar2r_mass_matrix_batch",
                                                                 "planar2r_gravity_vector", "planar2r_gravity_vector_batch"]
    torch_module = (out / "torch" / "planar2r_dynamics_torch.py").read_text()
    assert re.findall(r"^def ([a-z]\w*)\(", torch_module, re.MULTILINE) == ["mass_matrix", "gravity_vector"]
    assert sorted(p.name for p in (out / "matlab").glob("*.m")) == ["planar2r_gravity_vector.m", "planar2r_mass_matrix.m"]
    assert sorted(p.name for p in (out / "casadi").glob("*.casadi")) == ["planar2r_gravity_vector.casadi", "planar2r_mass_matrix.casadi"]
    assert sorted(p.name for p in (out / "latex").glob("*_M.tex")) == ["planar2r_M.tex"] and not list(out.rglob("*_V.tex"))
    if COMPILERS:
        for source in ("planar2r_dynamics.c", "planar2r_dynamics_batch.c"):
            run = subprocess.run([COMPILERS[0], *STRICT, "-c", str(out / "c" / source), "-o", str(tmp_path / "a.o")],
                                 capture_output=True, text=True, check=False)
            assert run.returncode == 0 and not run.stderr, run.stderr


def test_terms_bring_what_they_require(tmp_path):
    assert symdyn.derive(symdyn.load("planar2r"), "tau").exports == ("inverse_dynamics", "tip_wrench")
    assert symdyn.derive(symdyn.load("planar2r"), "qdd").exports == ("inverse_dynamics", "mass_matrix", "tip_wrench",
                                                                     "forward_dynamics")
    assert symdyn.derive(symdyn.load("planar2r")).exports == symdyn.dynamics.registry.TREE_FUNCTIONS


def test_show_and_report_take_terms(tmp_path):
    shown = run_symdyn("show", "planar2r", "--terms", "G,tau_tip", cwd=tmp_path)
    assert shown.returncode == 0, shown.stderr
    assert "G1 = g l1 (m1 + m2) c1 + g l2 m2 c12" in shown.stdout and "tau_tip2 = l2 f_tip2 + f_tip6" in shown.stdout
    assert "M11" not in shown.stdout
    default = run_symdyn("show", "planar2r", "--terms", cwd=tmp_path)  # bare --terms: M, V, G, F, T, J
    assert "M11 = " in default.stdout and "G1 = " in default.stdout
    report = run_symdyn("report", "planar2r", "--terms", "M", "--no-pdf", "-o", "rep", cwd=tmp_path)
    assert report.returncode == 0, report.stderr
    assert sorted(p.name for p in (tmp_path / "rep").glob("planar2r_?.tex")) == ["planar2r_M.tex"]
    text = (tmp_path / "rep" / "planar2r_report.tex").read_text()
    assert "The mass matrix $M(q)$" in text and "gravity vector" not in text


def test_bad_terms_are_one_line_with_a_hint(tmp_path):
    line = one_error_line(run_symdyn("generate", "planar2r", "--terms", "M,gravty_vector", cwd=tmp_path))
    assert "unknown term 'gravty_vector'; did you mean 'gravity_vector'?" in line
    line = one_error_line(run_symdyn("show", "--terms", "planar2r", cwd=tmp_path))
    assert "'planar2r' is a robot, not a list of terms: name SOURCE before --terms" in line
    assert not (tmp_path / "planar2r_symdyn").exists()


# -- messages -------------------------------------------------------------------------------------

def test_toml_missing_key_and_unquoted_expression(tmp_path):
    (tmp_path / "noconv.toml").write_text(ARM4.replace('convention = "dh"\n', ""))
    line = one_error_line(run_symdyn("show", "noconv.toml", cwd=tmp_path))
    assert "noconv.toml: convention: missing; expected one of dh, mdh, poe" in line and "None" not in line
    (tmp_path / "bare.toml").write_text(ARM4.replace('alpha = "pi/2"', "alpha = pi/2"))
    line = one_error_line(run_symdyn("show", "bare.toml", cwd=tmp_path))
    assert "bare.toml: invalid TOML" in line and 'quote it: alpha = "pi/2"' in line
    (tmp_path / "list.toml").write_text(ARM4.replace('com = ["-L2/2", 0, 0]', "com = [-L2/2, 0, 0]"))
    assert 'quote them: com = ["-L2/2", 0, 0]' in one_error_line(run_symdyn("show", "list.toml", cwd=tmp_path))


def test_urdf_missing_number_says_missing(tmp_path):
    text = robot_file(UR5).read_text()
    (tmp_path / "nomass.urdf").write_text(text.replace('<mass value="3.7"/>', "<mass/>", 1))
    line = one_error_line(run_symdyn("show", "nomass.urdf", cwd=tmp_path))
    assert "inertial mass: missing" in line and "None" not in line


def test_report_lists_each_parameter_once(tmp_path):
    (tmp_path / "arm4.toml").write_text(ARM4)
    result = run_symdyn("report", "arm4.toml", "--terms", "G", "--no-pdf", "-o", "rep", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    text = (tmp_path / "rep" / "arm4_parameters.tex").read_text()
    assert "Symbolic parameters: $L_{1}$, $L_{2}$, $L_{3}$, $L_{4}$, $g$, $m$." in text and "(L1)" not in text


# -- the bundled robots' parameter sets ------------------------------------------------------------------

def test_list_names_each_parameter_set(tmp_path):
    lines = run_symdyn("list", cwd=tmp_path).stdout.splitlines()
    assert all("parameters" in line for line in lines)
    (ur5,) = [line for line in lines if line.startswith("ur5 ")]
    assert "UR's published parameters" in ur5 and "not those of the ur_description URDF" in ur5
    assert "ur5_robot.urdf" in importlib.import_module("symdyn.robots.ur5").__doc__


def test_bundled_ur5_and_the_urdf_differ_as_documented():
    """The figures the ur5 docstring and the README quote: M11 at q = 0, bundled vs URDF."""
    bundled = symdyn.derive(symdyn.load("ur5"), "M").M(np.zeros(6))
    urdf = symdyn.derive(symdyn.load(robot_file(UR5), tip="tool0"), "M").M(np.zeros(6))
    assert round(bundled[0, 0], 2) == 3.93 and round(urdf[0, 0], 2) == 4.38
    assert "3.93 against 4.38" in (REPO / "docs" / "guides.md").read_text()  # the bundled robots
    assert "3.93, 3.80, 0.96" in importlib.import_module("symdyn.robots.ur5").__doc__ and "4.38, 3.97, 0.84" in importlib.import_module("symdyn.robots.ur5").__doc__
    assert np.round(np.diag(bundled)[:3], 2).tolist() == [3.93, 3.80, 0.96]
    assert np.round(np.diag(urdf)[:3], 2).tolist() == [4.38, 3.97, 0.84]


# -- show: the tool frame, merged links, locked joints --------------------------------------------------

def lines_of(result, *prefixes) -> dict[str, str]:
    assert result.returncode == 0, result.stderr
    return {p: next(line for line in result.stdout.splitlines() if line.startswith(p)) for p in prefixes}


def test_show_says_which_tool_frame_it_took(tmp_path):
    urdf = robot_file(UR5)
    shown = lines_of(run_symdyn("show", urdf, cwd=tmp_path), "tool frame:", "links merged:", "joints locked:", "tool origin:")
    assert shown["tool frame:"] == ("tool frame: wrist_3_link, the last moving link: 2 fixed frames below it (ee_link, "
                                    "tool0) could be the tool; --tip LINK (tip=LINK in Python) takes one")
    assert shown["links merged:"] == "links merged: base_link, base into world; ee_link, tool0 into wrist_3_link"
    assert shown["joints locked:"] == "joints locked: none"
    readme = (REPO / "docs" / "getting-started.md").read_text()  # From a URDF
    assert all(line in readme.splitlines() for line in (shown["tool frame:"], shown["links merged:"]))
    chosen = lines_of(run_symdyn("show", urdf, "--tip", "tool0", cwd=tmp_path), "tool frame:", "tool origin:")
    assert chosen["tool frame:"] == "tool frame: tool0 (--tip), fixed below the last moving link wrist_3_link"
    assert chosen["tool origin:"] == "tool origin: (0, 0.0823, 0), rpy (-pi/2, 0, 0) (in link wrist_3_link's frame)"
    leaf = lines_of(run_symdyn("show", robot_file("xarm_description/urdf/xarm7.urdf"), cwd=tmp_path), "tool frame:")
    assert leaf["tool frame:"].startswith("tool frame: link_eef, the single fixed leaf below the last moving link link7")


def test_show_lists_the_locked_joints(tmp_path):
    shown = lines_of(run_symdyn("show", robot_file("panda_description/urdf/panda.urdf"), "--tip", "panda_hand_tcp",
                                cwd=tmp_path), "joints locked:", "links merged:")
    assert shown["joints locked:"] == "joints locked: panda_finger_joint1, panda_finger_joint2 (off the chain, at zero)"
    assert "panda_leftfinger, panda_rightfinger into panda_link7" in shown["links merged:"]


def test_show_prints_the_tool_as_the_description_gives_it(tmp_path):
    (tmp_path / "arm4.toml").write_text(ARM4)
    shown = lines_of(run_symdyn("show", "arm4.toml", cwd=tmp_path), "tool origin:", "tool frame:")
    assert shown["tool origin:"] == "tool origin: (0, 0, 0), rpy (0, 0, 0) (in DH frame {4})"  # not (L4, 0, 0)
    assert shown["tool frame:"] == "tool frame: [tool] of arm4.toml, in DH frame {4}"
    robot = symdyn.load(tmp_path / "arm4.toml")
    assert robot.tool[0, 3] == symdyn.load(tmp_path / "arm4.toml").links[-1].X_body[0, 3]  # stored in the joint frame


def test_symbolic_lengths_on_a_urdf_keep_tool_and_centres_of_mass(tmp_path):
    """--symbolic-lengths names the placements between joint frames; the tool offset and the
    centres of mass are in their link's own frame and keep their values, as the help says."""
    robot = symdyn.symbolic_lengths(symdyn.load(robot_file(UR5), tip="tool0"))
    names = {s.name for s in robot.parameters()}
    assert {"pz1", "py2", "pz3"} <= names and robot.tool.free_symbols == set()
    assert all(not sp_free(link.com) for link in robot.links)
    shown = lines_of(run_symdyn("show", robot_file(UR5), "--tip", "tool0", "--symbolic-lengths", cwd=tmp_path),
                     "tool origin:", "free parameters:")
    assert shown["tool origin:"].startswith("tool origin: (0, 0.0823, 0)") and "pz1" in shown["free parameters:"]
    helptext = run_symdyn("show", "--help", cwd=tmp_path).stdout
    assert "the tool offset and the centres of mass" in " ".join(helptext.split())


def sp_free(values) -> set:
    import sympy as sp

    return set().union(*(sp.sympify(v).free_symbols for v in values))
