"""MJCF in (`symdyn.io.mjcf`): dm_control's models and synthesized ones covering each mapping, against
MuJoCo itself (`symdyn.check.oracles.MujocoOracle`: mj_fullM, qfrc_bias, mj_inverse, mj_forward,
xpos/xmat, efc_pos), exactness, warnings, the command line, and hostile files."""

from __future__ import annotations

import os
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

import symdyn
from symdyn.check.checks import configurations
from symdyn.model.robot import ModelError, ModelWarning

from cli_helpers import run_symdyn, snapshot

mujoco = pytest.importorskip("mujoco")
from symdyn.check.oracles import MujocoOracle  # noqa: E402

DATA = Path(__file__).parent / "data" / "mjcf"
TOLERANCE = 1e-9


def dm_control_file(relative: str) -> Path:
    dm_control = pytest.importorskip("dm_control")
    path = Path(dm_control.__file__).parent / relative
    if not path.exists():
        pytest.skip(f"dm_control has no {relative}")
    return path


def load(path, **options) -> symdyn.Robot:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ModelWarning)
        return symdyn.load(str(path), **options)


def relative(a, b) -> float:
    return float(np.max(np.abs(np.asarray(a) - np.asarray(b))) / max(1.0, float(np.max(np.abs(b)))))


def compare(path, samples: int = 3, **options) -> dict[str, float]:
    """The largest relative errors of the generated NumPy module against MuJoCo on random states:
    M, G, V, tau (less Coulomb friction, a constraint in MuJoCo), forward dynamics (no mimic joints),
    the tool pose (a chosen tip) and the loops' position errors."""
    robot = load(path, **options)
    module = symdyn.derive(robot).numpy()
    oracle = MujocoOracle(path, robot)
    worst: dict[str, float] = {}

    def record(key, ours, theirs):
        worst[key] = max(worst.get(key, 0.0), relative(ours, theirs))

    for q, qd, qdd in zip(*configurations(robot, samples, np.random.default_rng(7))):
        ref = oracle.terms(q, qd, qdd)
        record("M", module.mass_matrix(q), ref["M"])
        record("G", module.gravity_vector(q), ref["G"])
        record("V", module.coriolis_vector(q, qd), ref["V"])
        tau = module.inverse_dynamics(q, qd, qdd)
        record("tau", tau - oracle.coulomb(qd), ref["tau"])
        if not robot.mimic:
            record("qdd", oracle.forward(q, qd, tau), qdd)
        if robot.tool_name:
            record("tool", module.forward_kinematics(q), oracle.pose(q, robot.tool_name, options.get("base")))
        if robot.loops:
            record("loops", oracle.residual_errors(robot, module.loop_residual(q)), oracle.loop_errors(q))
    return worst


SUITE = ["suite/acrobot.xml", "suite/cartpole.xml", "suite/finger.xml", "suite/reacher.xml", "suite/swimmer.xml",
         "suite/humanoid.xml", "mujoco/testing/assets/model_with_ball_joints.xml"]


@pytest.mark.parametrize("relative_path", SUITE)
def test_dm_control_models_match_mujoco(relative_path):
    worst = compare(dm_control_file(relative_path))
    assert {"M", "G", "V", "tau", "qdd"} <= set(worst)
    assert max(worst.values()) < TOLERANCE, worst


def test_the_humanoid_floats_on_its_free_joint_in_pinocchios_convention():
    robot = load(dm_control_file("suite/humanoid.xml"))
    assert robot.floating and robot.links[0].joint_name == "root" and robot.links[0].name == "torso"
    assert robot.nq == 7 + 21 and robot.nv == 6 + 21
    assert [link.joint_name for link in robot.links[1:4]] == ["abdomen_z", "abdomen_y", "abdomen_x"]  # MuJoCo's order
    assert list(robot.gravity) == [0, 0, sp.Float(-9.81)]


CASES = {  # file, options: each mapping of the module docstring
    "several joints in a body, anchors, ref, drives, ball, site tip": ("mixed.xml", {"tip": "tcp"}),
    "every joint, two trees below the world": ("mixed.xml", {}),
    "a base body below the world (gravity in its frame)": ("mixed.xml", {"base": "base", "tip": "tcp"}),
    "base and tip inside the chain, the base's joints locked": ("mixed.xml", {"base": "upper", "tip": "hand"}),
    "two tips": ("mixed.xml", {"tips": ["tcp", "other"]}),
    "connect and weld loops": ("loops.xml", {}),
    "a four-bar with a motor": ("fourbar.xml", {}),
    "mimic and locked joints (joint equalities)": ("gripper.xml", {}),
    "a free torso on ball hips": ("floating.xml", {}),
    "explicit inertials: principal axes, rotated, full tensor": ("inertial.xml", {"tip": "l3"}),
}


