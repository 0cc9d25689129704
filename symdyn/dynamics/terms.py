"""The terms of tau = M(q) qdd + V(q, qd) + G(q) + F(qd) (+ J^T F_tip), as straight-line programs.

`derive` resolves the requested terms through `symdyn.dynamics.registry` (what each requires), runs each
term's algorithm once (`symdyn.algorithms`) and returns a `Dynamics`: the programs, with timings.
Terms built from other programs (forward dynamics, the tip-wrench variants of the exported
functions) are built on first use and cached, once per `Dynamics`, whichever exporter asks first.

A term the model does not have (forward dynamics when a joint moves no mass, so that M(q) has an
exact zero pivot) raises `symdyn.model.robot.Undefined` when built; `Dynamics.undefined()` lists them
and the exporters leave them out. For a robot with mimic joints the recursions run on the
unconstrained robot and `symdyn.dynamics.mimic` carries each program to the independent joints.
"""

from __future__ import annotations

import sys
import time
import weakref
from dataclasses import dataclass, field
from typing import Callable, Iterable

import sympy as sp

from . import mimic, registry
from ..algorithms import rnea
from ..model import origins
from ..model.caching import per_robot
from ..model.inertia import lowered, origin_inertias
from ..algorithms.friction import friction_expressions, link_drive
from ..algorithms.kinematics import JointTransforms
from ..model.robot import ModelError, Robot, Undefined
from ..programs import ir
from ..programs.collector import paused
from ..programs.matrix import Matrix
from ..programs.program import Merger, Program
from .registry import TERMS

__all__ = ["TERMS", "Dynamics", "Derivation", "derive", "friction_expressions", "tip_symbols"]

METHODS = ("craig", "modern_robotics")


def tip_symbols(tips: int = 1) -> tuple[sp.Symbol, ...]:
    """The tip wrenches, six per tip (force then moment, each in its tip's frame, `Robot.tips`
    order): f_tip1..f_tip6 the tool's, f_tip7..f_tip12 the next tip's, ..."""
    return tuple(sp.Symbol(f"f_tip{i}", real=True) for i in range(1, 6 * tips + 1))


