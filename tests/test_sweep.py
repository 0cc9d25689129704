"""The sweep: every URDF that example-robot-data ships, through `symdyn generate --target numpy` as
a user runs it (a subprocess, the defaults, at most `TIMEOUT` seconds each).

Each file either generates, and then the generated module matches Pinocchio on the same file (M and
the rigid-body tau to 1e-9 on random states, joints matched by name, every joint off the chain
locked at zero, mimic joints through Pinocchio's mimic model), or is refused with exit status 2 and
one line naming the file. A traceback, an internal error (status 1), more than one line, or a run
longer than `TIMEOUT` fails. Trees (several leaves) are refused by default (the
defaults name no --tip and no --all-joints).

Each tree (a file with several terminal moving joints) is run a second time as a tree:
`--all-joints --allow-nonphysical`, and `--floating` unless its description is a hand or an arm
bolted down (`FIXED_BASE`): legged robots, humanoids, mobile bases and drones float. It matches
Pinocchio's model of the file (a free-flyer root for floating ones, mimic joints through its mimic
model, also on a floating base: `FLOATING_MIMIC`, which must generate) in M, nle - g, g, rnea and
aba (M^-1 (tau - nle) with mimic joints, which Pinocchio's aba refuses; not at all where that M is
singular, romeo's) to 1e-9 at random states, joints matched by name, or is refused in one line as
above. Where Pinocchio cannot build its mimic model (romeo, talos_full_v2: "The parent joint of
the mimic joint is not in the kinematic tree") the oracle is its model with every joint free at
q_links = G q + b, its terms carried by G (`Robot.mimic_map`). Every tree, the humanoids included
(talos_full_v2, nv 38), is derived with the default terms and its generated M, V and qdd are
compared as they are. The counts, with the reasons, and a table of the trees (nv, derivation
seconds, largest error) are printed at the end (`-rA` not needed).

Slow (minutes): `python -m pytest -m sweep`, its own CI step.
"""

from __future__ import annotations

import json
import os
import re
import subprocess
import time
import warnings
from pathlib import Path

import numpy as np
import pytest

from cli_helpers import run_symdyn
from sweep_helpers import outcome_lines, write_report
from codegen_helpers import dearer
from symdyn.io import read_urdf
from symdyn.model.robot import ModelWarning
from pinocchio_urdf import pinocchio_terms, relative_error, snapped_copy
from urdf_paths import find_robots_dir

pytestmark = [pytest.mark.slow, pytest.mark.sweep]
pytest.importorskip("pinocchio")

TIMEOUT = 120  # seconds per file
TOLERANCE = 1e-9
SAMPLES = 5
TREE_SAMPLES = 2
FIXED_BASE = ("allegro_hand_description/", "baxter_description/", "panda_description/")  # hands, arms bolted down
# trees with mimic joints on a floating base: refused until the mimic map acted on the velocities
# (nv) and on q with the free-flyer's seven untouched; they must now generate and match
FLOATING_MIMIC = ("pr2_description/urdf/pr2.urdf", "romeo_description/urdf/romeo.urdf",
                  "talos_data/robots/talos_full_v2.urdf", "talos_data/robots/talos_full_v2_box.urdf",
                  "tiago_pro_description/robots/tiago_pro.urdf")

ROOT = find_robots_dir()
FILES = sorted(p.relative_to(ROOT).as_posix() for p in ROOT.rglob("*.urdf")) if ROOT else []
OUTCOMES: dict[str, tuple[str, str, float]] = {}  # file -> (generated | refused, why, seconds)
TREES: dict[str, str] = {}  # file -> its row in the table of trees
STAGE = re.compile(r"  (deriving|writing) [\w ]+: [0-9.]+ s\Z")
# the operation counts of every generated function before the program IR: a ceiling (mul + add, and
# fn, each); SYMDYN_RECORD_OPERATIONS=1 writes the counts of this run there instead of comparing
CEILING = Path(__file__).parent / "data" / "sweep_operations.json"
RECORD = bool(os.environ.get("SYMDYN_RECORD_OPERATIONS"))
RECORDED: dict[str, dict] = {}


def check_operations(key: str, manifest: dict) -> None:
    """The run's counts against the ceiling (or recorded, with SYMDYN_RECORD_OPERATIONS)."""
    counts = manifest["operations"]
    if RECORD:
        RECORDED[key] = counts
        return
    ceiling = json.loads(CEILING.read_text()).get(key, {}) if CEILING.exists() else {}
    found = dearer(counts, ceiling)
    assert not found, f"{key}: dearer than recorded in {CEILING.name}: " + "; ".join(found)


