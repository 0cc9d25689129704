"""Identification of the PUMA 560's base parameters from a simulated experiment.

1. Excitation: a finite Fourier series per joint (Swevers et al. 1997), 5 harmonics of 0.1 Hz, so
   the motion is periodic (10 s); the coefficients are optimised with CasADi and IPOPT for a small
   condition number of the stacked base regressor, within the joint limits (less a margin) and
   speed limits, starting from random coefficients that respect them. The objective is
   log tr(G) + log tr(G^-1), G = W^T W, a smooth stand-in for cond(W)^2 (it lies between
   log cond(W)^2 and that plus 2 log p), on a coarse time grid; the limits are checked on a finer one.
2. Measurement: torques from the generated inverse dynamics (the NumPy module, in memory) on the
   optimised trajectory, plus Gaussian noise of 1 % of each joint's RMS torque.
3. Identification: `symdyn.identify` (ordinary least squares on the base regressor).
4. Validation: the identified parameters predict the torques of a second, random trajectory.

The same steps on the random starting trajectory show what the optimisation buys.

    python examples/identification.py            # the full run
    python examples/identification.py --short    # the quick version the tests run
    python examples/identification.py --csv samples.csv   # also write the measured samples, then
    symdyn identify puma560 --data samples.csv            # identifies the same parameters
"""

from __future__ import annotations

import argparse
import time
from dataclasses import dataclass

import casadi as ca
import numpy as np

import symdyn
from symdyn.export.casadi_export import function
from symdyn.identification import Samples, fourier_trajectory, random_fourier_coefficients, regressors, write_samples

ROBOT = "puma560"
FREQUENCY = 0.1  # Hz, the base frequency: one period is 10 s
HARMONICS = 5
SPEED_LIMITS = (1.0, 1.0, 1.0, 2.0, 2.0, 2.0)  # rad/s
MARGIN = 0.1  # of each joint's range, kept free at both ends
NOISE = 0.01  # torque noise, a fraction of each joint's RMS torque
# IPOPT's verdict in words: the excitation needs a well-conditioned trajectory, not the optimum
STATUS = {"Solve_Succeeded": "converged", "Solved_To_Acceptable_Level": "converged to the acceptable tolerance",
          "Maximum_Iterations_Exceeded": "stopped at the iteration limit, as intended: the last iterate is used"}


@dataclass(frozen=True)
class Excitation:
    """q_i(t) = q0_i + sum_l a_il / (w l) sin(w l t) - b_il / (w l) cos(w l t), w = 2 pi FREQUENCY."""

    a: np.ndarray  # (n, HARMONICS)
    b: np.ndarray
    q0: np.ndarray  # (n,)

    def at(self, t):
        """q, qd, qdd at the times t, each (len(t), n)."""
        return fourier_trajectory(t, self.a, self.b, self.q0, frequency=FREQUENCY)


def period_grid(points: int) -> np.ndarray:
    return np.arange(points) / (points * FREQUENCY)


def joint_box(robot) -> tuple[np.ndarray, np.ndarray]:
    """The joint limits less `MARGIN` of the range at both ends."""
    lower = np.array([float(link.limits[0]) for link in robot.links])
    upper = np.array([float(link.limits[1]) for link in robot.links])
    margin = MARGIN * (upper - lower)
    return lower + margin, upper - margin


def within_limits(robot, a, b, q0=None) -> Excitation:
    """The coefficients (a, b) scaled per joint to respect the speed limits and the joint box:
    without q0, as large as both allow and centred in the box; with q0, shrunk about q0 (clipped
    into the box) only as far as needed. Checked on a fine grid of one period, with a thousandth
    spare for what lies between its points."""
    lower, upper = joint_box(robot)
    q, qd, _ = fourier_trajectory(period_grid(5000), a, b, np.zeros(robot.dof), frequency=FREQUENCY)
    speed = 0.999 * np.array(SPEED_LIMITS) / np.abs(qd).max(axis=0)
    lower, upper = lower + 0.0005 * (upper - lower), upper - 0.0005 * (upper - lower)
    if q0 is None:
        top, bottom = q.max(axis=0), q.min(axis=0)
        scale = np.minimum(speed, (upper - lower) / (top - bottom))
        q0 = (lower + upper) / 2 - (top + bottom) / 2 * scale
    else:
        q0 = np.clip(q0, lower, upper)
        with np.errstate(divide="ignore"):
            room = np.minimum(np.where(q.max(axis=0) > 0, (upper - q0) / q.max(axis=0), np.inf),
                              np.where(q.min(axis=0) < 0, (lower - q0) / q.min(axis=0), np.inf))
        scale = np.minimum(1.0, np.minimum(speed, room))
    return Excitation(a * scale[:, None], b * scale[:, None], np.asarray(q0, dtype=float))