class Derivation:
    """What a term's algorithm works with: the robot, the symbols of every input group, the
    recursion (`run`) and the kinematics on a recorder (an `ir.Graph`, one per program: the inputs
    are IR inputs named as their symbols, the model's SymPy values are lowered into it once), the
    shared trigonometric table, and the programs built so far (the requirements of the term)."""

    def __init__(self, robot: Robot, method: str = "craig", trig: dict | None = None,
                 programs: dict[str, Program] | None = None, progress: Callable[[str], None] | None = None,
                 bodies: list | None = None, drives: list | None = None, parameters: tuple | None = None,
                 base=None):
        if method not in METHODS:
            raise ValueError(f"unknown method {method!r}; choose from {', '.join(map(repr, METHODS))}")
        self.robot = robot
        self.method = method
        self.n = robot.nv  # the size of qd, qdd and tau (robot.dof without a floating base)
        self.q, self.qd, self.qdd = robot.joint_symbols()
        self.f_tip = tip_symbols(len(robot.tips))
        self.parameters = robot.parameters() if parameters is None else tuple(parameters)
        # the inertial bodies (m, MS, J) about the joint-frame origins, None for the robot's own
        # (regrouped by the recursion), and the drive parameters of every joint
        self.bodies = bodies
        self.base = base  # the base parameters, when already known (a base-parameter derivation)
        if drives is None:  # per velocity coordinate: a free-flyer's six have no drive
            drives = [link_drive(link) for link in robot.links for _ in range(link.joint_model.nv)]
        self.drives = list(drives)
        self.coupling = robot.coupling()  # K over v (`symdyn.algorithms.friction`), None: one drive per joint
        self.zeros = [0] * self.n
        # the elastic joints' motor angles, velocities and accelerations, named by the joint's v index
        elastic = robot.elastic_coordinates()
        self.theta, self.thetad, self.thetadd = (tuple(sp.Symbol(f"{stem}{k + 1}", real=True) for k in elastic)
                                                 for stem in ("theta", "thetad", "thetadd"))
        self.trig = {} if trig is None else trig
        self.programs = {} if programs is None else programs
        self.progress = progress
        self.reserved = (set(self.q) | set(self.qd) | set(self.qdd) | set(self.f_tip) | set(self.parameters)
                         | set(self.theta) | set(self.thetad) | set(self.thetadd))
        # per recorder, the joint transforms and the regrouped bodies every run of the recursion on
        # it shares (a later run would record the same expressions again, each one a table hit)
        self._shared: "weakref.WeakKeyDictionary[ir.Graph, dict]" = weakref.WeakKeyDictionary()
        self._dynamic: Robot | None = None

    def derivation_of(self, robot: Robot) -> "Derivation":
        """A derivation of another robot by the same method (an expanded model the algorithms build
        from, `symdyn.algorithms.elastic`), its own trigonometric table."""
        return Derivation(robot, self.method)

    def report(self, stage: str) -> None:
        if self.progress:
            self.progress(stage)

    def recorder(self) -> ir.Graph:
        """A new recorder: intermediates x0, x1, ..., never named as an input."""
        return ir.Graph("x", {s.name for s in self.reserved})

    @property
    def dynamic(self) -> Robot:
        """The model the recursion runs on: the robot with its frames slid along the joint axes
        (`symdyn.model.origins`; the same tau, M, V, G, C and energies), when its inverse dynamics
        takes fewer operations than on the robot's own frames (`recursion_model`); the robot
        itself for a derivation in given bodies (the base parameters are defined about the
        robot's own frames)."""
        if self._dynamic is None:
            self._dynamic = recursion_model(self.robot, self.method) if self.bodies is None else self.robot
        return self._dynamic

    def kinematics(self, record) -> JointTransforms:
        """The joint transforms of the robot's own frames on `record`, sharing the sines and
        cosines table."""
        return JointTransforms(self.robot, self.q, record, self.trig)

    def shared_kinematics(self, record) -> JointTransforms:
        """The joint transforms of the `dynamic` model that every run of the recursion on `record`
        shares."""
        shared = self._shared.setdefault(record, {})
        if "kinematics" not in shared:
            shared["kinematics"] = JointTransforms(self.dynamic, self.q, record, self.trig)
        return shared["kinematics"]

    def inertias(self, record, regroup: bool = True) -> list:
        """The bodies (m, MS, J) about the `dynamic` model's joint-frame origins on `record`, shared
        by every run on it: the derivation's own (`bodies`, lowered into the hook's scalars) or the
        robot's (`origin_inertias`, regrouped or not)."""
        shared = self._shared.setdefault(record, {})
        if ("bodies", regroup) not in shared:
            shared["bodies", regroup] = (origin_inertias(self.dynamic, record, regroup) if self.bodies is None
                                         else [lowered(body, record) for body in self.bodies])
        return shared["bodies", regroup]

    def run(self, record, velocity, acceleration, **options) -> list:
        """Joint forces of the recursion at (q, velocity, acceleration) on `record`."""
        if self.method == "craig":
            kinematics = options.pop("kinematics", None) or self.shared_kinematics(record)
            if options.get("bodies") is None:
                options["bodies"] = self.inertias(record, options.pop("regroup", True))
            return rnea.craig(self.dynamic, self.q, velocity, acceleration, record=record, kinematics=kinematics,
                              **options)
        if "qd2" in options:
            raise ValueError("the Coriolis matrix needs method='craig'")
        if self.bodies is not None:
            raise ValueError("a derivation in base parameters needs method='craig'")
        return rnea.modern_robotics(self.robot, self.q, velocity, acceleration, record=record, **options)

    def group(self, name: str) -> tuple[sp.Symbol, ...]:
        """The symbols of input group `name`."""
        if name == "tau":
            from ..algorithms.forward_dynamics import tau_symbols

            return tau_symbols(self.n, self.parameters)
        if name == "p":
            return tuple(self.parameters)
        if name == "baumgarte":  # the closed chains' stabilization gains (alpha, beta)
            taken = {s.name for s in self.parameters}
            stem = "baumgarte_" if not taken & {"baumgarte_alpha", "baumgarte_beta"} else "baumgarte__"
            return (sp.Symbol(stem + "alpha", real=True), sp.Symbol(stem + "beta", real=True))
        return tuple(getattr(self, name))

    def inputs(self, term: str) -> list[tuple[str, tuple]]:
        """The input groups of `term`, with the parameter vector last when the model has one."""
        groups = list(registry.term(term).inputs) + (["p"] if self.parameters else [])
        return [(g, self.group(g)) for g in groups]

    def doc(self, term: str) -> str:
        return registry.term(term).description

    def program(self, term: str, record: ir.Graph, outputs, doc: str | None = None) -> Program:
        """The program of `term` from `record`'s variables and `outputs` (a matrix or a column of
        its nodes), folded: an IR program, its input groups named as the derivation's symbols (its
        SymPy form is made on demand)."""
        inputs = self.inputs(term)
        rows = Matrix.of(outputs).tolist() if hasattr(outputs, "shape") else list(outputs)
        graph = record.program(term, [(g, [s.name for s in symbols]) for g, symbols in inputs], rows)
        return Program.from_ir(graph, tuple(inputs), doc or self.doc(term)).folded()


