"""generated/ holds exactly what the pipeline produces today, byte for byte."""

from __future__ import annotations

import difflib
import json

import pytest

from codegen_helpers import dearer
from symdyn.export.pipeline import bundled_files, generated_dir
from symdyn.robots import NAMES

SLOW = ("panda", "dual_puma560", "solo12", "ur5", "stanford", "puma560_mdh", "puma560")  # the default run keeps planar2r and mr3link
FAST = [n for n in NAMES if n not in SLOW]


def _compare(name: str) -> None:
    folder = generated_dir() / name
    expected = bundled_files(name)
    on_disk = {p.relative_to(folder).as_posix(): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()} if folder.is_dir() else {}
    hint = "regenerate with: python -m symdyn.export.pipeline"
    if "manifest.json" in on_disk:
        recorded = json.loads(on_disk["manifest.json"])
        installed = json.loads(expected["manifest.json"])
        for tool in ("sympy", "casadi"):
            if recorded.get(tool) != installed.get(tool):
                pytest.skip(f"generated/{name} was made with {tool} {recorded.get(tool)}, this is {installed.get(tool)}: "
                            "printers and serialization may differ between versions; " + hint)
    assert sorted(on_disk) == sorted(expected), f"generated/{name} has files {sorted(on_disk)}, expected {sorted(expected)}; {hint}"
    for file_name, content in expected.items():
        if on_disk[file_name] != content:
            try:
                diff = "".join(difflib.unified_diff(on_disk[file_name].decode().splitlines(True), content.decode().splitlines(True),
                                                    f"generated/{name}/{file_name}", "regenerated", n=1))
            except UnicodeDecodeError:
                diff = "(binary file differs)"
            pytest.fail(f"generated/{name}/{file_name} is stale; {hint}\n{diff[:4000]}")


@pytest.mark.parametrize("name", FAST)
def test_generated_files_are_up_to_date(name):
    _compare(name)


@pytest.mark.slow
@pytest.mark.parametrize("name", SLOW)
def test_generated_slow_robots_are_up_to_date(name):
    _compare(name)


def test_ci_pins_the_versions_generated_was_made_with():
    """CI installs the SymPy and CasADi that wrote generated/, so the comparison above runs there
    (it pins the frameworks of the JAX and PyTorch tests too)."""
    pins = dict(line.split("==") for line in (generated_dir().parent / ".ci" / "constraints.txt").read_text().split()
                if "==" in line)
    recorded = json.loads((generated_dir() / "puma560" / "manifest.json").read_text())
    assert {k: pins.get(k) for k in ("sympy", "casadi")} == {"sympy": recorded["sympy"], "casadi": recorded["casadi"]}


CEILING = generated_dir().parent / "tests" / "data" / "operations.json"  # the counts before the program IR


@pytest.mark.parametrize("name", NAMES)
def test_operation_counts_never_exceed_the_recorded_ceiling(name):
    """Every function of every bundled robot costs at most the operations recorded in
    tests/data/operations.json (mul + add, and function calls, each): a rewrite of the programs may
    make generated/ cheaper, never dearer. The manifests are checked against the pipeline above."""
    ceiling = json.loads(CEILING.read_text())[name]
    counts = json.loads((generated_dir() / name / "manifest.json").read_text())["operations"]
    assert set(ceiling) <= set(counts), f"{name}: functions gone: {sorted(set(ceiling) - set(counts))}"
    found = dearer(counts, ceiling)
    assert not found, f"{name}: " + "; ".join(found)


def test_the_regeneration_command_writes_a_folder_of_its_own(tmp_path):
    """`python -m symdyn.export.pipeline DIR ROBOT` writes DIR/ROBOT/ as generated/ holds it; an
    unknown robot is one line and exit status 2, nothing written."""
    import subprocess
    import sys

    from cli_helpers import symdyn_env

    command = [sys.executable, "-m", "symdyn.export.pipeline"]
    done = subprocess.run([*command, str(tmp_path / "out"), "planar2r"], cwd=tmp_path, env=symdyn_env(),
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    folder = generated_dir() / "planar2r"
    written = tmp_path / "out" / "planar2r"
    assert {p.relative_to(written).as_posix(): p.read_bytes() for p in written.rglob("*") if p.is_file()} == \
        {p.relative_to(folder).as_posix(): p.read_bytes() for p in folder.rglob("*") if p.is_file()}
    bad = subprocess.run([*command, str(tmp_path / "bad"), "nosuch"], cwd=tmp_path, env=symdyn_env(),
                         capture_output=True, text=True, timeout=600)
    assert bad.returncode == 2 and len(bad.stderr.splitlines()) == 1 and "'nosuch'" in bad.stderr, bad.stderr
    assert not (tmp_path / "bad").exists()
