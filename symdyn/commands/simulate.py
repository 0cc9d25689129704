"""`symdyn simulate`: integrate the generated forward dynamics in time, write the trajectory as CSV
and, with matplotlib (`pip install 'symdyn[plot]'`), a figure."""

from __future__ import annotations

import io
import math
import time

from .cli import Progress, UsageError, add_output_flags, add_source
from .common import file_name, load_robot

NAME = "simulate"
HELP = "integrate the forward dynamics in time, write the trajectory and a figure"
DESCRIPTION = ("Integrate qdd = forward_dynamics(q, qd, tau) from an initial state with the generated code (the C "
               "compiled by the system compiler when there is one, else the NumPy module; CasADi's CVODES with "
               "--integrator cvodes). Writes DIR/trajectory.csv (t, q, qd, qdd, tau, total energy T + U) and, with "
               "matplotlib installed, DIR/trajectory.png and .svg. Coulomb friction sign(qd) is integrated as it "
               "is (discontinuous at qd = 0: chatter of the order of the step near rest). A floating base moves on SE(3): "
               "q0 has nq entries (p, quaternion x y z w, joints; default: the base at the origin, identity quaternion), "
               "--qd0 and --tau nv (base linear and angular velocity in the base frame, joints).")
EXAMPLES = """examples:
  symdyn simulate ur5 --duration 2 --q0 0,-1,0.5,0,0,0
  symdyn simulate puma560 --duration 5 --controller computed-torque --q-ref 0.5,0,0,0,0,0
  symdyn simulate arm.urdf --duration 1 --tau 0,1.5 --integrator cvodes --out arm_sim"""


def _positive(what: str):
    def parse(text: str) -> float:
        value = _number(text, what)
        if not value > 0:
            raise UsageError(f"symdyn simulate: {what}: expected a positive number, got {text!r}")
        return value

    return parse


