"""Benchmark: symdyn's generated C of the dynamics derivatives against Pinocchio's C++
computeRNEADerivatives / computeABADerivatives, and against CasADi's generated C of the Jacobian of
symdyn's own CasADi graph, on real URDFs (example-robot-data); with inverse dynamics, the mass
matrix and the Coriolis matrix against rnea, crba and computeCoriolisMatrix on the same arms.

    python bench/bench_derivatives.py                          # UR5 and the 7-joint xArm7, -O3
    python bench/bench_derivatives.py --robot z1 --robot xarm7 # other arms (see ROBOTS), or PATH[:TIP]
    python bench/bench_derivatives.py --robot xarm7 --angle-tolerance 1e-5   # its 1.5708 taken as pi/2

Two harnesses (bench/c/bench_derivatives.c and .cpp), the timing scheme of bench_c.py: ROUNDS
rounds over NSTATES states, median ns per call. Pinocchio's model is the URDF's (its joint types as
Pinocchio's URDF parser chose them, `tests/pinocchio_urdf.reduced_pinocchio`), rebuilt in C++ from
its placements and inertias. symdyn's functions include the URDF's friction (viscous and Coulomb,
from <dynamics>), Pinocchio's algorithms do not: the first state's results are compared with
Pinocchio's plus the friction (F(qd) on tau, diag(Fv) on dtau/dqd; ABA at tau - F(qd) with
-M^-1 diag(Fv) on dqdd/dqd) before the timings are trusted.

On the machine these were written on, the large derivative functions of the 7-joint arms ran about
2.3 times faster built with --native (or -mavx2, even with -ffp-contract=off, so not from FMA)
than with SSE2 code, while Pinocchio's algorithms and symdyn's smaller functions did not change:
compare both builds before quoting a ratio.

The CasADi rows time CasADi-generated C (`casadi.CodeGenerator`, the same flags): "jacobian" is
casadi.jacobian of symdyn's to_casadi inverse_dynamics / forward_dynamics (CasADi's own AD of
symdyn's graph), "explicit" symdyn's own derivative functions as CasADi Functions.
"""

from __future__ import annotations

import argparse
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
from bench_c import PINOCCHIO_DEFINES, build, c_array, eigen_include, pinocchio_prefix, relative_gap, run_harness  # noqa: E402
from pinocchio_urdf import reduced_pinocchio  # noqa: E402
from symdyn.export import c  # noqa: E402
from symdyn.export.casadi_export import to_casadi  # noqa: E402
from urdf_paths import find_robots_dir, snapped_copy  # noqa: E402

HARNESS = ROOT / "bench" / "c"
ROBOTS = {
    "ur5": ("ur_description/urdf/ur5_robot.urdf", None),
    "xarm7": ("xarm_description/urdf/xarm7.urdf", None),
    "z1": ("z1_description/urdf/z1.urdf", None),
    "panda": ("panda_description/urdf/panda.urdf", "panda_hand_tcp"),
    "baxter": ("baxter_description/urdf/baxter.urdf", "right_gripper"),
}
# symdyn function -> Pinocchio algorithm, the goal ratio
PAIRS = [
    ("inverse_dynamics", "rnea", 0.15),
    ("mass_matrix", "crba", 0.3),
    ("coriolis_matrix", "computeCoriolisMatrix", 0.2),
    ("inverse_dynamics_derivatives", "computeRNEADerivatives", 0.25),
    ("forward_dynamics_derivatives", "computeABADerivatives", 0.25),
]
JOINT_TYPES = {"JointModelRX": 0, "JointModelRY": 1, "JointModelRZ": 2, "JointModelRevoluteUnaligned": 3}


def robot_path(name: str) -> tuple[Path, str | None]:
    path, _, tip = name.partition(":")
    if name in ROBOTS:
        relative, tip = ROBOTS[name]
        folder = find_robots_dir()
        if folder is None:
            raise SystemExit("bench_derivatives.py: example-robot-data is not installed")
        return folder / relative, tip
    return Path(path), tip or None


