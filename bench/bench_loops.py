"""Benchmark: symdyn's generated closed-chain forward dynamics in C against Pinocchio's C++
constraintDynamics (after initConstraintDynamics), on the bundled four-bar, Delta robot and
Gough-Stewart platform, the same states in one run.

    python bench/bench_loops.py                      # all three, -O3, 200 states, 41 rounds
    python bench/bench_loops.py --robots stewart --states 500

States: the actuated joints near q = 0 (within 0.1), the passive ones assembled
(`symdyn.simulation.assembly`), velocities that keep the loops closed, random actuator torques.
bench/c/bench_loops.c times constrained_forward_dynamics (and constraint_forces,
constrained_inverse_dynamics) from the generated C; bench/c/bench_loops.cpp builds Pinocchio's model
of the same robot (`symdyn.check.oracles.to_pinocchio`, written into the config header as C++) with
one RigidConstraintModel per point loop (CONTACT_3D, LOCAL) and times constraintDynamics. Both
print the first state's qdd, compared (1e-9) before the timings are trusted. Pinocchio's proximal
settings: mu = 0 and one iteration where the loop rows are independent (the Delta, the Stewart
platform: a plain KKT solve), mu = 1e-12 and up to 10 iterations for the four-bar, whose point
loop has a dependent (out-of-plane) row that Pinocchio's Cholesky needs regularised; symdyn drops
that row at generation. The table prints ns per call (the median round), the ratio, and the
program sizes.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path[:0] = [str(ROOT), str(ROOT / "bench")]

import symdyn  # noqa: E402
from bench_c import PINOCCHIO_DEFINES, build, c_array, eigen_include, pinocchio_prefix, run_harness  # noqa: E402
from symdyn.check.oracles import pinocchio_constraint_dynamics, to_pinocchio  # noqa: E402
from symdyn.export import c  # noqa: E402
from symdyn.simulation.assembly import assemble, loop_velocities  # noqa: E402
from symdyn.simulation.integration import neutral  # noqa: E402

HARNESS = ROOT / "bench" / "c"
_JOINTS = {"revolute": "JointModelRevoluteUnaligned", "prismatic": "JointModelPrismaticUnaligned",
           "universal": "JointModelUniversal", "spherical": "JointModelSpherical"}


def states(robot, module, count: int, seed: int) -> dict[str, np.ndarray]:
    rng = np.random.default_rng(seed)
    start = robot.coordinate_index("v")
    active = [start[i] for i in robot.coordinates if robot.links[i].actuated]  # one-coordinate joints
    out = {"q": [], "qd": [], "tau": [], "qdd": []}
    while len(out["q"]) < count:
        q = neutral(robot)
        q[active] += rng.uniform(-0.1, 0.1, len(active))
        q = assemble(robot, module, q)
        qd = np.zeros(robot.nv)
        qd[active] = rng.normal(size=len(active))
        qd = loop_velocities(robot, module, q, qd)
        tau = np.zeros(robot.nv)
        tau[active] = rng.normal(size=len(active))
        out["q"].append(q), out["qd"].append(qd), out["tau"].append(tau)
        out["qdd"].append(np.asarray(module.constrained_forward_dynamics(q, qd, tau)).ravel())
    return {k: np.array(v) for k, v in out.items()}


def _vector(v) -> str:
    return ", ".join(repr(float(x)) for x in np.ravel(v))


def model_source(robot, model) -> str:
    """C++ that builds Pinocchio's `model` (joints, placements, inertias, gravity) and its loops."""
    lines = ["static void build_model(pinocchio::Model &model)", "{", "    using namespace pinocchio;",
             f"    model.gravity.linear(Eigen::Vector3d({_vector(model.gravity.linear)}));"]
    for i, link in enumerate(robot.links, start=1):
        joint = model.joints[i]
        X, Y = model.jointPlacements[i], model.inertias[i]
        kind = link.joint
        if kind in ("revolute", "prismatic"):
            make = f"{_JOINTS[kind]}(Eigen::Vector3d({_vector(joint.extract().axis)}))"
        elif kind == "universal":
            make = f"JointModelUniversal(Eigen::Vector3d({_vector(joint.extract().axis1)}), Eigen::Vector3d({_vector(joint.extract().axis2)}))"
        else:
            make = f"{_JOINTS[kind]}()"
        lines += [
            "    {",
            f"        Eigen::Matrix3d R; R << {_vector(X.rotation)};",
            f"        const JointIndex id = model.addJoint({model.parents[i]}, {make}, SE3(R, Eigen::Vector3d({_vector(X.translation)})), \"j{i}\");",
            f"        Eigen::Matrix3d I; I << {_vector(Y.inertia)};",
            f"        model.appendBodyToJoint(id, Inertia({Y.mass!r}, Eigen::Vector3d({_vector(Y.lever)}), I), SE3::Identity());",
            "    }"]
    lines += ["}", "", "template <typename Vector>", "static void build_constraints(const pinocchio::Model &model, Vector &out)",
              "{", "    using namespace pinocchio;"]
    for loop in robot.loops:
        ends = []
        for link, pose in ((loop.a, loop.a_pose), (loop.b, loop.b_pose)):
            T = np.array(pose.evalf(17), dtype=float)
            ends.append(f"{0 if link < 0 else link + 1}, SE3((Eigen::Matrix3d() << {_vector(T[:3, :3])}).finished(), "
                        f"Eigen::Vector3d({_vector(T[:3, 3])}))")
        lines.append(f"    out.push_back(RigidConstraintModel(CONTACT_3D, model, {ends[0]}, {ends[1]}, LOCAL));")
    return "\n".join(lines + ["}"]) + "\n"


