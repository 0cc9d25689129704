"""Benchmark: symdyn's generated C against Pinocchio's C++ algorithms on the same robot and states,
and the generated NumPy module on a batch against a Python loop over `pinocchio.rnea`.

    python bench/bench_c.py                       # the bundled UR5, -O3
    python bench/bench_c.py --robot ur5_like      # UR5 table, random full inertias, friction, rotors
    python bench/bench_c.py --native --build-dir build/bench   # -march=native; keep the binaries
    python bench/bench_c.py --urdf solo12.urdf --all-joints --floating --opt -O2   # a free-flyer

Two harnesses in bench/c/ time each function the same way: ROUNDS rounds, each calling it once on
each of NSTATES states; the median round gives ns per call. symdyn's functions are compiled from
the generated C (C99, a separate translation unit, so no inlining into the loop); Pinocchio's
algorithms are compiled from its headers (shipped in the `pin` wheel; Eigen from the system or
`--eigen`) with the same optimization flags. The kinematics of the tool frame are compared with
Pinocchio's frame algorithms: the placement (forwardKinematics + updateFramePlacement), the
Jacobians (computeFrameJacobian, LOCAL_WORLD_ALIGNED and LOCAL) and Jdot qd (second-order
forwardKinematics + updateFramePlacement + getFrameClassicalAcceleration). Both print their results on the first state, which are
compared before the timings are trusted. If the C++ build fails, Pinocchio's Python bindings are
timed instead and the table says so. symdyn's inverse dynamics includes friction and rotor inertia,
Pinocchio's rnea rotor inertia (armature) only.

symdyn's regressor Y (n x 14n: per joint XX XY XZ YY YZ ZZ MX MY MZ m Ia Fv Fc Fo) and base
regressor Y_b (n x nb) are both timed against Pinocchio's computeJointTorqueRegressor (n x 10n, per
body m, mc_x, mc_y, mc_z, Ixx, Ixy, Iyy, Ixz, Iyz, Izz; no rotor inertia, no friction). On the first
state the rigid-body columns of Y (the first 10 of each joint's 14) are compared with Pinocchio's
reordered (tests/casadi_pinocchio_helpers.py PINOCCHIO_ORDER), and Y_b with the columns of Y the
base parameters keep. The table's last column is each symdyn program's size (multiplications /
additions, as in the generated header).

The same C harness also times CasADi-generated C (`casadi.CodeGenerator`, the same flags plus
-Wno-unused-parameter, a separate translation unit) of inverse dynamics: the hand-written SX RNEA
of bench/bench_casadi.py (with rotor inertia and without friction, as Pinocchio's rnea; when the
robot has friction, also with friction, as symdyn's inverse dynamics) and symdyn's own
`to_casadi(dynamics)["inverse_dynamics"]` (f_tip = NULL, read as zeros by CasADi's code).

A floating base (`--urdf FILE --floating`, with `--all-joints` or `--tip`): Pinocchio's model gets a
JointModelFreeFlyer root and its joints of the kinds Pinocchio's URDF parser makes (RX, RY, RZ, ...),
q holds nq = n + 7 coordinates (a normalized random quaternion), v, a and tau nv = n + 6; only the
terms a free-flyer has are timed (M, inverse and forward dynamics, V against nle - g, G), with the
issue's goals, after the first state's results are checked to agree (1e-9, else exit 1).
"""

from __future__ import annotations

import argparse
import hashlib
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import casadi as ca
import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path[:0] = [str(ROOT), str(ROOT / "tests"), str(ROOT / "bench")]

import symdyn  # noqa: E402
from bench_casadi import has_friction, rnea_function  # noqa: E402
from casadi_pinocchio_helpers import PINOCCHIO_ORDER, pinocchio_model, ur5_like  # noqa: E402
from symdyn.export import c, numpy_code  # noqa: E402
from symdyn.export.casadi_export import to_casadi  # noqa: E402
from symdyn.model.joints import FLOATING, REVOLUTE  # noqa: E402

