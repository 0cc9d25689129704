"""Benchmark: symdyn's generated C against Pinocchio's own code generation (Pinocchio's algorithms
templated on casadi::SX, written as C by casadi::CodeGenerator) and Pinocchio's C++ runtime
(double), on URDFs of example-robot-data, all compiled with the same flags (gcc -O3 -march=native).

    python bench/bench_pin_casadi.py --robot all                 # ur5, panda, xarm7
    python bench/bench_pin_casadi.py --robot xarm7 --angle-tolerance 1e-5 --build-dir build
    python bench/bench_pin_casadi.py --robot all --fuse-theirs   # CasADi's C fused too

Flags: the C files are compiled -std=c99, in which gcc does not fuse a * b + c into a multiply-add
unless told (g++ does in -std=c++17, clang in both); symdyn's C tells it (its fp-contract pragma),
and --fuse-theirs gives CasADi's C the same (-ffp-contract=fast, gcc's GNU modes' default).

Functions, symdyn <-> Pinocchio: inverse_dynamics <-> rnea, mass_matrix <-> crba (full symmetric M),
forward_dynamics <-> aba, coriolis_matrix <-> computeCoriolisMatrix, inverse_dynamics_derivatives
<-> computeRNEADerivatives (dtau/dq, dtau/dv).

Pinocchio's model (c/pin_model.hpp, one C++ loader for the CasADi generator and the runtime harness):
pinocchio::urdf::buildModel, every joint off symdyn's chain locked at zero (buildReducedModel), then
each joint placement's rotation entries within --angle-tolerance (default 1e-6, symdyn's default) of
0 or +-1 set to that value before model.cast<casadi::SX>(); symdyn's CLI gets the same tolerance
(it snaps the URDF's angles within it to k pi/2) and, as --rotation-tolerance, the same snap of the
joint placements' entries (--symdyn-rotation-tolerance; 0 gives symdyn the file's rotations, as its
default does: xArm7's 1.5708 twists leave entries 6.7e-12 from 1 that only Pinocchio's side then
snaps). The runtime harness times the same snapped model.
CasADi: casadi::Function option cse = true, CodeGenerator option with_header; dense outputs.

Harnesses: c/time_casadi.c (symdyn's C and CasADi's C, each its own translation unit) and
c/time_pinocchio.cpp (Pinocchio header-only), the timing scheme and output lines of
c/bench_timing.h(pp): ROUNDS rounds over NSTATES states, median ns per call; the C harness is
built in --layouts layouts (`layout_pad`: the generated code and data shifted), which run in turn
with the runtime harness --repeat times; per layout the fastest median is kept
(bench_derivatives.py's rule), and the median over the layouts is the figure (their range is
printed beside it). Before the
timings are trusted, the first --check states' results are compared: CasADi's functions with the
runtime's, symdyn's with the runtime's plus the URDF's friction (<dynamics damping friction> is
viscous and Coulomb friction in symdyn's tau; Pinocchio's algorithms have none): F(qd) on tau,
diag(Fv) on dtau/dqd, and aba at tau - F(qd).

Helpers come from bench_c.py beside this file; symdyn itself only through its CLI (`python -m symdyn
generate`) and `symdyn.load` (the friction values). Pinocchio's URDF parser needs urdfdom's headers,
which the pin wheels do not ship: `pip install -e '.[bench]'` brings them (cmeel-urdfdom-headers,
into the cmeel prefix), or --urdfdom-headers DIR.
"""

from __future__ import annotations

import argparse
import json
import os
import shlex
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import casadi
import numpy as np

HERE = Path(__file__).resolve().parent
sys.path[:0] = [str(HERE), str(HERE.parent), str(HERE.parent / "tests")]

import symdyn  # noqa: E402
from symdyn.io.urdf import MAX_ROTATION_TOLERANCE  # noqa: E402
from bench_derivatives import ROBOTS as ARMS  # noqa: E402
from urdf_paths import find_robots_dir  # noqa: E402
from bench_c import PINOCCHIO_DEFINES, build, c_array, eigen_include, pinocchio_prefix, relative_gap, run_harness  # noqa: E402

