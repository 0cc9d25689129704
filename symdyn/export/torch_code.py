"""The PyTorch target: `symdyn.export.frameworks.TORCH` (a module over torch tensors, autograd-ready)."""

from .frameworks import TORCH

__all__ = ["export", "file_name"]

export = TORCH.export
file_name = TORCH.file_name
