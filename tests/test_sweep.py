"""The sweep: every URDF that example-robot-data ships, through `symdyn generate --target numpy` as
a user runs it (a subprocess, the defaults, at most `TIMEOUT` seconds each).

Each file either generates, and then the generated module matches Pinocchio on the same file (M and
the rigid-body tau to 1e-9 on random states, joints matched by name, every joint off the chain
locked at zero, mimic joints through Pinocchio's mimic model), or is refused with exit status 2 and
one line naming the file. A traceback, an internal error (status 1), more than one line, or a run
longer than `TIMEOUT` fails. Trees (several leaves) are refused by default (the
defaults name no --tip and no --all-joints; tests/test_trees.py covers those). The counts, with the reasons, are printed at the end (`-rA` not needed).

Slow (minutes): `python -m pytest -m sweep`, its own CI step.
"""

from __future__ import annotations

import collections
import json
import re
import subprocess
import time
import warnings

import numpy as np
import pytest

from cli_helpers import run_symdyn
from symdyn.io import read_urdf
from symdyn.model import ModelWarning
from pinocchio_urdf import pinocchio_terms, relative_error, snapped_copy
from urdf_paths import find_robots_dir

pytestmark = [pytest.mark.slow, pytest.mark.sweep]
pytest.importorskip("pinocchio")

TIMEOUT = 120  # seconds per file
TOLERANCE = 1e-9
SAMPLES = 5

ROOT = find_robots_dir()
FILES = sorted(p.relative_to(ROOT).as_posix() for p in ROOT.rglob("*.urdf")) if ROOT else []
OUTCOMES: dict[str, tuple[str, str, float]] = {}  # file -> (generated | refused, why, seconds)


@pytest.fixture(scope="module", autouse=True)
def summary(request):
    """The counts at the end of the run: generated, and refused by reason."""
    yield
    if not OUTCOMES:
        return
    reporter = request.config.pluginmanager.get_plugin("terminalreporter")
    generated = [f for f, (kind, _, _) in OUTCOMES.items() if kind == "generated"]
    reasons = collections.Counter(why for kind, why, _ in OUTCOMES.values() if kind == "refused")
    total = sum(seconds for *_, seconds in OUTCOMES.values())
    lines = [f"sweep of {len(OUTCOMES)} URDF files in {total:.0f} s: {len(generated)} generated and matching Pinocchio, "
             f"{sum(reasons.values())} refused"]
    lines += [f"  refused, {why}: {count}" for why, count in reasons.most_common()]
    lines += [f"  generated: {f} ({OUTCOMES[f][1]}, {OUTCOMES[f][2]:.0f} s)" for f in generated]
    capture = request.config.pluginmanager.getplugin("capturemanager")
    if reporter is not None and capture is not None:
        with capture.global_and_fixture_disabled():  # past the capture of the module's teardown
            reporter.write_line("")
            reporter.write_sep("-", "example-robot-data sweep")
            for line in lines:
                reporter.write_line(line)


def _reason(line: str) -> str:
    """A refusal's kind, for the counts: the problem without the names."""
    problem = line.split(": ")[-1] if "several leaves" not in line else "several leaves"
    for key in ("several leaves", "has no links", "no moving joints", "closed kinematic loop", "not supported",
                "mimic", "inertial"):
        if key in line:
            return key
    return re.sub(r"'[^']*'", "'...'", problem)[:60]


@pytest.mark.skipif(not FILES, reason="example-robot-data is not installed")
@pytest.mark.parametrize("relative", FILES or ["none"])
def test_every_urdf_generates_and_matches_pinocchio_or_is_refused_in_one_line(relative, tmp_path):
    path = ROOT / relative
    start = time.perf_counter()
    try:
        result = run_symdyn("generate", path, "--target", "numpy", "--out", tmp_path / "out", "--quiet",
                            cwd=tmp_path, timeout=TIMEOUT)
    except subprocess.TimeoutExpired:
        pytest.fail(f"{relative}: symdyn generate ran longer than {TIMEOUT} s")
    seconds = time.perf_counter() - start
    lines = result.stderr.splitlines()
    assert "Traceback" not in result.stderr and "internal error" not in result.stderr, result.stderr
    if result.returncode == 2:
        assert len(lines) == 1 and lines[0].startswith(f"symdyn: error: {path.name}"), result.stderr
        OUTCOMES[relative] = ("refused", _reason(lines[0]), seconds)
        return
    assert result.returncode == 0, result.stderr
    assert all(line.startswith("symdyn: warning: ") for line in lines), result.stderr
    (module_file,) = (tmp_path / "out").glob("*_dynamics.py")
    module: dict = {}
    exec(compile(module_file.read_text(), str(module_file), "exec"), module)  # noqa: S102 - generated here
    manifest = json.loads((tmp_path / "out" / "manifest.json").read_text())
    with warnings.catch_warnings():  # the URDF joint names (the module's JOINTS are identifiers)
        warnings.simplefilter("ignore", ModelWarning)
        robot = read_urdf(path)
    chain = [link.joint_name for link in robot.links]
    coordinates = [link.joint_name for link in robot.coordinate_links]
    n = module["DOF"]
    assert n == len(coordinates) == len(module["JOINTS"])
    copy = snapped_copy(path, tmp_path)
    rng = np.random.default_rng(0)
    worst = {"M": 0.0, "tau": 0.0}
    for _ in range(SAMPLES):
        q, qd, qdd = rng.uniform(-1.5, 1.5, (3, n))
        theirs = pinocchio_terms(copy, chain, coordinates, q, qd, qdd, mimic=bool(robot.mimic))
        rigid = module["inverse_dynamics"](q, qd, qdd) - module["friction"](qd)  # Pinocchio's rnea has no friction
        worst["M"] = max(worst["M"], relative_error(module["mass_matrix"](q), theirs["M"]))
        worst["tau"] = max(worst["tau"], relative_error(rigid, theirs["tau"]))
    assert worst["M"] < TOLERANCE and worst["tau"] < TOLERANCE, (relative, worst)
    notes = [f"{n} joints"] + (["warned"] if lines else []) + (["omitted " + ", ".join(manifest["omitted"])] if "omitted" in manifest else [])
    OUTCOMES[relative] = ("generated", ", ".join(notes), seconds)
