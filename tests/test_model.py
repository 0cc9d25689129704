"""The model's parts: joint models, inertia helpers, named frames, parameter metadata, module layout."""

from __future__ import annotations

import ast
import pathlib

import numpy as np
import pytest
import sympy as sp

import symdyn
from symdyn.model import joints, parameters
from symdyn.model.builders import symbolic_lengths
from symdyn.export.latex import latex_name
from symdyn.export.manifest import canonical_text, model_hash
from symdyn.model.inertia import add_moved, parallel_axis
from symdyn.algorithms.kinematics import JointTransforms
from symdyn.model.robot import Frame, Link, ModelError, Robot

from conftest import random_chain


def test_joint_models_carry_what_differs_between_joint_types():
    Z = sp.Matrix([0, 0, 1])
    revolute, prismatic = joints.model("revolute"), joints.model("prismatic")
    assert (revolute.nq, revolute.nv, prismatic.nq, prismatic.nv) == (1, 1, 1, 1)
    joint = {kind: JointTransforms(Robot("r", (Link("l", -1, kind),)), [0]).joint(0) for kind in ("revolute", "prismatic")}
    assert revolute.subspace(joint["revolute"]) == (Z, sp.zeros(3, 1))
    assert prismatic.subspace(joint["prismatic"]) == (sp.zeros(3, 1), Z)
    n, f = sp.Matrix(sp.symbols("n1:4")), sp.Matrix(sp.symbols("f1:4"))
    assert revolute.project(joint["revolute"], n, f) == n[2] and prismatic.project(joint["prismatic"], n, f) == f[2]
    c = sp.Matrix(sp.symbols("cx cy cz"))
    assert revolute.screw(joint["revolute"], c) == sp.Matrix.vstack(Z, Z.cross(c))
    assert prismatic.screw(joint["prismatic"], c) == sp.Matrix.vstack(sp.zeros(3, 1), Z)
    assert revolute.regroupable and not prismatic.regroupable
    assert (revolute.dh_variable, prismatic.dh_variable) == ("theta", "d")
    assert Link("l", -1, "prismatic").joint_model is prismatic
    with pytest.raises(ModelError, match=r"unknown joint type 'screw' \(expected one of revolute, prismatic, helical"):
        Link("l", -1, "screw")


def test_joint_motion_places_the_frames_as_the_origin_and_rotation_maps_do():
    robot = random_chain(5, 4, "dh", (2,))
    q = np.random.default_rng(1).normal(size=robot.dof)
    kin = JointTransforms(robot, list(q))
    for i in range(robot.dof):
        T = sp.Matrix(robot.links[i].X_tree) * kin.joint_motion(i)
        assert np.allclose(np.array(T[:3, 3], float), np.array(kin.origin(i), float))
        assert np.allclose(np.array(T[:3, :3], float), np.array(robot.links[i].X_tree[:3, :3] * kin.joint_rotation(i), float))


def test_one_parallel_axis_theorem():
    m, c, I = sp.Integer(2), sp.Matrix([1, 2, 3]), sp.diag(1, 2, 3)
    J = parallel_axis(m, c, I)
    assert J == I + 2 * (14 * sp.eye(3) - c * c.T)
    assert parallel_axis(-m, c, J) == I  # and back to the centre of mass
    # a body about its centre of mass, moved by p: the same as the centre of mass moved by p
    p = sp.Matrix([0, 1, -1])
    total = add_moved((sp.Integer(0), sp.zeros(3, 1), sp.zeros(3, 3)), m, m * c, J, p)
    assert total[0] == m and total[1] == m * (c + p) and total[2] == parallel_axis(m, c + p, I)


def test_named_frames_keep_the_model_hash_while_empty():
    robot = symdyn.load("puma560")
    assert robot.frames == () and "frames" not in canonical_text(robot)
    assert robot.frame("tool") == Frame("tool", robot.dof - 1, robot.tool)
    camera = robot.with_frame("camera", "link3", sp.Matrix(sp.eye(4)))
    assert camera.frame("camera").link == 2 and camera.tool == robot.tool
    assert model_hash(camera) != model_hash(robot) and "frames[0].name='camera'" in canonical_text(camera)
    assert [f.name for f in camera.named_frames] == ["tool", "camera"]
    with pytest.raises(KeyError, match="no frame 'flange'"):
        robot.frame("flange")
    with pytest.raises(ModelError, match="taken by the tool frame"):
        robot.with_frame("tool", 0)
    with pytest.raises(ModelError, match="link index 9"):
        robot.with_frame("far", 9)