def config_header(prefix: str, header: str, model, states: dict, rounds: int) -> str:
    placements, inertias, types, axes = [], [], [], []
    for i in range(1, model.njoints):
        X = model.jointPlacements[i]
        placements.append(np.hstack([X.rotation, X.translation[:, None]]).ravel())
        Y = model.inertias[i]
        I = Y.inertia
        inertias.append([Y.mass, *Y.lever, I[0, 0], I[0, 1], I[0, 2], I[1, 1], I[1, 2], I[2, 2]])
        kind = model.joints[i].shortname()
        if kind not in JOINT_TYPES:
            raise SystemExit(f"bench_derivatives.py: joint {model.names[i]} is a {kind}; the harness builds revolute joints")
        types.append(JOINT_TYPES[kind])
        axes.append(model.joints[i].extract().axis if kind == "JointModelRevoluteUnaligned" else np.zeros(3))
    lines = [
        "/* Written by bench/bench_derivatives.py. */",
        "#ifndef BENCH_CONFIG_H",
        "#define BENCH_CONFIG_H",
        f'#define ROBOT_HEADER "{header}"',
        f"#define SYMDYN(name) {prefix}_ ## name",
        f"#define DOF {model.nv}",
        f"#define NSTATES {len(states['q'])}",
        f"#define ROUNDS {rounds}",
        *(c_array(k.upper(), states[k]) for k in ("q", "qd", "qdd", "tau", "tau_rigid")),
        "#ifdef __cplusplus",
        c_array("PLACEMENT", placements),
        c_array("INERTIA", inertias),
        f"static const int JOINT_TYPE[{len(types)}] = {{{', '.join(map(str, types))}}};\n",
        c_array("AXIS", axes),
        c_array("ARMATURE", model.armature),
        c_array("GRAVITY", model.gravity.linear),
        "#endif",
        "#endif",
    ]
    return "\n".join(lines) + "\n"


def casadi_derivatives(dynamics) -> dict[str, ca.Function]:
    """CasADi's jacobian of symdyn's CasADi inverse and forward dynamics, and symdyn's explicit
    derivative functions, each on SX inputs (q, qd, qdd) or (q, qd, tau), f_tip zero."""
    f = to_casadi(dynamics)
    n = dynamics.robot.dof
    q, qd, qdd, tau = (ca.SX.sym(s, n) for s in ("q", "qd", "qdd", "tau"))
    tip = ca.SX.zeros(len(dynamics.f_tip))  # six per tip
    tau_e = f["inverse_dynamics"](q, qd, qdd, tip)
    qdd_e = f["forward_dynamics"](q, qd, tau, tip)
    outputs = {
        "casadi_jacobian_id": ([q, qd, qdd], ca.jacobian(tau_e, ca.vertcat(q, qd))),
        "casadi_jacobian_fd": ([q, qd, tau], ca.jacobian(qdd_e, ca.vertcat(q, qd, tau))),
        "casadi_explicit_id": ([q, qd, qdd], f["inverse_dynamics_derivatives"](q, qd, qdd)),
        "casadi_explicit_fd": ([q, qd, tau], f["forward_dynamics_derivatives"](q, qd, tau)),
    }
    # dense outputs (structural zeros written), as symdyn's C writes them
    return {label: ca.Function(label, inputs, [ca.densify(out)]) for label, (inputs, out) in outputs.items()}


