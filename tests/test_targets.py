"""The target registry (`symdyn.export.targets`) and the command modules (`symdyn.commands`)."""

from __future__ import annotations

import subprocess
import sys

import pytest

import symdyn
from cli_helpers import symdyn_env
from symdyn.commands import cli
from symdyn import commands
from symdyn.export import pipeline
from symdyn.export import targets
from symdyn.export.templating import template_dir


def test_registry_order_is_the_pipeline_s():
    assert tuple(targets.TARGETS) == pipeline.TARGETS == ("c", "numpy", "casadi", "latex", "cpp", "matlab", "jax", "torch")
    for name, target in targets.TARGETS.items():
        assert target.name == name and target.description
        assert (template_dir() / target.template_folder).is_dir()


def test_export_is_the_exporter_module_s():
    from symdyn.export import c

    assert targets.target("c").export is c.export


def test_unknown_target():
    with pytest.raises(symdyn.ModelError) as raised:
        targets.target("fortran")
    assert str(raised.value) == ("--target: unknown target 'fortran'; choose from c, numpy, casadi, latex, cpp, matlab, jax, torch "
                                 "(or --templates DIR with DIR/fortran/)")
    with pytest.raises(symdyn.ModelError, match="unknown target 'fortran'"):
        pipeline.generate_files(symdyn.derive(symdyn.load("planar2r")), ["c", "fortran"])


def test_the_registry_and_the_parser_import_no_exporter():
    code = ("import sys, symdyn.export.targets, symdyn.commands.cli; symdyn.commands.cli.build_parser(); "
            "print(*sorted(m for m in sys.modules if m.split('.')[0] == 'casadi' or m.startswith('symdyn.export.')))")
    out = subprocess.run([sys.executable, "-c", code], env=symdyn_env(), capture_output=True, text=True, check=True)
    loaded = set(out.stdout.split())
    assert "casadi" not in loaded and not loaded & {t.module for t in targets.TARGETS.values()}


def test_every_command_module_is_on_the_command_line():
    modules = commands.modules()
    assert [m.NAME for m in modules] == ["generate", "list", "show", "report", "check", "simulate", "templates", "identify"]
    parser = cli.build_parser()
    required = {"identify": ["--data", "samples.csv"]}  # the options a command cannot do without
    for module in modules:
        assert parser.parse_args([module.NAME, *required.get(module.NAME, [])]).run is module.run


# -- the model file's names, verbatim and inert, in every target --------------------------------------

INJECTED = 'x"""\nraise SystemExit("injected")\n"""'  # a name that would end a docstring and run code


def hostile_urdf(folder) -> tuple[str, list[str], list[str]]:
    """A URDF whose joint and link names break strings, docstrings and comments of every language,
    with a dotted name as the Allegro hand's (`joint_0.0`); (path, joint names, tip names)."""
    from xml.sax.saxutils import quoteattr

    inertial = ('<inertial><mass value="1"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" '
                'iyz="0"/></inertial>')
    limit = '<limit lower="-1" upper="1" effort="1" velocity="1"/>'
    joints = ["joint_0.0", 'j "*/ \\' + INJECTED, "é ??= %\n*/"]
    links = ["link " + INJECTED + " */", "tip one", "tip\\ */ two"]

    def attr(text):
        return quoteattr(text, {"\n": "&#10;"})

    text = (f'<robot name="hostile"><link name="base"/>'
            f"<link name={attr(links[0])}>{inertial}</link><link name={attr(links[1])}>{inertial}</link>"
            f"<link name={attr(links[2])}>{inertial}</link>"
            f'<joint name={attr(joints[0])} type="revolute"><parent link="base"/><child link={attr(links[0])}/>'
            f'<axis xyz="0 0 1"/>{limit}</joint>'
            f'<joint name={attr(joints[1])} type="revolute"><parent link={attr(links[0])}/><child link={attr(links[1])}/>'
            f'<origin xyz="1 0 0"/><axis xyz="0 1 0"/>{limit}</joint>'
            f'<joint name={attr(joints[2])} type="revolute"><parent link={attr(links[0])}/><child link={attr(links[2])}/>'
            f'<origin xyz="0 1 0"/><axis xyz="1 0 0"/>{limit}</joint></robot>')
    path = folder / "hostile.urdf"
    path.write_text(text, encoding="utf-8")
    return str(path), joints, links[1:]


def test_the_model_files_names_stand_verbatim_and_inert_in_every_target(tmp_path):
    """`JOINTS` and `TIPS` (NumPy, JAX, PyTorch, CasADi), `<PREFIX>_JOINT_NAMES` and `_TIP_NAMES` (C),
    `joint_names` and `tip_names` (C++), the MATLAB help and the manifest hold the file's names
    verbatim (escaped literals, one-line comments): every Python file imports without running the
    injected code, the C and C++ compile with warnings as errors."""
    import ast
    import json
    import runpy

    from cli_helpers import run_symdyn
    from codegen_helpers import COMPILERS, CXX_COMPILERS, CXX_STRICT, STRICT, eigen_include

    path, joints, tips = hostile_urdf(tmp_path)
    robot = symdyn.load(path, tips=tips)
    assert robot.joint_names == tuple(joints) and robot.tip_names == tuple(tips)
    result = run_symdyn("generate", path, "--tip", tips[0], "--tip", tips[1], "--out", tmp_path / "out", "--quiet",
                        cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    out = tmp_path / "out"
    assert json.loads((out / "manifest.json").read_text())["joints"] == joints
    for file in out.rglob("*.py"):
        tree = ast.parse(file.read_text())
        values = {t.id: node.value for node in tree.body if isinstance(node, ast.Assign) for t in node.targets
                  if isinstance(t, ast.Name)}
        assert ast.literal_eval(values["JOINTS"]) == tuple(joints), file.name
        assert ast.literal_eval(values["TIPS"]) == tuple(tips), file.name
    namespace = runpy.run_path(str(out / "numpy" / "hostile_dynamics.py"))  # SystemExit("injected") if the name ran
    assert namespace["JOINTS"] == tuple(joints)
    for file in out.rglob("*.m"):
        assert all(line.startswith("%") for line in file.read_text().splitlines() if "injected" in line), file.name
    for cc in COMPILERS:
        for source in out.rglob("*.c"):
            run = subprocess.run([cc, *STRICT, "-c", str(source), "-o", str(tmp_path / f"{source.stem}_{cc}.o")],
                                 capture_output=True, text=True, check=False)
            assert run.returncode == 0 and not run.stderr, run.stderr
    if CXX_COMPILERS and eigen_include():
        run = subprocess.run([CXX_COMPILERS[0], *CXX_STRICT, f"-I{eigen_include()}", "-fsyntax-only", "-x", "c++",
                              str(out / "cpp" / "hostile_dynamics.hpp")], capture_output=True, text=True, check=False)
        assert run.returncode == 0 and not run.stderr, run.stderr
