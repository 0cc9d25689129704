"""Benchmark: the Savitzky-Golay cutoff of a positions-only identification against the noise, on
the PUMA 560 (five harmonics of 0.1 Hz, sampled at 200 Hz for 20 s), the table of
docs/identification.md.

    python bench/bench_cutoff.py

Per q noise level (1 % torque noise with it) and cutoff: the relative RMS error of the fitted
model's torque on the true motion, and of the filter's qdd.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

import symdyn  # noqa: E402
from symdyn.identification.excitation import fourier_trajectory, random_fourier_coefficients  # noqa: E402
from symdyn.identification.samples import Samples, estimate_derivatives  # noqa: E402

CUTOFFS = (None, 5.0, 2.0, 1.0)


def main() -> None:
    dynamics = symdyn.derive(symdyn.load("puma560"))
    module = dynamics.numpy()
    rng = np.random.default_rng(0)
    a, b = random_fourier_coefficients(6, rng, qd_max=1.5)
    fs = 200.0
    t = np.arange(0, 20, 1 / fs)
    q, qd, qdd = fourier_trajectory(t, a, b, rng.uniform(-1, 1, 6), frequency=0.1)
    tau = module.inverse_dynamics(q, qd, qdd)
    print(f"{'q noise':>9} " + " ".join(f"{('default ' + str(fs / 20)) if c is None else f'{c:g} Hz':>24}" for c in CUTOFFS))
    for noise in (0.0, 1e-4, 1e-3):
        noisy_q = q + rng.normal(scale=noise, size=q.shape)
        noisy_tau = tau + rng.normal(scale=0.01 * np.abs(tau).max(axis=0), size=tau.shape) * (noise > 0)
        cells = []
        for cutoff in CUTOFFS:
            qs, qds, qdds = estimate_derivatives(t, noisy_q, cutoff=cutoff)
            fit = symdyn.identify(dynamics, Samples(q=qs, qd=qds, qdd=qdds, tau=noisy_tau, t=t))
            torque = np.sqrt(np.mean((module.base_regressor(q, qd, qdd) @ fit.estimates - tau) ** 2) / np.mean(tau**2))
            acceleration = np.sqrt(np.mean((qdds - qdd) ** 2) / np.mean(qdd**2))
            cells.append(f"{torque:.1e} (qdd {acceleration:.1e})")
        print(f"{noise:9g} " + " ".join(f"{c:>24}" for c in cells))


if __name__ == "__main__":
    main()