def bench(name: str, args) -> None:
    import pinocchio as pin

    path, tip = robot_path(name)
    robot = symdyn.load(str(path), tip=tip, angle_tolerance=args.angle_tolerance)
    t0 = time.perf_counter()
    dynamics = symdyn.derive(robot)
    files = c.export(dynamics)
    seconds = time.perf_counter() - t0
    header, source = (next(f for f in files if f.endswith(ext)) for ext in (".h", ".c"))
    prefix = header.removesuffix("_dynamics.h")
    casadi_fns = casadi_derivatives(dynamics)
    snapped = tempfile.TemporaryDirectory()
    if args.angle_tolerance is not None:  # Pinocchio reads the file with the snapped angles written as k pi/2
        path = Path(snapped_copy(str(path), Path(snapped.name), tolerance=args.angle_tolerance))
    model = reduced_pinocchio(pin, path, robot)
    snapped.cleanup()
    n = robot.dof
    rng = np.random.default_rng(args.seed)
    states = {k: rng.uniform(-np.pi, np.pi, (args.states, n)) for k in ("q", "qd", "qdd")}
    states["tau"] = rng.normal(size=(args.states, n)) * 10
    Fv = np.array([float(link.viscous) for link in robot.links])
    Fc = np.array([float(link.coulomb_pos) for link in robot.links])
    if any(float(link.coulomb_pos) != -float(link.coulomb_neg) for link in robot.links):
        raise SystemExit("bench_derivatives.py: asymmetric Coulomb friction is not compared")
    friction = lambda qd: Fv * qd + Fc * np.sign(qd)  # noqa: E731
    states["tau_rigid"] = states["tau"] - friction(states["qd"])
    flags = [args.opt, "-DNDEBUG"] + (["-march=native"] if args.native else [])

    with tempfile.TemporaryDirectory() as scratch:
        folder = Path(args.build_dir or scratch) / (Path(path).stem + ("-snapped" if args.angle_tolerance is not None else ""))
        folder.mkdir(parents=True, exist_ok=True)
        for file, text in files.items():
            (folder / file).write_text(text)
        (folder / "bench_config.h").write_text(config_header(prefix, header, model, states, args.rounds))
        generator = ca.CodeGenerator("casadi_derivatives.c", {"with_header": True})
        for f in casadi_fns.values():
            generator.add(f)
        generator.generate(str(folder) + os.sep)
        cc = [args.cc, "-std=c99", *flags]
        subprocess.run([*cc, "-c", str(folder / source), "-o", str(folder / "generated.o")], check=True)
        subprocess.run([*cc, "-Wno-unused-parameter", "-c", str(folder / "casadi_derivatives.c"), "-o", str(folder / "casadi.o")], check=True)
        exe = folder / "bench_derivatives"
        subprocess.run([*cc, "-I", str(folder), str(HARNESS / "bench_derivatives.c"), str(folder / "generated.o"),
                        str(folder / "casadi.o"), "-o", str(exe), "-lm"], check=True)
        prefix_dir, eigen = pinocchio_prefix(), eigen_include(args.eigen)
        if prefix_dir is None or eigen is None or shutil.which(args.cxx) is None:
            raise SystemExit("bench_derivatives.py: Pinocchio's headers, Eigen or a C++ compiler are missing")
        exe_pin = folder / "bench_pinocchio_derivatives"
        command = [args.cxx, "-std=c++17", *flags, *PINOCCHIO_DEFINES, "-I", str(folder), "-I", str(prefix_dir / "include"),
                   "-I", str(eigen), str(HARNESS / "bench_derivatives.cpp"), "-o", str(exe_pin)]
        build(command, exe_pin, [folder / "bench_config.h", HARNESS / "bench_derivatives.cpp", HARNESS / "bench_timing.hpp"],
              f"compiling the Pinocchio harness ({args.cxx} {' '.join(flags)}; a minute or two) ...")
        # both harnesses in turn, `--repeat` times, the fastest median of each kept: the machine's
        # other load only ever adds time, and it should not favour whichever harness ran second
        best: dict[Path, dict] = {exe: {}, exe_pin: {}}
        values: dict[Path, dict] = {}
        for _ in range(args.repeat):
            for harness in (exe, exe_pin):
                times, values[harness] = run_harness(harness)
                for label, ns in times.items():
                    best[harness][label] = min(ns, best[harness].get(label, ns))
        ours, our_values, theirs, their_values = best[exe], values[exe], best[exe_pin], values[exe_pin]

    # the first state: symdyn against Pinocchio plus friction, CasADi's against symdyn's
    qd0 = states["qd"][0]
    Minv = their_values["computeABADerivatives"].reshape(n, 3 * n)[:, 2 * n:]
    expected = {
        "inverse_dynamics": their_values["rnea"] + friction(qd0),
        "mass_matrix": their_values["crba"],
        "coriolis_matrix": their_values["computeCoriolisMatrix"],
        "inverse_dynamics_derivatives": (their_values["computeRNEADerivatives"].reshape(n, 2 * n) + np.hstack([np.zeros((n, n)), np.diag(Fv)])).ravel(),
        "forward_dynamics_derivatives": (their_values["computeABADerivatives"].reshape(n, 3 * n)
                                         - np.hstack([np.zeros((n, n)), Minv @ np.diag(Fv), np.zeros((n, n))])).ravel(),
    }
    gap = max(relative_gap(our_values[k], v) for k, v in expected.items())
    casadi_gap = 0.0
    for label, f in casadi_fns.items():
        rows, cols = f.size_out(0)
        value = our_values[label].reshape(cols, rows).T.ravel()  # CasADi's output is column-major
        ref = our_values["inverse_dynamics_derivatives" if label.endswith("_id") else "forward_dynamics_derivatives"]
        casadi_gap = max(casadi_gap, relative_gap(value, ref))

    snap = f", angles within {args.angle_tolerance:g} rad of k pi/2 snapped" if args.angle_tolerance is not None else ""
    print(f"robot {robot.name} ({Path(path).name}{', tip ' + tip if tip else ''}{snap}; {n} joints), {args.states} states x "
          f"{args.rounds} rounds, median ns per call; symdyn agrees with Pinocchio (+ friction) on the first state to {gap:.1e}, "
          f"the CasADi functions with symdyn's C to {casadi_gap:.1e}")
    print(f"symdyn: derive + C export {seconds:.1f} s; {args.cc} / {args.cxx} {' '.join(flags)}; Pinocchio header-only")
    print(f"{'symdyn C function':<30}{'ns':>9}   {'Pinocchio C++':<24}{'ns':>9}{'ratio':>8}{'goal':>8}{'mul/add':>12}  mode")
    for ours_name, their_name, goal in PAIRS:
        a, b = ours[ours_name], theirs[their_name]
        program = dynamics.program(ours_name)
        ops = program.operations()
        mode = program.metadata.get("mode", "")
        print(f"{ours_name:<30}{a:>9.1f}   {their_name:<24}{b:>9.1f}{a / b:>8.3f}{'<=' + format(goal, '.2f'):>8}"
              f"{str(ops['mul']) + '/' + str(ops['add']):>12}  {mode}")
    what = {"casadi_jacobian_id": "jacobian of to_casadi tau", "casadi_jacobian_fd": "jacobian of to_casadi qdd",
            "casadi_explicit_id": "symdyn's explicit dtau", "casadi_explicit_fd": "symdyn's explicit dqdd"}
    print(f"{'CasADi-generated C':<30}{'ns':>9}   {'SX instr.':>10}{'symdyn C / it':>15}")
    for label, f in casadi_fns.items():
        mine = ours["inverse_dynamics_derivatives" if label.endswith("_id") else "forward_dynamics_derivatives"]
        print(f"{what[label]:<30}{ours[label]:>9.1f}   {f.n_instructions():>10}{mine / ours[label]:>15.3f}")
    print()


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robot", action="append", help=f"{', '.join(ROBOTS)} or PATH[:TIP] (repeatable; default ur5, xarm7)")
    parser.add_argument("--opt", default="-O3")
    parser.add_argument("--angle-tolerance", type=float,
                        help="symdyn.load's angle_tolerance (xArm7's 1.5708 snaps at 1e-5); Pinocchio reads the file so snapped")
    parser.add_argument("--native", action="store_true", help="add -march=native to both")
    parser.add_argument("--cc", default=os.environ.get("CC", "gcc"))
    parser.add_argument("--cxx", default=os.environ.get("CXX", "g++"))
    parser.add_argument("--eigen", help="Eigen include folder (default: Pinocchio's or the system's eigen3)")
    parser.add_argument("--build-dir", help="keep and reuse the binaries here (default: a temporary folder)")
    parser.add_argument("--states", type=int, default=64)
    parser.add_argument("--rounds", type=int, default=201)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--repeat", type=int, default=3, help="runs of each harness, in turn (default 3)")
    args = parser.parse_args(argv)
    for name in args.robot or ["ur5", "xarm7"]:
        bench(name, args)


if __name__ == "__main__":
    main()
