"""MATLAB/Octave exporter: one function file per exported function, `<robot>_<function>.m`, from
`templates/matlab/function.m.jinja` (rendered once per entry of `function_context`, as `fn`).

The functions have the names and argument order of the C target (`ur5_inverse_dynamics(q, qd,
qdd, f_tip, p)`; pass `[]` for no tip wrench, leave it out when there is no `p`) and are
vectorised over samples: an input is n x N, one column per sample (a row vector of n entries is
one sample), inputs with one column broadcast against the others, vectors come back n x N and
matrices n x n x N (n x n for one sample). Arithmetic is element-wise (`.*`, `./`) on the 1 x N
rows of the inputs, double precision. Each file carries its helpers as local functions, so a file
can be copied on its own (the functions taking f_tip call `<robot>_tip_wrench.m` beside them); `help ur5_mass_matrix` names the equation, the arguments and the joint
and parameter order. Runs in GNU Octave and in MATLAB R2016b or later (implicit expansion).
"""

from __future__ import annotations

from .. import __version__
from ..dynamics import registry
from ..programs import ir
from .context import (
    FUNCTIONS,
    INPUT_DOCS,
    floating_note,
    robot_phrase,
    function_context,
    joint_identifiers,
    model_names,
    tip_context,
    tip_doc,
    tip_identifiers,
    tips_note,
)
from .manifest import model_hash
from .printing import MATLAB_RESERVED, Namer, identifier
from .templating import render

__all__ = ["LANGUAGE", "context", "export", "file_name"]

TEMPLATE = "matlab/function.m.jinja"
HELPERS = ("symdyn_samples", "symdyn_batch")  # local functions of every file
LOCAL_NAMES = ("q", "qd", "qdd", "tau", "f_tip", "p", "baumgarte", "N", "tau_tip", *HELPERS, *(t.letter for t in registry.REGISTRY if t.exported))


LANGUAGE = ir.Language("MATLAB", {f: f for f in ir.FUNCTIONS}, times=".*", over="./", power="{0}.^{1}")
"""MATLAB/Octave, element-wise on rows of samples: repr-exact doubles, x.*x for integer powers,
`.*` and `./` between factors."""


def file_name(robot_name: str, function: str) -> str:
    return f"{identifier(robot_name, 'robot').lower()}_{function}.m"


def context(dynamics, name: str | None = None) -> dict:
    """What the MATLAB template is rendered with (besides `fn`, the function of the file):
    `prefix`, `PREFIX`, `dof`, `joints`, `tip_names` and `parameters` (identifiers), `has_p`, the `functions` of
    `function_context` printed for MATLAB, the public tip wrench the functions taking f_tip call
    (`tip_context`: `tip_name` is its file's function), `docs`
    (each input group's line of help), `model_hash`, `version`."""
    robot = dynamics.robot
    prefix = identifier(name or robot.name, "robot").lower()
    reserved = set(MATLAB_RESERVED) | set(LOCAL_NAMES) | {f"{prefix}_{f}" for f in FUNCTIONS}
    parameters = Namer()
    functions = function_context(dynamics, LANGUAGE, reserved, prefix=f"{prefix}_")
    return dict(
        prefix=prefix,
        PREFIX=prefix.upper(),
        dof=robot.nv,  # the size of qd, qdd, tau (and of q without a floating base)
        floating=floating_note(robot),
        size=robot_phrase(robot),
        tips=tips_note(robot),
        names=model_names(robot),
        nq=robot.nq,
        joints=joint_identifiers(robot),
        tip_names=tip_identifiers(robot),
        parameters=[parameters(s, s.name, "p") for s in dynamics.parameters],
        has_p=bool(dynamics.parameters),
        functions=functions,
        **tip_context(functions),
        docs={**INPUT_DOCS, "f_tip": tip_doc(robot, "tip wrench (fx, fy, fz, nx, ny, nz) in the tool frame"),
              "p": "model parameters, in the order below"},
        model_hash=model_hash(robot),
        version=__version__,
    )


def export(dynamics, name: str | None = None, templates=None) -> dict[str, str]:
    """One `.m` file per function of `dynamics` (file name -> text); `name` overrides the robot's
    name, `templates` is a user's templates folder laid over the shipped ones."""
    values = context(dynamics, name)
    return {
        f"{fn['name']}.m": render(TEMPLATE, templates, template_name=TEMPLATE, fn=fn, **values)
        for fn in values["functions"]
    }
