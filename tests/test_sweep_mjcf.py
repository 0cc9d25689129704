"""The MJCF sweep: every MJCF file that dm_control and MuJoCo's Python package ship, through
`symdyn generate --target numpy` as a user runs it (a subprocess, the defaults, at most `TIMEOUT`
seconds each).

Each file either generates, and then the generated module matches MuJoCo on the same file
(`MujocoOracle`: M by mj_fullM, G, and tau by mj_inverse less Coulomb friction, to 1e-9 at random
states, joints matched by name), or is refused with exit status 2 and one line naming the file (a
fragment with no moving joints, a mesh MuJoCo cannot find, a file that is not MJCF). A traceback, an
internal error (status 1), more than one line but warnings, or a run longer than `TIMEOUT` fails. A
file refused because several free bodies could float is run again with `--base` on the first of
them, as its message tells the user. Models of at most `EVERY_TARGET_NV` velocities are generated a
second time with the default targets (all of them), and their C is compiled with gcc and clang,
warnings as errors. The counts, with the reasons, are printed at the end.

Slow (minutes): `python -m pytest -m sweep`, its own CI step.
"""

from __future__ import annotations

import json
import re
import subprocess
import time
import warnings
from pathlib import Path

import numpy as np
import pytest

import symdyn
from symdyn.check.checks import configurations
from symdyn.model.robot import ModelWarning

from cli_helpers import run_symdyn
from codegen_helpers import COMPILERS, STRICT
from sweep_helpers import Outcomes, outcome_lines, write_report

pytestmark = [pytest.mark.slow, pytest.mark.sweep]
mujoco = pytest.importorskip("mujoco")
from symdyn.check.oracles import MujocoOracle  # noqa: E402

TIMEOUT = 300  # seconds per file (dm_control's rodent, nv 108, takes about 150)
TOLERANCE = 1e-9
SAMPLES = 2
EVERY_TARGET_NV = 30  # models up to this size also run through every default target
FREE_BODIES = re.compile(r"\d+ free bodies \(([^,)]+)")


def package_folder(name: str) -> Path | None:
    try:
        module = __import__(name)
    except ImportError:
        return None
    return Path(module.__file__).parent


ROOTS = {name: folder for name in ("dm_control", "mujoco") if (folder := package_folder(name))}
FILES = sorted(f"{name}/{p.relative_to(folder).as_posix()}" for name, folder in ROOTS.items()
               for p in folder.rglob("*.xml"))
OUTCOMES: Outcomes = {}


@pytest.fixture(scope="module", autouse=True)
def summary(request):
    """The counts at the end of the run: generated, and refused by reason."""
    yield
    if not OUTCOMES:
        return
    lines = outcome_lines(OUTCOMES, "MJCF", "MuJoCo")
    lines += [f"  refused: {f} ({why})" for f, (kind, why, _) in sorted(OUTCOMES.items()) if kind == "refused"]
    write_report(request, "MJCF sweep (dm_control, mujoco)", lines)

def _reason(line: str) -> str:
    """A refusal's kind, for the counts: the problem without the names."""
    problem = line.removeprefix("symdyn: error: ").partition(": ")[2]
    for key in ("no moving joints", "not an MJCF file", "free bodies"):
        if key in problem:
            return key
    if problem.startswith("<include"):
        return "an include names no file"
    if problem.startswith("MuJoCo refuses it: "):
        return "MuJoCo refuses it: " + re.sub(r"'[^']*'", "'...'", problem.removeprefix("MuJoCo refuses it: "))[:50]
    return re.sub(r"'[^']*'", "'...'", problem)[:60]