@per_robot
def recursion_model(robot: Robot, method: str = "craig") -> Robot:
    """Of `robot` and its slid models (`origins.slid`, weighing the bodies' entries as each of
    `origins.BODIES` says), the one on which the inverse dynamics (`Derivation.run` with gravity)
    costs the fewest multiplications and additions, `robot` on a tie: the slides are chosen by
    counting nonzero entries, and this keeps a count that misjudged from costing operations
    (once per robot)."""
    if method != "craig" or robot.mimic:  # a mimic robot's recursions run on its unconstrained robot, which chooses
        return robot
    moved = [m for m in (origins.slid(robot, body) for body in origins.BODIES) if m is not robot]
    if not moved:
        return robot

    def cost(model: Robot) -> int:
        d = Derivation(robot, method)
        d._dynamic = model
        record = d.recorder()
        ops = d.program("inverse_dynamics", record, d.run(record, d.qd, d.qdd, gravity=True)).operations()
        return ops["mul"] + ops["add"]

    models = [robot]
    for model in moved:
        if not any(model == other for other in models):
            models.append(model)
    costs = [cost(model) for model in models]
    return models[costs.index(min(costs))]  # the first of the cheapest: the robot's own frames on a tie


@dataclass
class Dynamics:
    """The derived terms of one robot: a straight-line program per term, with timings."""

    robot: Robot
    programs: dict[str, Program]
    q: tuple
    qd: tuple
    qdd: tuple
    f_tip: tuple
    parameters: tuple
    trig: dict = field(default_factory=dict)
    seconds: dict[str, float] = field(default_factory=dict)
    method: str = "craig"
    collect: tuple = ()  # parameters the closed forms collect first (the base parameters)
    base: object = None  # the base parameters a base-parameter derivation is written in
    exports: tuple = registry.FUNCTIONS  # the functions the code targets write: the terms asked for
    _built: dict = field(default_factory=dict, repr=False, compare=False)
    _undefined: dict = field(default_factory=dict, repr=False, compare=False)

    def __getitem__(self, name: str) -> Program:
        return self.program(name)

    @paused()
    def program(self, name: str) -> Program:
        """The program of term `name` (or its letter, "M"): derived, or built now from the derived
        ones and cached; `Undefined` if the model does not have it."""
        name = registry.canonical(name)
        if name in self.programs:
            return self.programs[name]
        if name in self._undefined:
            raise self._undefined[name]
        if name not in self._built:
            term = registry.term(name)
            if term.recursion:
                derived = ", ".join(t for t in self.programs) or "nothing"
                raise ValueError(f"{name} ({term.letter}) was not derived: derive() was run with {derived}; "
                                 f"derive(robot) derives {', '.join(TERMS)}, or name it: derive(robot, [{name!r}, ...])")
            self.require(term.requires, name)
            try:
                if self.robot.mimic and term.joint_axes is not None and not term.requires:
                    full = Derivation(self.robot.unconstrained(), self.method, parameters=self.parameters)
                    self._built[name] = self.carried(full, name)
                else:
                    context = Derivation(self.robot, self.method, self.trig, {r: self.program(r) for r in term.requires},
                                         parameters=self.parameters, base=self.base)
                    self._built[name] = registry.builder(name)(context)
            except Undefined as exc:
                self._undefined[name] = exc
                raise
        return self._built[name]

    def carried(self, full: "Derivation", name: str) -> Program:
        """Term `name` built by `full`, the derivation of this robot's unconstrained robot (it has
        mimic joints), kept in `full.programs` and carried to the coordinates (`symdyn.dynamics.mimic.carry`,
        the term's `joint_axes`): the recursion terms in `derive`, and those built from the
        kinematics alone (the centroidal ones) on first use."""
        full.programs[name] = registry.builder(name)(full)
        self.trig.update(mimic.trig_table(self.robot, full.trig))
        return mimic.carry(full.programs[name], self.robot, registry.term(name).joint_axes, self.trig)

    def _repr_html_(self) -> str:
        """What Jupyter shows: the table of the derived terms (letter, function, size, operations,
        seconds); each term (`dynamics.M`) shows its closed form (`Program._repr_latex_`)."""
        import html

        rows = []
        for name, program in self.programs.items():
            rows_, cols = program.shape
            ops = program.operations()
            seconds = self.seconds.get(name)
            cells = (registry.term(name).letter, program.name, f"{rows_} x {cols}", ops["mul"], ops["add"], ops["fn"],
                     f"{seconds:.2f}" if seconds is not None else "")
            rows.append("<tr>" + "".join(f"<td>{html.escape(str(c))}</td>" for c in cells) + "</tr>")
        head = "".join(f"<th>{h}</th>" for h in ("term", "function", "size", "mul", "add", "fn", "s"))
        title = (f"Dynamics of {self.robot.name!r}: {self.robot.dof} joints, method {self.method!r}; "
                 "each term displays its closed form (dynamics.M, dynamics['G'], ...)")
        return (f"<table><caption style='text-align:left'>{html.escape(title)}</caption><thead><tr>{head}</tr>"
                f"</thead><tbody>{''.join(rows)}</tbody></table>")

    def __repr__(self) -> str:
        n = self.robot.dof
        terms = []
        for name, program in self.programs.items():
            rows, cols = program.shape
            ops = program.operations()
            terms.append(f"{registry.term(name).letter} {rows}x{cols} ({ops['mul']} mul, {ops['add']} add)")
        p = f", p: {len(self.parameters)}" if self.parameters else ""
        return f"<Dynamics of {self.robot.name!r}, {n} joints{p}, method {self.method!r}: {'; '.join(terms)}>"

    def undefined(self, names: Iterable[str] | None = None) -> dict[str, Undefined]:
        """The terms among `names` (default: the exported functions, `exports`) that this model does
        not have, each with the `Undefined` that says why (building them to find out)."""
        out = {}
        for name in self.exports if names is None else names:
            try:
                self.program(name)
            except Undefined as exc:
                out[name] = exc
        return out

    def defined(self, names: Iterable[str] | None = None) -> tuple[str, ...]:
        """The terms among `names` (default: the exported functions, `exports`) that this model has,
        in order: what every code target exports."""
        names = self.exports if names is None else tuple(names)
        missing = self.undefined(names)
        return tuple(n for n in names if n not in missing)

    def available(self, name: str) -> Program | None:
        """The program of term `name` if it was derived or can be built now from the derived terms
        (the derivatives from tau); None if it was not derived, needs terms that were not, or the
        model does not have it."""
        if name in self.programs:
            return self.programs[name]
        if registry.term(name).recursion:
            return None
        try:
            return self.program(name)
        except (Undefined, ValueError):
            return None

    def require(self, names: Iterable[str], what: str = "the exporters") -> None:
        """Raise unless every term `names` needs has been derived (or is known to be undefined)."""
        needed = [t for t in registry.resolve(names) if registry.term(t).recursion]
        missing = [t for t in needed if t not in self.programs and t not in self._undefined]
        if missing:
            raise ValueError(f"{what} need all terms; derive() was run without {missing}")

    def with_tip(self, name: str) -> Program:
        """Exported function `name` with the tip wrench merged in (cached): tau + J^T F_tip when it
        adds to the result, tau - J^T F_tip in place of the input tau when it subtracts; f_tip
        comes before p among the inputs. Functions without a tip wrench come back as they are."""
        sign = registry.term(name).tip
        program = self.program(name)
        if not sign:
            return program
        key = ("with_tip", name)
        if key not in self._built:
            tip = self.program("tip_wrench")
            inputs = [(g, s) for g, s in program.inputs if g != "p"] + [("f_tip", self.f_tip)]
            inputs += [(g, s) for g, s in program.inputs if g == "p"]
            merger = Merger({s for _, group in inputs for s in group})
            if sign > 0:
                tau = merger.add(program)
                J_tip = merger.add(tip)
                out = [merger.record(tau[i] + J_tip[i]) for i in range(len(tau))]
                doc = f"{program.doc}, plus J(q)^T F_tip"
            else:
                J_tip = merger.add(tip)
                tau = dict(program.inputs)["tau"]
                out = merger.add(program, {t: t - J_tip[i] for i, t in enumerate(tau)})
                doc = f"{program.doc}, with tau - J(q)^T F_tip for tau"
            self._built[key] = merger.program(name, inputs, out, doc)
        return self._built[key]

    def numpy(self):
        """The generated NumPy module as a module object in memory (rendered once, cached; see
        `symdyn.export.runtime`)."""
        from ..export.runtime import numpy_module

        return numpy_module(self)

    def jax(self):
        """The generated JAX module in memory (`numpy`'s functions over jax.numpy: jit, vmap,
        grad; float64 needs jax_enable_x64)."""
        from ..export.runtime import python_module

        return python_module(self, "jax")

    def torch(self):
        """The generated PyTorch module in memory (`numpy`'s functions over tensors, autograd)."""
        from ..export.runtime import python_module

        return python_module(self, "torch")

    def compiled(self, compiler: str | None = None):
        """The generated C compiled with the system compiler and loaded through ctypes: a module
        with the NumPy module's names, signatures and shapes (cached here and on disk by the model
        hash; `symdyn.export.runtime.CompilerNotFound` without a compiler)."""
        from ..export.runtime import compiled

        return compiled(self, compiler)

    @property
    def base_parameters(self):
        """The base parameters beta (`symdyn.algorithms.base_parameters.BaseParameters`)."""
        if self.base is not None:
            return self.base
        return self.program("base_regressor").metadata["base_parameters"]

    @property
    def M(self) -> Program:
        return self.program("mass_matrix")

    @property
    def V(self) -> Program:
        return self.program("coriolis_vector")

    @property
    def G(self) -> Program:
        return self.program("gravity_vector")

    @property
    def F(self) -> Program:
        return self.program("friction")

    @property
    def C(self) -> Program:
        return self.program("coriolis_matrix")

    @property
    def tau(self) -> Program:
        return self.program("inverse_dynamics")


