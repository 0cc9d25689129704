"""The command line as a user meets it: `python -m symdyn ...` as a subprocess in a fresh folder.

Each command on a bundled robot, a URDF and a description file; every class of bad input gives
status 2, one line on stderr, no traceback, and leaves the folder exactly as it was; Ctrl-C leaves
the previous output untouched; the same input gives the same bytes whatever the hash seed.
"""

from __future__ import annotations

import os
import pty
import re
import signal
import subprocess
from pathlib import Path

import pytest

import symdyn
from cli_helpers import run_symdyn, snapshot, symdyn_command, symdyn_env
from symdyn.commands import cli
from symdyn.export import pipeline
from symdyn.dynamics.terms import TERMS
from urdf_fixtures import EMPTY, GRIPPER, MASSLESS, WRIST
from urdf_paths import robot_file

UR5 = "ur_description/urdf/ur5_robot.urdf"

INERTIAL = """<inertial><origin xyz="{x} 0 0"/><mass value="{m}"/>
      <inertia ixx="{ixx}" iyy="0.02" izz="0.02" ixy="0" iyz="0" ixz="0"/></inertial>"""
URDF = f"""<?xml version="1.0"?>
<robot name="two-link">
  <link name="base"/>
  <link name="l1">{INERTIAL.format(x=0.1, m=1.0, ixx=0.01)}</link>
  <link name="l2">{INERTIAL.format(x=0.15, m="MASS2", ixx="IXX2")}</link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="10" velocity="2"/></joint>
  <joint name="j2" type="JOINT2"><parent link="l1"/><child link="l2"/><origin xyz="0.3 0 0" rpy="1.5707963 0 0"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="10" velocity="2"/></joint>
</robot>
"""


def urdf(mass2="0.5", ixx2="0.01", joint2="revolute") -> str:
    return URDF.replace("MASS2", mass2).replace("IXX2", ixx2).replace("JOINT2", joint2)


TOML = """name = "arm2"
convention = "mdh"
gravity = [0, -9.81, 0]

[parameters]
symbols = ["l1", "l2", "m1", "m2"]

[[joint]]
mass = "m1"
com = ["l1", 0, 0]

[[joint]]
a = "A2"
mass = "M2"
com = ["l2", 0, 0]
INERTIA
"""


def toml(a2='"l1"', m2='"m2"', inertia="") -> str:
    return TOML.replace("A2", a2.strip('"')).replace('"M2"', m2).replace("INERTIA", inertia)


@pytest.fixture
def workdir(tmp_path) -> Path:
    """A folder with good and bad input files and a previous output folder `out/`."""
    files = {
        "good.urdf": urdf(),
        "malformed.urdf": urdf()[:300],
        "spherical.urdf": urdf(joint2="spherical"),
        "triangle.urdf": urdf(ixx2="0.05"),
        "negative_mass.urdf": urdf(mass2="-1"),
        "arm.toml": toml(),
        "malformed.toml": toml().replace('convention = "mdh"', 'convention = "mdh'),
        "unknown_key.toml": toml().replace("mass = \"m1\"", "masss = \"m1\""),
        "code.toml": toml(a2="__import__('os').getcwd()"),
        "unknown_name.toml": toml(a2="l3"),
        "joint_type.toml": toml().replace("[[joint]]\nmass", '[[joint]]\ntype = "spherical"\nmass', 1),
        "negative_mass.toml": toml(m2="-2"),
        "triangle.toml": toml(inertia="inertia = [1, 1, 5, 0, 0, 0]"),
        "arm.xyz": "not a robot\n",
        "massless.urdf": MASSLESS,
        "wrist.urdf": WRIST,
        "gripper.urdf": GRIPPER,
        "empty.urdf": EMPTY,
        "afile": "in the way\n",
        "out/manifest.json": '{"robot": "old_robot", "symdyn": "0.1.0"}\n',
        "out/old_robot_dynamics.c": "/* the previous output */\n",
        "out/sub/data.bin": "\x00\x01previous\n",
    }
    for name, text in files.items():
        path = tmp_path / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    return tmp_path


# -- bad input: status 2, one line naming the file / key / option, nothing changed ---------------

