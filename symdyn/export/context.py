"""The functions every code target exports, and the one template context they are printed from.

    inverse_dynamics(q, qd, qdd[, f_tip])  tau = M qdd + V + G + F (+ J^T F_tip)     Craig 6.59
    mass_matrix(q)                         M(q)
    coriolis_vector(q, qd)                 V(q, qd)
    coriolis_matrix(q, qd)                 C(q, qd), V = C qd
    gravity_vector(q)                      G(q)
    friction(qd)                           F(qd)
    tip_wrench(q, f_tip)                   tau_tip = J_tool(q)^T f_tip (sum_k J_k^T f_k, 6 per tip), what the others add
    forward_dynamics(q, qd, tau[, f_tip])  qdd = M^-1 (tau - b (- J^T F_tip)), b = tau(q, qd, 0)
    inverse_dynamics_derivatives(q, qd, qdd)  [dtau/dq dtau/dqd], n x 2n (no tip wrench)
    forward_dynamics_derivatives(q, qd, tau)  [dqdd/dq dqdd/dqd dqdd/dtau], n x 3n
    regressor(q, qd, qdd), base_regressor  Y, Y_b with tau = Y pi = Y_b beta
    forward_kinematics(q), link_poses(q)   the tool pose T (4 x 4), every joint frame's (4n x 4)
    tip_poses(q)                           every tip's pose (4 ntips x 4, the tool's first)
    jacobian(q), tool_jacobian(q)          J (6 x n) in base-frame and in tool-frame axes
    tip_jacobians(q)                       every tip's J in its own axes (6 ntips x n; contact Jacobians)
    jacobian_dot_qd(q, qd)                 Jdot qd, the tool's classical acceleration at qdd = 0
    task_inertia(q), task_bias(q, qd)      Lambda = (J M^-1 J^T)^-1, mu + p (Khatib 1987)

The list is `symdyn.dynamics.registry.FUNCTIONS` (or the terms a derivation was asked for and what they
require, `Dynamics.exports`), less the terms the model does not have (`Dynamics.defined`: forward
dynamics when M(q) is singular), the same for every target. The functions that take the optional
f_tip call the public `tip_wrench` (which is why they require it); each
function's program comes from the `Dynamics` (built once there, whichever target asks first). `function_context` is what every code template receives
per function, whatever the target: its printed code, inputs, output and operation counts.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..dynamics import registry
from ..model.robot import TOOL
from ..programs.program import Program
from ..dynamics.registry import FUNCTIONS, TREE_FUNCTIONS
from .printing import Namer, code, comment_text, once_per_object

__all__ = ["FUNCTIONS", "TREE_FUNCTIONS", "OUTPUTS", "INPUT_DOCS", "FLOATING_INPUT_DOCS", "floating_note", "robot_phrase", "tip_doc", "tips_note", "Function", "exported", "functions", "function_context", "tip_context",
           "has_base_parameters", "joint_identifiers", "model_names", "tip_identifiers",
           "parameter_context"]

# the name of each function's result, the textbook letter
OUTPUTS = {name: registry.term(name).letter for name in FUNCTIONS}

INPUT_DOCS = {
    "q": "joint positions",
    "qd": "joint velocities",
    "qdd": "joint accelerations",
    "tau": "joint forces/torques",
    "f_tip": "tip wrench (fx, fy, fz, nx, ny, nz) in the tool frame",
    "p": "model parameters, see the parameter enum",
    "baumgarte": "Baumgarte gains (alpha, beta) of the loops' stabilization, (0, 0) for none",
    "theta": "motor angles of the elastic joints (motor side, before the gear)",
    "thetad": "motor velocities of the elastic joints",
    "thetadd": "motor accelerations of the elastic joints",
}
# a floating base's vectors (Pinocchio's free-flyer), `floating_note` says it once per file
FLOATING_INPUT_DOCS = {
    **INPUT_DOCS,
    "q": "configuration: base position, base quaternion (x, y, z, w), joint positions",
    "qd": "velocities: base linear, base angular (base frame), joint velocities",
    "qdd": "accelerations: base linear, base angular (base frame), joint accelerations",
    "tau": "forces: net force, net moment on the base (base frame), joint forces/torques",
}


def tip_doc(robot, one: str) -> str:
    """The doc of the f_tip input: `one` (the target's words for one tip) for a robot with one tip,
    else the six entries per tip in `Robot.tips` order (named by `Robot.tip_names`)."""
    if len(robot.tips) == 1:
        return one
    return comment_text(f"tip wrenches, 6 per tip in the order {', '.join(robot.tip_names)}: "
                        "each (fx, fy, fz, nx, ny, nz) in its tip's frame")


def tips_note(robot) -> str:
    """What every target says about f_tip on a robot with several tips (empty for one tip: the
    templates then say it is the tool's wrench), safe in every target's comments (`comment_text`)."""
    tips, names = robot.tips, robot.tip_names
    if len(tips) == 1:
        return ""
    order = "; then ".join(f"{name}'s, on {robot.links[f.link].name}" for f, name in zip(tips[1:], names[1:]))
    first = "the tool's" if names[0] == TOOL else f"{names[0]}'s (the tool frame)"
    return comment_text(
        f"f_tip has {6 * len(tips)} entries, six per tip in tip order (the first six {first}, on "
        f"{robot.links[tips[0].link].name}; then {order}): each the wrench (fx, fy, fz, nx, ny, nz) the tip "
        "exerts on the environment, force then moment, in the tip's own frame; the torques gain sum_k J_k^T f_k. "
        "tip_poses and tip_jacobians stack the tips in the same order.")  # the names are the model file's


def robot_phrase(robot) -> str:
    """How every target sizes the robot in its first line: "6 joints", "12 joints on a floating
    base", "4 joints (nq 7, nv 6)"."""
    if robot.floating:
        return f"{robot.nv - 6} joints on a floating base"
    if robot.multi_dof:
        return f"{len(robot.coordinates)} joints (nq {robot.nq}, nv {robot.nv})"
    return f"{robot.nv} joints"


def floating_note(robot) -> str:
    """What every target says about the vectors of a floating base, or of joints of several
    coordinates (empty for one-coordinate joints on a fixed base)."""
    if not robot.floating and robot.multi_dof:
        kinds = ", ".join(sorted({link.joint for link in robot.links if link.joint_model.nq != 1 or link.joint_model.nv != 1}))
        return (f"Joints of several coordinates ({kinds}; symdyn.model.joints): q has nq = {robot.nq} entries, "
                f"qd, qdd, tau and the rows and columns of M nv = {robot.nv}, joint by joint in the joint order, "
                f"with Pinocchio's coordinates (a ball joint's quaternion x, y, z, w and angular velocity in its "
                f"link's frame; a planar joint's x, y, cos, sin and planar twist); the derivatives' q columns are in "
                f"the tangent space (nv of them, as Pinocchio's dtau_dq).")
    if not robot.floating:
        return ""
    return (f"Floating base (Pinocchio's free-flyer): q has nq = {robot.nq} entries (base position p_x, p_y, p_z, "
            f"base quaternion x, y, z, w, then the joints), qd, qdd, tau and the rows and columns of M have "
            f"nv = {robot.nv} (base linear then angular velocity, both in the base frame, then the joints; the base "
            f"rows of tau are the net force and moment on the base). Joint k >= 1 of the joint order is q[k+6] "
            f"and qd[k+5]. C is Pinocchio's computeCoriolisMatrix (the base columns carry 1/2 M (v_b x e_j)); "
            f"the base body has ten standard parameters and no drive (rotor, friction) ones; the first pose of "
            f"link_poses is the base's; the derivatives' q columns are in the tangent space (nv of them, as "
            f"Pinocchio's dtau_dq).")


@dataclass(frozen=True)
class Function:
    """One exported function: its main program, its result's name, and how it takes the optional
    tip wrench (`symdyn.dynamics.registry.Term.tip`: +1 adds J^T F_tip to the result, -1 subtracts it from
    the input tau, 0 none; the `tip_wrench` program computes it)."""

    name: str
    program: Program
    output: str
    tip: int

    @property
    def doc(self) -> str:
        return self.program.doc

    def operations(self) -> dict[str, int]:
        """Operation count of the main program (the tip wrench's comes on top when f_tip is given)."""
        return self.program.operations()


def joint_identifiers(robot, reserved=()) -> list[str]:
    """The joints of the coordinates q1..qn as identifiers, in order (every target's `JOINTS`,
    joint enum or joint_names): the URDF joint names made valid, `joint1`, ... without names."""
    joints = Namer(reserved)
    return [joints(i, link.joint_name or f"joint{i + 1}", "joint") for i, link in enumerate(robot.coordinate_links)]


def model_names(robot) -> dict[str, list[str]]:
    """The model file's names, verbatim (every target's `names`): `joints` (`Robot.joint_names`) and
    `tips` (`Robot.tip_names`), for the string lists users map by name; templates print them
    through the `py_string`, `c_string` or `comment` filters, never as identifiers."""
    return {"joints": list(robot.joint_names), "tips": list(robot.tip_names)}


def tip_identifiers(robot, reserved=()) -> list[str]:
    """The tips as identifiers, in the order of f_tip, tip_poses and tip_jacobians (every target's
    `TIPS`, tip enum or tip_names), one per tip even for one: `Robot.tip_names` made valid (a URDF's
    tip links, Pinocchio's frame names; "tool" where the source names none)."""
    tips = Namer(reserved)
    return [tips(i, name, "tip") for i, name in enumerate(robot.tip_names)]


def exported(dynamics) -> tuple[str, ...]:
    """The names of the exported functions of `dynamics`: its `exports` (`FUNCTIONS` unless
    derived for a few terms) less those it does not have."""
    dynamics.require(dynamics.exports)
    return dynamics.defined()


def functions(dynamics) -> tuple[Function, ...]:
    """The exported functions of `dynamics`, in `FUNCTIONS` order (`exported`)."""
    return tuple(Function(name, dynamics.program(name), OUTPUTS[name], registry.term(name).tip) for name in exported(dynamics))


def function_context(dynamics, language, reserved, prefix: str = "") -> list[dict]:
    """Per exported function, what a template prints it from: `term`, `name` (with `prefix`), `doc`,
    `ops` (and `tip_ops` when it takes f_tip), `tip` (the sign), `inputs` (name, size, doc,
    `optional`: the f_tip of a function that takes it or not; f_tip before p), `output` (name, rows,
    cols) and `code` (`symdyn.export.printing.Code`)."""
    n = dynamics.robot.dof
    sizes = {"f_tip": len(dynamics.f_tip), "p": len(dynamics.parameters)}
    docs = dict(FLOATING_INPUT_DOCS if dynamics.robot.floating else INPUT_DOCS)
    docs["f_tip"] = tip_doc(dynamics.robot, docs["f_tip"])
    entries = []
    for f in functions(dynamics):
        main = code(f.program, language, reserved)
        groups = [g for g, _ in f.program.inputs if g != "p"] + (["f_tip"] if f.tip else [])
        groups += ["p"] if dynamics.parameters else []
        entries.append(dict(
            term=f.name,
            name=f"{prefix}{f.name}",
            doc=comment_text(f.doc),
            ops=f.operations(),
            tip_ops=dynamics.program("tip_wrench").operations() if f.tip else None,
            tip=f.tip,
            inputs=[dict(name=g, size=sizes.get(g, len(dict(f.program.inputs).get(g, ())) or n), doc=docs[g],
                         optional=g == "f_tip" and bool(f.tip))
                    for g in groups],
            output=dict(name=f.output, rows=main.rows, cols=main.cols),
            code=main,
        ))
    return entries


def tip_context(entries: list[dict]) -> dict:
    """The public tip wrench among the `function_context` `entries`, which the functions taking
    f_tip call: `tip` (its printed code: name, inputs), `tip_name` (its name in the target),
    `tip_doc` and `tip_size` (the size of f_tip, 6 per tip); None each when it is not exported (no
    function takes f_tip)."""
    entry = next((e for e in entries if e["term"] == "tip_wrench"), None)
    if entry is None:
        return {"tip": None, "tip_name": None, "tip_doc": None, "tip_size": None}
    size = next(a["size"] for a in entry["inputs"] if a["name"] == "f_tip")
    return dict(tip=entry["code"], tip_name=entry["name"], tip_doc=entry["doc"], tip_size=size)


def has_base_parameters(dynamics) -> bool:
    """Whether `dynamics` knows its base parameters: a base-parameter derivation, or one with the
    regressor (a derivation of a few terms without it leaves the constants below out)."""
    return dynamics.base is not None or "regressor" in dynamics.programs


def parameter_context(dynamics) -> dict:
    """The linear-in-parameters constants every target publishes: the names of the standard
    parameters pi (tau = Y pi) and of the base parameters beta (tau = Y_b beta), beta in pi as
    text, and, for a numeric model, both value vectors as repr-exact literals (else None); every
    one None when the derivation has no regressor (`has_base_parameters`)."""
    return dict(_parameter_context(dynamics))


@once_per_object
def _parameter_context(dynamics) -> dict:
    """`parameter_context`'s, once per derivation (a copy for each target)."""
    import sympy as sp

    from .printing import float_text

    if not has_base_parameters(dynamics):
        return dict.fromkeys(("standard_parameters", "base_parameters", "base_expressions", "standard_values",
                              "base_values"))
    base = dynamics.base_parameters
    numeric = base.numeric and all(v.is_number for v in base.standard_values)
    return dict(
        standard_parameters=[s.name for s in base.standard],
        base_parameters=[s.name for s in base.symbols],
        base_expressions=[comment_text(sp.sstr(e)) for e in base.expressions],
        standard_values=[float_text(v) for v in base.standard_values] if numeric else None,
        base_values=[float_text(v) for v in base.values] if numeric else None,
    )
