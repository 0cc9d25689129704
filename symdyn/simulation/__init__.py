"""Simulation: forward dynamics integrated in time (RK4 on the compiled C or NumPy, CVODES), on the
configuration manifold of a floating base.
"""

from .integration import Trajectory, initial_state, simulate

__all__ = ["Trajectory", "initial_state", "simulate"]