def random_excitation(robot, rng) -> Excitation:
    """Random coefficients, as large as the limits allow (`within_limits`)."""
    return within_limits(robot, *random_fourier_coefficients(robot.dof, rng, harmonics=HARMONICS, qd_max=1.0))


def optimise(robot, base_regressor, start: Excitation, *, iterations: int, grid: int = 50, checks: int = 200) -> tuple[Excitation, dict]:
    """Coefficients (a, b, q0) that make the base regressor, stacked at `grid` points of one
    period, well conditioned, with q within the joint box and |qd| within the speed limits at
    `checks` points; IPOPT (limited-memory Hessian), at most `iterations` iterations, from `start`."""
    n = robot.dof
    Y = function(base_regressor, "Y_b").map(grid)
    p = base_regressor.shape[1]
    w = 2 * np.pi * FREQUENCY * np.arange(1, HARMONICS + 1)

    opti = ca.Opti()
    a, b, q0 = opti.variable(n, HARMONICS), opti.variable(n, HARMONICS), opti.variable(n)

    def trajectory(t):  # linear in (a, b, q0): q, qd, qdd as n x len(t)
        s, c = ca.DM(np.sin(np.outer(w, t))), ca.DM(np.cos(np.outer(w, t)))
        over, times = ca.DM(np.tile(1 / w, (n, 1))), ca.DM(np.tile(w, (n, 1)))
        q = ca.repmat(q0, 1, len(t)) + ca.mtimes(a * over, s) - ca.mtimes(b * over, c)
        return q, ca.mtimes(a, c) + ca.mtimes(b, s), ca.mtimes(b * times, c) - ca.mtimes(a * times, s)

    blocks = Y(*trajectory(period_grid(grid)))  # n x (p grid): one n x p block per time
    W = ca.vertcat(*[blocks[:, k * p:(k + 1) * p] for k in range(grid)])
    G = ca.mtimes(W.T, W)
    opti.minimize(ca.log(ca.trace(G)) + ca.log(ca.trace(ca.solve(G, ca.MX.eye(p), "lapackqr", {}))))
    lower, upper = joint_box(robot)
    q, qd, _ = trajectory(period_grid(checks))
    speed = ca.DM(np.tile(SPEED_LIMITS, (checks, 1)).T)
    opti.subject_to(opti.bounded(ca.DM(np.tile(lower, (checks, 1)).T), q, ca.DM(np.tile(upper, (checks, 1)).T)))
    opti.subject_to(opti.bounded(-speed, qd, speed))
    opti.set_initial(a, start.a)
    opti.set_initial(b, start.b)
    opti.set_initial(q0, start.q0)
    opti.solver("ipopt", {"print_time": False},
                {"print_level": 0, "sb": "yes", "hessian_approximation": "limited-memory", "max_iter": iterations,
                 "tol": 1e-4})
    solution = opti.solve_limited()  # an iteration limit is an answer here
    # an interior-point iterate stopped early may overstep a limit a little, or between the checks
    found = within_limits(robot, np.array(solution.value(a)).reshape(n, HARMONICS),
                          np.array(solution.value(b)).reshape(n, HARMONICS), np.array(solution.value(q0)).reshape(n))
    stats = solution.stats()
    return found, {"status": STATUS.get(stats["return_status"], stats["return_status"]), "iterations": int(stats["iter_count"])}


def measure(module, excitation: Excitation, rate: float, rng, noise: float = NOISE) -> tuple[Samples, np.ndarray]:
    """One period sampled at `rate` Hz: the exact torques of the generated inverse dynamics plus
    Gaussian noise of `noise` times each joint's RMS torque; (samples, exact torques)."""
    t = np.arange(0.0, 1 / FREQUENCY, 1 / rate)
    q, qd, qdd = excitation.at(t)
    tau = module.inverse_dynamics(q, qd, qdd)
    sigma = noise * np.sqrt(np.mean(tau**2, axis=0))
    return Samples(q=q, qd=qd, qdd=qdd, tau=tau + sigma * rng.normal(size=tau.shape), t=t), tau


def evaluate(module, regressors, samples: Samples, validation: tuple) -> dict:
    """Identify from `samples` (`regressors`: what `symdyn.identify` takes as the model, here
    derived once for both runs); the parameter errors against the model's own BASE_VALUES and the
    torque error on the validation trajectory (q, qd, qdd, exact tau), relative to the largest
    joint's RMS torque there."""
    fit = symdyn.identify(regressors, samples)
    beta = module.BASE_VALUES
    error = fit.estimates - beta
    q, qd, qdd, tau = validation
    predicted = fit.predict(module.base_regressor(q, qd, qdd))
    scale = float(np.max(np.sqrt(np.mean(tau**2, axis=0))))
    well = fit.relative_std < 10
    return {
        "fit": fit,
        "condition_number": fit.condition_number,
        "beta_error": float(np.linalg.norm(error) / np.linalg.norm(beta)),
        "error_in_std": float(np.sqrt(np.mean((error / fit.std) ** 2))),
        "well_identified": int(np.sum(well)),
        "well_identified_error": float(np.median(np.abs(error[well]) / np.abs(beta[well]))),
        "held_out": np.sqrt(np.mean((predicted - tau) ** 2, axis=0)) / scale,
    }


