"""Derivation speed and program size: symdyn vs sympy.physics.mechanics (Kane), same run.

    python bench/bench_derivation.py [--repeat 3] [--no-kane]

Prints, per robot and parameterization, the median seconds to derive every term's straight-line
program (`derive`'s default), the seconds to build the terms made from them on first use (forward
dynamics, the base regressor, the task-space terms), each program's multiplications/additions, then the Kane's-method baseline (mass matrix
and forcing of the same robot) and the numeric agreement of its mass matrix with symdyn's.
Reference figures (issue 2, this machine): SymPyBotics 9.6 s (PUMA, symbolic inertia) and 14.2 s
(Panda); Kane 9-13 s for a 6-joint arm's M and forcing.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np
import sympy as sp

import symdyn
from symdyn.model.inertia import body_in_joint_frame


def median_time(fn, repeat):
    times, result = [], None
    for _ in range(repeat):
        start = time.perf_counter()
        result = fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times), result


def kane_model(robot: symdyn.Robot):
    """The same serial robot in sympy.physics.mechanics, derived with Kane's method."""
    from sympy.physics import mechanics as me

    n = robot.dof
    q = me.dynamicsymbols(f"q1:{n + 1}")
    u = me.dynamicsymbols(f"u1:{n + 1}")
    N = me.ReferenceFrame("N")
    O = me.Point("O")
    O.set_vel(N, 0)
    frames, points, bodies, loads, kd = [N], [O], [], [], []
    g = sp.Matrix(robot.gravity)
    for i, link in enumerate(robot.links):
        parent_frame, parent_point = frames[-1], points[-1]
        R = sp.Matrix(link.X_tree[:3, :3])
        p = sp.Matrix(link.X_tree[:3, 3])
        fixed = me.ReferenceFrame(f"A{i + 1}")
        fixed.orient_explicit(parent_frame, R)  # columns: the fixed frame's axes in the parent
        frame = me.ReferenceFrame(f"B{i + 1}")
        axis = sp.Matrix(link.axis)
        axis_vec = sum((axis[k] * fixed.x if k == 0 else axis[k] * fixed.y if k == 1 else axis[k] * fixed.z) for k in range(3))
        origin = parent_point.locatenew(f"P{i + 1}", sum(p[k] * [parent_frame.x, parent_frame.y, parent_frame.z][k] for k in range(3)))
        if link.joint == "revolute":
            frame.orient_axis(fixed, axis_vec, q[i] + link.offset)
            frame.set_ang_vel(fixed, u[i] * axis_vec)
        else:
            frame.orient_axis(fixed, axis_vec, 0)
            origin = origin.locatenew(f"Q{i + 1}", (q[i] + link.offset) * axis_vec)
        origin.v2pt_theory(parent_point, N, parent_frame) if link.joint == "revolute" else origin.set_vel(N, origin.pos_from(O).dt(N).subs({qq.diff(): uu for qq, uu in zip(q, u)}))
        m, c, I = body_in_joint_frame(link)
        vec = lambda v: sum(v[k] * [frame.x, frame.y, frame.z][k] for k in range(3))  # noqa: E731
        com = origin.locatenew(f"C{i + 1}", vec(c))
        com.v2pt_theory(origin, N, frame)
        inertia = me.inertia(frame, I[0, 0], I[1, 1], I[2, 2], I[0, 1], I[1, 2], I[0, 2])
        bodies.append(me.RigidBody(f"L{i + 1}", com, frame, m, (inertia, com)))
        loads.append((com, m * sum(g[k] * [N.x, N.y, N.z][k] for k in range(3))))
        kd.append(q[i].diff() - u[i])
        frames.append(frame)
        points.append(origin)
    kane = me.KanesMethod(N, q_ind=q, u_ind=u, kd_eqs=kd)
    kane.kanes_equations(bodies, loads)
    return kane, q, u


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--no-kane", action="store_true")
    args = parser.parse_args(argv)
    cases = [
        ("puma560", "numeric"),
        ("puma560", "symbolic inertia (origin)"),
        ("puma560", "symbolic inertia (com)"),
        ("panda", "numeric"),
        ("panda", "symbolic inertia (origin)"),
        ("ur5", "numeric"),
    ]
    built = [t.name for t in symdyn.dynamics.registry.REGISTRY if not t.recursion and t.exported]  # on first use, by the exporters
    print(f"{'robot':10} {'parameters':28} {'all terms s':>11} {'+ built s':>9}  " + "  ".join(f"{t[:10]:>10}" for t in symdyn.TERMS + tuple(built)))
    results = {}
    for name, kind in cases:
        robot = symdyn.load(name)
        if "origin" in kind:
            robot = robot.with_symbolic_inertia(about="origin")
        elif "com" in kind:
            robot = robot.with_symbolic_inertia(about="com")
        seconds, d = median_time(lambda: symdyn.derive(robot), args.repeat)
        results[(name, kind)] = d
        start = time.perf_counter()
        ops = [d.program(t).operations() for t in symdyn.TERMS + tuple(built)]
        later = time.perf_counter() - start
        print(f"{name:10} {kind:28} {seconds:11.2f} {later:9.2f}  " + "  ".join(f"{o['mul']:>4}m/{o['add']:<4}a" for o in ops))
    tau = results[("puma560", "numeric")].tau.operations()
    C = results[("puma560", "numeric")].C.operations()
    print(f"\nPUMA 560 numeric: C program / tau program = {C['mul'] / tau['mul']:.2f} (multiplications)")
    if args.no_kane:
        return
    print("\nKane's method (sympy.physics.mechanics), mass matrix and forcing:")
    for name, kind in (("puma560", "numeric"), ("ur5", "numeric"), ("puma560", "symbolic inertia (com)")):
        robot = symdyn.load(name)
        if kind != "numeric":
            start = time.perf_counter()
            kane, q, u = kane_model(robot.with_symbolic_inertia(about="com"))
            kane.mass_matrix, kane.forcing
            print(f"  {name:10} {time.perf_counter() - start:8.2f} s   ({kind}; symdyn all terms: see the table)")
            continue
        start = time.perf_counter()
        kane, q, u = kane_model(robot)
        M = kane.mass_matrix
        forcing = kane.forcing
        seconds = time.perf_counter() - start
        rng = np.random.default_rng(0)
        qv = rng.normal(size=robot.dof)
        subs = dict(zip(q, qv))
        M_kane = np.array(M.xreplace(subs).evalf(), dtype=float)
        M_ours = np.array(results.get((name, "numeric"), symdyn.derive(robot, terms=["mass_matrix"])).M.evaluator()(qv), dtype=float)
        rotor = np.diag([float(l.gear_ratio**2 * l.motor_inertia) for l in robot.links])
        error = np.max(np.abs(M_kane + rotor - M_ours)) / np.max(np.abs(M_ours))
        print(f"  {name:10} {seconds:8.2f} s   (forcing has {sp.count_ops(forcing)} operations; |M_kane - M_symdyn| / |M| = {error:.1e})")


if __name__ == "__main__":
    main()