ROBOTS = {name: ARMS[name] for name in ("ur5", "panda", "xarm7")}  # bench_derivatives': (URDF, symdyn's --tip)
# symdyn function, CasADi function, Pinocchio algorithm
ROWS = [
    ("inverse_dynamics", "pin_rnea", "rnea"),
    ("mass_matrix", "pin_crba", "crba"),
    ("forward_dynamics", "pin_aba", "aba"),
    ("coriolis_matrix", "pin_coriolis", "computeCoriolisMatrix"),
    ("inverse_dynamics_derivatives", "pin_rnea_derivatives", "computeRNEADerivatives"),
]


def timed(command: list[str], **kwargs) -> tuple[float, subprocess.CompletedProcess]:
    t0 = time.perf_counter()
    try:
        result = subprocess.run(command, check=True, capture_output=True, text=True, **kwargs)
    except subprocess.CalledProcessError as error:
        sys.stderr.write(error.stdout + error.stderr)
        raise SystemExit(f"bench_pin_casadi.py: failed: {' '.join(command[:3])} ...")
    return time.perf_counter() - t0, result


def urdfdom_headers(explicit: str | None, prefix: Path) -> Path:
    candidates = [Path(explicit)] if explicit else []
    candidates += [prefix / "include", prefix / "include" / "urdfdom_headers",
                   Path("/usr/include")]
    for folder in candidates:
        if (folder / "urdf_model" / "model.h").is_file():
            return folder
    raise SystemExit("bench_pin_casadi.py: urdfdom's headers (urdf_model/model.h) are missing: pass --urdfdom-headers, "
                     "or install the bench extra: pip install -e '.[bench]'")


class Toolchain:
    """Include folders, libraries and the two robot-independent binaries (built once per build dir)."""

    def __init__(self, args, folder: Path):
        self.args = args
        self.prefix = pinocchio_prefix()
        if self.prefix is None:
            raise SystemExit("bench_pin_casadi.py: Pinocchio's headers (the pin wheel's cmeel.prefix) are missing")
        self.casadi = Path(casadi.__file__).resolve().parent
        eigen = eigen_include(args.eigen) or (self.casadi / "include" / "eigen3")  # CasADi's wheel ships Eigen 3.4
        self.eigen = eigen
        lib = self.prefix / "lib"
        self.includes = ["-I", str(HERE / "c"), "-I", str(self.prefix / "include"), "-I", str(self.prefix / "include" / "urdfdom"),
                         "-I", str(urdfdom_headers(args.urdfdom_headers, self.prefix)), "-I", str(eigen)]
        self.pin_libs = [f"-L{lib}", f"-Wl,-rpath,{lib}", "-lpinocchio_parsers", "-lpinocchio_default", "-lurdfdom_model"]
        self.flags = [args.opt, "-DNDEBUG"] + (["-march=native"] if args.native else [])
        self.folder = folder
        self.compile_seconds: dict[str, float | None] = {}

    def _build(self, key: str, command: list[str], output: Path, inputs: list[Path], note: str) -> None:
        t0 = time.perf_counter()
        stamp = output.with_suffix(".stamp")
        before = stamp.read_text() if stamp.exists() and output.exists() else None
        try:
            build(command, output, inputs, note)
        except subprocess.CalledProcessError as error:
            sys.stderr.write(error.stderr[-4000:])
            raise SystemExit(f"bench_pin_casadi.py: building {output.name} failed")
        rebuilt = before is None or stamp.read_text() != before
        self.compile_seconds[key] = time.perf_counter() - t0 if rebuilt else None

    def generator(self) -> Path:
        exe = self.folder / "pin_casadi_codegen"
        command = [self.args.cxx, "-std=c++17", "-O1", "-DNDEBUG", *PINOCCHIO_DEFINES, *self.includes,
                   "-I", str(self.casadi / "include"), str(HERE / "c" / "pin_casadi_codegen.cpp"), "-o", str(exe),
                   *self.pin_libs, f"-L{self.casadi}", f"-Wl,-rpath,{self.casadi}", "-lcasadi"]
        self._build("generator", command, exe, [HERE / "c" / "pin_casadi_codegen.cpp", HERE / "c" / "pin_model.hpp"],
                    "compiling pin_casadi_codegen (Pinocchio on casadi::SX, -O1; about 5 minutes) ...")
        return exe

    def runtime(self) -> Path:
        exe = self.folder / "time_pinocchio"
        command = [self.args.cxx, "-std=c++17", *self.flags, *PINOCCHIO_DEFINES, f"-DROUNDS={self.args.rounds}",
                   f"-DNSTATES={self.args.states}", "-I", str(HERE / "c"), "-I", str(self.prefix / "include"), "-I", str(self.eigen),
                   "-I", str(HERE / "c"), str(HERE / "c" / "time_pinocchio.cpp"), "-o", str(exe)]  # header-only
        self._build("runtime", command, exe, [HERE / "c" / "time_pinocchio.cpp", HERE / "c" / "pin_model.hpp", HERE / "c" / "bench_timing.hpp"],
                    f"compiling time_pinocchio (Pinocchio double, {' '.join(self.flags)}; a few minutes) ...")
        return exe


