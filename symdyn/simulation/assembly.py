"""Closed chains at the position and velocity level: `assemble` solves the loop equations
phi(q) = 0 for the passive joints (`Link.actuated` false) by a damped Newton method on the generated
residual and constraint Jacobian (`loop_residual`, `constraint_jacobian` of the NumPy module or
of the compiled C, whichever `module` is), and `loop_velocities` gives the passive joints'
velocities that keep the loops closed, J_c qd = 0.

Each step is Levenberg-Marquardt's (J_p^T J_p + mu 1) delta = -J_p^T phi (redundant loop rows,
such as a planar four-bar's out-of-plane row, are consistent and cost nothing), q moved by delta
on the passive joints' groups (`integrate`), mu raised until |phi| decreases and lowered after
each success, so that near a solution the steps are Gauss-Newton's (quadratic convergence) and far
from it they do not overshoot into a singular configuration of the passive joints. The iteration stops when |phi|_inf <=
`tolerance` (default 1e-12) and fails after `iterations` (default 50) steps; it then starts again
from `restarts` (default 10) seeded random configurations of the passive joints, and then raises
an `AssemblyError` naming the residual: a configuration the actuated joints cannot reach (or
guesses in the basin of none).
"""

from __future__ import annotations

import numpy as np

from .configuration import integrate

__all__ = ["AssemblyError", "assemble", "loop_velocities", "closing_velocities"]

TOLERANCE = 1e-12
ITERATIONS = 50
RESTARTS = 10


class AssemblyError(ValueError):
    """The loops could not be closed (`assemble`)."""


def assemble(robot, module, q, *, tolerance: float = TOLERANCE, iterations: int = ITERATIONS,
             restarts: int = RESTARTS) -> np.ndarray:
    """q with its passive joints moved so that phi(q) = 0, the actuated ones as given (`q` is also
    the starting guess of the passive ones); if Newton's method fails from it, from up to
    `restarts` random configurations of the passive joints (`JointModel.random`, seeded: the same
    every run)."""
    passive = robot.passive_velocities()
    if not passive:
        raise AssemblyError(f"robot {robot.name!r} has no passive joints to assemble (mark them actuated = false)")
    q = np.asarray(q, dtype=float)
    rng = np.random.default_rng(0)
    start = robot.coordinate_index("q")
    for attempt in range(restarts + 1):
        guess = q.copy()
        if attempt:
            for i in robot.coordinates:
                link = robot.links[i]
                if not link.actuated:
                    guess[start[i]:start[i] + link.joint_model.nq] = link.joint_model.random(rng, 1)[0]
        try:
            return _newton(robot, module, guess, passive, tolerance, iterations)
        except AssemblyError as exc:
            failure = exc
    raise AssemblyError(f"{failure} (and from {restarts} random starts of the passive joints)")


def _newton(robot, module, q, passive, tolerance, iterations) -> np.ndarray:
    """Levenberg-Marquardt on the passive joints from `q` (see the module docstring)."""
    q = q.copy()

    def residual(q):
        return np.asarray(module.loop_residual(q), dtype=float).ravel()

    phi = residual(q)
    damping = None
    for _ in range(iterations + 1):
        error = float(np.max(np.abs(phi)))
        if error <= tolerance:
            return q
        J = np.asarray(module.constraint_jacobian(q), dtype=float)[:, passive]
        A, g = J.T @ J, J.T @ phi
        if damping is None:
            damping = 1e-6 * max(1.0, float(np.max(np.diag(A))))
        for _ in range(60):  # Levenberg-Marquardt: (J^T J + mu 1) delta = -J^T phi, mu raised until |phi| decreases
            step = np.zeros(robot.nv)
            step[passive] = np.linalg.solve(A + damping * np.eye(len(passive)), -g)
            trial = integrate(robot, q, step)
            trial_phi = residual(trial)
            if np.linalg.norm(trial_phi) < np.linalg.norm(phi):
                damping = max(damping / 4, 1e-300)
                break
            damping *= 4
        else:
            break  # no step decreases |phi|: a local minimum of |phi| (the loops cannot close from here)
        q, phi = trial, trial_phi
    raise AssemblyError(f"the loops of {robot.name!r} did not close in {iterations} Newton steps "
                        f"(|phi| = {error:.2e} > {tolerance:g}): the actuated joints cannot reach this configuration, "
                        "or the guess is too far from one")


def loop_velocities(robot, module, q, qd) -> np.ndarray:
    """qd with its passive entries solving J_c qd = 0 for the actuated ones as given
    (least squares, minimum norm)."""
    passive = robot.passive_velocities()
    qd = np.asarray(qd, dtype=float).copy()
    J = np.asarray(module.constraint_jacobian(q), dtype=float)
    active = [k for k in range(robot.nv) if k not in passive]
    qd[passive] = np.linalg.lstsq(J[:, passive], -J[:, active] @ qd[active], rcond=None)[0]
    return qd


def closing_velocities(module, q, qd) -> np.ndarray:
    """qd less its component off the loops' tangent space, in the least-squares sense
    (qd - J^+ J qd, J = J_c(q)): the velocity projection after each step of a closed chain's
    simulation, which moves every joint's velocity as little as it can (`loop_velocities` keeps
    the actuated ones)."""
    J = np.asarray(module.constraint_jacobian(q), dtype=float)
    return qd - np.linalg.lstsq(J, J @ qd, rcond=None)[0]
