"""`symdyn generate` as a user runs it: CPU seconds per case against its goal, Kane beside it.

    python bench/bench_generate.py [--repeat 3] [--skip-large]

Each case runs in a fresh process (import included), as the README's commands do, into a
temporary folder; the figure is the median over `--repeat` runs of the child's user + system CPU
time. The cases are the goals of the program-IR issue: the PUMA 560, the Panda URDF and solo12
with the defaults and every target, a 38-velocity humanoid (example-robot-data's talos_full_v2,
`--all-joints --floating`) with the C target and with every target, the regeneration of
`generated/` (all bundled robots, and the 9 there were when the goal was set), and the fully symbolic PUMA 560 (`--symbolic-inertia`, C target) against SymPy's
own Kane's method on the same 6-joint symbolic chain (`bench_derivation.kane_model`: its mass
matrix and forcing), timed the same way in the same run.
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
KANE = (
    "import sys; sys.path.insert(0, {here!r}); import symdyn; from bench_derivation import kane_model; "
    "kane, q, u = kane_model(symdyn.load('puma560').with_symbolic_inertia(about='com')); "
    "kane.mass_matrix, kane.forcing"
)
# the bundled robots when the goal of 20 s was set (later issues added fourbar, fivebar, delta, stewart, elastic2r)
FIRST_NINE = ("planar2r", "puma560", "puma560_mdh", "stanford", "ur5", "panda", "mr3link", "dual_puma560", "solo12")


def robots_dir() -> Path | None:
    """example-robot-data's robots folder, found as the tests find it."""
    sys.path.insert(0, str(HERE.parent / "tests"))
    try:
        from urdf_paths import find_robots_dir
    finally:
        sys.path.pop(0)
    return find_robots_dir()


def cpu_seconds(command: list[str], repeat: int) -> float:
    """The median user + system CPU seconds of `command` (run in a fresh temporary folder)."""
    times = []
    for _ in range(repeat):
        with tempfile.TemporaryDirectory() as folder:
            before = resource.getrusage(resource.RUSAGE_CHILDREN)
            done = subprocess.run([arg.replace("{out}", folder) for arg in command], capture_output=True, text=True,
                                  cwd=folder)
            after = resource.getrusage(resource.RUSAGE_CHILDREN)
        if done.returncode != 0:
            raise SystemExit(f"{' '.join(command)} failed:\n{done.stderr}")
        times.append(after.ru_utime - before.ru_utime + after.ru_stime - before.ru_stime)
    return statistics.median(times)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--skip-large", action="store_true", help="leave out the humanoid and the pipeline")
    args = parser.parse_args(argv)
    symdyn = [sys.executable, "-m", "symdyn", "generate"]
    root = robots_dir()
    cases = [("PUMA 560, defaults, all targets", [*symdyn, "puma560", "-o", "{out}/g"], 2.5)]
    if root is not None:
        cases.append(("Panda URDF --tip panda_hand_tcp, all targets",
                      [*symdyn, str(root / "panda_description/urdf/panda.urdf"), "--tip", "panda_hand_tcp", "-o", "{out}/g"], 4.0))
    cases.append(("solo12 (floating, all joints), all targets", [*symdyn, "solo12", "-o", "{out}/g"], 6.0))
    if root is not None and not args.skip_large:
        talos = [*symdyn, str(root / "talos_data/robots/talos_full_v2.urdf"), "--all-joints", "--floating", "-o", "{out}/g"]
        cases.append(("talos_full_v2 (nv 38, floating), C target", [*talos, "--target", "c"], 15.0))
        cases.append(("talos_full_v2 (nv 38, floating), all targets", talos, 30.0))
    if not args.skip_large:
        from symdyn.robots import NAMES

        cases.append((f"python -m symdyn.export.pipeline ({len(NAMES)} robots)", [sys.executable, "-m", "symdyn.export.pipeline", "{out}"], 20.0))
        cases.append(("  the 9 robots bundled when the goal was set",
                      [sys.executable, "-m", "symdyn.export.pipeline", "{out}", *FIRST_NINE], 20.0))
    print(f"{'case':48} {'CPU s':>7} {'goal s':>7}")
    for label, command, goal in cases:
        seconds = cpu_seconds(command, args.repeat)
        print(f"{label:48} {seconds:7.2f} {goal:7.1f}{'' if seconds <= goal else '   (over)'}", flush=True)
    symbolic = cpu_seconds([*symdyn, "puma560", "--symbolic-inertia", "--target", "c", "-o", "{out}/g"], args.repeat)
    kane = cpu_seconds([sys.executable, "-c", KANE.format(here=str(HERE))], args.repeat)
    print(f"{'PUMA 560 --symbolic-inertia, C target':48} {symbolic:7.2f}")
    print(f"{'  Kane (sympy.physics.mechanics), M and forcing':48} {kane:7.2f}   ratio {symbolic / kane:.2f} (goal 0.30)")


if __name__ == "__main__":
    os.environ.setdefault("PYTHONHASHSEED", "0")
    main()
