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
velocity in the base frame, joints)) moves on SE(3): RK4's stages and its step advance q by
`integrate` (q (+) dv, the exponential of se(3) for the base, M exp(dv), as Pinocchio's
`integrate`; a sum for the joints), so the quaternion stays a unit quaternion; CVODES integrates
dp/dt = R v_lin and dquat/dt = 1/2 quat (w; 0) and the samples' quaternions are normalized. The
initial q0 defaults to the base at the origin with the identity quaternion; computed torque, which
needs every coordinate actuated, is refused.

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

from ..model.joints import quaternion_rotation_rows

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


def neutral(robot) -> np.ndarray:
    """The default q0: zeros, and a floating base at the origin with the identity quaternion."""
    q = np.zeros(robot.nq)
    if robot.floating:
        q[6] = 1.0
    return q


def initial_state(robot, q0=None, qd0=None, tau=None, controller=None) -> tuple[np.ndarray, np.ndarray]:
    """q0 (default `neutral`) and qd0 (default zeros) as arrays, after checking the sizes of q0, qd0,
    tau and the controller's q_ref, and a floating base's quaternion (unit to 1e-6, then normalized);
    a `ValueError` says what is wrong."""
    nq, n = robot.nq, robot.nv
    if controller is not None and robot.floating:
        raise ValueError("computed torque needs every coordinate actuated; a floating base's six are not")
    q0 = neutral(robot) if q0 is None else np.asarray(q0, float)
    qd0 = np.zeros(n) if qd0 is None else np.asarray(qd0, float)
    for name, x, size in (("q0", q0, nq), ("qd0", qd0, n), ("tau", tau, n),
                          ("q_ref", None if controller is None else controller[0], nq)):
        if x is not None and np.shape(x) != (size,):
            raise ValueError(f"{name} must have {size} entries, got shape {np.shape(x)}")
    if robot.floating:
        norm = float(np.linalg.norm(q0[3:7]))
        if abs(norm - 1) > 1e-6:
            raise ValueError(f"q0's quaternion (entries 4 to 7, x y z w) must be a unit quaternion, its norm is {norm:g}")
        q0 = np.concatenate([q0[:3], q0[3:7] / norm, q0[7:]])
    return q0, qd0


def _quaternion_product(a, b) -> np.ndarray:
    """a b for quaternions (x, y, z, w)."""
    u, s, v, t = a[:3], a[3], b[:3], b[3]
    return np.concatenate([s * v + t * u + np.cross(u, v), [s * t - u @ v]])


def integrate(robot, q, dv) -> np.ndarray:
    """q (+) dv (Pinocchio's `integrate`): q + dv for the joints; a floating base's placement M =
    (R(quat), p) times exp(dv[0:6]) of se(3) (Murray, Li & Sastry 2.36: rotation exp([w]), p +=
    R (u + (1 - cos t)/t^2 w x u + (t - sin t)/t^3 w x (w x u)), t = |w|), the quaternion normalized."""
    q, dv = np.asarray(q, float), np.asarray(dv, float)
    if not robot.floating:
        return q + dv
    out = np.empty_like(q)
    out[7:] = q[7:] + dv[6:]
    u, w = dv[0:3], dv[3:6]
    t = float(np.linalg.norm(w))
    if t < 1e-6:  # the series, exact to rounding here
        a, b = 1 / 2, 1 / 6
        half = np.concatenate([w * (0.5 - t * t / 48), [1 - t * t / 8]])
    else:
        a, b = (1 - np.cos(t)) / t**2, (t - np.sin(t)) / t**3
        half = np.concatenate([w * (np.sin(t / 2) / t), [np.cos(t / 2)]])
    wu = np.cross(w, u)
    out[0:3] = q[0:3] + np.array(quaternion_rotation_rows(*q[3:7])) @ (u + a * wu + b * np.cross(w, wu))
    quaternion = _quaternion_product(q[3:7], half)
    out[3:7] = quaternion / np.linalg.norm(quaternion)
    return out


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
    start = time.perf_counter()
    if integrator == "rk4":
        x = _rk4(module, torque, t, q0, qd0, lambda q, dv: integrate(robot, q, dv), progress)
    elif integrator == "cvodes":
        x = _cvodes(dynamics, t, q0, qd0, tau, controller)
        name = "casadi cvodes"
    else:
        raise ValueError(f"unknown integrator {integrator!r}; choose from {INTEGRATORS}")
    seconds = time.perf_counter() - start
    q, qd = x[:, :nq], x[:, nq:]
    taus = np.array([torque(a, b) for a, b in zip(q, qd)]).reshape(len(t), n)
    qdd = module.forward_dynamics(q, qd, taus)
    energy = module.kinetic_energy(q, qd)[:, 0] + module.potential_energy(q)[:, 0]
    return Trajectory(t, q, qd, qdd, taus, energy, name, seconds)


def _rk4(module, torque, t, q0, qd0, integrate, progress):
    """RK4 with the stages' and the step's q advanced by `integrate(q, dv)` (q + dv, or a floating
    base's exponential map: the tangent-space RK4 of Munthe-Kaas with the tangent taken at q)."""
    fd = module.forward_dynamics
    nq = len(q0)
    out = np.empty((len(t), nq + len(qd0)))
    q, qd = q0.copy(), qd0.copy()
    out[0, :nq], out[0, nq:] = q, qd
    every = max(1, (len(t) - 1) // 100)
    for k in range(len(t) - 1):
        h = t[k + 1] - t[k]
        a1 = fd(q, qd, torque(q, qd))
        q2, qd2 = integrate(q, h / 2 * qd), qd + h / 2 * a1
        a2 = fd(q2, qd2, torque(q2, qd2))
        q3, qd3 = integrate(q, h / 2 * qd2), qd + h / 2 * a2
        a3 = fd(q3, qd3, torque(q3, qd3))
        q4, qd4 = integrate(q, h * qd3), qd + h * a3
        a4 = fd(q4, qd4, torque(q4, qd4))
        q = integrate(q, h / 6 * (qd + 2 * qd2 + 2 * qd3 + qd4))
        qd = qd + h / 6 * (a1 + 2 * a2 + 2 * a3 + a4)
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
    if dynamics.robot.floating:  # dp/dt = R v_lin, dquat/dt = 1/2 quat (w; 0), quat = (u, s)
        vector, scalar, w = q[3:6], q[6], qd[3:6]
        R = ca.vertcat(*(ca.horzcat(*row) for row in quaternion_rotation_rows(*(q[k] for k in range(3, 7)))))
        rate = ca.vertcat(R @ qd[0:3], (scalar * w + ca.cross(vector, w)) / 2, -ca.dot(vector, w) / 2, qd[6:])
    ode = ca.vertcat(rate, f["forward_dynamics"](q, qd, u, no_tip))
    solver = ca.integrator("simulate", "cvodes", {"x": x, "ode": ode}, float(t[0]), [float(s) for s in t[1:]],
                           {"abstol": tolerance, "reltol": tolerance})
    xf = np.array(solver(x0=np.concatenate([q0, qd0]))["xf"]).T
    out = np.vstack([np.concatenate([q0, qd0]), xf])
    if dynamics.robot.floating:
        out[:, 3:7] /= np.linalg.norm(out[:, 3:7], axis=1)[:, None]
    return out

