"""symdyn: closed-form robot dynamics tau = M(q) qdd + V(q, qd) + G(q) + F(qd), derived with SymPy."""

from .model.builders import DH, from_dh, from_mdh, from_poe, symbolic_lengths
from .model.robot import Link, ModelError, Robot
from .identification.model import identify
from .programs.program import Program
from . import io, robots
from .io import load_source as load  # a bundled name, a .urdf, an MJCF .xml or a .toml path
from .dynamics.terms import TERMS, Dynamics, derive

__version__ = "0.1.0"

__all__ = ["DH", "from_dh", "from_mdh", "from_poe", "symbolic_lengths", "Link", "ModelError", "Robot", "Program", "load", "TERMS", "Dynamics", "derive", "identify", "__version__"]
