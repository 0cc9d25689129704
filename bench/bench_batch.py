"""Benchmark: the batched targets, side by side in one run, at batch sizes 1, 64 and 4096.

    python bench/bench_batch.py                          # everything found
    python bench/bench_batch.py --part jax --robot ur5   # one part, one robot
    python bench/bench_batch.py --part c --build-dir build/batch

- JAX: `jax.jit(jax.vmap(f))` of the generated module's mass_matrix, inverse_dynamics and
  forward_dynamics against adam's JAX back end (`adam.jax.KinDynComputations` on the same URDF and
  joints, float64, its mass_matrix, `M @ [0; qdd] + bias_force` for the inverse dynamics and a
  solve with M's joint block for the forward dynamics, since adam's aba moves a free base; each
  jitted and vmapped the same way), on the UR5 and Panda URDFs of
  example-robot-data. Per state: the median of --repeat calls on a batch, divided by its size,
  after a first call that compiles; the first batch's results are compared (1e-9 relative).
- PyTorch: the generated module's functions on batched tensors against adam's batched PyTorch back
  end (`adam.pytorch.KinDynComputationsBatch`), float64, CPU, the same way (no jit on either side).
- C: the generated `_batch` functions (structures of arrays) against the scalar functions called
  on each of 4096 states, and Pinocchio's C++ runtime per call (bench_c.py's harness on the same
  robot, header-only, the same flags), gcc -O3 -march=native, on the bundled UR5 and PUMA 560
  (bench_c.py's Pinocchio harness builds revolute-Z chains).

adam builds a floating base always (its M is (6+n) x (6+n)); here its base is the identity pose
at rest and its joint block is what is compared and timed as it comes (the whole matrix). adam
gets symdyn's gravity (9.81, adam's default is 9.80665) and a copy of the URDF whose joints off
symdyn's chain are fixed (`locked_urdf`; its prismatic joints fail in adam 0.5); the URDF's
friction (<dynamics damping friction>, in symdyn's tau) is added to adam's, which has none.
Frameworks that are not installed are skipped with a line saying so; adam's JAX back end needs
jax <= 0.6 (its own pin).
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path[:0] = [str(ROOT), str(ROOT / "tests"), str(ROOT / "bench")]

import symdyn  # noqa: E402
from symdyn.export import c, jax_code, torch_code  # noqa: E402
from urdf_paths import find_robots_dir  # noqa: E402

URDFS = {  # example-robot-data file, symdyn's --tip (the joints adam gets are symdyn's chain)
    "ur5": ("ur_description/urdf/ur5_robot.urdf", None),
    "panda": ("panda_description/urdf/panda.urdf", "panda_hand_tcp"),
}
SIZES = (1, 64, 4096)
FUNCTIONS = ("mass_matrix", "inverse_dynamics", "forward_dynamics")


def load_text(text: str, name: str):
    import types

    module = types.ModuleType(name)
    exec(compile(text, name, "exec"), module.__dict__)  # noqa: S102 - our own generated code
    return module


def locked_urdf(urdf: Path, joints: list[str], folder: Path) -> Path:
    """A copy of `urdf` whose joints off symdyn's chain are fixed (at zero, as symdyn locks them):
    adam's back ends build every joint of the file, and fail on the Panda's prismatic fingers."""
    import xml.etree.ElementTree as ET

    tree = ET.parse(urdf)
    for joint in tree.getroot().iter("joint"):
        if joint.get("name") not in joints and joint.get("type") != "fixed":
            joint.set("type", "fixed")
    path = folder / urdf.name
    tree.write(path)
    return path


def per_state(call, size: int, repeat: int) -> float:
    """Median seconds per state of `call()` (which blocks until done) over `repeat` calls."""
    samples = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        call()
        samples.append((time.perf_counter() - t0) / size)
    return statistics.median(samples)


def states(n: int, size: int, seed: int = 0) -> dict[str, np.ndarray]:
    rng = np.random.default_rng(seed)
    return {"q": rng.uniform(-np.pi, np.pi, (size, n)), "qd": rng.uniform(-np.pi, np.pi, (size, n)),
            "qdd": rng.uniform(-np.pi, np.pi, (size, n)), "tau": rng.normal(size=(size, n)) * 10}


def gap(a, b) -> float:
    a, b = np.asarray(a, float), np.asarray(b, float)
    return float(np.max(np.abs(a - b)) / max(1.0, np.max(np.abs(b))))


def frameworks(args, part: str) -> None:
    """The JAX or PyTorch table: symdyn's module against adam's back end."""
    try:
        if part == "jax":
            import jax
            jax.config.update("jax_enable_x64", True)
            import jax.numpy as xp
            from adam.jax import KinDynComputations as Adam
        else:
            import torch
            torch.set_default_dtype(torch.float64)
            from adam.pytorch import KinDynComputationsBatch as Adam
    except Exception as error:  # noqa: BLE001 - any import failure means: not here
        print(f"{part}: skipped ({type(error).__name__}: {error}); pip install 'symdyn[{part}]' adam-robotics\n")
        return
    import adam

    robots_dir = find_robots_dir()
    versions = f"jax {jax.__version__}" if part == "jax" else f"torch {torch.__version__}"
    print(f"{part}: symdyn's generated module against adam {getattr(adam, '__version__', '')} ({versions}, float64, CPU); "
          f"us per state, median of {args.repeat} calls")
    print(f"{'robot':<8}{'function':<20}" + "".join(f"{'batch ' + str(s):>24}" for s in SIZES) + f"{'adam/symdyn at 4096':>22}")
    for name in args.robot:
        relative, tip = URDFS[name]
        urdf = Path(robots_dir) / relative
        robot = symdyn.load(str(urdf), tip=tip)
        joints = [link.joint_name for link in robot.links]
        dynamics = symdyn.derive(robot, terms=FUNCTIONS, progress=False)
        exporter = jax_code if part == "jax" else torch_code
        (file_name, text), = exporter.export(dynamics).items()
        ours = load_text(text, file_name[:-3])
        n = robot.dof
        urdf = locked_urdf(urdf, joints, Path(args.scratch))
        g = [0.0, 0.0, *(float(x) for x in robot.gravity)][-3:] + [0.0, 0.0, 0.0]  # symdyn's gravity for adam's
        Fv, Fc = (np.array([float(getattr(link, k)) for link in robot.links]) for k in ("viscous", "coulomb_pos"))
        if part == "jax":
            kd = Adam(str(urdf), joints, gravity=xp.asarray(g))
            kd.set_frame_velocity_representation(adam.Representations.BODY_FIXED_REPRESENTATION)
            H, zero6 = xp.eye(4), xp.zeros(6)

            def adam_id(q, qd, qdd):
                M = kd.mass_matrix(H, q)
                return (M @ xp.concatenate([zero6, qdd]))[6:] + kd.bias_force(H, q, zero6, qd)[6:] + Fv * qd + Fc * xp.sign(qd)

            def adam_fd(q, qd, tau):
                rhs = tau - kd.bias_force(H, q, zero6, qd)[6:] - Fv * qd - Fc * xp.sign(qd)
                return xp.linalg.solve(kd.mass_matrix(H, q)[6:, 6:], rhs)

            theirs = {"mass_matrix": jax.jit(jax.vmap(lambda q: kd.mass_matrix(H, q))),
                      "inverse_dynamics": jax.jit(jax.vmap(adam_id)),
                      "forward_dynamics": jax.jit(jax.vmap(adam_fd))}
            mine = {f: jax.jit(jax.vmap(getattr(ours, f))) for f in FUNCTIONS}
            convert, block = xp.asarray, (lambda x: x.block_until_ready())
        else:
            kd = Adam(str(urdf), joints, dtype=torch.float64, gravity=torch.tensor(g))
            kd.set_frame_velocity_representation(adam.Representations.BODY_FIXED_REPRESENTATION)

            Fv, Fc = torch.as_tensor(Fv), torch.as_tensor(Fc)

            def base(size):
                return torch.eye(4).expand(size, 4, 4), torch.zeros(size, 6)

            def adam_id(q, qd, qdd):
                H, z = base(q.shape[0])
                M = kd.mass_matrix(H, q).reshape(q.shape[0], 6 + n, 6 + n)
                a = torch.cat([z, qdd], dim=1)
                h = kd.bias_force(H, q, z, qd).reshape(q.shape[0], -1)  # adam squeezes a batch of one
                return (M @ a[..., None])[..., 0][:, 6:] + h[:, 6:] + Fv * qd + Fc * torch.sign(qd)

            def adam_fd(q, qd, tau):
                H, z = base(q.shape[0])
                h = kd.bias_force(H, q, z, qd).reshape(q.shape[0], -1)
                rhs = tau - h[:, 6:] - Fv * qd - Fc * torch.sign(qd)
                M = kd.mass_matrix(H, q).reshape(q.shape[0], 6 + n, 6 + n)
                return torch.linalg.solve(M[:, 6:, 6:], rhs[..., None])[..., 0]

            theirs = {"mass_matrix": lambda q: kd.mass_matrix(base(q.shape[0])[0], q).reshape(q.shape[0], 6 + n, 6 + n),
                      "inverse_dynamics": adam_id, "forward_dynamics": adam_fd}
            mine = {f: getattr(ours, f) for f in FUNCTIONS}
            convert, block = torch.as_tensor, (lambda x: x)
        for f in FUNCTIONS:
            inputs = {"mass_matrix": ("q",), "inverse_dynamics": ("q", "qd", "qdd"), "forward_dynamics": ("q", "qd", "tau")}[f]
            cells, ratio = [], ""
            for size in SIZES:
                data = states(n, size, args.seed)
                xs = [convert(data[k]) for k in inputs]
                a, b = block(mine[f](*xs)), block(theirs[f](*xs))  # compiles (JAX), checks
                b = b[..., 6:, 6:] if f == "mass_matrix" else b
                difference = gap(np.asarray(a), np.asarray(b))
                if difference > 1e-9:
                    raise SystemExit(f"bench_batch.py: {name} {f} differs from adam's by {difference:.2g}")
                t_ours = per_state(lambda: block(mine[f](*xs)), size, args.repeat)
                t_adam = per_state(lambda: block(theirs[f](*xs)), size, max(3, args.repeat // (10 if size > 64 else 1)))
                cells.append(f"{t_ours * 1e6:>10.3f} vs {t_adam * 1e6:>10.2f}")
                if size == SIZES[-1]:
                    ratio = f"{t_adam / t_ours:>20.1f}x"
            print(f"{name:<8}{f:<20}" + "".join(f"{cell:>24}" for cell in cells) + f"{ratio:>22}")
    print()


def c_part(args) -> None:
    """The C table: _batch against the scalar functions and Pinocchio's C++ runtime."""
    import bench_c

    flags = ["-O3", "-DNDEBUG", "-march=native"]
    with tempfile.TemporaryDirectory() as scratch:
        root = Path(args.build_dir or scratch).resolve()
        print(f"C: per state at {args.count} states, ns; gcc {' '.join(flags)}; the scalar function called state by state "
              f"(arrays of structures), its _batch on structures of arrays; Pinocchio's C++ runtime per call")
        print(f"{'robot':<10}{'function':<20}{'scalar':>9}{'batch':>9}{'scalar/batch':>14}{'Pinocchio':>11}"
              f"{'Pin/batch':>11}{'batch gap':>11}")
        for name in args.c_robot:
            folder = root / name
            folder.mkdir(parents=True, exist_ok=True)
            robot = symdyn.load(name)
            dynamics = symdyn.derive(robot, progress=False)
            files = c.export(dynamics)
            for file_name, text in files.items():
                (folder / file_name).write_text(text)
            header = next(f for f in files if f.endswith(".h"))
            prefix = header.removesuffix("_dynamics.h")
            (folder / "bench_config.h").write_text(
                f'#define ROBOT_HEADER "{header}"\n#define SYMDYN(name) {prefix}_ ## name\n#define NQ {robot.nq}\n'
                f"#define DOF {robot.nv}\n#define COUNT {args.count}\n#define ROUNDS {args.rounds}\n")
            exe = folder / "time_batch"
            subprocess.run(["gcc", "-std=c99", *flags, "-I", str(folder), "-I", str(ROOT / "bench" / "c"),
                            str(ROOT / "bench" / "c" / "time_batch.c"), str(folder / f"{prefix}_dynamics.c"),
                            str(folder / f"{prefix}_dynamics_batch.c"), "-o", str(exe), "-lm"],
                           check=True)
            out = subprocess.run([str(exe)], check=True, capture_output=True, text=True).stdout.split("\n")
            times = {line.split()[1]: float(line.split()[2]) for line in out if line.startswith("time")}
            gaps = {line.split()[1]: float(line.split()[2]) for line in out if line.startswith("gap")}
            # Pinocchio's runtime: bench_c.py's harness on its states of the same robot
            model = bench_c.pinocchio_model(robot)
            rng = np.random.default_rng(args.seed)
            pin_states = {k: rng.uniform(-np.pi, np.pi, (64, robot.dof)) for k in ("q", "qd", "qdd")}
            pin_states["tau"] = rng.normal(size=(64, robot.dof)) * 10
            (folder / "bench_config.h").write_text(
                bench_c.config_header(prefix, header, model, pin_states, 301, robot))
            pin_args = argparse.Namespace(cxx="g++", eigen=None, pinocchio_library=False)
            label, theirs, _, why = bench_c.pinocchio_cxx(pin_args, folder, flags)
            for f, pin in (("mass_matrix", "crba"), ("inverse_dynamics", "rnea"), ("forward_dynamics", "aba")):
                scalar, batch = times[f"{f}_scalar"], times[f"{f}_batch"]
                pin_ns = theirs.get(pin)
                pin_cells = f"{pin_ns:>11.1f}{pin_ns / batch:>10.1f}x" if pin_ns else f"{'(' + why + ')':>22}"
                print(f"{name:<10}{f:<20}{scalar:>9.1f}{batch:>9.1f}{scalar / batch:>13.2f}x{pin_cells}{gaps[f]:>11.1e}")
    print()


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--part", action="append", choices=["jax", "torch", "c"], help="default: all three")
    parser.add_argument("--robot", action="append", choices=list(URDFS), help="URDFs of the JAX and PyTorch tables")
    parser.add_argument("--c-robot", action="append", help="bundled robots of the C table (default ur5, puma560)")
    parser.add_argument("--repeat", type=int, default=30)
    parser.add_argument("--count", type=int, default=4096, help="states of the C table")
    parser.add_argument("--rounds", type=int, default=51, help="rounds of the C table (median)")
    parser.add_argument("--build-dir")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    args.robot = args.robot or list(URDFS)
    args.c_robot = args.c_robot or ["ur5", "puma560"]
    print(f"symdyn {symdyn.__version__}, numpy {np.__version__}, {os.cpu_count()} CPUs\n")
    with tempfile.TemporaryDirectory() as scratch:
        args.scratch = scratch
        for part in args.part or ["jax", "torch", "c"]:
            if part == "c":
                c_part(args)
            else:
                frameworks(args, part)


if __name__ == "__main__":
    main()