HARNESS = ROOT / "bench" / "c"
PINOCCHIO_DEFINES = [
    "-DBOOST_MPL_LIMIT_LIST_SIZE=30",
    "-DBOOST_MPL_LIMIT_VECTOR_SIZE=30",
    "-DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS",
    "-DBOOST_FUSION_INVOKE_MAX_ARITY=12",
]
# symdyn function -> the Pinocchio algorithm it is compared with, and the goal ratio
PAIRS = [
    ("inverse_dynamics", "rnea", 0.15),
    ("mass_matrix", "crba", 0.3),
    ("coriolis_vector", "nonLinearEffects", None),
    ("coriolis_matrix", "computeCoriolisMatrix", 0.2),
    ("gravity_vector", "computeGeneralizedGravity", None),
    ("forward_dynamics", "aba", 0.3),
    ("forward_kinematics", "framePlacement", 0.3),
    ("jacobian", "computeFrameJacobian", 0.3),
    ("tool_jacobian", "computeFrameJacobianLocal", None),
    ("jacobian_dot_qd", "frameClassicalAcceleration", None),
    ("regressor", "computeJointTorqueRegressor", None),
    ("base_regressor", "computeJointTorqueRegressor", 0.3),
]
# SymPyBotics' own operation count of its generated (base) regressor code, for reference: none
# published that we found (its README, repository and issue threads searched; the repository has a
# counting helper, symcode.generation.codestring_count, but states no figure).
SYMPYBOTICS_REGRESSOR_FIGURE = None
# timed without a Pinocchio counterpart (Pinocchio has no one-call Lambda)
ALONE = ("task_inertia", "task_bias")


def robot_named(name: str) -> symdyn.Robot:
    return ur5_like(0, friction=True, rotor=True) if name == "ur5_like" else symdyn.load(name)


def c_array(name: str, values) -> str:
    """A static const double array (1-D or 2-D) with repr-exact entries."""
    values = np.asarray(values, float)
    if values.ndim == 1:
        return f"static const double {name}[{len(values)}] = {{" + ", ".join(repr(float(x)) for x in values) + "};\n"
    body = ",\n    ".join("{" + ", ".join(repr(float(x)) for x in row) + "}" for row in values)
    return f"static const double {name}[{values.shape[0]}][{values.shape[1]}] = {{\n    {body}\n}};\n"


def joint_kind(link) -> tuple[int, list[float]]:
    """A link's joint in bench_pinocchio.cpp's JOINT_KIND numbering (0-2 revolute X Y Z, 3 revolute
    unaligned, 4-6 prismatic X Y Z, 7 prismatic unaligned, 8 free-flyer; an axis along +x, +y or +z
    is aligned, as Pinocchio's URDF parser makes it) and its axis."""
    if link.joint == FLOATING:
        return 8, [0.0, 0.0, 1.0]
    axis = [float(a) for a in link.axis]
    first = 0 if link.joint == REVOLUTE else 4
    aligned = [k for k in range(3) if axis == [1.0 if j == k else 0.0 for j in range(3)]]
    return (first + aligned[0] if aligned else first + 3), axis


