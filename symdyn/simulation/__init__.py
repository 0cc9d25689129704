"""Simulation: forward dynamics integrated in time (RK4 on the compiled C or NumPy, CVODES), on the
configuration manifolds of the joints; closed chains assembled (`assemble`, `loop_velocities`).
"""

from .assembly import AssemblyError, assemble, loop_velocities
from .integration import Trajectory, initial_state, simulate

__all__ = ["Trajectory", "initial_state", "simulate", "AssemblyError", "assemble", "loop_velocities"]
