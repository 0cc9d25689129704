"""The JAX and PyTorch exporters: one module per robot over `jax.numpy` or `torch`, with the
functions, names, inputs and layouts of the NumPy module (`symdyn.export.numpy_code`), from
`templates/jax/dynamics.py.jinja` and `templates/torch/dynamics.py.jinja` (both lay out
`templates/_macros/array_module.jinja`).

Each function is the straight-line program printed once more, batched over leading axes (they
broadcast between arguments), differentiable by the framework (`jax.grad`, `torch.autograd`) and
traceable (`jax.jit`, `jax.vmap`, `torch.compile`): no Python control flow but on shapes, no
in-place writes. The dtype is the inputs' (float32 or float64; JAX needs `jax_enable_x64` for
float64); a PyTorch module keeps the inputs' device.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..programs import ir
from .numpy_code import MODULE_NAMES, context
from .printing import identifier, trig_names
from .templating import render

__all__ = ["Framework", "JAX", "TORCH"]


@dataclass(frozen=True)
class Framework:
    """One array framework's target: its `name` (the target's and its templates folder's), the
    `language` its expressions are printed in, and the module name it is imported as."""

    name: str
    language: ir.Language
    module: str  # the generated module's name for the framework (jnp, torch)

    def file_name(self, robot_name: str) -> str:
        return f"{identifier(robot_name, 'robot').lower()}_dynamics_{self.name}.py"

    def export(self, dynamics, name: str | None = None, templates=None) -> dict[str, str]:
        """The module of `dynamics` (file name -> text); `name` overrides the robot's name,
        `templates` is a user's templates folder laid over the shipped ones."""
        template = f"{self.name}/dynamics.py.jinja"
        values = context(dynamics, name, self.language,
                         (*MODULE_NAMES, "_array", "_batch", "_common", "_stack", "_vector", "_materialized", self.module))
        for entry in values["functions"]:
            entry["angles"] = trig_names(entry["code"], self.language)
        return {self.file_name(name or dynamics.robot.name): render(template, templates, template_name=template,
                                                                    **values)}


JAX = Framework("jax", ir.LANGUAGES["jax"], "jnp")
TORCH = Framework("torch", ir.LANGUAGES["torch"], "torch")