def moving_joints(path) -> tuple[int, int]:
    """(moving joints, terminal moving joints: those with no moving joint below) of a URDF file, read
    with the standard library (the selection of the trees, before symdyn reads the file)."""
    import xml.etree.ElementTree as ET

    joints = ET.parse(path).getroot().findall("joint")
    below: dict[str, list] = {}
    for j in joints:
        below.setdefault(j.find("parent").get("link"), []).append(j)
    moving = [j for j in joints if j.get("type") in ("revolute", "continuous", "prismatic")]

    def moves_below(link: str) -> bool:
        return any(j.get("type") in ("revolute", "continuous", "prismatic") or moves_below(j.find("child").get("link"))
                   for j in below.get(link, []))

    return len(moving), sum(not moves_below(j.find("child").get("link")) for j in moving)


TREE_FILES = [f for f in FILES if moving_joints(ROOT / f)[1] > 1]


@pytest.fixture(scope="module", autouse=True)
def summary(request):
    """The counts at the end of the run: generated, and refused by reason."""
    yield
    if RECORD and RECORDED:
        old = json.loads(CEILING.read_text()) if CEILING.exists() else {}
        CEILING.write_text(json.dumps({**old, **RECORDED}, indent=1, sort_keys=True) + "\n")
    if not OUTCOMES and not TREES:
        return
    lines = outcome_lines(OUTCOMES, "URDF", "Pinocchio")
    if TREES:
        lines += [f"trees ({len(TREES)} files; --all-joints --allow-nonphysical, floating unless a hand or a "
                  "fixed arm): file | options | nv | derived in | largest relative error (M, V, G, tau, qdd)"]
        lines += [f"  {f} | {TREES[f]}" for f in sorted(TREES)]
    write_report(request, "example-robot-data sweep", lines)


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
    check_operations(relative, manifest)


def pinocchio_state(model, names, floating, q, v):
    """Pinocchio's (q, v) of symdyn's (q, v) (sizes robot.nq, robot.nv), the joints matched by name
    (`names`: symdyn's coordinates; a continuous joint stores (cos q, sin q), the free-flyer its
    seven numbers as symdyn does), and P with v_pinocchio = P v."""
    q_out, P = np.zeros(model.nq), np.zeros((model.nv, len(v)))
    i = k = 0
    for name in names:
        joint = model.joints[model.getJointId(name)]
        if floating and k == 0:
            q_out[joint.idx_q:joint.idx_q + 7], size_q, size_v = q[:7], 7, 6
        else:
            q_out[joint.idx_q:joint.idx_q + joint.nq] = [q[i]] if joint.nq == 1 else [np.cos(q[i]), np.sin(q[i])]
            size_q, size_v = 1, 1
        assert joint.nv == size_v, (name, joint.shortname())
        P[joint.idx_v:joint.idx_v + size_v, k:k + size_v] = np.eye(size_v)
        i, k = i + size_q, k + size_v
    assert i == len(q) and k == len(v) == model.nv
    return q_out, P


