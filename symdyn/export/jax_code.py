"""The JAX target: `symdyn.export.frameworks.JAX` (a module over jax.numpy, jit/vmap/grad-ready)."""

from .frameworks import JAX

__all__ = ["export", "file_name"]

export = JAX.export
file_name = JAX.file_name
