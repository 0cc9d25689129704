"""
Identification of the base parameters
=====================================

Torques measured (here: computed with 1 % noise) along an exciting trajectory give the base
parameters by least squares on the base regressor (``symdyn.identify``). The bars compare the
identified values with the model's.
"""

import matplotlib.pyplot as plt
import numpy as np

import symdyn
from symdyn.identification import Samples, fourier_trajectory, random_fourier_coefficients

robot = symdyn.load("planar2r").substitute({"l1": 0.5, "l2": 0.4, "m1": 2.0, "m2": 1.0, "g": 9.81})
dynamics = symdyn.derive(robot)
module = dynamics.numpy()
rng = np.random.default_rng(3)
t = np.linspace(0.0, 10.0, 1001)
a, b = random_fourier_coefficients(2, rng, harmonics=5, qd_max=1.5)
q, qd, qdd = fourier_trajectory(t, a, b, np.zeros(2), frequency=0.1)
tau = module.inverse_dynamics(q, qd, qdd)
tau += rng.normal(0.0, 0.01 * np.sqrt(np.mean(tau**2, axis=0)), tau.shape)
fit = symdyn.identify(dynamics, Samples(q=q, qd=qd, qdd=qdd, tau=tau, t=t))
print(fit)

names = list(fit.names)
x = np.arange(len(names))
fig, ax = plt.subplots(figsize=(7, 3.5))
ax.bar(x - 0.2, [dict(zip(module.BASE_PARAMETERS, module.BASE_VALUES))[n] for n in names], 0.4, label="model")
ax.bar(x + 0.2, fit.estimates, 0.4, label="identified")
ax.set_xticks(x, names, rotation=45, ha="right")
ax.legend()
fig.tight_layout()
