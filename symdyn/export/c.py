"""C99 exporter: one header and two source files per robot (the functions, and their `_batch`
twins), from `templates/c/`.

The functions are those of `symdyn.export.context` with the robot's identifier as prefix
(`ur5_mass_matrix`, ...), each with a `_batch` twin over arrays of states whose loop the compiler
vectorizes, in a source file of their own (`<robot>_dynamics_batch.c`). Arrays are `double`,
matrices row-major; no allocation, no mutable state, `restrict` on every pointer (outputs must not
overlap inputs). A model with free symbols takes the
parameter vector `p` as the last input, in the order of the header's `<PREFIX>_P_*` enum.
"""

from __future__ import annotations

from .. import __version__
from ..dynamics import registry
from ..programs import ir
from .context import (
    FUNCTIONS,
    floating_note,
    robot_phrase,
    function_context,
    functions,
    parameter_context,
    model_names,
    tip_context,
    tip_identifiers,
    tips_note,
)
from .manifest import model_hash
from .printing import C_RESERVED, Namer, analysis, code, identifier, scheduled, trig_of_inputs
from .templating import render

__all__ = ["LANGUAGE", "context", "export", "file_names", "rendered"]

SIGN = "symdyn_sign"  # static inline helper of the source file
# array arguments, locals of the templates (every input group and result letter), and the header's
# fixed macro/enum suffixes
LOCAL_NAMES = ("q", "qd", "qdd", "tau", "f_tip", "p", "baumgarte", "tau_tip", "u", "i", "k", "count", "start", "block", "trig", *(t.letter for t in registry.REGISTRY if t.exported), SIGN)
FIXED_GLOBALS = ("DOF", "NUM_PARAMETERS", "PARAMETER_NAMES", "RESTRICT", "DYNAMICS_H", "NUM_STANDARD_PARAMETERS",
                 "STANDARD_PARAMETER_NAMES", "STANDARD_VALUES", "NUM_BASE_PARAMETERS", "BASE_PARAMETER_NAMES",
                 "BASE_VALUES", "NUM_TIPS", "TIP_NAMES")


LANGUAGE = ir.LANGUAGES["c"].replaced(name="C99", functions={"sign": SIGN})
"""C99: repr-exact doubles, x*x for powers, fabs, sign(x) -> symdyn_sign(x) (the source's helper)."""


def file_names(robot_name: str) -> tuple[str, str, str]:
    """(header, source, batch source) of a robot named `robot_name`."""
    prefix = identifier(robot_name, "robot").lower()
    return f"{prefix}_dynamics.h", f"{prefix}_dynamics.c", f"{prefix}_dynamics_batch.c"


def _functions_used(program) -> frozenset[str]:
    return analysis(scheduled(program.ir)).functions  # the analysis `code` made of the printed order


def context(dynamics, name: str | None = None) -> dict:
    """What the C templates are rendered with (and a user's target, `symdyn.export.user`): the
    robot's `prefix`, `PREFIX`, `header`, `dof`, `joints`, `parameters` and `tip_names` (enum, index[, name]),
    the `functions` of `function_context` printed as C99, the public tip wrench the functions taking
    f_tip call (`tip`, `tip_name`, `tip_doc` of `tip_context`), the `static` helper's name (the
    forward dynamics without f_tip), `has_p`, `sign`, `uses_sign`, `uses_trig` (whether a
    function computes sines and cosines of its inputs: each function's `trig`, `trig_of_inputs`,
    says how, by `<prefix>_trig_all` in the scalar source and the sincos in the batch one),
    `model_hash`, `version`."""
    robot = dynamics.robot
    prefix = identifier(name or robot.name, "robot").lower()
    PREFIX = prefix.upper()
    header = file_names(prefix)[0]

    enums = Namer(C_RESERVED | {f"{PREFIX}_{g}" for g in FIXED_GLOBALS}, fold_case=True)
    joints = [
        (enums(("joint", i), f"{PREFIX}_JOINT_{identifier(link.joint_name or f'joint{i + 1}', 'joint')}".upper()), i)
        for i, link in enumerate(robot.coordinate_links)
    ]
    tip_names = [(enums(("tip", i), f"{PREFIX}_TIP_{tip}".upper()), i, tip) for i, tip in enumerate(tip_identifiers(robot))]
    documented = Namer()
    parameters = [
        (enums(("p", s), f"{PREFIX}_P_{identifier(s.name, 'p')}".upper()), i, documented(s, s.name, "p"))
        for i, s in enumerate(dynamics.parameters)
    ]
    constants = parameter_context(dynamics)
    base_enums = [
        (enums(("beta", k), f"{PREFIX}_B_{identifier(name, 'b')}".upper()), k, name, expression)
        for k, (name, expression) in enumerate(zip(constants["base_parameters"] or (), constants["base_expressions"] or ()))
    ]
    static = {"solve": f"{prefix}_solve_forward_dynamics", "step": f"{prefix}_assembly_step",
              "cholesky": f"{prefix}_assembly_solve"}
    reserved = set(C_RESERVED) | set(LOCAL_NAMES) | set(static.values()) | {f"{prefix}_{f}" for f in FUNCTIONS}
    reserved |= {e for e, _ in joints} | {e for e, _, _ in parameters} | {f"{PREFIX}_{g}" for g in FIXED_GLOBALS}
    reserved |= {e for e, *_ in base_enums} | {e for e, *_ in tip_names}

    reserved |= {f"{prefix}_assemble"}
    reserved |= {f"{prefix}_{f}_batch" for f in FUNCTIONS} | {f"{prefix}_sincos", f"{prefix}_trig", "large"}
    reserved |= {f"{prefix}_trig_all", f"{prefix}_angle", f"{prefix}_sin", f"{prefix}_cos"}
    entries = function_context(dynamics, LANGUAGE, reserved, prefix=f"{prefix}_")
    for entry in entries:
        entry["trig"] = trig_of_inputs(entry["code"], LANGUAGE)
        entry["staged"] = staged_outputs(entry["code"])
    used = set().union(*(_functions_used(f.program) for f in functions(dynamics)))
    assembly = _assembly(dynamics, entries, reserved, prefix)
    tip = tip_context(entries)
    return dict(
        prefix=prefix,
        PREFIX=PREFIX,
        header=header,
        dof=robot.nv,  # the size of qd, qdd, tau (and of q without a floating base)
        floating=floating_note(robot),
        size=robot_phrase(robot),
        tips=tips_note(robot),
        names=model_names(robot),
        nq=robot.nq,
        joints=joints,
        tip_names=tip_names,
        parameters=parameters,
        base_enums=base_enums,
        **constants,
        functions=entries,
        **tip,
        static=static,
        assembly=assembly,
        has_p=bool(dynamics.parameters),
        sign=SIGN,
        uses_sign="sign" in used,
        uses_trig=any(entry["trig"]["angles"] for entry in entries) or bool(assembly and assembly["trig"]["angles"]),
        model_hash=model_hash(robot),
        version=__version__,
    )