def generate(path: Path, options: list[str], out: Path,
             targets: str | None = "numpy") -> tuple[subprocess.CompletedProcess, list[str]]:
    """`symdyn generate PATH OPTIONS` (`targets`, None: the defaults) checked for its exit: 0 with
    warnings at most, or 2 with one line naming the file."""
    chosen = ["--target", targets] if targets else []
    try:
        result = run_symdyn("generate", path, *options, *chosen, "--out", out, "--quiet",
                            cwd=out.parent, timeout=TIMEOUT)
    except subprocess.TimeoutExpired:
        pytest.fail(f"{path.name}: symdyn generate {' '.join(options)} ran longer than {TIMEOUT} s")
    assert "Traceback" not in result.stderr and "internal error" not in result.stderr, result.stderr
    lines = result.stderr.splitlines()
    if result.returncode == 2:
        assert len(lines) == 1 and lines[0].startswith(f"symdyn: error: {path.name}"), result.stderr
    else:
        assert result.returncode == 0, result.stderr
        assert all(line.startswith("symdyn: warning: ") for line in lines), result.stderr
    return result, lines


def relative_error(ours, theirs) -> float:
    return float(np.max(np.abs(np.asarray(ours) - theirs), initial=0.0) / max(1.0, float(np.max(np.abs(theirs), initial=0.0))))


@pytest.mark.skipif(not FILES, reason="neither dm_control nor mujoco is installed")
@pytest.mark.parametrize("relative", FILES or ["none"])
def test_every_mjcf_file_generates_and_matches_mujoco_or_is_refused_in_one_line(relative, tmp_path):
    package, _, inside = relative.partition("/")
    path = ROOTS[package] / inside
    start = time.perf_counter()
    options: list[str] = []
    result, lines = generate(path, options, tmp_path / "out")
    if result.returncode == 2 and (free := FREE_BODIES.search(lines[0])):
        options = ["--base", free.group(1)]
        result, lines = generate(path, options, tmp_path / "out")
    seconds = time.perf_counter() - start
    if result.returncode == 2:
        OUTCOMES[relative] = ("refused", _reason(lines[0]), seconds)
        return
    (module_file,) = (tmp_path / "out").glob("*_dynamics.py")
    module: dict = {}
    exec(compile(module_file.read_text(), str(module_file), "exec"), module)  # noqa: S102 - generated here
    manifest = json.loads((tmp_path / "out" / "manifest.json").read_text())
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ModelWarning)
        robot = symdyn.load(str(path), base=options[1] if options else None)
    assert module["DOF"] == robot.nv
    oracle = MujocoOracle(path, robot)
    worst: dict[str, float] = {}
    for q, qd, qdd in zip(*configurations(robot, SAMPLES, np.random.default_rng(0))):
        theirs = oracle.terms(q, qd, qdd)
        ours = {"tau": module["inverse_dynamics"](q, qd, qdd) - oracle.coulomb(qd)}  # a constraint in MuJoCo
        if "mass_matrix" in module:
            ours["M"] = module["mass_matrix"](q)
        if "gravity_vector" in module:
            ours["G"] = module["gravity_vector"](q)
        for key, value in ours.items():
            worst[key] = max(worst.get(key, 0.0), relative_error(value, theirs[key]))
    assert "tau" in worst and max(worst.values()) < TOLERANCE, (relative, worst)
    targets = []
    if robot.nv <= EVERY_TARGET_NV:  # and every other target: it writes, its C compiles with warnings as errors
        every, _ = generate(path, options, tmp_path / "every", targets=None)
        assert every.returncode == 0, every.stderr
        (source,) = (tmp_path / "every" / "c").glob("*_dynamics.c")
        for cc in COMPILERS:
            run = subprocess.run([cc, *STRICT, "-O0", "-c", str(source), "-o", str(tmp_path / f"{cc}.o")],
                                 capture_output=True, text=True, check=False)
            assert run.returncode == 0 and not run.stderr, run.stderr
        targets = ["every target"]
    notes = [f"nv {robot.nv}"] + options + (["warned"] if lines else []) + \
        (["omitted " + ", ".join(manifest["omitted"])] if "omitted" in manifest else []) + \
        targets + [f"largest error {' '.join(f'{key} {value:.0e}' for key, value in sorted(worst.items()))}"]
    OUTCOMES[relative] = ("generated", ", ".join(notes), seconds)