def _number(text: str, what: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise UsageError(f"symdyn simulate: {what}: expected a number, got {text!r}") from None
    if not math.isfinite(value):
        raise UsageError(f"symdyn simulate: {what}: expected a finite number, got {text!r}")
    return value


def _vector(text: str | None, n: int, what: str, each: str = "joint"):
    """A comma-separated list of n numbers ("0" alone means n zeros), or None."""
    if text is None:
        return None
    items = [t.strip() for t in text.split(",")]
    if items == ["0"]:
        return [0.0] * n
    if len(items) != n:
        raise UsageError(f"symdyn simulate: {what}: expected {n} comma-separated numbers (one per {each}), got {len(items)}")
    return [_number(t, what) for t in items]


def add_arguments(parser) -> None:
    add_source(parser)
    parser.add_argument("--duration", metavar="T", type=_positive("--duration"), help="seconds to simulate (required)")
    parser.add_argument("--dt", metavar="H", type=_positive("--dt"), default=None,
                        help="step and sampling interval in seconds (default 0.0005)")
    parser.add_argument("--q0", metavar="A,B,...", help="initial joint positions (default zeros)")
    parser.add_argument("--qd0", metavar="A,B,...", help="initial joint velocities (default zeros)")
    parser.add_argument("--tau", metavar="0|A,B,...", help="constant joint torques (default 0)")
    parser.add_argument("--controller", choices=["computed-torque"], help="feedback law instead of --tau")
    parser.add_argument("--q-ref", metavar="A,B,...", help="set point of the controller")
    parser.add_argument("--kp", type=_positive("--kp"), default=100.0, help="controller stiffness (default 100 1/s^2)")
    parser.add_argument("--kd", type=_positive("--kd"), default=20.0, help="controller damping (default 20 1/s)")
    parser.add_argument("--integrator", choices=["rk4", "cvodes"], default="rk4",
                        help="fixed-step Runge-Kutta 4 (default) or CasADi's CVODES")
    parser.add_argument("--out", metavar="DIR", help="output folder (default: ./<name>_simulation)")
    add_output_flags(parser)


def run(args) -> int:
    from ..export.pipeline import check_writable, write_folder
    from ..simulation.assembly import AssemblyError
    from ..simulation.integration import DEFAULT_DT, initial_state, simulate
    from ..dynamics.terms import derive

    if args.duration is None:
        raise UsageError("symdyn simulate: --duration T is required")
    dt = DEFAULT_DT if args.dt is None else args.dt
    if dt > args.duration:
        raise UsageError(f"symdyn simulate: --dt {dt:g} is longer than --duration {args.duration:g}")
    if args.controller and args.tau is not None:
        raise UsageError("symdyn simulate: --tau and --controller exclude each other")
    if args.controller and args.q_ref is None:
        raise UsageError("symdyn simulate: --controller computed-torque needs --q-ref")
    if args.q_ref is not None and not args.controller:
        raise UsageError("symdyn simulate: --q-ref needs --controller computed-torque")
    robot = load_robot(args)
    # a floating base: q of nq = n + 7 (p, quaternion x y z w, joints), qd and tau of nv = n + 6
    each = ("entry of q: p, quaternion x y z w, joints", "entry of v: linear, angular velocity, joints") if robot.floating else \
        ("entry of q (joint by joint, as `symdyn show` lists them)", "entry of v") if robot.multi_dof else ("joint", "joint")
    q0 = _vector(args.q0, robot.nq, "--q0", each[0])
    qd0, tau = (_vector(getattr(args, k), robot.nv, f"--{k}", each[1]) for k in ("qd0", "tau"))
    if q0 is not None and robot.floating and args.q0.strip() == "0":
        raise UsageError("symdyn simulate: --q0 0 gives a zero quaternion; write the base's q0 in full (0,0,0,0,0,0,1,...)")
    controller = (_vector(args.q_ref, robot.nq, "--q-ref"), args.kp, args.kd) if args.controller else None
    try:
        initial_state(robot, q0, qd0, tau, controller)
    except ValueError as exc:
        raise UsageError(f"symdyn simulate: {exc}") from None
    if robot.parameters():
        raise UsageError(f"symdyn simulate: {robot.name} has free parameters "
                         f"({', '.join(s.name for s in robot.parameters()[:6])}...); simulate needs a numeric model")
    name = file_name(robot)
    out = args.out or f"{name}_simulation"
    check_writable(out)
    if args.integrator == "cvodes":
        try:
            import casadi  # noqa: F401
        except ImportError:
            raise UsageError("symdyn simulate: --integrator cvodes needs casadi (pip install casadi)") from None
    progress = Progress(args.quiet, args.verbose)
    start = time.perf_counter()
    dynamics = derive(robot, progress=progress.derivation())
    progress("building the generated functions")
    progress("integrating")
    try:
        trajectory = simulate(dynamics, args.duration, dt=dt, q0=q0, qd0=qd0, tau=tau, controller=controller,
                              integrator=args.integrator, progress=lambda f: progress.detail(f"{100 * f:.0f} %"))
    except AssemblyError as exc:  # a closed chain whose loops do not close (at q0 or on the way)
        raise UsageError(f"symdyn simulate: {exc}") from None
    files = {"trajectory.csv": trajectory.csv().encode()}
    note = ""
    try:
        files.update(figures(trajectory, robot))
    except ImportError:
        note = "; for the figure, pip install 'symdyn[plot]' (matplotlib)"
    write_folder(files, out)
    progress.done()
    if not args.quiet:
        drift = float(abs(trajectory.energy - trajectory.energy[0]).max())
        print(f"{robot.name}: {len(trajectory.t) - 1} steps of {dt:g} s over {args.duration:g} s by "
              f"{args.integrator} on {trajectory.backend} in {trajectory.seconds:.2f} s; energy drift {drift:.2e} J")
        print(f"wrote {len(files)} files to {out.rstrip('/')}/ in {time.perf_counter() - start:.1f} s{note}: "
              + ", ".join(files))
    return 0


def figures(trajectory, robot) -> dict[str, bytes]:
    """trajectory.png and .svg: joint positions, velocities, torques and the energy drift, against
    time (ImportError without matplotlib)."""
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    q_units, v_units = coordinate_units(robot)
    units = [q_units, [v for v, _ in v_units], [f for _, f in v_units]]
    mixed = len(set(q_units)) > 1
    fig = Figure(figsize=(8, 9), layout="constrained")
    axes = fig.subplots(4, 1, sharex=True)
    what = "base and joint" if robot.floating else "joint"
    panels = [("q", trajectory.q, 0, f"{what} positions"), ("qd", trajectory.qd, 1, f"{what} velocities"),
              ("tau", trajectory.tau, 2, "base wrench, joint torques" if robot.floating else "joint torques")]
    for ax, (letter, values, u, title) in zip(axes, panels):
        for i in range(values.shape[1]):
            ax.plot(trajectory.t, values[:, i], label=f"{letter}{i + 1}" + (f" [{units[u][i]}]" if mixed else ""))
        ax.set_ylabel(f"{title}" + ("" if mixed else f" [{units[u][0]}]"))
        ax.grid(True, alpha=0.3)
    axes[0].legend(loc="upper right", ncols=min(4, robot.dof), fontsize="small")
    axes[3].plot(trajectory.t, trajectory.energy - trajectory.energy[0], color="k")
    axes[3].set_ylabel("energy drift E - E(0) [J]")
    axes[3].set_xlabel("time [s]")
    axes[3].grid(True, alpha=0.3)
    fig.suptitle(f"{robot.name}: {trajectory.backend}, E = T + U")
    out = {}
    for ext in ("png", "svg"):
        buffer = io.BytesIO()
        fig.savefig(buffer, format=ext, dpi=120)
        out[f"trajectory.{ext}"] = buffer.getvalue()
    return out


def coordinate_units(robot) -> tuple[list[str], list[tuple[str, str]]]:
    """Per entry of q its unit; per entry of v the units of the velocity and of the force or torque
    (`JointModel.q_units`, `v_units`; a floating base: position m, quaternion 1, linear m/s and N,
    angular rad/s and N m)."""
    q_units, v_units = [], []
    for link in robot.coordinate_links:
        q_units += link.joint_model.q_units
        v_units += link.joint_model.v_units
    return q_units, v_units