STAGED_ENTRIES = 9
"""Results of at least this many entries are staged per block (`staged_outputs`)."""
STAGED_BYTES = 65536
"""The stack a _batch function's staging buffer may take, at most (but for 8 states)."""


def staged_outputs(code) -> dict | None:
    """How a _batch function writes a result of many entries (at least `STAGED_ENTRIES`): the body
    loop stores each distinct value once into a buffer of `states` states on the stack (`values`,
    the distinct output expressions, constants included), then each of the result's rows is copied
    out in one contiguous run (`rows`: each entry's index into `values`, `type` the C type of that
    table). Storing straight into the result writes one line of each of its rows per vector of
    states, rows that lie count * 8 bytes apart: for a count that is a power of two they all map to
    the same cache sets, and the UR5's mass matrix (36 rows) ran 4x slower at 4096 states than at
    4000. `states` is the block's width, the most that fit in `STAGED_BYTES` (a multiple of 8;
    <PREFIX>_BLOCK if smaller). None for a smaller result (6 entries measured 5 % slower staged)."""
    if len(code.outputs) < STAGED_ENTRIES:
        return None
    position: dict[str, int] = {}  # each distinct value's index, in order of first appearance
    rows = [position.setdefault(value, len(position)) for _, _, _, value in code.outputs]
    values = list(position)
    type_ = "unsigned char" if len(values) <= 256 else "unsigned short" if len(values) <= 65536 else "long"
    return dict(values=values, rows=rows, type=type_, states=max(8, STAGED_BYTES // (8 * len(values)) // 8 * 8))


def _assembly(dynamics, entries, reserved, prefix: str) -> dict | None:
    """What `<prefix>_assemble` is printed from (a closed chain whose loop residual and constraint
    Jacobian are exported): its `name`, the `passive` velocities it moves, the sizes `rows` (of
    phi), `nq`, `nv`, the residual's and the Jacobian's names, and the `code` of its step
    (`symdyn.algorithms.loops.assembly_step`); None otherwise."""
    robot = dynamics.robot
    names = {e["term"]: e["name"] for e in entries}
    passive = robot.passive_velocities() if robot.loops else ()
    if not passive or "loop_residual" not in names or "constraint_jacobian" not in names:
        return None
    step = dynamics.program("assembly_step")
    residual = next(e for e in entries if e["term"] == "loop_residual")
    return dict(name=f"{prefix}_assemble", passive=list(passive), rows=residual["output"]["rows"], nq=robot.nq,
                nv=robot.nv, residual=names["loop_residual"], jacobian=names["constraint_jacobian"],
                code=(printed := code(step, LANGUAGE, reserved)), trig=trig_of_inputs(printed, LANGUAGE),
                tolerance="1e-12", iterations=50)


def export(dynamics, name: str | None = None, templates=None) -> dict[str, str]:
    """The header, the source and the batch source of `dynamics` (file name -> text); `name`
    overrides the robot's, `templates` is a user's templates folder laid over the shipped ones."""
    return rendered(context(dynamics, name), templates)


def rendered(values: dict, templates=None) -> dict[str, str]:
    """The header and the source files rendered from a `context`."""
    header, source, batch = file_names(values["prefix"])
    return {
        header: render("c/dynamics.h.jinja", templates, template_name="c/dynamics.h.jinja", **values),
        source: render("c/dynamics.c.jinja", templates, template_name="c/dynamics.c.jinja", **values),
        batch: render("c/dynamics_batch.c.jinja", templates, template_name="c/dynamics_batch.c.jinja", **values),
    }
