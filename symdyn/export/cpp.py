"""C++17 exporter: one header-only file per robot on Eigen, from `templates/cpp/dynamics.hpp.jinja`.

Every function of `symdyn.export.context` is a function template on the scalar type,

    template <typename Scalar>
    Eigen::Matrix<Scalar, 6, 6> mass_matrix(const Eigen::Matrix<Scalar, 6, 1>& q);

so the same code runs with `double`, `float` and automatic-differentiation or symbolic scalars
(`Eigen::AutoDiffScalar`, CppAD, `casadi::SX`). Inputs and results are Eigen fixed-size matrices
(no allocation); everything sits in a namespace named after the robot, beside `constexpr` sizes,
joint and parameter indices and names. The functions taking the tip wrench have two overloads, with
and without `f_tip`; a model with free symbols takes the parameter vector `p` last, as in C.

The math is printed in `LANGUAGE`: elementary functions unqualified (`sin(x)`), found through the
namespace's `using std::sin` for built-in types and by argument-dependent lookup for the scalar's
own (`Eigen::sin` of an AutoDiffScalar), and sign(x) as a templated helper.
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
from .printing import CPP_RESERVED, Namer, identifier
from .templating import render

__all__ = ["LANGUAGE", "context", "export", "file_name"]

TEMPLATE = "cpp/dynamics.hpp.jinja"
SIGN = "detail::sign"  # the helper of the header's detail namespace
# the math functions the printed code may call unqualified; the header brings std's into scope
MATH = ("abs", "sqrt", "exp", "log", "pow", "sin", "cos", "tan", "asin", "acos", "atan", "atan2", "sinh", "cosh", "tanh")
# names of the robot's namespace, and locals of the templates (every input group and result letter)
NAMESPACE_NAMES = ("dof", "num_parameters", "num_tips", "joint_names", "parameter_names", "tip_names", "joint", "parameter", "tip",
                   "detail", "sign",
                   "tip_wrench", *FUNCTIONS, *MATH)
LOCAL_NAMES = ("q", "qd", "qdd", "tau", "f_tip", "p", "baumgarte", "tau_tip", *(t.letter for t in registry.REGISTRY if t.exported))


LANGUAGE = ir.LANGUAGES["c"].replaced(name="C++17", functions={"abs": "abs", "sign": SIGN}, power="pow({0}, {1})")
"""C++17 on a template scalar: repr-exact double constants, x*x for powers, elementary functions
unqualified (sin(x), not std::sin(x): found by argument-dependent lookup in the scalar's namespace),
abs, sign(x) -> detail::sign(x)."""


def file_name(robot_name: str) -> str:
    return f"{identifier(robot_name, 'robot').lower()}_dynamics.hpp"


def context(dynamics, name: str | None = None) -> dict:
    """What the C++ template is rendered with: `namespace`, `guard`, `header`, `dof`, `joints`,
    `tip_names` and `parameters` (identifier, index), the `functions` of `function_context` printed as C++, the public
    tip wrench the overloads taking f_tip call (`tip_context`), `has_p`, `math` (the std functions brought into scope),
    `docs` (each input group's line of documentation), `model_hash`, `version`."""
    robot = dynamics.robot
    stem = identifier(name or robot.name, "robot").lower()
    namespace = Namer(CPP_RESERVED)(stem, stem, "robot")
    parameters = Namer(CPP_RESERVED)
    reserved = set(CPP_RESERVED) | set(NAMESPACE_NAMES) | set(LOCAL_NAMES) | {namespace}
    functions = function_context(dynamics, LANGUAGE, reserved)
    return dict(
        namespace=namespace,
        guard=f"{stem.upper()}_DYNAMICS_HPP",
        header=file_name(stem),
        dof=robot.nv,  # the size of qd, qdd, tau (and of q without a floating base)
        floating=floating_note(robot),
        size=robot_phrase(robot),
        tips=tips_note(robot),
        names=model_names(robot),
        nq=robot.nq,
        joints=[(joint, i) for i, joint in enumerate(joint_identifiers(robot, CPP_RESERVED))],
        tip_names=[(tip, i) for i, tip in enumerate(tip_identifiers(robot, CPP_RESERVED))],
        parameters=[(parameters(s, s.name, "p"), i) for i, s in enumerate(dynamics.parameters)],
        has_p=bool(dynamics.parameters),
        functions=functions,
        **tip_context(functions),
        math=MATH,
        docs={**INPUT_DOCS, "f_tip": tip_doc(robot, "the wrench (fx, fy, fz, nx, ny, nz) the tool exerts, in the tool frame"),
              "p": f"model parameters, in the order of {namespace}::parameter"},
        model_hash=model_hash(robot),
        version=__version__,
    )


def export(dynamics, name: str | None = None, templates=None) -> dict[str, str]:
    """The header of `dynamics` (file name -> text); `name` overrides the robot's name, `templates`
    is a user's templates folder laid over the shipped ones."""
    values = context(dynamics, name)
    return {values["header"]: render(TEMPLATE, templates, template_name=TEMPLATE, **values)}
