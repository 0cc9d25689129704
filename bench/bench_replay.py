"""Replay symdyn's programs through SymPy and through the IR, and time operator-overloaded
construction.

    python bench/bench_replay.py [--repeat 3] [--robots puma560,panda]

(1) SymPy: a fresh symdyn `Recorder` re-records every assignment (`expr.xreplace(table)`, then the
    recorder, then `Recorder.program`'s pruned program): symdyn's `Merger.add`, what building the
    expressions costs today. SymPy's global cache is cleared before each run (the derivation has
    just filled it with these very expressions).
(2) IR: `ir.replay` lowers every assignment with its symbols mapped to the earlier nodes, records
    it, and prunes.

Times are `time.process_time`, the median of `--repeat` runs. After the derivations the objects
alive are moved out of the garbage collector's reach (`gc.freeze`), so that neither side pays for
traversing the derivation's expressions. Operations are mul + add as symdyn's `count_operations`
counts them (`Program.operations` on both sides).

Then a synthetic recursion written once for numbers (3x3 rotations of sin/cos of the inputs
times vectors, Craig's outward velocity pass on a DH chain) runs on IR nodes and on SymPy
expressions with a recorder; a counting scalar gives the number of arithmetic operations it
performs, hence the cost per operation.
"""

from __future__ import annotations

import argparse
import gc
import math
import os
import statistics
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, os.pardir, "tests"))
from symdyn.programs import ir  # noqa: E402
from urdf_paths import find_robots_dir  # noqa: E402


def panda_urdf() -> str:
    """example-robot-data's panda.urdf (where the tests find it)."""
    robots = find_robots_dir()
    if robots is None:
        raise FileNotFoundError("example-robot-data is not installed")
    return str(robots / "panda_description" / "urdf" / "panda.urdf")


def recorder_class():
    """symdyn's Recorder."""
    from symdyn.programs.program import Recorder

    return Recorder


def load(robot: str):
    import symdyn

    if robot == "panda":
        return symdyn.load(panda_urdf(), tip="panda_hand_tcp")
    return symdyn.load(robot)


def sympy_replay(Recorder, program):
    """symdyn's Merger.add + Merger.program on a fresh recorder."""
    record = Recorder("x", [s for _, group in program.inputs for s in group])
    table = {}
    for symbol, expr in program.assignments:
        table[symbol] = record(expr.xreplace(table), name=symbol.name)
    return record.program(program.name, program.inputs, program.outputs.xreplace(table))


def timed(f, repeat: int, before=None):
    times = []
    result = None
    for _ in range(repeat):
        if before is not None:
            before()
        t0 = time.process_time()
        result = f()
        times.append(time.process_time() - t0)
    return statistics.median(times), result


def replay_table(robots, repeat: int) -> None:
    from sympy.core.cache import clear_cache

    Recorder = recorder_class()
    derived = {}
    for robot in robots:
        t0 = time.process_time()
        import symdyn

        derived[robot] = symdyn.derive(load(robot)).programs
        print(f"# derived {robot} in {time.process_time() - t0:.1f} s (not timed below)")
    gc.collect()
    gc.freeze()
    header = (f"{'robot':8s} {'program':18s} {'assign':>6s} {'IR asg':>6s} {'SymPy ops':>9s} {'IR ops':>7s} "
              f"{'SymPy s':>8s} {'IR s':>7s} {'speedup':>7s}")
    print(header)
    print("-" * len(header))
    for robot in robots:
        total = [0, 0, 0, 0, 0.0, 0.0]
        for name, p in derived[robot].items():
            t_sympy, _ = timed(lambda: sympy_replay(Recorder, p), repeat, clear_cache)
            t_ir, q = timed(lambda: ir.replay(p), repeat)
            ops_s, ops_i = p.operations(), q.operations()
            n_s, n_i = ops_s["mul"] + ops_s["add"], ops_i["mul"] + ops_i["add"]
            row = [len(p.assignments), len(q.assignments), n_s, n_i, t_sympy, t_ir]
            total = [a + b for a, b in zip(total, row)]
            print(f"{robot:8s} {name:18s} {row[0]:6d} {row[1]:6d} {n_s:9d} {n_i:7d} {t_sympy:8.4f} {t_ir:7.4f} "
                  f"{t_sympy / max(t_ir, 1e-9):6.1f}x")
        print(f"{robot:8s} {'TOTAL':18s} {total[0]:6d} {total[1]:6d} {total[2]:9d} {total[3]:7d} {total[4]:8.3f} "
              f"{total[5]:7.3f} {total[4] / max(total[5], 1e-9):6.1f}x")
        print("-" * len(header))
    gc.unfreeze()