def config_header(prefix: str, header: str, model, states: dict, rounds: int, robot: symdyn.Robot) -> str:
    """bench_config.h: the robot's header and prefix (and its parameter counts, which size the
    regressors), the states, and Pinocchio's model data (its joints of `robot`'s kinds; a floating
    base defines FLOATING_BASE and Q of NQ coordinates)."""
    placements, inertias = [], []
    for i in range(1, model.njoints):
        X = model.jointPlacements[i]
        placements.append(np.hstack([X.rotation, X.translation[:, None]]).ravel())
        Y = model.inertias[i]
        I = Y.inertia
        inertias.append([Y.mass, *Y.lever, I[0, 0], I[0, 1], I[0, 2], I[1, 1], I[1, 2], I[2, 2]])
    n = model.nv
    lines = [
        "/* Written by bench/bench_c.py. */",
        "#ifndef BENCH_CONFIG_H",
        "#define BENCH_CONFIG_H",
        f'#define ROBOT_HEADER "{header}"',
        f"#define SYMDYN(name) {prefix}_ ## name",
        *([f"#define NSTANDARD {prefix.upper()}_NUM_STANDARD_PARAMETERS  /* from ROBOT_HEADER */",
           f"#define NBASE {prefix.upper()}_NUM_BASE_PARAMETERS"] if not robot.floating else
          ["#define NSTANDARD 1  /* no regressor on a floating base */", "#define NBASE 1"]),
        f"#define DOF {n}",
        f"#define NQ {model.nq}",
        f"#define NJOINTS {model.njoints - 1}",
        *(["#define FLOATING_BASE 1"] if robot.floating else []),
        f"#define NSTATES {len(states['q'])}",
        f"#define ROUNDS {rounds}",
        c_array("Q", states["q"]),
        c_array("QD", states["qd"]),
        c_array("QDD", states["qdd"]),
        c_array("TAU", states["tau"]),
        "#ifdef __cplusplus  /* Pinocchio's model of the same robot */",
        c_array("PLACEMENT", placements),  # rotation row-major with the translation as 4th column
        c_array("INERTIA", inertias),  # mass, com (3), Ixx Ixy Ixz Iyy Iyz Izz about the com
        c_array("ARMATURE", model.armature),
        f"static const int JOINT_KIND[{model.njoints - 1}] = {{{', '.join(str(joint_kind(link)[0]) for link in robot.links)}}};",
        c_array("AXIS", [joint_kind(link)[1] for link in robot.links]),
        c_array("GRAVITY", model.gravity.linear),
        c_array("TOOL", model.frames[model.getFrameId("tool")].placement.homogeneous[:3].ravel()),  # 3 x 4, row-major
        # a tree: each joint's parent joint (0 for the base) and the tool frame's joint
        f"static const int PARENT[{model.njoints - 1}] = {{{', '.join(str(model.parents[i]) for i in range(1, model.njoints))}}};",
        f"#define TOOL_JOINT {model.frames[model.getFrameId('tool')].parentJoint}",
        "#endif",
        "#endif",
    ]
    return "\n".join(lines) + "\n"


def casadi_functions(robot: symdyn.Robot, dynamics) -> dict[str, ca.Function]:
    """The CasADi functions of inverse dynamics timed in C, keyed by their harness labels."""
    functions = {"casadi_rnea": rnea_function(robot)}
    if has_friction(robot):
        functions["casadi_rnea_friction"] = rnea_function(robot, friction=True)
    functions["casadi_inverse_dynamics"] = to_casadi(dynamics)["inverse_dynamics"]
    return functions


def casadi_source(functions: dict[str, ca.Function], folder: Path) -> tuple[str, str]:
    """Write casadi_functions.c/.h with `casadi.CodeGenerator`; returns (source, header) names."""
    generator = ca.CodeGenerator("casadi_functions.c", {"with_header": True})
    for f in functions.values():
        generator.add(f)
    generator.generate(str(folder) + os.sep)
    return "casadi_functions.c", "casadi_functions.h"


def pinocchio_prefix() -> Path | None:
    for entry in sys.path:
        prefix = Path(entry) / "cmeel.prefix"
        if (prefix / "include" / "pinocchio").is_dir():
            return prefix
    return None


def eigen_include(explicit: str | None) -> Path | None:
    candidates = [explicit] if explicit else []
    prefix = pinocchio_prefix()
    candidates += [str(prefix / "include" / "eigen3")] if prefix else []
    candidates += ["/usr/include/eigen3", "/usr/local/include/eigen3"]
    for candidate in candidates:
        if candidate and (Path(candidate) / "Eigen" / "Core").is_file():
            return Path(candidate)
    return None


def build(command: list[str], output: Path, stamp_inputs: list[Path], note: str = "") -> None:
    """Run `command` unless `output` exists with a stamp of the same command and inputs."""
    digest = hashlib.sha256(" ".join(command).encode())
    for path in stamp_inputs:
        digest.update(path.read_bytes())
    stamp = output.with_suffix(".stamp")
    if output.exists() and stamp.exists() and stamp.read_text() == digest.hexdigest():
        return
    if note:
        print(note, file=sys.stderr)
    subprocess.run(command, check=True, capture_output=True, text=True)
    stamp.write_text(digest.hexdigest())


def run_harness(executable: Path) -> tuple[dict[str, float], dict[str, np.ndarray]]:
    out = subprocess.run([str(executable)], check=True, capture_output=True, text=True).stdout
    times, values = {}, {}
    for line in out.splitlines():
        kind, label, *rest = line.split()
        if kind == "time":
            times[label] = float(rest[0])  # the second (warm) pass wins
        else:
            values[label] = np.array([float(x) for x in rest])
    return times, values