def layout_pad(folder: Path, k: int, cc: list[str]) -> Path:
    """An object linked before the generated code: k * 1088 bytes of code, k * 1344 of read-only and
    k * 704 of writable data, so that both generated files' functions, constants and harness buffers
    land elsewhere. Their speed depends on where (the Panda's Coriolis matrix took 340 to 510 ns,
    CasADi's 850 to 1550, from padding alone): one layout's figure is a draw, the median over
    several is the measurement (Mytkowicz et al., "Producing wrong data without doing anything
    obviously wrong!", ASPLOS 2009)."""
    source = folder / f"layout_pad_{k}.c"
    source.write_text(f'__asm__(".text\\n.skip {k * 1088}, 0x90\\n.section .rodata\\n.skip {k * 1344}\\n'
                      f'.data\\n.skip {k * 704}\\n.text\\n");\nint layout_pad_{k};\n')
    obj = source.with_suffix(".o")
    timed([*cc, "-c", str(source), "-o", str(obj)])
    return obj


def friction_of(robot) -> tuple[np.ndarray, np.ndarray]:
    Fv = np.array([float(link.viscous) for link in robot.links])
    Fc = np.array([float(link.coulomb_pos) for link in robot.links])
    if any(float(link.coulomb_pos) != -float(link.coulomb_neg) for link in robot.links):
        raise SystemExit("bench_pin_casadi.py: asymmetric Coulomb friction is not compared")
    return Fv, Fc