@pytest.mark.skipif(not TREE_FILES, reason="example-robot-data is not installed")
@pytest.mark.parametrize("relative", TREE_FILES or ["none"])
def test_every_tree_runs_as_a_tree_and_matches_pinocchio_or_is_refused_in_one_line(relative, tmp_path):
    import pinocchio as pin

    path = ROOT / relative
    floating = not relative.startswith(FIXED_BASE)
    options = ["--all-joints", "--allow-nonphysical"] + (["--floating"] if floating else [])
    label = "floating" if floating else "fixed"
    start = time.perf_counter()
    try:
        result = run_symdyn("generate", path, *options, "--target", "numpy",
                            "--out", tmp_path / "out", "--verbose", cwd=tmp_path, timeout=TIMEOUT)
    except subprocess.TimeoutExpired:
        pytest.fail(f"{relative}: symdyn generate {' '.join(options)} ran longer than {TIMEOUT} s")
    seconds = time.perf_counter() - start
    lines = [line for line in result.stderr.splitlines() if not STAGE.match(line)]  # --verbose's stage times
    assert "Traceback" not in result.stderr and "internal error" not in result.stderr, result.stderr
    if result.returncode == 2:
        assert len(lines) == 1 and lines[0].startswith(f"symdyn: error: {path.name}"), result.stderr
        assert relative not in FLOATING_MIMIC, result.stderr
        TREES[relative] = f"{label} | refused: {lines[0].removeprefix('symdyn: error: ')}"
        return
    assert result.returncode == 0, result.stderr
    assert all(line.startswith("symdyn: warning: ") for line in lines), result.stderr
    derived = re.search(r"derived in ([0-9.]+) s", result.stdout)
    (module_file,) = (tmp_path / "out").glob("*_dynamics.py")
    module: dict = {}
    exec(compile(module_file.read_text(), str(module_file), "exec"), module)  # noqa: S102 - generated here
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ModelWarning)
        robot = read_urdf(path, all_joints=True, allow_nonphysical=True, floating=floating)
    names = [link.joint_name for link in robot.coordinate_links]
    assert module["DOF"] == robot.nv and len(module["JOINTS"]) == len(names)
    copy = snapped_copy(path, tmp_path)
    root = [pin.JointModelFreeFlyer()] if floating else []
    try:
        model, carried = pin.buildModelFromUrdf(copy, *root, mimic=bool(robot.mimic)), False
    except ValueError:  # "The parent joint of the mimic joint is not in the kinematic tree" (romeo, talos_full_v2)
        if not robot.mimic:
            raise
        model, carried = pin.buildModelFromUrdf(copy, *root), True
    if carried:  # then its model with every joint free, at q_links = G q + b, its terms carried by G
        names = [link.joint_name for link in robot.links]
        G_q, b = (np.array(x.evalf(), dtype=float) for x in robot.mimic_map("q"))
        G_v = np.array(robot.mimic_map("v")[0].evalf(), dtype=float)
    # the same independent joints in the same order (Pinocchio's mimic joints have no coordinates)
    assert sorted(model.names[j] for j in range(1, model.njoints) if model.joints[j].nv) == sorted(names)
    if not carried:
        assert [model.names[j] for j in range(1, model.njoints) if model.joints[j].nv] == names
    data = model.createData()
    rng = np.random.default_rng(1)
    worst = dict.fromkeys(("M", "V", "G", "tau", "qdd"), 0.0)
    for _ in range(TREE_SAMPLES):
        q = rng.uniform(-1.5, 1.5, robot.nq)
        if floating:
            q[3:7] /= np.linalg.norm(q[3:7])
        v, a, tau = rng.uniform(-1, 1, (3, robot.nv))
        if carried:
            q_pin, P = pinocchio_state(model, names, floating, G_q @ q + b.ravel(), G_v @ v)
            P = P @ G_v  # v_pinocchio = P v, and its terms carried by P^T
        else:
            q_pin, P = pinocchio_state(model, names, floating, q, v)
        v_pin, a_pin, tau_pin = P @ v, P @ a, P @ tau
        G = pin.computeGeneralizedGravity(model, data, q_pin).copy()
        M = pin.crba(model, data, q_pin)
        theirs = {"G": G, "V": pin.nonLinearEffects(model, data, q_pin, v_pin) - G, "M": np.triu(M) + np.triu(M, 1).T,
                  "tau": pin.rnea(model, data, q_pin, v_pin, a_pin).copy()}
        if carried:
            theirs = {key: P.T @ value @ P if key == "M" else P.T @ value for key, value in theirs.items()}
        # Pinocchio's aba has no mimic joints: then its M^-1 (tau - nle), unless M is singular (a
        # coordinate that moves no mass, romeo's: no forward dynamics to compare)
        singular = bool(robot.mimic) and np.linalg.matrix_rank(theirs["M"]) < robot.nv
        if not singular:
            theirs["qdd"] = (np.linalg.solve(theirs["M"], (tau if carried else tau_pin) - theirs["V"] - theirs["G"])
                             if robot.mimic else pin.aba(model, data, q_pin, v_pin, tau_pin).copy())

        def rigid(v, a):  # symdyn's tau without the joint friction (Pinocchio has none)
            return module["inverse_dynamics"](q, v, a) - module["friction"](v)

        ours = {"G": module["gravity_vector"](q), "tau": rigid(v, a), "V": module["coriolis_vector"](q, v),
                "M": module["mass_matrix"](q)}
        if not singular:
            ours["qdd"] = module["forward_dynamics"](q, v, tau + module["friction"](v))
        if not carried:
            ours = {key: P @ value @ P.T if key == "M" else P @ value for key, value in ours.items()}
        for key in theirs:
            worst[key] = max(worst[key], relative_error(ours[key], theirs[key]))
    TREES[relative] = (f"{label} | nv {robot.nv} | {float(derived.group(1)) if derived else seconds:.1f} s | "
                       f"{max(worst.values()):.1e}" + (f" | {seconds:.0f} s in all" if derived else "")
                       + (" | Pinocchio's free model carried by G" if carried else "")
                       + (" | M singular: no qdd" if singular else "")
                       + (f" | {len(lines)} warning(s)" if lines else ""))
    assert max(worst.values()) < TOLERANCE, (relative, worst)
    check_operations(f"{relative} {' '.join(options)}", json.loads((tmp_path / "out" / "manifest.json").read_text()))