def exports(terms) -> tuple[str, ...]:
    """The functions the code targets write for a derivation of `terms`: the exported ones among
    them and what they require (`registry.resolve`), in `registry.FUNCTIONS` order; every one for
    None."""
    if terms is None:
        return registry.FUNCTIONS
    needed = set(registry.resolve(registry.selection(terms)))
    return tuple(f for f in registry.FUNCTIONS if f in needed)


@paused()
def derive(
    robot: Robot,
    terms: Iterable[str] | str | None = None,
    *,
    method: str = "craig",
    parameters: str = "model",
    progress: Callable[[str], None] | bool | None = None,
) -> Dynamics:
    """Derive the terms of `robot` as straight-line programs (one recorder per term), each term's
    requirements first (`symdyn.dynamics.registry`).

    `progress` is called with each stage ("mass_matrix", then details such as "mass_matrix
    (column 3/6)"); by default (None or True) every stage that takes longer than a second says so
    on stderr when it ends (`symdyn: derived coriolis_b in 2.1 s`), and False silences it.

    `terms` names the terms by name or letter, as a list or one string (`"mass_matrix"`,
    `["M", "G"]`, `"M,V,G"`); what they require is derived too, and the code targets write those
    functions only (`Dynamics.exports`). By default the recursion terms (`registry.TERMS`) are
    derived and every function is written; on a floating base those of `registry.FLOATING_TERMS`
    and `FLOATING_FUNCTIONS` (Craig's B and C, the regressors and the derivatives on request).
    `method` is "craig" (Craig 6.5) or "modern_robotics" (Lynch & Park 8.3); the Coriolis matrix
    needs the bilinear form, which only "craig" provides. `parameters="base"` writes every term in
    the robot's base parameters beta instead of its own inertial and drive data (the free
    parameters p are then beta and the geometry's symbols): M, V, G as linear combinations of beta,
    the short closed forms textbooks print."""
    lines = _SlowStages() if progress is None or progress is True else None
    try:
        return _derive(robot, terms, method, parameters, lines or progress or None)
    finally:
        if lines is not None:
            lines.close()