def relative_gap(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.max(np.abs(a - b)) / max(1.0, np.max(np.abs(b))))


def rigid_body_columns(regressor: np.ndarray, n: int) -> np.ndarray:
    """symdyn's regressor (row-major n x 14n) -> n x n x 10: per joint XX XY XZ YY YZ ZZ MX MY MZ m."""
    return regressor.reshape(n, n, -1)[:, :, :10]


def pinocchio_rigid_body_columns(regressor: np.ndarray, n: int) -> np.ndarray:
    """Pinocchio's joint torque regressor (row-major n x 10n) -> n x n x 10 in symdyn's order."""
    return regressor.reshape(n, n, 10)[:, :, list(PINOCCHIO_ORDER)]


def pinocchio_python_times(model, states, rounds: int) -> dict[str, float]:
    """The fallback: Pinocchio's Python bindings, timed the same way (ns per call)."""
    import pinocchio as pin

    data = model.createData()
    tool, zero = model.getFrameId("tool"), np.zeros(model.nv)
    calls = {
        "rnea": lambda k: pin.rnea(model, data, states["q"][k], states["qd"][k], states["qdd"][k]),
        "crba": lambda k: pin.crba(model, data, states["q"][k]),
        "nonLinearEffects": lambda k: pin.nonLinearEffects(model, data, states["q"][k], states["qd"][k]),
        "computeCoriolisMatrix": lambda k: pin.computeCoriolisMatrix(model, data, states["q"][k], states["qd"][k]),
        "computeGeneralizedGravity": lambda k: pin.computeGeneralizedGravity(model, data, states["q"][k]),
        "aba": lambda k: pin.aba(model, data, states["q"][k], states["qd"][k], states["tau"][k]),
        "framePlacement": lambda k: (pin.forwardKinematics(model, data, states["q"][k]), pin.updateFramePlacement(model, data, tool)),
        "computeFrameJacobian": lambda k: pin.computeFrameJacobian(model, data, states["q"][k], tool, pin.LOCAL_WORLD_ALIGNED),
        "computeFrameJacobianLocal": lambda k: pin.computeFrameJacobian(model, data, states["q"][k], tool, pin.LOCAL),
        "frameClassicalAcceleration": lambda k: (pin.forwardKinematics(model, data, states["q"][k], states["qd"][k], zero),
                                                 pin.updateFramePlacement(model, data, tool),
                                                 pin.getFrameClassicalAcceleration(model, data, tool, pin.LOCAL_WORLD_ALIGNED)),
        "computeJointTorqueRegressor": lambda k: pin.computeJointTorqueRegressor(model, data, states["q"][k], states["qd"][k], states["qdd"][k]),
    }
    times = {}
    for label, call in calls.items():
        samples = []
        for _ in range(max(rounds // 10, 5)):
            t0 = time.perf_counter_ns()
            for k in range(len(states["q"])):
                call(k)
            samples.append((time.perf_counter_ns() - t0) / len(states["q"]))
        times[label] = float(np.median(samples))
    return times


def pinocchio_cxx(args, folder: Path, flags: list[str]) -> tuple[str, dict, dict, str]:
    """Build (or reuse) and run bench_pinocchio.cpp on folder's bench_config.h: (label, times,
    values, why not); when it cannot, the label says the bindings are timed instead and why."""
    prefix_dir, eigen = pinocchio_prefix(), eigen_include(args.eigen)
    if prefix_dir is None or eigen is None or shutil.which(args.cxx) is None:
        why = "no Pinocchio headers" if prefix_dir is None else "no Eigen headers" if eigen is None else f"no {args.cxx}"
        return "Pinocchio Python", {}, {}, why
    exe_pin = folder / "bench_pinocchio"
    command = [args.cxx, "-std=c++17", *flags, *PINOCCHIO_DEFINES, "-I", str(folder), "-I", str(prefix_dir / "include"), "-I", str(eigen), str(HARNESS / "bench_pinocchio.cpp"), "-o", str(exe_pin)]
    if args.pinocchio_library:
        lib = prefix_dir / "lib"
        command += ["-DPINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION", "-DEIGEN_MALLOC_ALREADY_ALIGNED=1", f"-L{lib}", "-lpinocchio_default", f"-Wl,-rpath,{lib}"]
    try:
        note = f"compiling the Pinocchio harness ({args.cxx} {' '.join(flags)}; a minute or two) ..."
        build(command, exe_pin, [folder / "bench_config.h", HARNESS / "bench_pinocchio.cpp", HARNESS / "bench_timing.hpp"], note)
        return ("Pinocchio C++", *run_harness(exe_pin), "")
    except subprocess.CalledProcessError as error:
        lines = (error.stderr or "").strip().splitlines()
        return "Pinocchio Python", {}, {}, "C++ build failed" + (f" ({lines[-1][:200]})" if lines else "")


def numpy_batch(dynamics, model, batch: int, seed: int) -> tuple[float, float]:
    """µs per state (best of several runs): the NumPy module's inverse dynamics on a batch, and a
    Python loop over pin.rnea on the same states."""
    import pinocchio as pin

    namespace: dict = {}
    (name, text), = numpy_code.export(dynamics).items()
    exec(compile(text, name, "exec"), namespace)  # noqa: S102 - our own generated module
    rng = np.random.default_rng(seed)
    n = dynamics.robot.dof
    q, qd, qdd = (rng.uniform(-np.pi, np.pi, (batch, n)) for _ in range(3))
    best = float("inf")
    for _ in range(7):  # best of 7: the machine's other load only ever adds time
        t0 = time.perf_counter()
        namespace["inverse_dynamics"](q, qd, qdd)
        best = min(best, (time.perf_counter() - t0) / batch)
    data = model.createData()
    loop = float("inf")
    for _ in range(3):
        t0 = time.perf_counter()
        for k in range(batch):
            pin.rnea(model, data, q[k], qd[k], qdd[k])
        loop = min(loop, (time.perf_counter() - t0) / batch)
    return 1e6 * best, 1e6 * loop


# a floating base: symdyn function -> Pinocchio algorithm and the issue's goal ratio
FLOATING_PAIRS = [
    ("mass_matrix", "crba", 0.3),
    ("inverse_dynamics", "rnea", 0.2),
    ("forward_dynamics", "aba", 0.3),
    ("coriolis_vector", "nonLinearEffects", None),
    ("gravity_vector", "computeGeneralizedGravity", None),
]


def floating_states(model, count: int, rng) -> dict[str, np.ndarray]:
    """q = (position in (-1, 1), a normalized random quaternion, joints in (-pi, pi)); v, a in
    (-pi, pi) of size nv; tau normal, scaled by 10."""
    quaternions = rng.normal(size=(count, 4))
    quaternions /= np.linalg.norm(quaternions, axis=1, keepdims=True)
    q = np.hstack([rng.uniform(-1, 1, (count, 3)), quaternions, rng.uniform(-np.pi, np.pi, (count, model.nq - 7))])
    states = {"q": q, "qd": rng.uniform(-np.pi, np.pi, (count, model.nv)), "qdd": rng.uniform(-np.pi, np.pi, (count, model.nv))}
    states["tau"] = rng.normal(size=(count, model.nv)) * 10
    return states


def bench_floating(args, dynamics, files: dict[str, str], seconds: float) -> None:
    """The floating-base table: the terms a free-flyer has (FLOATING_PAIRS) against Pinocchio's C++
    on a model with a JointModelFreeFlyer root, after checking that the first state's results agree
    (V against nle - g)."""
    robot = dynamics.robot
    header, source = (next(name for name in files if name.endswith(ext)) for ext in (".h", ".c"))
    model = pinocchio_model(robot)
    states = floating_states(model, args.states, np.random.default_rng(args.seed))
    flags = [args.opt, "-DNDEBUG"] + (["-march=native"] if args.native else [])
    with tempfile.TemporaryDirectory() as scratch:
        folder = Path(args.build_dir or scratch)
        folder.mkdir(parents=True, exist_ok=True)
        for name, text in files.items():
            (folder / name).write_text(text)
        (folder / "bench_config.h").write_text(config_header(header.removesuffix("_dynamics.h"), header, model, states, args.rounds, robot))
        compile_start = time.perf_counter()
        subprocess.run([args.cc, "-std=c99", *flags, "-c", str(folder / source), "-o", str(folder / "generated.o")], check=True)
        compile_c = time.perf_counter() - compile_start
        exe = folder / "bench_symdyn"
        subprocess.run([args.cc, "-std=c99", *flags, "-I", str(folder), str(HARNESS / "bench_symdyn.c"), str(folder / "generated.o"), "-o", str(exe), "-lm"], check=True)
        ours, our_values = run_harness(exe)
        pin_label, theirs, their_values, why = pinocchio_cxx(args, folder, flags)
    if why:
        raise SystemExit(f"bench_c.py: the floating-base table needs Pinocchio's C++ harness: {why}")
    their_values["nonLinearEffects"] = their_values["nonLinearEffects"] - their_values["computeGeneralizedGravity"]  # V
    pairs = [(a, b) for a, b, _ in FLOATING_PAIRS]
    if has_friction(robot):  # friction is not in Pinocchio's algorithms
        pairs = [pq for pq in pairs if pq[0] not in ("inverse_dynamics", "forward_dynamics")]
    gaps = {a: relative_gap(our_values[a], their_values[b]) for a, b in pairs}
    worst = max(gaps.values())
    compared = ", ".join(a for a, _ in pairs) + ("" if len(pairs) == len(FLOATING_PAIRS) else " (friction: no ID, FD)")
    if worst > 1e-9:
        raise SystemExit(f"bench_c.py: symdyn and Pinocchio disagree on the first state: {gaps}")
    print(f"robot {robot.name} on a free-flyer (nq {robot.nq}, nv {robot.nv}), {args.states} states x {args.rounds} rounds, "
          f"median ns per call; {compared} agree with Pinocchio on the first state to {worst:.1e}")
    print(f"symdyn: derive all terms + export C {seconds:.1f} s, compiling the generated C {compile_c:.2f} s ({args.cc} -std=c99 {' '.join(flags)})")
    print(f"{pin_label}: {args.cxx} {' '.join(flags)}" + (" (libpinocchio_default)" if args.pinocchio_library else " (header-only)"))
    print()
    print(f"{'symdyn C function':<20}{'ns':>10}   {'Pinocchio algorithm':<27}{'ns':>10}{'ratio':>8}{'goal':>8}{'mul/add':>12}")
    for ours_name, their_name, goal in FLOATING_PAIRS:
        a, b = ours[ours_name], theirs[their_name]
        ops = dynamics.program(ours_name).operations()
        goal_text = f"<={goal:.2f}" if goal else ""
        print(f"{ours_name:<20}{a:>10.1f}   {their_name:<27}{b:>10.1f}{a / b:>8.3f}{goal_text:>8}{ops['mul']:>6}/{ops['add']}")


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robot", default="ur5", help="a bundled robot or ur5_like (default ur5)")
    parser.add_argument("--opt", default="-O3", help="optimization flag for both harnesses")
    parser.add_argument("--native", action="store_true", help="add -march=native to both")
    parser.add_argument("--cc", default=os.environ.get("CC", "gcc"))
    parser.add_argument("--cxx", default=os.environ.get("CXX", "g++"))
    parser.add_argument("--eigen", help="Eigen include folder (default: the system's eigen3)")
    parser.add_argument("--pinocchio-library", action="store_true", help="link libpinocchio_default (explicit instantiations) instead of header-only")
    parser.add_argument("--build-dir", help="keep and reuse the binaries here (default: a temporary folder)")
    parser.add_argument("--states", type=int, default=64)
    parser.add_argument("--rounds", type=int, default=301)
    parser.add_argument("--batch", type=int, default=10_000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--urdf", help="a URDF file instead of --robot")
    parser.add_argument("--tip", action="append", help="with --urdf: a tip link (repeatable)")
    parser.add_argument("--all-joints", action="store_true", help="with --urdf: every moving joint")
    parser.add_argument("--floating", action="store_true", help="with --urdf: the root on a free-flyer (q of size n + 7, v of n + 6)")
    parser.add_argument("--allow-nonphysical", action="store_true", help="with --urdf: load inertias outside the triangle inequality")
    args = parser.parse_args(argv)

    if args.urdf:
        robot = symdyn.load(args.urdf, tips=args.tip, all_joints=args.all_joints, floating=args.floating,
                            allow_nonphysical=args.allow_nonphysical)
    elif args.tip or args.all_joints or args.floating or args.allow_nonphysical:
        parser.error("--tip, --all-joints, --floating and --allow-nonphysical need --urdf")
    else:
        robot = robot_named(args.robot)
    t0 = time.perf_counter()
    dynamics = symdyn.derive(robot)
    files = c.export(dynamics)
    seconds = time.perf_counter() - t0
    if dynamics.parameters:
        parser.error(f"{robot.name} has free parameters; the benchmark needs a numeric robot")
    header, source = (next(name for name in files if name.endswith(ext)) for ext in (".h", ".c"))
    prefix = header.removesuffix("_dynamics.h")
    if robot.floating:
        return bench_floating(args, dynamics, files, seconds)
    casadi_fns = casadi_functions(robot, dynamics)
    if any(list(link.axis) != [0, 0, 1] or link.joint != "revolute" for link in robot.links):
        raise SystemExit("bench_c.py: the C++ harness builds revolute-Z joints; this robot has others")
    model = pinocchio_model(robot)
    rng = np.random.default_rng(args.seed)
    n = robot.dof
    states = {k: rng.uniform(-np.pi, np.pi, (args.states, n)) for k in ("q", "qd", "qdd")}
    states["tau"] = rng.normal(size=(args.states, n)) * 10
    flags = [args.opt, "-DNDEBUG"] + (["-march=native"] if args.native else [])

    with tempfile.TemporaryDirectory() as scratch:
        folder = Path(args.build_dir or scratch)
        folder.mkdir(parents=True, exist_ok=True)
        for name, text in files.items():
            (folder / name).write_text(text)
        (folder / "bench_config.h").write_text(config_header(prefix, header, model, states, args.rounds, robot))

        compile_start = time.perf_counter()
        exe = folder / "bench_symdyn"
        subprocess.run([args.cc, "-std=c99", *flags, "-c", str(folder / source), "-o", str(folder / "generated.o")], check=True)
        compile_c = time.perf_counter() - compile_start
        casadi_c, casadi_h = casadi_source(casadi_fns, folder)
        subprocess.run([args.cc, "-std=c99", *flags, "-Wno-unused-parameter", "-c", str(folder / casadi_c), "-o", str(folder / "casadi.o")], check=True)
        defines = [f'-DCASADI_HEADER="{casadi_h}"'] + (["-DCASADI_FRICTION"] if "casadi_rnea_friction" in casadi_fns else [])
        subprocess.run([args.cc, "-std=c99", *flags, *defines, "-I", str(folder), str(HARNESS / "bench_symdyn.c"), str(folder / "generated.o"), str(folder / "casadi.o"), "-o", str(exe), "-lm"], check=True)
        ours, our_values = run_harness(exe)

        pin_label, theirs, their_values, why = pinocchio_cxx(args, folder, flags)
        if why:
            theirs = pinocchio_python_times(model, states, args.rounds)

    gap = ""
    if their_values:
        pairs = [("inverse_dynamics", "rnea"), ("mass_matrix", "crba"), ("coriolis_matrix", "computeCoriolisMatrix"), ("forward_dynamics", "aba"),
                 ("forward_kinematics", "framePlacement"), ("jacobian", "computeFrameJacobian"),
                 ("tool_jacobian", "computeFrameJacobianLocal"), ("jacobian_dot_qd", "frameClassicalAcceleration")]
        if has_friction(robot):  # friction is not in Pinocchio's algorithms (ur5_like, the PUMA)
            pairs = [pq for pq in pairs if pq[0] not in ("inverse_dynamics", "forward_dynamics")]
        worst = max(relative_gap(our_values[a], their_values[b]) for a, b in pairs)
        regressor_gap = relative_gap(rigid_body_columns(our_values["regressor"], n),
                                     pinocchio_rigid_body_columns(their_values["computeJointTorqueRegressor"], n))
        worst = max(worst, regressor_gap)
        gap = f"; results agree with Pinocchio on the first state to {worst:.1e}"
    base_columns = list(dynamics.base_parameters.columns)
    base_gap = relative_gap(our_values["base_regressor"], our_values["regressor"].reshape(n, -1)[:, base_columns].ravel())

    # each CasADi function against what it must equal: symdyn's C inverse dynamics, or for the RNEA
    # without friction Pinocchio's rnea (symdyn's C when there is no friction and no Pinocchio C++)
    references = {label: our_values["inverse_dynamics"] for label in casadi_fns}
    references["casadi_rnea"] = their_values.get("rnea", None if has_friction(robot) else our_values["inverse_dynamics"])
    casadi_gap = max(relative_gap(our_values[label], ref) for label, ref in references.items() if ref is not None)

    batch_numpy, batch_loop = numpy_batch(dynamics, model, args.batch, args.seed)
    print(f"robot {robot.name} ({n} joints), {args.states} states x {args.rounds} rounds, median ns per call{gap}")
    print(f"symdyn: derive + export {seconds:.1f} s, compiling the generated C {compile_c:.2f} s ({args.cc} -std=c99 {' '.join(flags)})")
    print(f"{pin_label}: {args.cxx} {' '.join(flags)}" + (" (libpinocchio_default)" if args.pinocchio_library else " (header-only)") if not why else f"{pin_label}: {why}, timed through the bindings")
    print()
    print(f"{'symdyn C function':<20}{'ns':>10}   {'Pinocchio algorithm':<27}{'ns':>10}{'ratio':>8}{'goal':>8}{'mul/add':>12}")
    for ours_name, their_name, goal in PAIRS:
        a, b = ours[ours_name], theirs[their_name]
        goal_text = f"<={goal:.2f}" if goal else ""
        ops = dynamics.program(ours_name).operations()
        size = f"{ops['mul']}/{ops['add']}"
        print(f"{ours_name:<20}{a:>10.1f}   {their_name:<27}{b:>10.1f}{a / b:>8.3f}{goal_text:>8}{size:>12}")
    for ours_name in ALONE:
        print(f"{ours_name:<20}{ours[ours_name]:>10.1f}")
    nb, npi = len(dynamics.base_parameters), len(dynamics.base_parameters.standard)
    check = (f"rigid-body columns agree with Pinocchio's (reordered) to {regressor_gap:.1e}; " if their_values else "")
    print(f"regressor {n} x {npi}, base_regressor {n} x {nb}: {check}base_regressor = the regressor's base columns to {base_gap:.1e}")
    figure = SYMPYBOTICS_REGRESSOR_FIGURE or "no published operation count found (README, repository, issues)"
    print(f"SymPyBotics' generated regressor, for reference: {figure}")
    print()
    what = {
        "casadi_rnea": "RNEA graph (bench_casadi.py)",
        "casadi_rnea_friction": "RNEA graph + friction",
        "casadi_inverse_dynamics": "symdyn to_casadi",
    }
    print(f"CasADi-generated C of inverse dynamics ({args.cc} -std=c99 {' '.join(flags)} -Wno-unused-parameter); results agree to {casadi_gap:.1e}")
    print(f"{'CasADi function':<32}{'SX instr.':>10}{'ns':>10}{'/ rnea':>9}{'symdyn C / it':>15}")
    rnea_ns = theirs["rnea"]
    for label, f in casadi_fns.items():
        a = ours[label]
        print(f"{what[label]:<32}{f.n_instructions():>10}{a:>10.1f}{a / rnea_ns:>9.3f}{ours['inverse_dynamics'] / a:>15.3f}")
    fair = "casadi_rnea_friction" if "casadi_rnea_friction" in casadi_fns else "casadi_rnea"
    ours_ns, casadi_ns = ours["inverse_dynamics"], ours[fair]
    print(
        f"goal: symdyn C inverse_dynamics {ours_ns:.1f} ns < CasADi {what[fair]} {casadi_ns:.1f} ns: "
        f"{'yes' if ours_ns < casadi_ns else 'NO'}; {ours_ns / rnea_ns:.3f} x {pin_label} rnea <= 0.15: {'yes' if ours_ns <= 0.15 * rnea_ns else 'NO'}"
    )
    print()
    print(f"NumPy module, inverse_dynamics on a batch of {args.batch}: {batch_numpy:.3f} us/state; Python loop over pinocchio.rnea: {batch_loop:.3f} us/state")


if __name__ == "__main__":
    main()
