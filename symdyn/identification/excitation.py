"""Exciting trajectories for identification: finite Fourier series (Swevers et al. 1997)."""

from __future__ import annotations


import numpy as np

from ..model.robot import ModelError

# excitation


def fourier_trajectory(t, a, b, q0, *, frequency: float):
    """A finite Fourier series excitation trajectory (Swevers et al. 1997), with its derivatives.

        q_i(t)   = q0_i + sum_l  a_il / (w l) sin(w l t) - b_il / (w l) cos(w l t)
        qd_i(t)  =        sum_l  a_il cos(w l t) + b_il sin(w l t)
        qdd_i(t) =        sum_l -a_il w l sin(w l t) + b_il w l cos(w l t)

    with w = 2 pi `frequency` (the base frequency in Hz; the motion is periodic with period
    1/frequency) and l = 1..H. `a`, `b` are (n, H), `q0` (n,), `t` (N,). Returns q, qd, qdd, each (N, n).
    """
    t = np.asarray(t, dtype=float).reshape(-1)
    a = np.atleast_2d(np.asarray(a, dtype=float))
    b = np.atleast_2d(np.asarray(b, dtype=float))
    q0 = np.asarray(q0, dtype=float).reshape(-1)
    if a.shape != b.shape or a.shape[0] != q0.shape[0]:
        raise ModelError("trajectory", f"a {a.shape} and b {b.shape} must both be (n, H) with n = len(q0) = {q0.shape[0]}")
    if not frequency > 0:
        raise ModelError("trajectory", f"frequency must be positive, got {frequency!r}")
    w = 2 * np.pi * frequency
    wl = w * np.arange(1, a.shape[1] + 1)  # (H,)
    s, c = np.sin(np.outer(t, wl)), np.cos(np.outer(t, wl))  # (N, H)
    q = q0 + s @ (a / wl).T - c @ (b / wl).T
    qd = c @ a.T + s @ b.T
    qdd = -s @ (a * wl).T + c @ (b * wl).T
    return q, qd, qdd


def random_fourier_coefficients(dof: int, rng: np.random.Generator, *, harmonics: int = 5, qd_max: float = 1.0):
    """Random Fourier coefficients (a, b), each (dof, harmonics), scaled so that sum_l |a_il| + |b_il|
    equals `qd_max`: every joint speed then stays within qd_max (and reaches a good part of it)."""
    a = rng.normal(size=(dof, harmonics))
    b = rng.normal(size=(dof, harmonics))
    total = np.abs(a).sum(axis=1, keepdims=True) + np.abs(b).sum(axis=1, keepdims=True)
    return a * qd_max / total, b * qd_max / total