def bench(name: str, args, tools: Toolchain, generator: Path, runtime: Path) -> int:
    relative, tip = ROBOTS[name]
    urdf = (find_robots_dir() or tools.prefix / "share" / "example-robot-data" / "robots") / relative
    if not urdf.is_file():
        raise SystemExit(f"bench_pin_casadi.py: {urdf} is missing (example-robot-data)")
    rotation = (min(args.angle_tolerance, MAX_ROTATION_TOLERANCE) if args.symdyn_rotation_tolerance is None
                else args.symdyn_rotation_tolerance)
    folder = tools.folder / f"{name}-tol{args.angle_tolerance:g}-rot{rotation:g}{'' if args.cse else '-nocse'}"
    folder.mkdir(parents=True, exist_ok=True)
    seconds: dict[str, float] = {}

    # symdyn's C through its CLI, only the five terms (and what they require)
    out = folder / "symdyn"
    command = [sys.executable, "-m", "symdyn", "generate", str(urdf), "--target", "c", "--out", str(out),
               "--angle-tolerance", repr(args.angle_tolerance), "--rotation-tolerance", repr(rotation),
               "--terms", ",".join(row[0] for row in ROWS)]
    command += ["--tip", tip] if tip else []
    seconds["symdyn generate"], _ = timed(command)
    manifest = json.loads((out / "manifest.json").read_text())
    prefix, joints = manifest["identifier"], manifest["joints"]
    robot = symdyn.load(str(urdf), tip=tip, angle_tolerance=args.angle_tolerance, rotation_tolerance=rotation)
    assert [link.joint_name for link in robot.links] == joints
    Fv, Fc = friction_of(robot)

    # Pinocchio + CasADi's C
    keep = ["--keep", ",".join(joints), "--tolerance", repr(args.angle_tolerance)] + ([] if args.cse else ["--no-cse"])
    seconds["CasADi codegen"], result = timed([str(generator), str(urdf), str(folder), *keep])
    counts, snap = {}, None
    for line in result.stdout.splitlines():
        kind, *rest = line.split()
        if kind == "function":
            counts[rest[0]] = dict(zip(("instructions", "mul", "add", "div", "fn", "neg", "other"), map(int, rest[1:])))
        elif kind == "snap":
            snap = (int(rest[0]), float(rest[1]), float(rest[2]))

    # states: q, qd, qdd uniform in (-pi, pi), tau normal * 10 (bench_derivatives.py's)
    n = len(joints)
    rng = np.random.default_rng(args.seed)
    states = {k: rng.uniform(-np.pi, np.pi, (args.states, n)) for k in ("q", "qd", "qdd")}
    states["tau"] = rng.normal(size=(args.states, n)) * 10
    friction = lambda qd: Fv * qd + Fc * np.sign(qd)  # noqa: E731
    states["tau_rigid"] = states["tau"] - friction(states["qd"])
    config = [
        "/* Written by bench_pin_casadi.py. */", "#ifndef BENCH_CONFIG_H", "#define BENCH_CONFIG_H",
        f'#define ROBOT_HEADER "{prefix}_dynamics.h"', f"#define SYMDYN(name) {prefix}_ ## name", f"#define DOF {n}",
        f"#define NSTATES {args.states}", f"#define ROUNDS {args.rounds}", f"#define NCHECK {args.check}",
        *(c_array(k.upper(), states[k]) for k in ("q", "qd", "qdd", "tau", "tau_rigid")), "#endif",
    ]
    (folder / "bench_config.h").write_text("\n".join(config) + "\n")
    np.savetxt(folder / "states.txt", np.hstack([states[k] for k in ("q", "qd", "qdd", "tau_rigid")]), fmt="%.17g")

    cc = [args.cc, "-std=c99", *tools.flags]
    seconds["gcc symdyn C"], _ = timed([*cc, "-c", str(out / f"{prefix}_dynamics.c"), "-o", str(folder / "symdyn.o")])
    fuse = ["-ffp-contract=fast"] if args.fuse_theirs else []
    seconds["gcc CasADi C"], _ = timed([*cc, *fuse, "-Wno-unused-parameter", "-c", str(folder / "pin_casadi.c"), "-o", str(folder / "casadi.o")])
    executables = []
    for k in range(args.layouts):
        exe = folder / f"time_casadi_{k}"
        pad = [str(layout_pad(folder, k, cc))] if k else []
        timed([*cc, "-I", str(folder), "-I", str(out), "-I", str(HERE / "c"), str(HERE / "c" / "time_casadi.c"), *pad,
               str(folder / "symdyn.o"), str(folder / "casadi.o"), "-o", str(exe), "-lm"])
        executables.append(exe)
    # run_harness takes an executable alone: a wrapper with the runtime harness's arguments
    wrapper = folder / "time_pinocchio.sh"
    wrapper.write_text("#!/bin/sh\nexec " + " ".join(shlex.quote(x) for x in
                       [str(runtime), str(folder / "pin_model.txt"), str(folder / "states.txt"), "--check", str(args.check)]) + "\n")
    wrapper.chmod(0o755)

    # per layout (and for the runtime), the fastest of the repeats' medians; then the median over layouts
    best: dict = {("pin", 0): {}, **{("c", k): {} for k in range(args.layouts)}}
    values: dict[str, dict] = {}
    for _ in range(args.repeat):
        for key, harness in [(("c", k), exe) for k, exe in enumerate(executables)] + [(("pin", 0), wrapper)]:
            times, values[key[0]] = run_harness(harness)
            for label, ns in times.items():
                best[key][label] = min(ns, best[key].get(label, ns))
    layouts = [best["c", k] for k in range(args.layouts)]
    ours = {label: float(np.median([t[label] for t in layouts])) for label in layouts[0]}
    spread = {label: (min(t[label] for t in layouts), max(t[label] for t in layouts)) for label in layouts[0]}
    theirs = best["pin", 0]

    # agreement on the first --check states
    gaps = {"casadi": [0.0, 0.0], "symdyn": [0.0, 0.0]}  # max abs, max relative (bench_c.relative_gap)
    worst: dict[str, tuple[float, str]] = {"casadi": (0.0, ""), "symdyn": (0.0, "")}  # the row of the largest relative gap
    row_gaps: dict[str, float] = {}

    def compare(key: str, a, b, row: str) -> None:
        a, b = np.asarray(a, float).ravel(), np.asarray(b, float).ravel()
        rel = relative_gap(a, b)
        gaps[key][0] = max(gaps[key][0], float(np.max(np.abs(a - b))))
        gaps[key][1] = max(gaps[key][1], rel)
        row_gaps[row] = max(row_gaps.get(row, 0.0), rel)
        if rel >= worst[key][0]:
            worst[key] = (rel, row)

    c, p = values["c"], values["pin"]
    colmajor = lambda x, rows, cols: x.reshape(cols, rows).T  # noqa: E731 - CasADi's dense output
    for k in range(min(args.check, args.states)):
        t = f"#{k}"
        qd = states["qd"][k]
        dtau = p["computeRNEADerivatives" + t].reshape(n, 2 * n)
        compare("casadi", c["pin_rnea" + t], p["rnea" + t], "pin_rnea")
        compare("casadi", c["pin_crba" + t], p["crba" + t], "pin_crba")
        compare("casadi", c["pin_aba" + t], p["aba" + t], "pin_aba")
        compare("casadi", colmajor(c["pin_coriolis" + t], n, n), p["computeCoriolisMatrix" + t].reshape(n, n), "pin_coriolis")
        d = c["pin_rnea_derivatives" + t]
        compare("casadi", np.hstack([colmajor(d[: n * n], n, n), colmajor(d[n * n:], n, n)]), dtau, "pin_rnea_derivatives")
        compare("symdyn", c["inverse_dynamics" + t], p["rnea" + t] + friction(qd), "inverse_dynamics")
        compare("symdyn", c["mass_matrix" + t], p["crba" + t], "mass_matrix")
        compare("symdyn", c["forward_dynamics" + t], p["aba" + t], "forward_dynamics")
        compare("symdyn", c["coriolis_matrix" + t], p["computeCoriolisMatrix" + t], "coriolis_matrix")
        compare("symdyn", c["inverse_dynamics_derivatives" + t], dtau + np.hstack([np.zeros((n, n)), np.diag(Fv)]),
                "inverse_dynamics_derivatives")
    bad = [key for key, (_, rel) in gaps.items() if not rel <= args.tolerance_check]

    has_friction = bool(np.any(Fv) or np.any(Fc))
    print(f"robot {name} ({urdf.name}{', tip ' + tip if tip else ''}; {n} joints), {args.states} states x {args.rounds} rounds, "
          f"median over {args.layouts} layouts of the fastest of {args.repeat} medians, ns per call; {args.cc}/{args.cxx} {' '.join(tools.flags)}; CasADi cse {args.cse}"
          + ("; multiply-adds fused in all three (CasADi's C by -ffp-contract=fast)" if args.fuse_theirs
             else "; multiply-adds fused in symdyn's C (its pragma) and Pinocchio's runtime (g++'s default), not in CasADi's C"))
    if snap:
        kept = f"; nearest entry left unsnapped {snap[2]:.2g} from 0/+-1" if np.isfinite(snap[2]) else ""
        print(f"Pinocchio model: {snap[0]} joint-rotation entries within {args.angle_tolerance:g} of 0/+-1 snapped "
              f"(largest residue {snap[1]:.2g}){kept}")
    said = dict(robot.provenance).get("rotations")
    print(f"symdyn model: --angle-tolerance {args.angle_tolerance:g} --rotation-tolerance {rotation:g}"
          + (f" ({said})" if said else " (no joint-rotation entry snapped)"))
    print(f"agreement on {args.check} states, max |error| (relative): CasADi vs runtime {gaps['casadi'][0]:.1e} ({gaps['casadi'][1]:.1e}), "
          f"symdyn vs runtime{' + friction' if has_friction else ''} {gaps['symdyn'][0]:.1e} ({gaps['symdyn'][1]:.1e}); "
          f"largest: {worst['casadi'][1]}, {worst['symdyn'][1]}"
          + (f"  MISMATCH: {', '.join(bad)}" if bad else ""))
    if has_friction:
        print(f"  symdyn's tau includes the URDF's friction (Fv {np.unique(Fv).tolist()}, Fc {np.unique(Fc).tolist()}); Pinocchio's has none")
    print("compile/generate s: " + ", ".join(f"{k} {v:.2f}" for k, v in seconds.items()))
    head = (f"{'function (symdyn / Pinocchio)':<55}{'symdyn':>9}{'Pin+CasADi':>11}{'Pin C++':>9}{'sd/PinCas':>10}{'sd/C++':>8}"
            f"{'symdyn mul/add':>16}{'CasADi mul/add(/div)':>22}{'rel.err sd/Cas':>16}{'layouts: symdyn':>18}{'Pin+CasADi':>14}")
    print(head)
    for ours_name, cas_name, pin_name in ROWS:
        a, b, r = ours[ours_name], ours[cas_name], theirs[pin_name]
        ops = manifest["operations"][ours_name]
        k = counts[cas_name]
        cas_ops = f"{k['mul']}/{k['add']}" + (f"/{k['div']}" if k["div"] else "")
        label = f"{ours_name} / {pin_name}"
        print(f"{label:<55}{a:>9.1f}{b:>11.1f}{r:>9.1f}{a / b:>10.3f}{a / r:>8.3f}{str(ops['mul']) + '/' + str(ops['add']):>16}{cas_ops:>22}"
              f"{row_gaps[ours_name]:>8.0e}/{row_gaps[cas_name]:.0e}{'%.0f-%.0f' % spread[ours_name]:>18}{'%.0f-%.0f' % spread[cas_name]:>14}")
    print()
    return 1 if bad else 0


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robot", default="all", choices=[*ROBOTS, "all"])
    parser.add_argument("--angle-tolerance", type=float, default=1e-6,
                        help="symdyn's --angle-tolerance and the snap of Pinocchio's joint rotations (default 1e-6)")
    parser.add_argument("--symdyn-rotation-tolerance", type=float,
                        help="symdyn's --rotation-tolerance (default: --angle-tolerance, at most 1e-6: the joint placements "
                             "Pinocchio's side gets; 0: symdyn's default model, the file's rotations)")
    parser.add_argument("--no-cse", dest="cse", action="store_false", help="CasADi Functions without the cse option")
    parser.add_argument("--opt", default="-O3")
    parser.add_argument("--no-native", dest="native", action="store_false", help="leave out -march=native")
    parser.add_argument("--fuse-theirs", action="store_true",
                        help="compile CasADi's C with -ffp-contract=fast, so that it fuses multiply-adds as symdyn's C "
                             "does by its own pragma and g++ does in Pinocchio's runtime (gcc's ISO C modes do not)")
    parser.add_argument("--cc", default=os.environ.get("CC", "gcc"))
    parser.add_argument("--cxx", default=os.environ.get("CXX", "g++"))
    parser.add_argument("--eigen", help="Eigen include folder (default: bench_c's search, else CasADi's bundled Eigen)")
    parser.add_argument("--urdfdom-headers", help="folder holding urdf_model/model.h")
    parser.add_argument("--build-dir", help="keep and reuse the binaries here (default: a temporary folder)")
    parser.add_argument("--states", type=int, default=64)
    parser.add_argument("--rounds", type=int, default=201)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--layouts", type=int, default=5,
                        help="builds of the C harness with the generated code and data shifted (default 5; see layout_pad)")
    parser.add_argument("--check", type=int, default=4, help="states whose results are compared (default 4)")
    parser.add_argument("--tolerance-check", type=float, default=1e-9, help="relative agreement required (default 1e-9)")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    names = list(ROBOTS) if args.robot == "all" else [args.robot]
    with tempfile.TemporaryDirectory() as scratch:
        folder = Path(args.build_dir or scratch).resolve()
        folder.mkdir(parents=True, exist_ok=True)
        tools = Toolchain(args, folder)
        generator, runtime = tools.generator(), tools.runtime()
        built = ", ".join(f"{k} {v:.0f} s" if v is not None else f"{k} cached" for k, v in tools.compile_seconds.items())
        import pinocchio

        gcc = subprocess.run([args.cc, "-dumpfullversion"], capture_output=True, text=True).stdout.strip()
        print(f"symdyn {getattr(symdyn, '__version__', '?')}, casadi {casadi.__version__}, Pinocchio {pinocchio.__version__} "
              f"(headers {tools.prefix / 'include'}), Eigen {tools.eigen}, {args.cc} {gcc}; one-time builds: {built}\n")
        status = 0
        for name in names:
            status |= bench(name, args, tools, generator, runtime)
    return status


if __name__ == "__main__":
    sys.exit(main())
