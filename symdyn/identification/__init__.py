"""Identification of the dynamic parameters, one way through: `samples`, `excitation`, `least_squares`
(base columns, OLS/WLS), `physical` (consistent fit), `model` (a symdyn model's regressors: `symdyn.identify`).
"""

from .excitation import fourier_trajectory, random_fourier_coefficients
from .least_squares import Fit
from .model import Regressors, document, identify, regressors
from .physical import PhysicalFit
from .samples import Samples, read_samples, write_samples

__all__ = ["Fit", "PhysicalFit", "Regressors", "Samples", "document", "fourier_trajectory", "identify",
           "random_fourier_coefficients", "read_samples", "regressors", "write_samples"]