BAD_INPUT = {
    "unknown robot": ("generate nosuchrobot --out out", "nosuchrobot"),
    "missing urdf": ("generate missing.urdf --out out", "missing.urdf"),
    "missing toml": ("check missing.toml", "missing.toml"),
    "folder as source": ("show out", "out"),
    "unknown file type": ("generate arm.xyz --out out", "arm.xyz"),
    "malformed urdf": ("generate malformed.urdf --out out", "malformed.urdf"),
    "malformed toml": ("generate malformed.toml --out out", "malformed.toml"),
    "unknown toml key": ("generate unknown_key.toml --out out", "joint[1].masss"),
    "code in toml": ("generate code.toml --out out", "code.toml: joint[2].a"),
    "unknown name in toml": ("show unknown_name.toml", "l3"),
    "urdf joint type": ("generate spherical.urdf --out out", "spherical"),
    "toml joint type": ("generate joint_type.toml --out out", "joint[1].type"),
    "urdf inertia": ("generate triangle.urdf --out out", "triangle inequality"),
    "urdf negative mass": ("report negative_mass.urdf --out out", "negative mass"),
    "toml negative mass": ("check negative_mass.toml", "negative mass"),
    "toml inertia": ("generate triangle.toml --out out", "triangle inequality"),
    "urdf unknown tip": ("generate good.urdf --tip nosuch --out out", "nosuch"),
    "urdf unknown base": ("show good.urdf --base nosuch", "nosuch"),
    "tip on a bundled robot": ("generate planar2r --tip l2 --out out", "tip"),
    "output is a file": ("generate planar2r --out afile", "afile"),
    "output below a file": ("generate planar2r --out afile/sub", "afile"),
    "report output is a file": ("report planar2r --out afile", "afile"),
    "unknown target": ("generate planar2r --target c,fortran --out out", "fortran"),
    "empty target": ("generate planar2r --target , --out out", "--target"),
    "unknown option": ("generate planar2r --bogus --out out", "--bogus"),
    "unknown command": ("frobnicate", "frobnicate"),
    "bad name": ("generate planar2r --name 2-link --out out", "--name"),
    "keyword name": ("generate planar2r --name class --out out", "--name"),
    "zero samples": ("check planar2r --samples 0", "--samples"),
    "text samples": ("check planar2r --samples many", "--samples"),
    "negative seed": ("check planar2r --seed -3", "--seed"),
    "empty robot": ("generate empty.urdf --out out", "empty.urdf: robot 'empty': has no links"),
    "strict massless link": ("generate massless.urdf --strict --out out", "massless.urdf: link 'l2': no <inertial>"),
    "strict singular mass matrix": ("generate wrist.urdf --strict --target numpy --out out", "wrist.urdf: joint 'wrist'"),
    "strict check": ("check wrist.urdf --strict --samples 2", "refused by --strict"),
    "several leaves": ("generate gripper.urdf --out out", "--tip"),
    "xacro argument for a urdf": ("show good.urdf --xacro-arg side:=left", "xacro arguments apply to .xacro files only"),
    "bad xacro argument": ("show good.urdf --xacro-arg side", "--xacro-arg"),
    "angle tolerance too large": ("generate good.urdf --angle-tolerance 0.1 --out out", "good.urdf: angle_tolerance 0.1 rad"),
    "angle tolerance off a urdf": ("show planar2r --angle-tolerance 1e-5", "applies to URDF files only"),
    "rotation tolerance too large": ("generate good.urdf --rotation-tolerance 1e-5 --out out",
                                     "good.urdf: rotation_tolerance 1e-05 is outside [0, 1e-06]"),
    "rotation tolerance off a urdf": ("show planar2r --rotation-tolerance 1e-6", "rotation_tolerance applies to URDF files only"),
}


@pytest.mark.parametrize("case", list(BAD_INPUT), ids=lambda c: c.replace(" ", "-"))
def test_bad_input_is_one_line_with_status_2_and_changes_nothing(workdir, case):
    args, named = BAD_INPUT[case]
    before = snapshot(workdir)
    result = run_symdyn(*args.split(), cwd=workdir)
    assert result.returncode == 2, result.stderr
    assert "Traceback" not in result.stderr
    lines = result.stderr.splitlines()
    assert len(lines) == 1, result.stderr
    assert named in lines[0]
    assert result.stdout == ""
    assert snapshot(workdir) == before


@pytest.mark.skipif(os.name != "posix" or os.geteuid() == 0, reason="needs a non-root POSIX user to deny writing")
def test_unwritable_output_folder(workdir):
    locked = workdir / "locked"
    locked.mkdir()
    locked.chmod(0o555)
    try:
        before = snapshot(workdir)
        result = run_symdyn("generate", "planar2r", "--out", "locked/out", cwd=workdir)
        assert result.returncode == 2
        assert len(result.stderr.splitlines()) == 1 and "locked/out" in result.stderr
        assert snapshot(workdir) == before
    finally:
        locked.chmod(0o755)


def test_check_writable_refuses_a_folder_without_write_permission(workdir, monkeypatch):
    monkeypatch.setattr(pipeline.os, "access", lambda path, mode: Path(path) != workdir)  # as if mode 555
    with pytest.raises(symdyn.ModelError, match="no write permission"):
        pipeline.check_writable(workdir / "new" / "out")
    monkeypatch.undo()
    pipeline.check_writable(workdir / "new" / "out")
    assert not (workdir / "new").exists()  # a check, not a write


def test_debug_shows_the_traceback(workdir):
    result = run_symdyn("generate", "malformed.urdf", "--out", "out", "--debug", cwd=workdir)
    assert result.returncode == 2
    assert "Traceback" in result.stderr and result.stderr.splitlines()[-1].startswith("symdyn: error: malformed.urdf")


def test_internal_error_exits_1_with_a_hint(monkeypatch, capsys, tmp_path):
    import symdyn.dynamics.terms

    def broken(*args, **kwargs):
        raise RuntimeError("the recursion\nbroke")

    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(symdyn.dynamics.terms, "derive", broken)
    assert cli.main(["generate", "planar2r", "--out", "out"]) == 1
    err = capsys.readouterr().err
    assert err.splitlines() == [
        "symdyn: internal error: RuntimeError: the recursion broke (rerun with --debug for the traceback)"]
    assert cli.main(["generate", "planar2r", "--out", "out", "--debug"]) == 1
    assert "Traceback" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