def test_frames_follow_symbolic_lengths_and_substitution():
    robot = symdyn.load("puma560").with_frame("wrist", 5, sp.eye(4))
    symbolic = symbolic_lengths(robot)
    values = {"a2": 0.4318, "a3": 0.0203, "d3": 0.15005, "d4": 0.4318}
    back = symbolic.substitute(values)
    assert np.allclose(np.array((back.frame("wrist").pose - robot.frame("wrist").pose).evalf(), float), 0)
    assert np.allclose(np.array((back.tool - robot.tool).evalf(), float), 0)


def test_parameter_symbols_carry_metadata_and_stay_plain_symbols():
    robot = symdyn.load("planar2r")
    symbolic = robot.with_symbolic_inertia(friction=True, rotor=True, about="origin")
    for s in symbolic.parameters():
        assert s == sp.Symbol(s.name, real=True)
    XX, XY, XZ, YY, YZ, ZZ, MX, MY, MZ, m = parameters.standard_parameter_symbols(0)
    assert [s.name for s in (XX, XY, ZZ, MX, MZ, m)] == ["XX1", "XY1", "ZZ1", "MX1", "MZ1", "m1"]
    assert parameters.metadata(MY).kind == parameters.FIRST_MOMENT and parameters.metadata(MY).component == "y"
    assert parameters.metadata(XZ) == parameters.Parameter(XZ, parameters.INERTIA_ORIGIN, 0, "xz", "\\mathrm{XZ}_{1}")
    assert [s.name for s in parameters.drive_parameter_symbols(1)] == ["Ia2", "Fv2", "Fc2", "Fo2"]
    assert latex_name("Fv2")[0] == "F_{v,2}" and latex_name("Ia2")[0] == "I_{a,2}"
    assert parameters.metadata(sp.Symbol("fv1", real=True)).kind == parameters.VISCOUS
    assert parameters.metadata("Jm2").link == 1 and parameters.metadata("q1") is None


def test_metadata_names_print_as_the_name_patterns_did():
    """The printed names (and their estimated widths) of metadata symbols are those the name
    patterns give: the LaTeX of existing models does not change."""
    robot = symdyn.load("puma560").with_symbolic_inertia(friction=True, rotor=True, about="com")
    symbols = set(robot.parameters()) | set(robot.with_symbolic_inertia(about="origin").parameters())
    symbols |= set(symbolic_lengths(symdyn.load("puma560")).parameters()) | set(symbolic_lengths(symdyn.load("mr3link")).parameters())
    assert len(symbols) > 100
    for s in symbols:
        meta = parameters._TABLE.pop(s)  # the same name without metadata
        try:
            fallback = latex_name(s.name)
        finally:
            parameters._TABLE[s] = meta
        assert latex_name(s.name) == fallback, s


def test_the_modules_import_no_cycle():
    """No module imports one that imports it back (the model is data: it imports no builder)."""
    root = pathlib.Path(symdyn.__file__).parent
    modules = {".".join(p.relative_to(root.parent).with_suffix("").parts).removesuffix(".__init__"): p for p in root.rglob("*.py")}
    graph = {}
    for name, path in modules.items():
        tree = ast.parse(path.read_text())
        guarded = {id(n) for node in ast.walk(tree) if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.dump(node.test)
                   for b in node.body for n in ast.walk(b)}
        package = name if path.name == "__init__.py" else name.rpartition(".")[0]
        deps = set()
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom) and id(node) not in guarded and node.level:
                base = ".".join(package.split(".")[: len(package.split(".")) - node.level + 1] + ([node.module] if node.module else []))
                deps |= {f"{base}.{a.name}" if f"{base}.{a.name}" in modules else base for a in node.names}
        graph[name] = {d for d in deps if d in modules and d != name and not name.startswith(d + ".")}

    def reaches(start, goal, seen):
        return any(d == goal or (d not in seen and not seen.add(d) and reaches(d, goal, seen)) for d in graph[start])

    assert [name for name in sorted(graph) if reaches(name, name, set())] == []
    below = set()
    reaches("symdyn.model.robot", None, below)  # everything the description imports, transitively
    assert below <= {"symdyn.model.joints", "symdyn.model.parameters", "symdyn.model.inertia", "symdyn.model.spatial", "symdyn.programs.program",
                     "symdyn.programs.matrix", "symdyn.programs.ir", "symdyn.model.caching"}, below
    assert not hasattr(symdyn.model.robot, "_symbolic_lengths")  # no hook that the builders install