def main(short: bool = False, seed: int = 0, csv: str | None = None, quiet: bool = False) -> dict:
    """The whole experiment; `short` optimises for fewer iterations and samples at 50 Hz instead of
    100 Hz. Returns the figures (and prints them unless `quiet`)."""
    say = (lambda *args: None) if quiet else print
    start_time = time.perf_counter()
    robot = symdyn.load(ROBOT)
    dynamics = symdyn.derive(robot)
    module = dynamics.numpy()
    model = regressors(dynamics)
    rng = np.random.default_rng(seed)
    start = random_excitation(robot, rng)
    optimising = time.perf_counter()
    excitation, solver = optimise(robot, dynamics.program("base_regressor"), start, iterations=15 if short else 40)
    optimising = time.perf_counter() - optimising
    rate = 50.0 if short else 100.0

    lower, upper = joint_box(robot)
    q, qd, _ = excitation.at(period_grid(20000))
    inside = bool(np.all(q >= lower - 1e-9) and np.all(q <= upper + 1e-9) and np.all(np.abs(qd) <= np.array(SPEED_LIMITS) + 1e-9))

    held_out = random_excitation(robot, np.random.default_rng(seed + 1))
    t = np.arange(0.0, 1 / FREQUENCY, 1 / rate)
    qv, qdv, qddv = held_out.at(t)
    validation = (qv, qdv, qddv, module.inverse_dynamics(qv, qdv, qddv))
    results = {}
    for name, trajectory in (("random", start), ("optimised", excitation)):
        samples, _ = measure(module, trajectory, rate, np.random.default_rng(seed + 2))
        results[name] = evaluate(module, model, samples, validation)
        if name == "optimised" and csv:
            write_samples(csv, samples)
    seconds = time.perf_counter() - start_time

    n_beta = len(module.BASE_PARAMETERS)
    say(f"{robot.name}: {robot.dof} joints, {n_beta} base parameters; {len(t)} samples per trajectory "
        f"({1 / FREQUENCY:.0f} s at {rate:.0f} Hz), torque noise {100 * NOISE:.0f} % of each joint's RMS")
    say(f"excitation: {HARMONICS} harmonics of {FREQUENCY} Hz; IPOPT {solver['iterations']} iterations "
        f"({solver['status']}) in {optimising:.1f} s; within the joint limits less {100 * MARGIN:.0f} % and the "
        f"speed limits: {'yes' if inside else 'NO'}")
    say("")
    say(f"{'':44} {'random':>12} {'optimised':>12}")
    rows = [
        ("condition number of the base regressor", "condition_number", "{:12.4g}"),
        ("base parameter error |beta^ - beta| / |beta|", "beta_error", "{:11.3f}%"),
        ("RMS of (beta^ - beta) / std (1 if honest)", "error_in_std", "{:12.2f}"),
        ("parameters with relative std < 10 %", "well_identified", "{:12d}"),
        ("  their median relative error", "well_identified_error", "{:11.2f}%"),
    ]
    for label, key, fmt in rows:
        values = [results[r][key] * (100 if fmt.endswith("%") else 1) for r in ("random", "optimised")]
        say(f"{label:44} " + " ".join(fmt.format(v) for v in values))
    for r in ("random", "optimised"):
        say(f"held-out torque RMS error per joint, % of the largest joint's RMS torque ({r}): "
            + "  ".join(f"{100 * x:.2f}" for x in results[r]["held_out"]))
    if not short and not quiet:
        fit, beta = results["optimised"]["fit"], module.BASE_VALUES
        say("")
        say(f"{'parameter':10} {'model':>12} {'identified':>12} {'std':>10} {'error/std':>9}")
        for name, true, est, std in zip(module.BASE_PARAMETERS, beta, fit.estimates, fit.std):
            say(f"{name:10} {true:12.5g} {est:12.5g} {std:10.3g} {(est - true) / std:9.2f}")
    if csv:
        say(f"\nwrote the measured samples of the optimised trajectory to {csv}: try `symdyn identify {ROBOT} --data {csv}`")
    say(f"\ntotal {seconds:.1f} s (derivation, optimisation, two identifications)")
    return {"results": results, "solver": solver, "inside_limits": inside, "seconds": seconds,
            "optimisation_seconds": optimising, "excitation": excitation, "start": start}


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--short", action="store_true", help="the quick version the tests run")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--csv", metavar="FILE", help="also write the measured samples of the optimised trajectory")
    options = parser.parse_args()
    main(short=options.short, seed=options.seed, csv=options.csv)
