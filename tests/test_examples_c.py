"""The C examples under examples/ compile warning-free against the checked-in generated/ files and
run to success (the Cartesian impedance controller settles where its stiffness says)."""

from __future__ import annotations

import subprocess
from pathlib import Path

import pytest

from codegen_helpers import COMPILERS, STRICT

ROOT = Path(__file__).resolve().parent.parent
EXAMPLE = ROOT / "examples" / "cartesian_impedance.c"

pytestmark = pytest.mark.skipif(not COMPILERS, reason="no C compiler")


def test_cartesian_impedance_holds_the_pose_against_the_push(tmp_path):
    generated = ROOT / "generated" / "ur5" / "c"
    exe = tmp_path / "cartesian_impedance"
    build = subprocess.run([COMPILERS[0], *STRICT, "-O2", "-I", str(generated), str(EXAMPLE), str(generated / "ur5_dynamics.c"),
                            "-o", str(exe), "-lm"], capture_output=True, text=True)
    assert build.returncode == 0 and build.stderr == "", build.stderr
    run = subprocess.run([str(exe)], capture_output=True, text=True, timeout=60)
    assert run.returncode == 0, run.stdout + run.stderr
    assert "tool deflected by 10.45 mm" in run.stdout


def test_the_example_says_how_to_build_it():
    text = EXAMPLE.read_text()
    assert "gcc -std=c99 -O2 -Igenerated/ur5/c examples/cartesian_impedance.c generated/ur5/c/ur5_dynamics.c -lm" in text
