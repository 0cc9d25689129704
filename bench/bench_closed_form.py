"""Benchmark of `symdyn.closed_forms.simplify.closed_forms`: operation counts and seconds per term.

    python bench/bench_closed_form.py                  # the bundled PUMA 560
    python bench/bench_closed_form.py --robot ur5 --robot panda
    python bench/bench_closed_form.py --random         # PUMA kinematics, random full inertias
    python bench/bench_closed_form.py --trigsimp       # sympy.trigsimp baseline on a small arm

Columns: `ops` is `count_ops` of the closed form (distinct entries; M's upper triangle), `poly ops`
the bare polynomial (expanded and reduced by s^2 + c^2 = 1, no angle sums, no grouping), `seconds`
the closed-form time (the derivation time is printed apart).
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import sympy as sp

import symdyn
from symdyn.closed_forms.simplify import closed_forms

TERMS = ("mass_matrix", "coriolis_vector", "gravity_vector", "friction")


def random_inertia_puma(seed: int = 0) -> symdyn.Robot:
    """The PUMA 560's DH kinematics with random masses, centres of mass and full (non-diagonal)
    inertias: no zero to help the simplification."""
    rng = np.random.default_rng(seed)
    puma = symdyn.load("puma560")
    rows = []
    for row in puma.table:
        a, b = rng.uniform(0.02, 0.1, 2)
        c = rng.uniform(abs(a - b) + 1e-3, a + b)
        Q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
        I = Q @ np.diag([a, b, c]) @ Q.T
        rows.append(
            symdyn.DH(a=row.a, alpha=row.alpha, d=row.d, theta=row.theta, mass=float(rng.uniform(0.5, 20)),
                      com=tuple(rng.uniform(-0.2, 0.2, 3)), inertia=(I[0, 0], I[1, 1], I[2, 2], I[0, 1], I[1, 2], I[0, 2]))
        )
    return symdyn.from_dh(rows, name="puma_random_inertia")


def table(robot: symdyn.Robot) -> None:
    start = time.perf_counter()
    dynamics = symdyn.derive(robot, terms=TERMS)
    derived = time.perf_counter() - start
    forms = closed_forms(dynamics, TERMS)
    print(f"\n{robot.name} ({robot.dof} joints), derivation {derived:.2f} s")
    print(f"{'term':<18}{'ops':>9}{'poly ops':>10}{'program ops':>13}{'seconds':>9}")
    total = 0.0
    for name, form in forms.items():
        program_ops = sum(dynamics.programs[name].operations().values())
        print(f"{name:<18}{form.total_ops:>9}{form.polynomial_ops:>10}{program_ops:>13}{form.seconds:>9.2f}")
        total += form.seconds
    print(f"{'total':<18}{'':>32}{total:>9.2f}")


def trigsimp_baseline(name: str = "mr3link") -> None:
    """sympy.trigsimp on the inlined mass matrix of a small arm (it takes minutes at 5-6 joints)."""
    dynamics = symdyn.derive(symdyn.load(name), terms=("mass_matrix",))
    program = dynamics.programs["mass_matrix"]
    start = time.perf_counter()
    M = program.inlined()
    n = M.shape[0]
    ops = sum(sp.count_ops(sp.trigsimp(M[i, j])) for i in range(n) for j in range(i, n))
    seconds = time.perf_counter() - start
    form = closed_forms(dynamics, ("mass_matrix",))["mass_matrix"]
    print(f"\ntrigsimp baseline, {name} mass matrix")
    print(f"{'method':<18}{'ops':>9}{'seconds':>9}")
    print(f"{'trigsimp':<18}{ops:>9}{seconds:>9.2f}")
    print(f"{'closed_form':<18}{form.total_ops:>9}{form.seconds:>9.2f}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robot", action="append", help="bundled robot name (repeatable); default puma560")
    parser.add_argument("--random", action="store_true", help="also the PUMA with random full inertias")
    parser.add_argument("--trigsimp", action="store_true", help="also the trigsimp baseline on a 3-joint arm")
    args = parser.parse_args()
    for name in args.robot or ["puma560"]:
        table(symdyn.load(name))
    if args.random:
        table(random_inertia_puma())
    if args.trigsimp:
        trigsimp_baseline()


if __name__ == "__main__":
    main()