# -- each command -------------------------------------------------------------------------------

def test_version(tmp_path):
    result = run_symdyn("--version", cwd=tmp_path)
    assert result.returncode == 0 and result.stdout.strip() == f"symdyn {symdyn.__version__}"


@pytest.mark.parametrize("command", ["", "generate", "list", "show", "report", "check", "simulate", "templates", "identify"])
def test_help_with_an_example(tmp_path, command):
    result = run_symdyn(*command.split(), "--help", cwd=tmp_path)
    assert result.returncode == 0 and result.stderr == ""
    assert "example" in result.stdout
    assert f"  symdyn {command}" in result.stdout


def test_no_command_prints_help(tmp_path):
    result = run_symdyn(cwd=tmp_path)
    assert result.returncode == 0 and "COMMAND" in result.stdout and "generate" in result.stdout


def test_list(tmp_path):
    result = run_symdyn("list", cwd=tmp_path)
    assert result.returncode == 0
    lines = result.stdout.splitlines()
    assert [line.split()[0] for line in lines] == list(symdyn.robots.NAMES)
    assert lines[1].split()[1:3] == ["6", "joints"]


def test_show_bundled_robot(tmp_path):
    result = run_symdyn("show", "planar2r", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    out = result.stdout
    assert out.startswith("robot planar2r: 2 joints, convention mdh\n")
    assert "alpha_{i-1}" in out and "theta_i" in out
    assert "free parameters: l1, l2, m1, m2, g" in out
    assert "gravity: (0, -g, 0)" in out


def test_show_urdf(tmp_path):
    result = run_symdyn("show", robot_file(UR5), "--tip", "tool0", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    out = result.stdout
    assert "6 joints, convention urdf" in out and "chain world -> tool0" in out
    for joint in ("shoulder_pan", "shoulder_lift", "elbow", "wrist_1", "wrist_2", "wrist_3"):
        assert f"{joint}_joint" in out
    assert "(0, pi/2, 0)" in out  # the snapped rpy of shoulder_lift_joint
    assert "free parameters: none" in out


def test_show_symbolic_inertia(workdir):
    result = run_symdyn("show", "good.urdf", "--symbolic-inertia", cwd=workdir)
    assert result.returncode == 0, result.stderr
    (line,) = [line for line in result.stdout.splitlines() if line.startswith("free parameters: ")]
    assert {"m1", "m2", "MX1", "MZ2", "XX1", "XZ2"} <= set(line.split(": ")[1].split(", "))


def test_generate_bundled_robot_writes_what_the_pipeline_renders(tmp_path):
    result = run_symdyn("generate", "planar2r", "--out", "arm", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert result.stderr == ""  # no progress when stderr is not a terminal
    lines = result.stdout.splitlines()
    assert lines[0].startswith("planar2r: 2 joints, free parameters: l1, l2, m1, m2, g; derived in ")
    dynamics = symdyn.derive(symdyn.load("planar2r"))
    for term in TERMS:  # one summary line per term: size (2x2 for M, 4x4 for T, 6x2 for J), operation counts, time
        (line,) = [line for line in lines if line.split()[:1] == [term]]
        rows, cols = dynamics.programs[term].shape
        assert line.split()[1] == f"{rows}x{cols}" and line.endswith(" s")
    assert lines[-1].startswith("wrote ") and "arm" + os.sep in lines[-1]
    expected = pipeline.generate_files(dynamics, pipeline.TARGETS, "planar2r")
    written = {k: v for k, v in snapshot(tmp_path / "arm").items() if v is not None}
    assert written == expected
    assert {p.name for p in tmp_path.iterdir()} == {"arm"}  # no temporary folder left
    # 78 files, one folder per target with the manifest at the top: the line counts each folder
    assert lines[-1].endswith(": c/ (3 files), casadi/ (30 files), cpp/ (1 file), jax/ (1 file), latex/ (12 files), "
                              "manifest.json, matlab/ (28 files), numpy/ (1 file), torch/ (1 file)")


def test_generate_defaults_to_puma560_and_quiet_prints_nothing(tmp_path):
    result = run_symdyn("generate", "--target", "c", "--quiet", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert result.stdout == "" and result.stderr == ""
    assert sorted(p.name for p in (tmp_path / "puma560_symdyn").iterdir()) == [
        "manifest.json", "puma560_dynamics.c", "puma560_dynamics.h", "puma560_dynamics_batch.c"]


def test_generate_urdf(tmp_path):
    result = run_symdyn("generate", robot_file(UR5), "--tip", "tool0", "--target", "c,numpy", "--out", "ur5_out",
                        cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert result.stdout.startswith("ur5: 6 joints, free parameters: none")
    assert sorted(p.relative_to(tmp_path / "ur5_out").as_posix() for p in (tmp_path / "ur5_out").rglob("*") if p.is_file()) == [
        "c/ur5_dynamics.c", "c/ur5_dynamics.h", "c/ur5_dynamics_batch.c", "manifest.json", "numpy/ur5_dynamics.py"]


def test_generate_description_file_with_options(workdir):
    result = run_symdyn("generate", "arm.toml", "--symbolic-inertia", "--name", "arm_sym", "--target", "numpy",
                        cwd=workdir)
    assert result.returncode == 0, result.stderr
    assert "XX1" in result.stdout.splitlines()[0]
    module = (workdir / "arm_sym_symdyn" / "arm_sym_dynamics.py").read_text()
    assert "XX2" in module
    result = run_symdyn("generate", "good.urdf", "--symbolic-lengths", "--target", "c", "--quiet", cwd=workdir)
    assert result.returncode == 0, result.stderr
    # the robot is called "two-link": its files get a valid identifier for a name
    assert (workdir / "two_link_symdyn" / "two_link_dynamics.h").exists()


def test_generate_replaces_the_previous_output(workdir):
    result = run_symdyn("generate", "planar2r", "--target", "numpy", "--out", "out", cwd=workdir)
    assert result.returncode == 0, result.stderr
    assert sorted(snapshot(workdir / "out")) == ["manifest.json", "planar2r_dynamics.py"]
    assert b"old_robot" not in (workdir / "out" / "manifest.json").read_bytes()
    assert not [p for p in workdir.iterdir() if p.name.startswith(".")]


def test_report(tmp_path):
    pytest.importorskip("symdyn.export.latex")
    import shutil

    result = run_symdyn("report", "planar2r", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    files = sorted(p.name for p in (tmp_path / "planar2r_report").iterdir())
    assert "planar2r_report.tex" in files and "planar2r_M.tex" in files
    if shutil.which("pdflatex"):
        assert "planar2r_report.pdf" in files
        assert (tmp_path / "planar2r_report" / "planar2r_report.pdf").read_bytes().startswith(b"%PDF")
    else:
        assert "pdflatex not found" in result.stdout
    tex = (tmp_path / "planar2r_report" / "planar2r_report.tex").read_text()
    assert "\\documentclass" in tex and "\\end{document}" in tex


@pytest.mark.slow
def test_report_urdf_without_pdf(tmp_path):
    pytest.importorskip("symdyn.export.latex")
    result = run_symdyn("report", robot_file(UR5), "--no-pdf", "--out", "rep", "--quiet", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert result.stdout == ""
    files = sorted(p.name for p in (tmp_path / "rep").iterdir())
    assert "ur5_report.tex" in files and not any(f.endswith(".pdf") for f in files)


def _check_lines(stdout: str) -> dict[str, str]:
    rows = [line.split("  ", 1) for line in stdout.splitlines()[:-1]]
    return {name.strip().split("  ")[0]: status for status, name in rows}


def test_check_symbolic_robot(tmp_path):
    result = run_symdyn("check", "planar2r", "--samples", "5", cwd=tmp_path)
    assert result.returncode == 0, result.stdout + result.stderr
    checks = _check_lines(result.stdout)
    assert checks["M positive definite"] == "PASS" and checks["Mdot - 2C skew-symmetric"] == "PASS"
    assert checks["Pinocchio cross-check"] == "SKIP"  # free parameters
    assert checks["J qd = d/dt of the tool pose"] == "PASS" and checks["Lambda (J M^-1 J^T) = 1"] == "PASS"
    assert result.stdout.splitlines()[-1] == "12 of 12 checks passed, 1 skipped"


@pytest.mark.slow
def test_check_bundled_robot_against_pinocchio(tmp_path):
    pytest.importorskip("pinocchio")
    result = run_symdyn("check", "puma560", "--samples", "5", cwd=tmp_path)
    assert result.returncode == 0, result.stdout + result.stderr
    checks = _check_lines(result.stdout)
    assert checks["Pinocchio tau (on the same description)"] == "PASS"
    assert checks["Pinocchio J (on the same description)"] == "PASS"
    assert set(checks.values()) == {"PASS"}


@pytest.mark.parametrize("base", [None, "upper_arm_link"])
def test_check_urdf_against_pinocchio_on_the_file(tmp_path, base):
    pytest.importorskip("pinocchio")
    args = ["--base", base] if base else []
    result = run_symdyn("check", robot_file(UR5), "--samples", "5", *args, cwd=tmp_path)
    assert result.returncode == 0, result.stdout + result.stderr
    checks = _check_lines(result.stdout)
    for term in ("M", "G", "V", "tau"):  # a base below the root turns gravity into Pinocchio's world frame
        assert checks[f"Pinocchio {term} (on the URDF)"] == "PASS"


def test_check_failure_exits_3(monkeypatch, capsys):
    import symdyn.check.checks

    real = symdyn.check.checks.run_checks

    def failing(*args, **kwargs):
        return real(*args, **kwargs) + [symdyn.check.checks.Result("made to fail", False, "by the test")]

    monkeypatch.setattr(symdyn.check.checks, "run_checks", failing)
    assert cli.main(["check", "planar2r", "--samples", "3", "--quiet"]) == 3  # not 1, an internal error
    # --quiet: the failures only
    assert capsys.readouterr().out.split() == ["FAIL", "made", "to", "fail", "by", "the", "test"]


def test_check_help_documents_its_exit_statuses(tmp_path):
    result = run_symdyn("check", "--help", cwd=tmp_path)
    assert result.returncode == 0
    assert "3 when one fails" in result.stdout and "2 bad input" in result.stdout
    assert "3 a failed check" in run_symdyn("--help", cwd=tmp_path).stdout


# -- real files: massless links, a singular M, mimic joints, xacro --------------------------------

def _warnings(stderr: str) -> list[str]:
    lines = stderr.splitlines()
    assert all(line.startswith("symdyn: warning: ") for line in lines), stderr
    return lines


def test_a_massless_link_is_one_warning_line_and_the_files_are_written(workdir):
    result = run_symdyn("generate", "massless.urdf", "--target", "numpy", "--out", "m", "--quiet", cwd=workdir)
    assert result.returncode == 0, result.stderr
    assert _warnings(result.stderr) == ["symdyn: warning: massless.urdf: link 'l2': no <inertial> data: taken as "
                                        "massless (--strict refuses)"]
    assert (workdir / "m" / "test_dynamics.py").exists()


def test_a_singular_mass_matrix_leaves_forward_dynamics_out_of_every_target(workdir):
    result = run_symdyn("generate", "wrist.urdf", "--out", "w", cwd=workdir)
    assert result.returncode == 0, result.stderr
    (line,) = _warnings(result.stderr)
    assert line.startswith("symdyn: warning: wrist.urdf: joint 'wrist': moves no mass or inertia about its axis "
                           "(it moves hand)") and line.endswith("left out: forward_dynamics, forward_dynamics_derivatives, task_inertia, task_bias (--strict refuses)")
    out = workdir / "w"
    assert "forward_dynamics" not in (out / "numpy" / "test_dynamics.py").read_text()
    for name in ("c/test_dynamics.h", "c/test_dynamics.c", "casadi/test_casadi.py", "latex/test_report.tex"):
        assert "forward_dynamics" not in (out / name).read_text(), name
    assert not list(out.rglob("*forward_dynamics*"))
    import json

    manifest = json.loads((out / "manifest.json").read_text())
    assert "forward_dynamics" not in manifest["operations"]
    assert set(manifest["omitted"]) == {"forward_dynamics", "forward_dynamics_derivatives", "task_inertia", "task_bias"}  # all need M^-1
    # what is written works: the check passes, forward dynamics skipped, M only semi-definite
    check = run_symdyn("check", "wrist.urdf", "--samples", "3", cwd=workdir)
    assert check.returncode == 0, check.stdout + check.stderr
    assert "SKIP  forward dynamics undoes inverse dynamics" in check.stdout
    assert "PASS  M positive semi-definite" in check.stdout


@pytest.mark.slow
def test_a_gripper_with_mimic_joints_takes_the_independent_joints(workdir):
    result = run_symdyn("generate", "gripper.urdf", "--tip", "fingertip", "--target", "numpy", "--out", "g", "--quiet",
                        cwd=workdir)
    # Craig's B(q) and C(q) have no carry to the coordinates yet: left out, one line each
    assert result.returncode == 0, result.stderr
    assert [line.split(": ")[3] for line in result.stderr.splitlines()] == ["term 'coriolis_b'", "term 'centrifugal_c'"]
    namespace: dict = {}
    exec((workdir / "g" / "test_dynamics.py").read_text(), namespace)  # noqa: S102 - generated here
    assert namespace["JOINTS"] == ("j1", "wrist", "knuckle_joint") and namespace["DOF"] == 3
    assert namespace["mass_matrix"]([0.1, 0.2, 0.3]).shape == (3, 3)
    assert namespace["centroidal_momentum_matrix"]([0.1, 0.2, 0.3]).shape == (6, 3)  # carried by the mimic map
    check = run_symdyn("check", "gripper.urdf", "--tip", "fingertip", "--samples", "3", cwd=workdir)
    assert check.returncode == 0, check.stdout + check.stderr
    assert "PASS  Pinocchio tau (on the URDF)" in check.stdout  # against Pinocchio's mimic model
    shown = run_symdyn("show", "gripper.urdf", "--tip", "fingertip", cwd=workdir).stdout
    assert "3 joints (5 links, 2 mimic joints)" in shown
    assert "mimic: finger_joint (link 5) = -1.5 q3 + 0.2, following knuckle_joint" in shown


XACRO = """<?xml version="1.0"?>
<robot name="xarm" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:arg name="prefix" default=""/>
  <xacro:property name="prefix" value="$(arg prefix)"/>
  <xacro:macro name="body" params="name mass">
    <link name="${prefix}${name}"><inertial><mass value="${mass}"/>
      <inertia ixx="0.01" iyy="0.02" izz="0.025" ixy="0" iyz="0" ixz="0"/></inertial></link>
  </xacro:macro>
  <xacro:macro name="hinge" params="name parent child z">
    <joint name="${prefix}${name}" type="revolute"><parent link="${prefix}${parent}"/><child link="${prefix}${child}"/>
      <origin xyz="0 0 ${z}"/><axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  </xacro:macro>
  <xacro:body name="base" mass="1"/>
  <xacro:body name="upper" mass="${2 * 0.75}"/>
  <xacro:body name="lower" mass="0.5"/>
  <xacro:hinge name="shoulder" parent="base" child="upper" z="0.1"/>
  <xacro:hinge name="elbow" parent="upper" child="lower" z="0.3"/>
</robot>
"""


def test_a_xacro_file_is_expanded_with_its_arguments(tmp_path):
    pytest.importorskip("xacro")
    (tmp_path / "arm.urdf.xacro").write_text(XACRO)
    result = run_symdyn("show", "arm.urdf.xacro", "--xacro-arg", "prefix:=left_", cwd=tmp_path)
    assert result.returncode == 0 and result.stderr == "", result.stderr
    assert "left_shoulder" in result.stdout and "chain left_base -> left_lower" in result.stdout
    assert " 1.5 " in result.stdout  # mass="${2 * 0.75}"
    generated = run_symdyn("generate", "arm.urdf.xacro", "--target", "numpy", "--out", "x", "--quiet", cwd=tmp_path)
    assert generated.returncode == 0, generated.stderr
    assert (tmp_path / "x" / "xarm_dynamics.py").exists()
    (tmp_path / "stub.xacro").write_text('<robot xmlns:xacro="http://www.ros.org/wiki/xacro"><xacro:include filename="$(find ur_description)/ur.xacro"/></robot>')
    refused = run_symdyn("show", "stub.xacro", cwd=tmp_path)
    assert refused.returncode == 2 and len(refused.stderr.splitlines()) == 1, refused.stderr
    assert refused.stderr.startswith("symdyn: error: stub.xacro: xacro needs ROS")


def test_without_the_xacro_extra_one_line_says_how_to_get_it(tmp_path, monkeypatch, capsys):
    import sys

    monkeypatch.setitem(sys.modules, "xacro", None)  # import xacro raises ImportError
    (tmp_path / "arm.urdf.xacro").write_text(XACRO)
    assert cli.main(["show", str(tmp_path / "arm.urdf.xacro")]) == 2
    (line,) = capsys.readouterr().err.splitlines()
    assert line == "symdyn: error: arm.urdf.xacro: expanding a xacro file needs the xacro package: pip install 'symdyn[xacro]' (or pip install xacro)"


# -- progress -----------------------------------------------------------------------------------

def test_verbose_times_every_stage_without_a_terminal(tmp_path):
    result = run_symdyn("generate", "planar2r", "--target", "c", "--verbose", "--quiet", cwd=tmp_path)
    assert result.returncode == 0 and result.stderr == "" and result.stdout == ""  # --quiet wins
    result = run_symdyn("generate", "planar2r", "--target", "c", "--verbose", cwd=tmp_path)
    stages = [line.split(":")[0].strip() for line in result.stderr.splitlines()]
    assert stages == [f"deriving {t}" for t in TERMS] + ["writing c"]
    assert all(line.endswith(" s") for line in result.stderr.splitlines())
    assert "\r" not in result.stderr
    everything = run_symdyn("generate", "planar2r", "--verbose", "--out", "all", cwd=tmp_path)
    listed = everything.stdout.splitlines()[-1]
    assert "manifest.json" in listed and "c/planar2r_dynamics.c" in listed and "(--verbose lists them)" not in listed


def _stderr_on_a_terminal(*args, cwd) -> str:
    master, slave = pty.openpty()
    proc = subprocess.Popen(symdyn_command(*args), cwd=cwd, env=symdyn_env(), stdout=subprocess.DEVNULL, stderr=slave)
    os.close(slave)
    chunks = []
    while True:
        try:
            data = os.read(master, 65536)
        except OSError:  # EIO: the child closed the terminal
            break
        if not data:
            break
        chunks.append(data)
    os.close(master)
    assert proc.wait(timeout=300) == 0
    return b"".join(chunks).decode()


def test_progress_on_a_terminal_names_the_term_and_column(tmp_path):
    shown = _stderr_on_a_terminal("generate", "planar2r", "--target", "c", "--out", "o", cwd=tmp_path)
    assert "deriving inverse_dynamics ... " in shown
    assert "deriving mass_matrix: column 2/2 ... " in shown
    assert "writing c ... " in shown
    assert shown.endswith("\r\x1b[K")  # the progress line is cleared at the end
    assert _stderr_on_a_terminal("generate", "planar2r", "--target", "c", "--out", "o", "--quiet", cwd=tmp_path) == ""


# -- nothing lost or half-written -------------------------------------------------------------

def test_ctrl_c_leaves_the_previous_output_untouched(workdir):
    before = snapshot(workdir)
    proc = subprocess.Popen(symdyn_command("generate", "panda", "--verbose", "--out", "out"), cwd=workdir,
                            env=symdyn_env(), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    first = proc.stderr.readline()  # the first stage is done: the derivation is under way
    assert first.startswith("  deriving inverse_dynamics"), first
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=300)
    assert proc.returncode == 130, err
    assert "Traceback" not in err and err.splitlines()[-1].startswith("symdyn: interrupted")
    assert snapshot(workdir) == before


def _files(n: int) -> dict[str, bytes]:
    return {f"f{i}.txt": f"new {i}\n".encode() for i in range(n)} | {"sub/g.txt": b"new\n"}


def test_write_folder_interrupted_while_writing(workdir, monkeypatch):
    before = snapshot(workdir)
    real = Path.write_bytes
    calls = []

    def write_bytes(self, data):
        calls.append(self)
        if len(calls) == 3:
            raise KeyboardInterrupt
        return real(self, data)

    monkeypatch.setattr(Path, "write_bytes", write_bytes)
    with pytest.raises(KeyboardInterrupt):
        pipeline.write_folder(_files(5), workdir / "out")
    monkeypatch.undo()
    assert snapshot(workdir) == before


def test_write_folder_holds_ctrl_c_back_during_the_swap(workdir, monkeypatch):
    real = os.rename

    def rename(src, dst):
        signal.raise_signal(signal.SIGINT)  # Ctrl-C between the renames that swap the folders
        return real(src, dst)

    monkeypatch.setattr(pipeline.os, "rename", rename)
    with pytest.raises(KeyboardInterrupt):
        pipeline.write_folder(_files(2), workdir / "out")
    monkeypatch.undo()
    # delivered after the swap: the new folder is complete and nothing temporary is left
    assert snapshot(workdir / "out") == {"f0.txt": b"new 0\n", "f1.txt": b"new 1\n", "sub": None, "sub/g.txt": b"new\n"}
    assert not [p for p in workdir.iterdir() if p.name.startswith(".")]


def test_write_folder_failing_rename_restores_the_previous_output(workdir, monkeypatch):
    before = snapshot(workdir)
    real = os.rename

    def rename(src, dst):
        if ".tmp" in str(src):
            raise OSError(28, "No space left on device")
        return real(src, dst)

    monkeypatch.setattr(pipeline.os, "rename", rename)
    with pytest.raises(symdyn.ModelError, match="No space left"):
        pipeline.write_folder(_files(2), workdir / "out")
    monkeypatch.undo()
    assert snapshot(workdir) == before


# -- same input, same bytes ---------------------------------------------------------------------

@pytest.mark.slow
def test_generate_is_byte_identical_across_hash_seeds(tmp_path):
    outputs = []
    for seed in ("1", "4242"):
        folder = tmp_path / f"seed{seed}"
        folder.mkdir()
        for robot in ("planar2r", "puma560"):
            result = run_symdyn("generate", robot, "--out", robot, "--quiet", cwd=folder,
                                env=symdyn_env(PYTHONHASHSEED=seed))
            assert result.returncode == 0, result.stderr
        outputs.append(snapshot(folder))
    assert len(outputs[0]) > 30
    assert outputs[0] == outputs[1]


def test_report_pdf_is_byte_identical(tmp_path):
    pytest.importorskip("symdyn.export.latex")
    import shutil

    if not shutil.which("pdflatex"):
        pytest.skip("pdflatex is not installed")
    pdfs = []
    for seed in ("1", "2"):
        result = run_symdyn("report", "planar2r", "--out", f"r{seed}", "--quiet", cwd=tmp_path,
                            env=symdyn_env(PYTHONHASHSEED=seed))
        assert result.returncode == 0, result.stderr
        pdfs.append(snapshot(tmp_path / f"r{seed}"))
    assert "planar2r_report.pdf" in pdfs[0] and pdfs[0] == pdfs[1]


def test_progress_callback_maps_terms_to_stages_and_columns():
    seen = []

    class Recorder(cli.Progress):
        def __call__(self, stage):
            seen.append(("stage", stage))
            super().__call__(stage)

        def detail(self, text):
            seen.append(("detail", text))

    callback = Recorder(quiet=True).derivation()
    for message in ("inverse_dynamics", "mass_matrix", "mass_matrix (column 1/2)", "mass_matrix (column 2/2)",
                    "friction"):
        callback(message)
    assert seen == [("stage", "deriving inverse_dynamics"), ("stage", "deriving mass_matrix"), ("detail", "column 1/2"),
                    ("detail", "column 2/2"), ("stage", "deriving friction")]


def test_a_folder_symdyn_did_not_write_is_never_replaced(tmp_path):
    """--out pointing at someone's project folder, or at the current folder, is refused."""
    project = tmp_path / "myproject"
    project.mkdir()
    (project / "thesis.tex").write_text("years of work")
    before = snapshot(project)
    result = run_symdyn("generate", "planar2r", "--out", "myproject", "--quiet", cwd=tmp_path)
    assert result.returncode == 2 and "not a symdyn output folder" in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1
    assert snapshot(project) == before
    here = run_symdyn("generate", "planar2r", "--out", ".", "--quiet", cwd=project)
    assert here.returncode == 2 and "current folder" in here.stderr
    assert snapshot(project) == before
    # its own output is replaced, for generate and for report
    for command in (["generate", "planar2r"], ["report", "planar2r", "--no-pdf"]):
        for _ in range(2):
            again = run_symdyn(*command, "--out", "out", "--quiet", cwd=tmp_path)
            assert again.returncode == 0, again.stderr


@pytest.mark.slow
def test_check_reports_a_urdf_pinocchio_cannot_read_as_skipped(tmp_path):
    """urdfdom refuses a revolute joint without <limit>; symdyn reads it: the cross-check is
    skipped with the reason, the self-checks still run, and the status is 0."""
    import re

    from urdf_paths import robot_file

    text = robot_file("ur_description/urdf/ur5_robot.urdf").read_text()
    (tmp_path / "nolimit.urdf").write_text(re.sub(r"<limit[^>]*/>", "", text))
    result = run_symdyn("check", "nolimit.urdf", "--samples", "3", cwd=tmp_path)
    assert result.returncode == 0, result.stdout + result.stderr
    assert "SKIP" in result.stdout and "Pinocchio could not read" in result.stdout
    assert "PASS  M symmetric" in result.stdout and "Traceback" not in result.stderr


def test_show_terms_prints_the_textbook_closed_forms(tmp_path):
    result = run_symdyn("show", "planar2r", "--terms", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert "M11 = l1^2 (m1 + m2) + l2^2 m2 + 2 l1 l2 m2 c2" in result.stdout  # the constant first
    assert "V1 = -2 l1 l2 m2 s2 qd1 qd2 - l1 l2 m2 s2 qd2^2" in result.stdout
    assert "G2 = g l2 m2 c12" in result.stdout and "c12 = cos(q1 + q2)" in result.stdout
    nested = run_symdyn("show", "planar2r", "--terms", "--layout", "nested", cwd=tmp_path)
    assert "M22 = l2**2*m2" in nested.stdout


def test_show_terms_tolerance(tmp_path):
    result = run_symdyn("show", "puma560_mdh", "--terms", "--tolerance", "1%", "--digits", "3", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert "M: 49 of 99 terms kept" in result.stdout
    assert re.search(r"^M11 = 2\.69 \+ 1\.6 c2\^2 .*  \|e\| <= 0\.077$", result.stdout, re.M)  # with the rounding to 3 digits
    refused = run_symdyn("show", "planar2r", "--terms", "--tolerance", "1%", cwd=tmp_path)
    assert refused.returncode == 2 and refused.stdout == ""
    assert refused.stderr.strip() == ("symdyn: error: --tolerance: needs a numeric model, this one has free "
                                      "parameters (l1, l2, m1, m2, g)")
    bad = run_symdyn("show", "puma560", "--terms", "--tolerance", "150%", cwd=tmp_path)
    assert bad.returncode == 2 and "is not between 0 and 100%" in bad.stderr


# -- a newcomer's command line -----------------------------------------------------------------------

def test_the_default_source_is_said_unless_quiet(capsys):
    from symdyn.commands.cli import main

    assert main(["show"]) == 0
    assert "no SOURCE given: using the bundled puma560 (see `symdyn list`)" in capsys.readouterr().err
    assert main(["show", "planar2r"]) == 0
    assert "no SOURCE given" not in capsys.readouterr().err


def test_an_unknown_option_gets_did_you_mean(capsys):
    from symdyn.commands.cli import main

    assert main(["generate", "planar2r", "--taget", "c"]) == 2
    assert capsys.readouterr().err.strip() == "symdyn generate: unrecognized arguments: --taget c; did you mean --target?"


def test_o_is_short_for_out(tmp_path):
    from symdyn.commands.cli import main

    assert main(["generate", "planar2r", "--target", "numpy", "-o", str(tmp_path / "p2"), "--quiet"]) == 0
    assert (tmp_path / "p2" / "planar2r_dynamics.py").exists()


def test_check_compares_with_pinocchio_on_the_angles_symdyn_took_as_exact(tmp_path):
    """A URDF writing pi/2 as 1.5708: with --angle-tolerance symdyn takes it as exact, and `check`
    hands Pinocchio the file with pi/2 written out (on the file as written it would miss by 1e-6);
    --rotation-tolerance moves the robot by 7e-12 only, within check's tolerance of the file."""
    from urdf_fixtures import joint, link, robot_xml

    text = robot_xml(link("base", 1.0, (0.01, 0.01, 0.01, 0, 0, 0)), link("a", 1.0, (0.02, 0.03, 0.025, 0.001, 0, 0), xyz="0.1 0 0"),
                     link("b", 0.5, (0.015, 0.02, 0.012, 0, 0.001, 0), xyz="0 0.1 0.05"),
                     joint("j1", "revolute", "base", "a", xyz="0 0 0.1", axis="0 0 1"),
                     joint("j2", "revolute", "a", "b", xyz="0.2 0 0", rpy="1.5708 0 0", axis="0 0 1"))
    (tmp_path / "arm.urdf").write_text(text)
    for extra in ([], ["--angle-tolerance", "1e-5"], ["--rotation-tolerance", "1e-6"]):
        result = run_symdyn("check", "arm.urdf", "--samples", "3", *extra, cwd=tmp_path)
        assert result.returncode == 0 and "PASS  Pinocchio M" in result.stdout, result.stdout + result.stderr
    shown = run_symdyn("show", "arm.urdf", "--rotation-tolerance", "1e-6", cwd=tmp_path)
    assert shown.returncode == 0 and ("rotations: 2 joint-rotation entries within 6.7e-12 of 0 or +-1 taken as exact "
                                      "(--rotation-tolerance 1e-06)") in shown.stdout, shown.stdout + shown.stderr
    from symdyn.io.urdf import snapped

    assert 'rpy="1.5707963267948966 0 0"' in snapped(text, 1e-5) and snapped(text) == text


def test_a_file_that_cannot_be_read_is_named_with_its_folder(tmp_path):
    result = run_symdyn("generate", "no_such_folder/arm.urdf", cwd=tmp_path)
    assert result.returncode == 2 and result.stderr.strip() == (
        "symdyn: error: no_such_folder/arm.urdf: cannot read: No such file or directory"), result.stderr


def test_identify_without_data_says_what_it_needs_in_its_own_words(tmp_path):
    result = run_symdyn("identify", "puma560", cwd=tmp_path)
    assert result.returncode == 2 and len(result.stderr.strip().splitlines()) == 1, result.stderr
    assert result.stderr.startswith("symdyn identify: --data CSV is required"), result.stderr
