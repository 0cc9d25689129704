"""NumPy exporter: one plain Python module per robot (depending on numpy only), from
`templates/numpy/dynamics.py.jinja`.

Every function is vectorized over leading batch axes, which broadcast between arguments: `q` of
shape (..., n) gives `M` of shape (..., n, n); float64 throughout, no Python loop over the batch.
A model with free symbols takes the parameter vector `p` (order: the module's `PARAMETERS`) as the
last argument.
"""

from __future__ import annotations

from .. import __version__
from ..dynamics import registry
from .context import (
    FUNCTIONS,
    function_context,
    joint_identifiers,
    model_names,
    parameter_context,
    tip_context,
    tip_identifiers,
    floating_note,
    robot_phrase,
    tips_note,
)
from .manifest import model_hash
from ..programs import ir
from .printing import PYTHON_RESERVED, Namer, identifier
from .templating import render

__all__ = ["LANGUAGE", "context", "export", "file_name"]

MODULE_NAMES = ("DOF", "JOINTS", "TIPS", "PARAMETERS", "STANDARD_PARAMETERS", "BASE_PARAMETERS", "STANDARD_VALUES", "BASE_VALUES",
                "_split", "_need", "_by_name")
GROUPS = ("q", "qd", "qdd", "tau", "f_tip", "p", "baumgarte")
LOCAL_NAMES = (*GROUPS, "batch", "tau_tip", *(t.letter for t in registry.REGISTRY if t.exported))


LANGUAGE = ir.LANGUAGES["numpy"]
"""NumPy: repr-exact floats, x*x for powers, functions as numpy.sin, numpy.sign, ..."""


def file_name(robot_name: str) -> str:
    return f"{identifier(robot_name, 'robot').lower()}_dynamics.py"


def context(dynamics, name: str | None = None, language: ir.Language = LANGUAGE, module_names=MODULE_NAMES) -> dict:
    """What the NumPy template is rendered with: `robot`, `dof`, `joints`, `tip_names` and
    `parameters` (identifiers), `has_p`, the `functions` of `function_context` printed for NumPy, the public tip
    wrench the functions taking f_tip call (`tip_context`), `model_hash`, `version`. The JAX and
    PyTorch modules (`symdyn.export.frameworks`) are rendered from the same context in their
    `language`, with their own `module_names` kept off the identifiers."""
    robot = dynamics.robot
    reserved = set(PYTHON_RESERVED) | set(module_names) | set(LOCAL_NAMES) | set(FUNCTIONS)
    reserved |= {f"batch_{g}" for g in GROUPS} | {"_" + f for f in FUNCTIONS}
    names = Namer()
    values = dict(
        robot=identifier(name or robot.name, "robot").lower(),
        dof=robot.nv,  # the size of qd, qdd, tau (and of q without a floating base)
        floating=floating_note(robot),
        size=robot_phrase(robot),
        tips=tips_note(robot),
        names=model_names(robot),
        nq=robot.nq,
        joints=joint_identifiers(robot),
        tip_names=tip_identifiers(robot),
        parameters=[names(s, s.name, "p") for s in dynamics.parameters],
        has_p=bool(dynamics.parameters),
        functions=function_context(dynamics, language, reserved),
        **parameter_context(dynamics),
        model_hash=model_hash(robot),
        version=__version__,
    )
    values.update(tip_context(values["functions"]))
    return values


def export(dynamics, name: str | None = None, templates=None) -> dict[str, str]:
    """The module of `dynamics` (file name -> text); `name` overrides the robot's name,
    `templates` is a user's templates folder laid over the shipped ones."""
    module = file_name(name or dynamics.robot.name)
    template = "numpy/dynamics.py.jinja"
    return {module: render(template, templates, template_name=template, **context(dynamics, name))}

