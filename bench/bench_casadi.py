"""Benchmark: symdyn's CasADi functions against a hand-written CasADi SX RNEA of the same arm.

    python bench/bench_casadi.py [--seed 0] [--calls 2000]

The arm is the UR5-like test robot (UR5 standard DH table and masses, random centres of mass and
inertias, tests/casadi_pinocchio_helpers.py). The reference is Craig's iterative Newton-Euler
(Introduction to Robotics 6.5) written directly on SX with the same numeric link data; its mass
matrix is the Jacobian of tau(q, 0, qdd) without gravity with respect to qdd. The table gives
`n_instructions` of each SX function and the time per evaluation in CasADi's virtual machine
(`Function.map` over many random states, so Python's call overhead is spread out).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import casadi as ca
import numpy as np
import sympy as sp

ROOT = Path(__file__).resolve().parent.parent
sys.path[:0] = [str(ROOT), str(ROOT / "tests")]

import symdyn  # noqa: E402
from casadi_pinocchio_helpers import ur5_like  # noqa: E402
from symdyn.export.casadi_export import to_casadi  # noqa: E402


def _array(matrix) -> np.ndarray:
    return np.array(sp.Matrix(matrix).evalf(), dtype=float)


def rnea(robot: symdyn.Robot, q, qd, qdd, f_tip, gravity: bool = True):
    """Craig's iterative Newton-Euler on CasADi SX for a numeric chain of revolute-Z joints (joint
    frames as in `symdyn.model.robot`): outward velocities and accelerations, inward forces and moments,
    tau_i = n_i . Z_i. Returns tau (n x 1 SX)."""
    n = robot.dof
    Z = ca.DM([0, 0, 1])
    w, wd = ca.SX.zeros(3), ca.SX.zeros(3)
    vd = ca.SX(-_array(robot.gravity)) if gravity else ca.SX.zeros(3)
    R, P, Pc, F, N = [], [], [], [], []
    for i, link in enumerate(robot.links):
        X = _array(link.X_tree)
        theta = q[i] + float(link.offset)
        c, s = ca.cos(theta), ca.sin(theta)
        Rz = ca.blockcat([[c, -s, 0], [s, c, 0], [0, 0, 1]])
        Ri = ca.mtimes(ca.DM(X[:3, :3]), Rz)  # ^{i-1}_{i}R
        Pi = ca.DM(X[:3, 3])
        B = _array(link.X_body)
        Pci = ca.DM(B[:3, :3] @ _array(link.com).ravel() + B[:3, 3])
        Ic = ca.DM(B[:3, :3] @ _array(link.inertia) @ B[:3, :3].T)
        m = float(link.mass)
        RT = Ri.T
        vd = ca.mtimes(RT, ca.cross(wd, Pi) + ca.cross(w, ca.cross(w, Pi)) + vd)
        Rw = ca.mtimes(RT, w)
        wd = ca.mtimes(RT, wd) + ca.cross(Rw, qd[i] * Z) + qdd[i] * Z
        w = Rw + qd[i] * Z
        vdc = ca.cross(wd, Pci) + ca.cross(w, ca.cross(w, Pci)) + vd
        F.append(m * vdc)
        N.append(ca.mtimes(Ic, wd) + ca.cross(w, ca.mtimes(Ic, w)))
        R.append(Ri)
        P.append(Pi)
        Pc.append(Pci)
    T = _array(robot.tool)
    f = ca.mtimes(ca.DM(T[:3, :3]), f_tip[:3])
    nm = ca.mtimes(ca.DM(T[:3, :3]), f_tip[3:]) + ca.cross(ca.DM(T[:3, 3]), f)
    tau = []
    for i in reversed(range(n)):
        if i < n - 1:
            f = ca.mtimes(R[i + 1], f)
            nm = ca.mtimes(R[i + 1], nm) + ca.cross(P[i + 1], f)
        nm = N[i] + nm + ca.cross(Pc[i], F[i])
        f = F[i] + f
        tau.append(nm[2])
    return ca.vertcat(*reversed(tau))


def has_friction(robot: symdyn.Robot) -> bool:
    return any(link.viscous or link.coulomb_pos or link.coulomb_neg for link in robot.links)


def rnea_function(robot: symdyn.Robot, *, friction: bool = False) -> ca.Function:
    """inverse_dynamics(q, qd, qdd) -> tau: `rnea` without tip wrench plus rotor inertia
    (gear_ratio^2 motor_inertia qdd, Pinocchio's armature), as Pinocchio's rnea computes; with
    `friction`, also F(qd) = B qd + Coulomb (Craig 6.9), as symdyn's inverse dynamics computes."""
    n = robot.dof
    q, qd, qdd = (ca.SX.sym(name, n) for name in ("q", "qd", "qdd"))
    tau = rnea(robot, q, qd, qdd, ca.SX.zeros(6))
    extra = []
    for i, link in enumerate(robot.links):
        tau_i = float(link.gear_ratio**2 * link.motor_inertia) * qdd[i]
        if friction:
            s = ca.sign(qd[i])
            odd, even = float((link.coulomb_pos - link.coulomb_neg) / 2), float((link.coulomb_pos + link.coulomb_neg) / 2)
            tau_i += float(link.viscous) * qd[i] + odd * s + even * s * s
        extra.append(tau_i)
    name = "rnea_friction" if friction else "rnea"
    return ca.Function(name, [q, qd, qdd], [tau + ca.vertcat(*extra)], ["q", "qd", "qdd"], ["tau"])


def seconds_per_call(f: ca.Function, calls: int, rng: np.random.Generator, repeats: int = 20) -> float:
    """The best of `repeats` timings of one mapped evaluation over `calls` random states, per state."""
    mapped = f.map(calls)
    args = [rng.uniform(-2, 2, (f.size1_in(k), calls)) for k in range(f.n_in())]
    mapped(*args)
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        mapped(*args)
        best = min(best, time.perf_counter() - start)
    return best / calls


def functions(robot: symdyn.Robot) -> dict[str, dict[str, ca.Function]]:
    """{"symdyn": ..., "rnea": ..., "rnea + cse": ...}, each with inverse_dynamics, mass_matrix and
    the Jacobian of inverse dynamics with respect to (q, qd)."""
    n = robot.dof
    q, qd, qdd, f_tip = (ca.SX.sym(name, k) for name, k in (("q", n), ("qd", n), ("qdd", n), ("f_tip", 6)))
    ours = to_casadi(symdyn.derive(robot))
    tau_ours = ours["inverse_dynamics"](q, qd, qdd, f_tip)
    tau = rnea(robot, q, qd, qdd, f_tip)
    M = ca.jacobian(rnea(robot, q, ca.SX.zeros(n), qdd, ca.SX.zeros(6), gravity=False), qdd)
    x = ca.vertcat(q, qd)
    inputs, names = [q, qd, qdd, f_tip], ["q", "qd", "qdd", "f_tip"]
    table = {}
    for label, simplify in (("rnea", lambda e: e), ("rnea + cse", ca.cse)):
        table[label] = {
            "inverse_dynamics": ca.Function("rnea", inputs, [simplify(tau)], names, ["tau"]),
            "mass_matrix": ca.Function("rnea_M", [q], [simplify(M)], ["q"], ["M"]),
            "jacobian d tau/d(q, qd)": ca.Function("rnea_J", inputs, [simplify(ca.jacobian(tau, x))], names, ["J"]),
        }
    table["symdyn"] = {
        "inverse_dynamics": ours["inverse_dynamics"],
        "mass_matrix": ours["mass_matrix"],
        "jacobian d tau/d(q, qd)": ca.Function("J", inputs, [ca.cse(ca.jacobian(tau_ours, x))], names, ["J"]),
    }
    return table


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seed", type=int, default=0, help="seed of the random inertias")
    parser.add_argument("--calls", type=int, default=2000, help="states per timing run")
    args = parser.parse_args(argv)
    robot = ur5_like(args.seed)
    table = functions(robot)
    rng = np.random.default_rng(args.seed)
    state = [rng.uniform(-2, 2, k) for k in (6, 6, 6, 6)]
    gap = max(
        float(np.max(np.abs(np.array(table["symdyn"][name](*state[: f.n_in()])) - np.array(f(*state[: f.n_in()])))))
        for name, f in table["rnea"].items()
    )
    print(f"UR5-like arm (seed {args.seed}), max |symdyn - RNEA| on a random state: {gap:.1e}")
    print(f"{'function':<26}{'implementation':<14}{'n_instructions':>16}{'us/call':>10}")
    for name in table["symdyn"]:
        for label in ("symdyn", "rnea", "rnea + cse"):
            f = table[label][name]
            print(f"{name:<26}{label:<14}{f.n_instructions():>16}{1e6 * seconds_per_call(f, args.calls, rng):>10.2f}")


if __name__ == "__main__":
    main()