@pytest.mark.parametrize("case", CASES)
def test_synthesized_models_match_mujoco(case):
    name, options = CASES[case]
    worst = compare(DATA / name, **options)
    assert max(worst.values()) < TOLERANCE, worst
    if "tip" in options or "tips" in options:
        assert "tool" in worst
    if name in ("loops.xml", "fourbar.xml"):
        assert "loops" in worst


def test_mappings_are_read_as_mujoco_compiles_them():
    robot = load(DATA / "mixed.xml", tip="tcp")
    links = {link.joint_name: link for link in robot.links}
    assert [link.joint_name for link in robot.links] == ["yaw", "pitch", "slide", "wrist"]
    assert [link.joint for link in robot.links] == ["revolute", "revolute", "prismatic", "spherical"]
    assert links["yaw"].name == "upper_yaw" and links["pitch"].name == "upper"  # a chain of joint frames in one body
    assert links["yaw"].mass == 0 and links["pitch"].mass > 0
    assert links["yaw"].offset == sp.Float(-0.4) and links["slide"].offset == sp.Float(-0.05)  # ref: q is qpos
    # dof armature 0.01 + gear^2 armature of the motor 50^2 0.001; damping 0.05 + 50^2 0.0002
    assert float(links["yaw"].gear_ratio**2 * links["yaw"].motor_inertia) == pytest.approx(2.51)
    assert float(links["yaw"].viscous) == pytest.approx(0.55)
    assert float(links["pitch"].coulomb_pos) == 0.2 and float(links["pitch"].coulomb_neg) == -0.2
    assert robot.tool_name == "tcp"
    assert any(what == "joints locked" and "side" in how for what, how in robot.provenance)
    assert any(what == "actuators" and "gear 50" in how for what, how in robot.provenance)


def test_exact_numbers_stay_exact():
    """Axes, right angles in degrees and Euler angles come out of MuJoCo's compiler as doubles within
    1e-16 of 0 and +-1 and of multiples of pi/2: exact in the model (zeros the recursion drops)."""
    robot = load(dm_control_file("suite/finger.xml"))
    proximal = robot.links[0]
    assert proximal.offset == sp.pi / 2  # ref="-90" (degrees)
    assert list(proximal.axis) == [0, -1, 0] and all(x.is_Integer for x in proximal.axis)
    fourbar = load(DATA / "fourbar.xml")
    assert all(x.is_Integer for link in fourbar.links for x in link.X_tree[:3, :3])


def test_mimic_offsets_follow_mujocos_reference_positions():
    robot = load(DATA / "gripper.xml")
    (mimic,) = robot.mimic
    assert robot.links[mimic.joint].joint_name == "right" and robot.links[mimic.leader].joint_name == "left"
    # right - (-0.02) = 0.003 - (left - 0.01)
    assert float(mimic.multiplier) == -1 and float(mimic.offset) == pytest.approx(-0.007)
    assert "locked" not in [link.joint_name for link in robot.links]


def test_passive_joints_of_a_closed_chain_are_those_without_an_actuator():
    robot = load(DATA / "fourbar.xml")
    assert [link.actuated for link in robot.links] == [True, False, False]
    assert robot.loops[0].type == "point" and robot.loops[0].b == -1


# -- warnings: what is left out, one line each ---------------------------------------------------

LEFT_OUT = """<mujoco model="leftout">
  <worldbody>
    <body name="a"><joint name="j1" stiffness="3"/><geom size="0.1" mass="1"/><site name="s1"/>
      <body name="b" pos="0 0 -0.3" gravcomp="1"><joint name="j2" stiffness="1"/><geom size="0.1" mass="1"/><site name="s2"/></body>
    </body>
    <body name="box" pos="1 0 0"><freejoint/><geom type="box" size="0.1 0.1 0.1"/></body>
  </worldbody>
  <tendon><spatial name="t"><site site="s1"/><site site="s2"/></spatial></tendon>
  <equality><joint joint1="j2" joint2="j1" polycoef="0 1 0.5 0 0"/><connect body1="a" body2="b" anchor="0 0 0" active="false"/></equality>
</mujoco>"""


