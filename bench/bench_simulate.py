"""Benchmark: `simulate`'s accuracy and run time per robot and integrator, side by side in one run.

    python bench/bench_simulate.py                       # UR5, Z1 (gripper, friction), solo12 falling
    python bench/bench_simulate.py --robots ur5 --duration 1

For each robot: the defaults (dopri5, rtol = atol = 1e-11), dopri5 at 1e-8, fixed-step RK4 at the
old default step (0.5 ms) and CVODES at the defaults, each against a converged run (dopri5 at
1e-13): the largest error of q and qd over the samples, the energy balance |E - E(0) - W + D|, the
accepted steps, and the median wall time of `--repeat` runs (the compiled C forward dynamics).
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path[:0] = [str(ROOT), str(ROOT / "tests")]

import symdyn  # noqa: E402
from symdyn.simulation.integration import SimulationError, neutral, simulate  # noqa: E402

RUNS = {
    "dopri5 (defaults)": dict(integrator="dopri5"),
    "dopri5 1e-8": dict(integrator="dopri5", rtol=1e-8, atol=1e-8),
    "rk4 0.5 ms": dict(integrator="rk4", step=5e-4),
    "cvodes (defaults)": dict(integrator="cvodes"),
}


def robots(names):
    from urdf_paths import find_robots_dir

    folder = find_robots_dir()
    cases = {
        "ur5": lambda: (symdyn.load("ur5"), [0.3, -1.0, 0.5, 0.2, 0.1, 0.0]),
        "z1": lambda: (symdyn.load(str(folder / "z1_description/urdf/z1.urdf")), [0, 1.0, -1.0, 0, 0, 0, -0.5]),
        "solo12": lambda: (symdyn.load("solo12"), None),
    }
    for name in names:
        robot, q0 = cases[name]()
        yield name, robot, (neutral(robot) if q0 is None else np.array(q0, float))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robots", default="ur5,z1,solo12")
    parser.add_argument("--duration", type=float, default=2.0)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    print(f"{'robot':8} {'integrator':18} {'wall s':>7} {'steps':>7} {'max |q err|':>12} {'max |qd err|':>12} {'balance J':>10}")
    for name, robot, q0 in robots(args.robots.split(",")):
        dynamics = symdyn.derive(robot)
        duration = 0.3 if robot.floating else args.duration
        simulate(dynamics, min(duration, 0.01), q0=q0)  # compile once
        converged = simulate(dynamics, duration, q0=q0, rtol=1e-13, atol=1e-13)
        for label, options in RUNS.items():
            times, run = [], None
            try:
                for _ in range(args.repeat):
                    start = time.perf_counter()
                    run = simulate(dynamics, duration, q0=q0, **options)
                    times.append(time.perf_counter() - start)
            except SimulationError as exc:
                print(f"{name:8} {label:18} failed: {exc}", flush=True)
                continue
            q_err = float(np.abs(run.q - converged.q).max())
            qd_err = float(np.abs(run.qd - converged.qd).max())
            steps = "-" if options["integrator"] == "cvodes" else str(run.steps)
            print(f"{name:8} {label:18} {statistics.median(times):7.2f} {steps:>7} {q_err:12.2e} {qd_err:12.2e} "
                  f"{float(np.abs(run.balance).max()):10.2e}", flush=True)


if __name__ == "__main__":
    main()
