"""Forward dynamics in time: integrate qdd = forward_dynamics(q, qd, tau) from an initial state.

`simulate` runs the classical fourth-order Runge-Kutta method at a fixed step on the generated
functions (the compiled C when a compiler is there, `Dynamics.compiled`, else the NumPy module,
`Dynamics.numpy`), or CasADi's CVODES (variable-order BDF with error control) on the CasADi
functions, reporting the state at the same fixed grid. The torque is zero, a constant vector, or a
computed-torque controller tau = inverse_dynamics(q, qd, Kp (q_ref - q) - Kd qd) (Craig 10.4;
for the exact model it makes the error obey e'' + Kd e' + Kp e = 0), evaluated at every stage.

The total energy E = T + U (`kinetic_energy`, `potential_energy`) comes with every sample: for a
passive frictionless arm it stays constant, so its drift measures the integration error.

A floating base (Pinocchio's free-flyer, q = (p, quaternion x y z w, joints), v = (linear, angular
velocity in the base frame, joints)), a ball joint (a quaternion, v the angular velocity) and a
planar joint (x, y, cos, sin; v the planar twist) move on their groups SE(3), SO(3), SE(2): RK4's
stages and its step advance q by `integrate` (q (+) theta, the group's exponential, as
Pinocchio's `integrate`; a sum for the other joints), with each stage's theta rate
`dexp_inverse(theta, v)` (Runge-Kutta-Munthe-Kaas, order 4 on the groups: without it, order 2),
so the quaternions stay unit quaternions; CVODES integrates dq/dt = `JointModel.tangent(q)` v
(dp/dt = R v_lin, dquat/dt = 1/2 quat (w; 0)) and the samples' unit vectors are normalized. The
initial q0 defaults to every joint's neutral configuration (the base at the origin with the
identity quaternion); computed torque, which needs every coordinate actuated, is refused on a
floating base.

Coulomb friction `sign(qd)` is discontinuous: the integrators evaluate it as it is (sign(0) = 0),
so an arm that comes to rest under Coulomb friction chatters about qd = 0 with an amplitude of the
order of the step times Fc / M (RK4), or makes CVODES take very small steps. For a smooth model,
the CasADi target's `coulomb="smooth"` replaces sign by tanh(qd / eps).
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Callable

import numpy as np

from .assembly import assemble, closing_velocities, loop_velocities
from .configuration import blocks, dexp_inverse, integrate, neutral, unit_vectors  # noqa: F401 - integrate, neutral re-exported


__all__ = ["Trajectory", "simulate", "backend", "integrate", "neutral", "initial_state", "DEFAULT_DT", "INTEGRATORS"]

DEFAULT_DT = 5e-4
INTEGRATORS = ("rk4", "cvodes")


@dataclass
class Trajectory:
    """Samples at the times t (shape (k,)); q, qd, qdd, tau of shape (k, n); energy (k,).
    `backend` says what evaluated the dynamics, `seconds` how long the integration took."""

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    tau: np.ndarray
    energy: np.ndarray
    backend: str
    seconds: float

    def table(self) -> tuple[list[str], np.ndarray]:
        """The CSV header and rows: t, q1..qn, qd1..qdn, qdd1..qddn, tau1..taun, energy."""
        nq, nv = self.q.shape[1], self.qd.shape[1]
        header = ["t"] + [f"{g}{i}" for g, n in (("q", nq), ("qd", nv), ("qdd", nv), ("tau", nv)) for i in range(1, n + 1)]
        header.append("energy")
        return header, np.column_stack([self.t, self.q, self.qd, self.qdd, self.tau, self.energy])

    def csv(self) -> str:
        header, rows = self.table()
        lines = [",".join(header)] + [",".join(repr(float(x)) for x in row) for row in rows]
        return "\n".join(lines) + "\n"


def backend(dynamics, prefer: str = "auto"):
    """(module, name): the compiled C ("c") when a compiler is there (or `prefer="c"`), else the
    NumPy module ("numpy")."""
    from ..export.runtime import find_compiler

    if prefer == "c" or (prefer == "auto" and find_compiler()):
        return dynamics.compiled(), "c"
    return dynamics.numpy(), "numpy"


def initial_state(robot, q0=None, qd0=None, tau=None, controller=None) -> tuple[np.ndarray, np.ndarray]:
    """q0 (default `neutral`) and qd0 (default zeros) as arrays, after checking the sizes of q0, qd0,
    tau and the controller's q_ref, and the unit vectors in q0 (quaternions, a planar joint's
    cosine and sine: unit to 1e-6, then normalized); a `ValueError` says what is wrong."""
    nq, n = robot.nq, robot.nv
    if controller is not None and robot.floating:
        raise ValueError("computed torque needs every coordinate actuated; a floating base's six are not")
    q0 = neutral(robot) if q0 is None else np.asarray(q0, float)
    qd0 = np.zeros(n) if qd0 is None else np.asarray(qd0, float)
    for name, x, size in (("q0", q0, nq), ("qd0", qd0, n), ("tau", tau, n),
                          ("q_ref", None if controller is None else controller[0], nq)):
        if x is not None and np.shape(x) != (size,):
            raise ValueError(f"{name} must have {size} entries, got shape {np.shape(x)}")
    q0 = q0.copy()
    for what, part in unit_vectors(robot):
        norm = float(np.linalg.norm(q0[part]))
        if abs(norm - 1) > 1e-6:
            unit = "a unit quaternion" if what.startswith("quaternion") else "a unit vector"
            raise ValueError(f"q0's {what} (entries {part.start + 1} to {part.stop}) must be {unit}, its norm is {norm:g}")
        q0[part] /= norm
    return q0, qd0


def _torque(module, n, tau, controller):
    """tau(q, qd): zeros, a constant vector, or the computed-torque law."""
    if controller is not None:
        q_ref, kp, kd = controller
        q_ref = np.asarray(q_ref, float)
        return lambda q, qd: module.inverse_dynamics(q, qd, kp * (q_ref - q) - kd * qd)
    constant = np.zeros(n) if tau is None else np.asarray(tau, float)
    return lambda q, qd: constant


def simulate(dynamics, duration: float, *, dt: float = DEFAULT_DT, q0=None, qd0=None, tau=None,
             controller: tuple | None = None, integrator: str = "rk4", prefer: str = "auto",
             progress: Callable[[float], None] | None = None) -> Trajectory:
    """Integrate the forward dynamics of a numeric `dynamics` over [0, duration] with samples
    every `dt` (the last one at `duration`). `tau`: None (zero) or a constant vector;
    `controller`: (q_ref, Kp, Kd) for computed torque. `progress(fraction)` is called now and then."""
    if dynamics.parameters:
        raise ValueError("the model has free parameters; simulate needs numbers")
    robot = dynamics.robot
    nq, n = robot.nq, robot.nv
    q0, qd0 = initial_state(robot, q0, qd0, tau, controller)
    if not (duration > 0 and 0 < dt <= duration):
        raise ValueError(f"need 0 < dt <= duration, got dt={dt}, duration={duration}")
    steps = max(1, int(round(duration / dt)))
    t = np.linspace(0.0, steps * dt, steps + 1)
    if abs(t[-1] - duration) > 1e-9 * max(1.0, duration):
        t = np.append(t[t < duration], duration)
    module, name = backend(dynamics, prefer)
    torque = _torque(module, n, tau, controller)
    fd, project = module.forward_dynamics, None
    if robot.loops:  # a closed chain: its own forward dynamics, the state projected onto the loops
        if controller is not None:
            raise ValueError("computed torque is not available for closed chains (the passive joints take no torque)")
        if integrator != "rk4":
            raise ValueError("a closed chain is simulated by rk4 with projection onto the loops")
        fd = module.constrained_forward_dynamics

        def project(q, qd):
            q = assemble(robot, module, q)
            return q, closing_velocities(module, q, qd)

        q0 = assemble(robot, module, q0)
        qd0 = loop_velocities(robot, module, q0, qd0)
    start = time.perf_counter()
    if integrator == "rk4":
        x = _rk4(fd, torque, t, q0, qd0, lambda q, dv: integrate(robot, q, dv),
                 lambda theta, v: dexp_inverse(robot, theta, v), progress, project)
    elif integrator == "cvodes":
        x = _cvodes(dynamics, t, q0, qd0, tau, controller)
        name = "casadi cvodes"
    else:
        raise ValueError(f"unknown integrator {integrator!r}; choose from {INTEGRATORS}")
    seconds = time.perf_counter() - start
    q, qd = x[:, :nq], x[:, nq:]
    taus = np.array([torque(a, b) for a, b in zip(q, qd)]).reshape(len(t), n)
    qdd = fd(q, qd, taus)
    energy = module.kinetic_energy(q, qd)[:, 0] + module.potential_energy(q)[:, 0]
    return Trajectory(t, q, qd, qdd, taus, energy, name, seconds)


def _rk4(fd, torque, t, q0, qd0, integrate, dexp_inverse, progress, project=None):
    """RK4 of qdd = fd(q, qd, tau) with q advanced by `integrate(q, theta)` (q + theta, or a joint's
    exponential map): Runge-Kutta-Munthe-Kaas, each stage's theta rate `dexp_inverse(theta, v)`
    (v itself where v is dq/dt), so that the scheme keeps its order 4 on the groups (Iserles et
    al. 2000, 4.2). `project(q, qd)`, if given, moves each step's state back onto a closed chain's
    loops (position by `assemble`, velocity by `closing_velocities`)."""
    nq = len(q0)
    out = np.empty((len(t), nq + len(qd0)))
    q, qd = q0.copy(), qd0.copy()
    out[0, :nq], out[0, nq:] = q, qd
    every = max(1, (len(t) - 1) // 100)
    for k in range(len(t) - 1):
        h = t[k + 1] - t[k]
        a1, r1 = fd(q, qd, torque(q, qd)), qd
        theta, qd2 = h / 2 * r1, qd + h / 2 * a1
        q2 = integrate(q, theta)
        a2, r2 = fd(q2, qd2, torque(q2, qd2)), dexp_inverse(theta, qd2)
        theta, qd3 = h / 2 * r2, qd + h / 2 * a2
        q3 = integrate(q, theta)
        a3, r3 = fd(q3, qd3, torque(q3, qd3)), dexp_inverse(theta, qd3)
        theta, qd4 = h * r3, qd + h * a3
        q4 = integrate(q, theta)
        a4, r4 = fd(q4, qd4, torque(q4, qd4)), dexp_inverse(theta, qd4)
        q = integrate(q, h / 6 * (r1 + 2 * r2 + 2 * r3 + r4))
        qd = qd + h / 6 * (a1 + 2 * a2 + 2 * a3 + a4)
        if project is not None:
            q, qd = project(q, qd)
        out[k + 1, :nq], out[k + 1, nq:] = q, qd
        if progress and k % every == 0:
            progress((k + 1) / (len(t) - 1))
    return out


def _cvodes(dynamics, t, q0, qd0, tau, controller, tolerance: float = 1e-10):
    import casadi as ca

    from ..export.casadi_export import to_casadi

    f = to_casadi(dynamics)
    nq, n = len(q0), len(qd0)
    x = ca.SX.sym("x", nq + n)
    q, qd = x[:nq], x[nq:]
    no_tip = ca.DM.zeros(len(dynamics.f_tip))
    if controller is not None:
        q_ref, kp, kd = controller
        u = f["inverse_dynamics"](q, qd, kp * (ca.DM(q_ref) - q) - kd * qd, no_tip)
    else:
        u = ca.DM.zeros(n) if tau is None else ca.DM(np.asarray(tau, float))
    rate = qd
    if dynamics.robot.multi_dof:  # dq/dt = tangent(q) v joint by joint (dp/dt = R v_lin, dquat/dt = 1/2 quat (w; 0))
        rates = []
        for link, a, b in blocks(dynamics.robot):
            T = link.joint_model.tangent([q[k] for k in range(a.start, a.stop)])
            rates += [sum((T[r][c] * qd[b.start + c] for c in range(b.stop - b.start)), ca.SX(0)) for r in range(len(T))]
        rate = ca.vertcat(*rates)
    ode = ca.vertcat(rate, f["forward_dynamics"](q, qd, u, no_tip))
    solver = ca.integrator("simulate", "cvodes", {"x": x, "ode": ode}, float(t[0]), [float(s) for s in t[1:]],
                           {"abstol": tolerance, "reltol": tolerance})
    xf = np.array(solver(x0=np.concatenate([q0, qd0]))["xf"]).T
    out = np.vstack([np.concatenate([q0, qd0]), xf])
    for _, part in unit_vectors(dynamics.robot):
        out[:, part] /= np.linalg.norm(out[:, part], axis=1)[:, None]
    return out