def test_what_is_left_out_is_one_warning_line_each(tmp_path):
    path = tmp_path / "leftout.xml"
    path.write_text(LEFT_OUT)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        robot = symdyn.load(str(path))
    messages = [str(w.message) for w in caught if isinstance(w.message, ModelWarning)]
    assert all(m.startswith("leftout.xml") and "\n" not in m for m in messages)
    text = " | ".join(messages)
    for expected in ("stiffness", "gravity compensation", "tendon", "nonlinear polynomial", "inactive", "free body"):
        assert expected in text, text
    assert len(messages) == 6, messages
    assert [link.joint_name for link in robot.links] == ["j1", "j2"] and not robot.floating
    with pytest.raises(ModelError, match="strict"):
        symdyn.load(str(path), strict=True)


def test_mujocos_own_warnings_become_model_warnings_and_no_log_file(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        load_path = dm_control_file("suite/cheetah.xml")
        symdyn.load(str(load_path))
    assert any("MuJoCo warns" in str(w.message) for w in caught)
    assert not (tmp_path / "MUJOCO_LOG.TXT").exists()


def test_several_free_bodies_need_a_base(tmp_path):
    path = tmp_path / "two.xml"
    path.write_text((DATA / "floating.xml").read_text().replace(
        "</worldbody>", '<body name="box" pos="2 0 0"><freejoint/><geom type="box" size="0.1 0.1 0.1"/></body></worldbody>'))
    with pytest.raises(ModelError, match=r"two.xml: 2 free bodies \(torso, box\): choose the floating base with --base"):
        load(path)
    robot = load(path, base="torso")  # the base body's subtree is the robot
    assert robot.floating and robot.nv == 6 + 3 + 1 + 3 + 1 and "box" not in [link.name for link in robot.links]
    assert max(compare(path, base="torso").values()) < TOLERANCE


# -- the command line -------------------------------------------------------------------------------

def test_generate_check_and_show_read_mjcf(tmp_path):
    model = DATA / "fourbar.xml"
    result = run_symdyn("generate", model, "--target", "numpy,c", "--out", tmp_path / "out", "--quiet", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert sorted(p.relative_to(tmp_path / "out").as_posix() for p in (tmp_path / "out").glob("*/fourbar_dynamics.*")) == [
        "c/fourbar_dynamics.c", "c/fourbar_dynamics.h", "numpy/fourbar_dynamics.py"]
    check = run_symdyn("check", model, "--samples", "4", cwd=tmp_path)
    assert check.returncode == 0, check.stdout + check.stderr
    rows = [line for line in check.stdout.splitlines() if "MuJoCo" in line]
    assert len(rows) == 7 and all(row.startswith("PASS") for row in rows), check.stdout
    show = run_symdyn("show", model, cwd=tmp_path)
    assert show.returncode == 0 and "drive on crank, gear 10" in show.stdout, show.stdout + show.stderr


@pytest.mark.slow
def test_every_target_takes_the_humanoid(tmp_path):
    """dm_control's humanoid (a free root, hinges about skewed float axes such as (-1, 1, 2)/sqrt(6))
    in every target: the shared sines and cosines are of the bare coordinates (|axis| = 1 to rounding
    is 1), named once for the whole derivation (an earlier program's variable is never taken for one:
    the LaTeX abbreviations failed on that), and the C compiles with warnings as errors."""
    from codegen_helpers import COMPILERS, STRICT

    model = dm_control_file("suite/humanoid.xml")
    dynamics = symdyn.derive(load(model))
    assert dynamics.trig and all(isinstance(e, (sp.sin, sp.cos)) and e.args[0].is_Symbol for e in dynamics.trig.values())
    result = run_symdyn("generate", model, "--out", tmp_path / "out", "--quiet", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    abbreviations = (tmp_path / "out" / "latex" / "humanoid_abbreviations.tex").read_text()
    assert "\\sin" in abbreviations and "\\cos" in abbreviations
    for cc in COMPILERS:
        run = subprocess.run([cc, *STRICT, "-O0", "-c", str(tmp_path / "out" / "c" / "humanoid_dynamics.c"), "-o",
                              str(tmp_path / f"humanoid_{cc}.o")], capture_output=True, text=True, check=False)
        assert run.returncode == 0 and not run.stderr, run.stderr


def test_check_fails_when_the_model_differs_from_mujocos(tmp_path):
    """The cross-check can fail: a robot that is not the file's (a heavier link) is caught."""
    from symdyn.check.checks import run_checks

    robot = load(DATA / "fourbar.xml")
    links = (robot.links[0].replace(mass=robot.links[0].mass * 1.01),) + robot.links[1:]
    results = run_checks(symdyn.derive(robot.replace(links=links)), samples=3, mjcf=str(DATA / "fourbar.xml"))
    failed = {r.name for r in results if not r.passed}
    assert "MuJoCo M (on the MJCF file)" in failed and "MuJoCo G (on the MJCF file)" in failed


HOSTILE = {
    "malformed.xml": ("<mujoco><worldbody><body>", "malformed XML"),
    "entity.xml": ('<!DOCTYPE m [<!ENTITY x "y">]><mujoco/>', "DOCTYPE"),
    "notmjcf.xml": ("<robot name='r'/>", "not an MJCF file"),
    "joint_type.xml": ("<mujoco><worldbody><body><joint type='screw'/><geom size='.1'/></body></worldbody></mujoco>",
                       "MuJoCo refuses it"),
    "escape.xml": ("<mujoco><include file='../outside.xml'/></mujoco>", "escapes the model's folder"),
    "absolute.xml": ("<mujoco><include file='/etc/hosts'/></mujoco>", "escapes the model's folder"),
    "missing_include.xml": ("<mujoco><include file='nowhere.xml'/></mujoco>", "no such file"),
    "nothing.xml": ("<mujoco><worldbody><body><geom size='.1'/></body></worldbody></mujoco>", "no moving joints"),
}


@pytest.mark.parametrize("name", HOSTILE)
def test_bad_mjcf_is_one_line_with_status_2_and_writes_nothing(tmp_path, name):
    text, expected = HOSTILE[name]
    folder = tmp_path / "models"
    folder.mkdir()
    (tmp_path / "outside.xml").write_text("<mujoco/>")
    (folder / name).write_text(text)
    before = snapshot(tmp_path)
    result = run_symdyn("generate", folder / name, "--out", tmp_path / "out", cwd=tmp_path)
    lines = result.stderr.splitlines()
    assert result.returncode == 2 and len(lines) == 1, result.stderr
    assert lines[0].startswith(f"symdyn: error: {name}") and expected in lines[0], lines[0]
    assert snapshot(tmp_path) == before


def test_unknown_bodies_and_options_are_named(tmp_path):
    model = str(DATA / "mixed.xml")
    with pytest.raises(ModelError, match="tip 'nosuch' is neither a body nor a site"):
        load(model, tip="nosuch")
    with pytest.raises(ModelError, match="base body 'nosuch' is not defined"):
        load(model, base="nosuch")
    with pytest.raises(ModelError, match="is not below the base body 'upper'"):
        load(model, base="upper", tip="other")
    with pytest.raises(ModelError, match="angle_tolerance applies to URDF files only"):
        symdyn.load(model, angle_tolerance=1e-3)
    with pytest.raises(ModelError, match="rotation_tolerance applies to URDF files only"):
        symdyn.load(model, rotation_tolerance=1e-6)


def test_without_mujoco_one_line_says_how_to_get_it(monkeypatch):
    monkeypatch.setitem(sys.modules, "mujoco", None)  # as if the extra were not installed
    with pytest.raises(ModelError, match=r"mixed.xml: reading MJCF needs MuJoCo: pip install 'symdyn\[mujoco\]'"):
        symdyn.load(str(DATA / "mixed.xml"))


def test_pinocchios_mjcf_reader_agrees_where_the_file_gives_the_inertias():
    """A third reading of the same file: Pinocchio's own MJCF parser, on a file with explicit
    `<inertial>` elements (principal axes, a rotated frame, a full tensor). On dm_control's files it
    disagrees with MuJoCo (0.88 relative in the acrobot's M): it does not compute inertias from the
    geoms as MuJoCo's compiler does; symdyn takes MuJoCo's."""
    pin = pytest.importorskip("pinocchio")
    if not hasattr(pin, "buildModelFromMJCF"):
        pytest.skip("Pinocchio without its MJCF parser")
    path = DATA / "inertial.xml"
    module = symdyn.derive(load(path)).numpy()
    model = pin.buildModelFromMJCF(os.fspath(path))
    data = model.createData()
    for q, qd, qdd in np.random.default_rng(3).uniform(-2, 2, (3, 3, 3)):
        assert relative(module.mass_matrix(q), pin.crba(model, data, q)) < TOLERANCE
        assert relative(module.inverse_dynamics(q, qd, qdd), pin.rnea(model, data, q, qd, qdd)) < TOLERANCE