# --------------------------------------------------------------------------- synthetic recursion

def dh_rotation(c, s, alpha):
    """Rz(theta) Rx(alpha) with c, s the cosine and sine of theta (exact for alpha in 0, +-pi/2)."""
    exact = {0.0: (1, 0), math.pi / 2: (0, 1), -math.pi / 2: (0, -1)}
    ca, sa = exact.get(alpha, (math.cos(alpha), math.sin(alpha)))
    return [[c, -s * ca, s * sa], [s, c * ca, -c * sa], [0, sa, ca]]


def times_transpose(R, v):
    return [R[0][k] * v[0] + R[1][k] * v[1] + R[2][k] * v[2] for k in range(3)]


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def chain(q, qd, qdd, lib, record, alphas, lengths):
    """Craig's outward pass on a DH chain (w, wd, vd of every link, each component recorded),
    written for numbers: `lib` gives sin and cos."""
    w = [0, 0, 0]
    wd = [0, 0, 0]
    vd = [0, 0, 9.81]
    out = []
    for i, (alpha, length) in enumerate(zip(alphas, lengths)):
        c, s = record(lib.cos(q[i])), record(lib.sin(q[i]))
        R = dh_rotation(c, s, alpha)
        P = [length, 0, 0]
        lin = [record(x) for x in [a + b for a, b in zip(vd, [u + v for u, v in zip(cross(wd, P), cross(w, cross(w, P)))])]]
        Rw = [record(x) for x in times_transpose(R, w)]
        Rwd = [record(x) for x in times_transpose(R, wd)]
        w = [record(x) for x in [Rw[0], Rw[1], Rw[2] + qd[i]]]
        wd = [record(x) for x in [a + b for a, b in zip(Rwd, cross(Rw, [0, 0, qd[i]]))]]
        wd[2] = record(wd[2] + qdd[i])
        vd = [record(x) for x in times_transpose(R, lin)]
        out += w + wd + vd
    return out


class Counting:
    """A scalar that counts the arithmetic operations performed on it."""

    __slots__ = ()
    count = 0

    def _op(self, other=None):
        Counting.count += 1
        return self

    __add__ = __radd__ = __sub__ = __rsub__ = __mul__ = __rmul__ = __truediv__ = __neg__ = _op


class CountingLib:
    @staticmethod
    def sin(x):
        Counting.count += 1
        return Counting()

    cos = sin


def synthetic(links: int, repeat: int) -> None:
    import sympy as sp
    from sympy.core.cache import clear_cache

    Recorder = recorder_class()
    alphas = [(-math.pi / 2, math.pi / 2, 0.0, 0.3)[i % 4] for i in range(links)]
    lengths = [(0.0, 0.4318, 0.0203, 0.25)[i % 4] for i in range(links)]

    def run_ir():
        g = ir.Graph()
        q, qd, qdd = (g.inputs([f"{k}{i + 1}" for i in range(links)]) for k in ("q", "qd", "qdd"))
        return chain(q, qd, qdd, ir, g.record, alphas, lengths), g

    def run_sympy():
        q, qd, qdd = ([sp.Symbol(f"{k}{i + 1}", real=True) for i in range(links)] for k in ("q", "qd", "qdd"))
        record = Recorder("x", q + qd + qdd)
        return chain(q, qd, qdd, sp, record, alphas, lengths), record

    Counting.count = 0
    scalars = [Counting() for _ in range(links)]
    chain(scalars, scalars, scalars, CountingLib, lambda x: x, alphas, lengths)
    ops = Counting.count
    t_ir, (_, g) = timed(run_ir, repeat)
    t_sympy, (_, record) = timed(run_sympy, repeat, clear_cache)
    print(f"\n# synthetic outward pass, {links} links: {ops} arithmetic operations (+, -, *, unary -, sin, cos) "
          f"in the generic code")
    print(f"{'':8s} {'seconds':>8s} {'us/op':>7s} {'variables':>9s}")
    print(f"{'SymPy':8s} {t_sympy:8.4f} {1e6 * t_sympy / ops:7.2f} {len(record.assignments):9d}")
    print(f"{'IR':8s} {t_ir:8.4f} {1e6 * t_ir / ops:7.2f} {len(g.variables):9d}")
    print(f"{'speedup':8s} {t_sympy / max(t_ir, 1e-9):7.1f}x")


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--robots", default="puma560,panda")
    parser.add_argument("--links", type=int, default=12)
    args = parser.parse_args(argv)
    replay_table([r for r in args.robots.split(",") if r], args.repeat)
    synthetic(args.links, args.repeat)


if __name__ == "__main__":
    main()