class _SlowStages:
    """`derive`'s default progress: one line on stderr for each stage that took over `LONG` seconds."""

    LONG = 1.0

    def __init__(self):
        self.stage: str | None = None
        self.start = 0.0

    def __call__(self, message: str) -> None:
        stage = message.split(" (")[0]  # "mass_matrix (column 3/6)" is a detail of "mass_matrix"
        if stage != self.stage:
            self.close()
            self.stage, self.start = stage, time.perf_counter()

    def close(self) -> None:
        seconds = time.perf_counter() - self.start
        if self.stage is not None and seconds > self.LONG:
            print(f"symdyn: derived {self.stage} in {seconds:.1f} s", file=sys.stderr, flush=True)
        self.stage = None


def _derive(robot: Robot, terms, method: str, parameters: str, progress) -> Dynamics:
    if terms is None and robot.floating:  # the rest on request: registry.Term.floating
        written, terms = (registry.FLOATING_FUNCTIONS + (registry.LOOP_FUNCTIONS if robot.loops else ())
                          + (registry.ELASTIC_FUNCTIONS if robot.elastic_coordinates() else ())), list(registry.FLOATING_TERMS)
    else:
        written = exports(terms)
        terms = registry.selection(TERMS if terms is None else terms)
    if not robot.loops:  # the closed loops' terms: only for robots that have loops
        written = tuple(f for f in written if not registry.term(f).loops)
    if not robot.elastic_coordinates():  # likewise the elastic joints' terms
        written = tuple(f for f in written if not registry.term(f).elastic)
    if parameters not in ("model", "base"):
        raise ValueError(f"parameters must be 'model' or 'base', not {parameters!r}")
    if robot.mimic:
        if parameters == "base":
            raise ModelError(f"robot {robot.name!r}", "base-parameter derivations are not available for robots with mimic joints")
        return _derive_with_mimic(robot, terms, method, progress, written)
    context = Derivation(robot, method, progress=progress)
    seconds: dict[str, float] = {}
    if parameters == "base":
        from ..algorithms.base_parameters import base_parameters, in_base_parameters

        context.report("base parameters")
        start = time.perf_counter()
        Y = registry.builder("regressor")(context)
        seconds["regressor"] = time.perf_counter() - start
        base = base_parameters(robot, Y)
        bodies, drives, symbols = in_base_parameters(robot, base)
        context = Derivation(robot, method, context.trig, progress=progress, bodies=bodies, drives=drives,
                             parameters=symbols, base=base)
        # the regressor does not depend on the inertial parameters: the one already built, on beta's p
        context.programs["regressor"] = Y.with_inputs(context.inputs("regressor"))
    undefined = {}
    for term in _build_order(terms):
        if term in context.programs:
            continue
        context.report(term)
        start = time.perf_counter()
        try:
            context.programs[term] = registry.builder(term)(context)
        except Undefined as exc:  # a term built from others that this model does not have (no loops, M singular)
            if registry.term(term).recursion:
                raise
            undefined[term] = exc
            continue
        seconds[term] = time.perf_counter() - start
    base = base if parameters == "base" else None
    collect = tuple(base.symbols) if base is not None else ()
    dynamics = Dynamics(robot, _as_asked(context.programs, terms), context.q, context.qd, context.qdd, context.f_tip,
                        context.parameters, context.trig, seconds, method, collect, base, written)
    dynamics._undefined.update(undefined)
    return dynamics


