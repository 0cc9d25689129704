"""What Jupyter shows (`Robot._repr_html_`, `Dynamics._repr_html_`, `Program._repr_latex_`): formatted by IPython's
own display formatter, as a notebook formats an output cell."""

from __future__ import annotations

import html
import re
from pathlib import Path

import pytest
import sympy as sp

import symdyn

IPython = pytest.importorskip("IPython")


def formatted(obj) -> dict[str, str]:
    """The MIME bundle a notebook cell shows for `obj`."""
    from IPython.core.formatters import DisplayFormatter

    data, _ = DisplayFormatter().format(obj)
    return data


def test_a_term_shows_its_closed_form():
    dynamics = symdyn.derive(symdyn.load("planar2r"))
    latex = formatted(dynamics.M)["text/latex"]
    assert latex == f"$\\displaystyle \\operatorname{{mass\\_matrix}}(q, p) = {sp.latex(dynamics.M.inlined())}$"
    assert "\\cos{\\left(q_{2} \\right)}" in latex
    gravity = formatted(dynamics.G)["text/latex"]  # a vector: a column
    assert gravity == f"$\\displaystyle \\operatorname{{gravity\\_vector}}(q, p) = {sp.latex(dynamics.G.inlined())}$"


def test_a_long_term_shows_its_size_and_why():
    dynamics = symdyn.derive(symdyn.load("puma560"), ["M"])
    latex = formatted(dynamics.M)["text/latex"]
    ops = dynamics.M.operations()
    assert f"6 x 6, a program of {ops['mul']} mul, {ops['add']} add" in latex and "too long to read here" in latex
    assert latex.count("{") == latex.count("}")


def test_a_robot_shows_its_tables_with_the_files_names_escaped(tmp_path):
    from test_targets import hostile_urdf

    path, joints, tips = hostile_urdf(tmp_path)
    text = Path(path).read_text(encoding="utf-8").replace("tip one", "&lt;script&gt;alert(1)&lt;/script&gt;")
    (tmp_path / "scripted.urdf").write_text(text, encoding="utf-8")
    robot = symdyn.load(str(tmp_path / "scripted.urdf"), tips=["<script>alert(1)</script>", tips[1]])
    page = formatted(robot)["text/html"]
    assert "<script>" not in page and "&lt;script&gt;alert(1)&lt;/script&gt;" in page
    rows = re.findall(r"<tr><td>(\d+)</td><td>([^<]*)</td><td>([^<]*)</td><td>(\w+)</td>", page)
    assert [(i, joint, kind) for i, _, joint, kind in rows] == [("1", "joint_0.0", "revolute"),
                                                                ("2", html.escape(joints[1]), "revolute"),
                                                                ("3", html.escape(joints[2]), "revolute")]
    puma = formatted(symdyn.load("puma560"))["text/html"]
    assert puma.count("<tr>") == 1 + 6 and "<td>prismatic</td>" not in puma


def test_a_derivation_shows_its_terms():
    dynamics = symdyn.derive(symdyn.load("planar2r"), ["M", "G"])
    page = formatted(dynamics)["text/html"]
    rows = re.findall(r"<tr><td>(\w+)</td><td>(\w+)</td><td>([\d x]+)</td>", page)
    assert ("M", "mass_matrix", "2 x 2") in rows and ("G", "gravity_vector", "2 x 1") in rows
    assert "text/plain" in formatted(dynamics)  # the repr stays
