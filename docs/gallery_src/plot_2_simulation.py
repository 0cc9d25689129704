"""
A simulation: the PUMA 560 falling under gravity
================================================

``symdyn.simulation.integration.simulate`` integrates the generated forward dynamics (Dormand-Prince
with error control); the trajectory carries the energy balance E - E(0) - W + D, which stays at the
integrator's tolerance: a check of M, V, G and F together.
"""

import matplotlib.pyplot as plt
import numpy as np

import symdyn
from symdyn.simulation.integration import simulate

dynamics = symdyn.derive(symdyn.load("puma560"))
run = simulate(dynamics, 2.0, dt=0.01, q0=[0.0, -0.5, 0.8, 0.0, 0.4, 0.0], limits="ignore")
balance = run.energy - run.energy[0] - run.work + run.dissipated
print(f"{run.steps} steps in {run.seconds:.2f} s on {run.backend}; largest energy imbalance {np.max(np.abs(balance)):.1e} J")

fig, (top, bottom) = plt.subplots(2, 1, sharex=True, figsize=(7, 5))
top.plot(run.t, run.q)
top.set_ylabel("q (rad)")
top.legend([f"q{i + 1}" for i in range(run.q.shape[1])], ncol=6, fontsize=8)
bottom.plot(run.t, balance)
bottom.set_ylabel("energy balance (J)")
bottom.set_xlabel("t (s)")
