"""Benchmark: the generated functions called from Python. One call of inverse dynamics, and a batch
of 10,000 states, through `dynamics.compiled()` (the generated C over ctypes, one C loop per
batch), `dynamics.numpy()` (the NumPy module) and `pinocchio.rnea` (one Python call per state).

    python bench/bench_python.py                 # the bundled UR5
    python bench/bench_python.py --robot panda

Times are the median of ROUNDS rounds (a single call: of 2,000 calls each). symdyn's inverse
dynamics includes friction and rotor inertia; the bundled UR5 has neither, so it is Pinocchio's
rnea on the same model (`symdyn.check.oracles.to_pinocchio`), checked before the timings are printed.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

import symdyn

ROUNDS = 7
CALLS = 2000
BATCH = 10_000


def median_time(f, repeat: int) -> float:
    """Seconds per call of f(), the median of ROUNDS rounds of `repeat` calls."""
    rounds = []
    for _ in range(ROUNDS):
        start = time.perf_counter()
        for _ in range(repeat):
            f()
        rounds.append((time.perf_counter() - start) / repeat)
    return statistics.median(rounds)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robot", default="ur5")
    args = parser.parse_args()
    robot = symdyn.load(args.robot)
    start = time.perf_counter()
    dynamics = symdyn.derive(robot)
    derived = time.perf_counter() - start
    start = time.perf_counter()
    m = dynamics.numpy()
    rendered = time.perf_counter() - start
    start = time.perf_counter()
    c = dynamics.compiled()
    built = time.perf_counter() - start
    n = robot.dof
    rng = np.random.default_rng(0)
    q, qd, qdd = rng.uniform(-np.pi, np.pi, (3, BATCH, n))
    rows = []
    one = (q[0], qd[0], qdd[0])
    assert np.allclose(c.inverse_dynamics(*one), m.inverse_dynamics(*one), rtol=1e-12, atol=1e-12)
    rows.append(("compiled C (ctypes)", median_time(lambda: c.inverse_dynamics(*one), CALLS),
                 median_time(lambda: c.inverse_dynamics(q, qd, qdd), 1)))
    rows.append(("NumPy module", median_time(lambda: m.inverse_dynamics(*one), CALLS),
                 median_time(lambda: m.inverse_dynamics(q, qd, qdd), 1)))
    try:
        import pinocchio as pin

        from symdyn.check.oracles import to_pinocchio
    except ImportError:
        pin = None
    if pin is not None:
        model = to_pinocchio(robot, armature=True)
        data = model.createData()
        rigid = m.inverse_dynamics(*one) - m.friction(one[1])
        assert np.allclose(pin.rnea(model, data, *one), rigid, rtol=1e-10, atol=1e-10)

        def loop():
            for a, b, d in zip(q, qd, qdd):
                pin.rnea(model, data, a, b, d)

        rows.append(("pinocchio.rnea (Python loop)", median_time(lambda: pin.rnea(model, data, *one), CALLS),
                     median_time(loop, 1)))
    print(f"{robot.name}: {n} joints; derived in {derived:.1f} s, NumPy module in {rendered:.1f} s, "
          f"compiled in {built:.1f} s (cached on disk afterwards)")
    print(f"{'inverse dynamics':30} {'one call':>12} {f'batch of {BATCH:,}':>18} {'per state':>12}")
    for name, single, batch in rows:
        print(f"{name:30} {single * 1e6:9.2f} us {batch * 1e3:15.2f} ms {batch / BATCH * 1e9:9.0f} ns")


if __name__ == "__main__":
    main()