def config(robot, dynamics, model, data: dict, rounds: int, prefix: str, header: str, redundant: bool) -> str:
    rows = len(dynamics.program("constraint_forces").metadata["loop_rows"])
    inverse = "constrained_inverse_dynamics" in dynamics.defined()
    actuated = sum(1 for link in robot.links if link.actuated)
    return "\n".join([
        "/* Written by bench/bench_loops.py. */", "#pragma once",
        f'#define ROBOT_HEADER "{header}"', f"#define SYMDYN(name) {prefix}_ ## name",
        f"#define DOF {robot.nv}", f"#define NQ {robot.nq}", f"#define NLOOP_ROWS {rows}", f"#define NACTUATED {actuated}",
        *(["#define HAS_INVERSE 1"] if inverse else []),
        f"#define NSTATES {len(data['q'])}", f"#define ROUNDS {rounds}",
        f"#define PROX_ACCURACY {1e-12 if redundant else 1e-9!r}", f"#define PROX_MU {1e-12 if redundant else 0.0!r}",
        f"#define PROX_ITERATIONS {10 if redundant else 1}",
        c_array("Q", data["q"]), c_array("QD", data["qd"]), c_array("QDD", data["qdd"]), c_array("TAU", data["tau"]),
        "#ifdef __cplusplus", model_source(robot, model), "#endif", ""])


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robots", nargs="+", default=["fourbar", "delta", "stewart"])
    parser.add_argument("--states", type=int, default=200)
    parser.add_argument("--rounds", type=int, default=41)
    parser.add_argument("--opt", default="-O3")
    parser.add_argument("--cc", default="gcc")
    parser.add_argument("--cxx", default="g++")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    prefix_dir, eigen = pinocchio_prefix(), eigen_include(None)
    if prefix_dir is None or eigen is None:
        sys.exit("bench_loops: Pinocchio's headers (the pin wheel) and Eigen are needed")
    flags = [args.opt]
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for name in args.robots:
            folder = Path(tmp) / name
            folder.mkdir()
            robot = symdyn.load(name)
            start = time.process_time()
            dynamics = symdyn.derive(robot, ["loop_residual", "constraint_jacobian", "constrained_forward_dynamics",
                                             "constraint_forces", "constrained_inverse_dynamics"])
            files = c.export(dynamics)
            seconds = time.process_time() - start
            for file, text in files.items():
                (folder / file).write_text(text)
            header = next(f for f in files if f.endswith(".h"))
            prefix = header.removesuffix("_dynamics.h")
            module = dynamics.numpy()
            data = states(robot, module, args.states, args.seed)
            model = to_pinocchio(robot)
            redundant = len(dynamics.program("constraint_forces").metadata["loop_rows"]) < sum(l.size for l in robot.loops)
            (folder / "bench_loops_config.h").write_text(config(robot, dynamics, model, data, args.rounds, prefix, header, redundant))
            exe_c, exe_cpp = folder / "bench_loops_c", folder / "bench_loops_cpp"
            source = next(f for f in files if f.endswith(".c"))
            build([args.cc, "-std=c99", *flags, "-I", str(folder), "-I", str(HARNESS), str(HARNESS / "bench_loops.c"),
                   str(folder / source), "-lm", "-o", str(exe_c)], exe_c, [folder / "bench_loops_config.h"])
            build([args.cxx, "-std=c++17", *flags, *PINOCCHIO_DEFINES, "-I", str(folder), "-I", str(HARNESS), "-I",
                   str(prefix_dir / "include"), "-I", str(eigen), str(HARNESS / "bench_loops.cpp"), "-o", str(exe_cpp)],
                  exe_cpp, [folder / "bench_loops_config.h"], note=f"compiling Pinocchio's harness for {name} (a minute)")
            ours, our_values = run_harness(exe_c)
            theirs, their_values = run_harness(exe_cpp)
            oracle = pinocchio_constraint_dynamics(robot, model, data["q"][0], data["qd"][0], data["tau"][0])
            for values, who in ((our_values["qdd"], "symdyn"), (their_values["qdd"], "Pinocchio C++")):
                gap = float(np.max(np.abs(values - oracle)))
                if gap > 1e-9:
                    sys.exit(f"bench_loops: {name}: {who}'s qdd differs from Pinocchio's Python result by {gap:.1e}")
            ops = dynamics.program("constrained_forward_dynamics").operations()
            rows.append((name, robot.nv, sum(l.size for l in robot.loops), ours, theirs["constraintDynamics"], ops, seconds))
    print(f"constrained forward dynamics, ns per call (median of {args.rounds} rounds over {args.states} states), "
          f"{args.cc}/{args.cxx} {' '.join(flags)}; goal symdyn / Pinocchio <= 0.3")
    print(f"{'robot':9} {'nv':>3} {'rows':>4}  {'symdyn C':>9}  {'Pinocchio':>9}  {'ratio':>6}  {'mul/add':>11}  "
          f"{'lambda':>7}  {'tau_a':>7}  {'derive':>7}")
    for name, nv, m, ours, pin_ns, ops, seconds in rows:
        fd = ours["constrained_forward_dynamics"]
        inverse = ours.get("constrained_inverse_dynamics")
        print(f"{name:9} {nv:3d} {m:4d}  {fd:9.1f}  {pin_ns:9.1f}  {fd / pin_ns:6.2f}  {ops['mul']:5d}/{ops['add']:<5d}  "
              f"{ours['constraint_forces']:7.1f}  {(f'{inverse:7.1f}' if inverse else '      -')}  {seconds:6.1f}s")


if __name__ == "__main__":
    main()