def _build_order(terms: list[str]) -> list[str]:
    """`terms` and what they require (`registry.resolve`): the recursion terms first, those asked
    for in the order given (a recursion term's requirements, such as the tip wrench its function
    calls, are not inputs of its builder), then the terms built from them, requirements first."""
    needed = registry.resolve(terms)
    recursion = [t for t in terms + needed if registry.term(t).recursion]
    recursion = list(dict.fromkeys(recursion))
    return recursion + [t for t in needed if t not in recursion]


def _as_asked(programs: dict, terms: list[str]) -> dict:
    """`programs` with the terms asked for first, in the order given, then what they required."""
    first = [t for t in terms if t in programs]
    return {t: programs[t] for t in first + [t for t in programs if t not in first]}


def _derive_with_mimic(robot: Robot, terms: list[str], method: str, progress, written: tuple) -> Dynamics:
    """`derive` for a robot with mimic joints: each recursion term on the unconstrained robot,
    carried to the coordinates (`symdyn.dynamics.mimic.carry`); the other terms built from those."""
    full = Derivation(robot.unconstrained(), method, progress=progress, parameters=robot.parameters())
    q, qd, qdd = robot.joint_symbols()
    dynamics = Dynamics(robot, {}, q, qd, qdd, full.f_tip, full.parameters, {}, {}, method, exports=written)
    for term in _build_order(terms):
        declared = registry.term(term)
        full.report(term)
        start = time.perf_counter()
        if not declared.recursion:
            dynamics.programs[term] = dynamics.program(term)
        elif declared.joint_axes is None:
            dynamics._undefined[term] = Undefined(f"term {term!r}", "is not defined for robots with mimic joints")
            continue
        else:
            dynamics.programs[term] = dynamics.carried(full, term)
        dynamics.seconds[term] = time.perf_counter() - start
    dynamics.programs = _as_asked(dynamics.programs, terms)
    return dynamics
