"""The C exporter: the generated C99 compiles warning-free under gcc and clang, agrees with the
NumPy module, the programs and Pinocchio to 1e-12, and never pastes a raw name into code."""

from __future__ import annotations

import os
import platform
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

import symdyn
from casadi_pinocchio_helpers import PinocchioOracle, ur5_like
from codegen_helpers import COMPILERS, STRICT, CLibrary, assert_close, compile_shared, derived, inputs_of, load_module, outside_strings, states, write
from conftest import random_chain
from symdyn.export import c, context, numpy_code
from symdyn.io import read_urdf

pytestmark = pytest.mark.skipif(not COMPILERS, reason="no C compiler")


def call_numpy(module, name: str, state: dict, p=None):
    extra = {"p": p} if p is not None else {}
    return getattr(module, name)(*[state.get(k) for k in inputs_of(name)], **extra)


def call(lib: CLibrary, name: str, state: dict, p=None, like=None, shape=None):
    """The C function on `state`, its output of `shape` (rows, cols), or shaped like the NumPy
    result `like` (a vector of n when neither is given)."""
    args = [state.get(k) for k in inputs_of(name)] + ([p] if p is not None else [])
    if shape is None and like is not None:
        shape = np.shape(like)[-2:] if np.ndim(like) >= 2 else (np.shape(like)[-1], 1)
    return lib(name, *args, shape=shape)


def both(lib, module, name, state, p=None):
    expected = call_numpy(module, name, state, p)
    return call(lib, name, state, p, like=expected), expected


@pytest.fixture(scope="module", params=[pytest.param("ur5_like", marks=pytest.mark.slow), "planar2r"])  # the 6-joint arm in the slow run
def robot_case(request, tmp_path_factory):
    dynamics = derived(request.param)
    files = c.export(dynamics)
    return request.param, dynamics, files, tmp_path_factory.mktemp(f"c_{request.param}")


@pytest.mark.parametrize("cc", COMPILERS)
def test_compiles_cleanly(robot_case, cc):
    _, _, files, folder = robot_case
    write(files, folder)
    source = next(folder / n for n in files if n.endswith(".c"))
    run = subprocess.run([cc, *STRICT, "-O2", "-c", str(source), "-o", str(folder / f"obj_{cc}.o")], capture_output=True, text=True)
    assert run.returncode == 0 and run.stderr == "", run.stderr


def test_header_is_valid_cpp(robot_case):
    if shutil.which("g++") is None:
        pytest.skip("no g++")
    _, _, files, folder = robot_case
    write(files, folder)
    header = next(n for n in files if n.endswith(".h"))
    (folder / "use.cpp").write_text(f'#include "{header}"\nint main() {{ return 0; }}\n')
    run = subprocess.run(["g++", "-std=c++11", "-Wall", "-Wextra", "-Werror", "-pedantic", "-fsyntax-only", str(folder / "use.cpp")], capture_output=True, text=True)
    assert run.returncode == 0, run.stderr


# functions through (J M^-1 J^T)^-1, whose conditioning near a singularity turns the last bit of a
# sine (the source's sincos against libm's, 2.2e-16 apart) into 1e-8 relative
ILL_CONDITIONED = ("task_inertia", "task_bias")


@pytest.mark.parametrize("cc", COMPILERS)
def test_agrees_with_numpy_module(robot_case, cc):
    """Every function against the NumPy module: built with libm's sines (<PREFIX>_LIBM_TRIG, as
    NumPy's) to 1e-12 relative, and as built by default (the source's sincos) to the same but for
    the ill-conditioned task-space terms."""
    name, dynamics, files, folder = robot_case
    libm = CLibrary(compile_shared(files, folder, cc, ("-O2", f"-D{name.upper()}_LIBM_TRIG")), name, dynamics.robot.dof)
    (folder / "default").mkdir(exist_ok=True)
    lib = CLibrary(compile_shared(files, folder / "default", cc), name, dynamics.robot.dof)
    module = load_module(numpy_code.export(dynamics))
    rng = np.random.default_rng(1)
    p = rng.uniform(0.5, 2.0, len(dynamics.parameters)) if dynamics.parameters else None
    for q, qd, qdd, tau, f_tip in states(rng, lib.n, 10):
        for tip in (None, f_tip):
            state = dict(q=q, qd=qd, qdd=qdd, tau=tau, f_tip=tip)
            for function in context.TREE_FUNCTIONS:
                if function == "tip_wrench" and tip is None:
                    continue  # the one function whose f_tip is not optional
                assert_close(*both(libm, module, function, state, p), what=f"{cc} {function} (libm)")
                if function not in ILL_CONDITIONED:
                    assert_close(*both(lib, module, function, state, p), what=f"{cc} {function}")


@pytest.mark.slow
def test_sines_by_libm_on_request_and_beyond_the_range(tmp_path):
    """The scalar functions' sines and cosines: the source's sincos by default, libm's compiled with
    <PREFIX>_LIBM_TRIG; the two builds agree to 1e-15 relative within the sincos's range, and bit
    for bit beyond it (|q| > 1e5, where the default build falls back to libm)."""
    dynamics = derived("ur5_like")
    files = c.export(dynamics)
    default = CLibrary(compile_shared(files, tmp_path), "ur5_like", 6)
    (tmp_path / "libm").mkdir()
    libm = CLibrary(compile_shared(files, tmp_path / "libm", flags=("-O2", "-DUR5_LIKE_LIBM_TRIG")), "ur5_like", 6)
    module = load_module(numpy_code.export(dynamics))
    rng = np.random.default_rng(3)
    differ = 0
    for q, qd, qdd, *_ in states(rng, 6, 20):
        for angles, beyond in ((q, False), (q + 3e5, True)):
            ours, theirs = default("inverse_dynamics", angles, qd, qdd, None), libm("inverse_dynamics", angles, qd, qdd, None)
            if beyond:
                assert np.array_equal(ours, theirs)
            else:
                assert_close(ours, theirs, rtol=1e-15, what="inverse dynamics, sincos against libm")
                differ += not np.array_equal(ours, theirs)
            assert_close(theirs, module.inverse_dynamics(angles, qd, qdd), what="libm build against NumPy")
    assert differ, "the default build computed libm's sines"


def _has_fma() -> bool:
    try:
        return "fma" in Path("/proc/cpuinfo").read_text().split()
    except OSError:
        return False


FUSED = re.compile(r"\bvfn?m(?:add|sub)\d*[sp]d\b")  # x86's fused multiply-add instructions


@pytest.mark.skipif(platform.machine() not in ("x86_64", "AMD64"), reason="counts x86's FMA instructions (-mfma)")
@pytest.mark.parametrize("cc", COMPILERS)
def test_multiply_adds_fuse_unless_told_not_to(tmp_path, cc):
    """Strict C99 with FMA code generation (-mfma): both files' a * b + c become fused
    multiply-adds (GCC by the files' pragma, clang by default), none with <PREFIX>_NO_FP_CONTRACT;
    where the machine has FMA, the two builds agree to 1e-13 relative and the fused one rounds
    differently somewhere (planar2r, its parameters p given)."""
    dynamics = derived("planar2r")
    files = c.export(dynamics)
    separate = ("-DPLANAR2R_NO_FP_CONTRACT",)
    (tmp_path / "separate").mkdir()
    libraries = {define: compile_shared(files, tmp_path / ("separate" if define else ""), cc, ("-O2", "-mfma", *define))
                 for define in ((), separate)}
    batch = next(tmp_path / name for name in files if name.endswith("_batch.c"))
    for define, library in libraries.items():
        listing = subprocess.run(["objdump", "-d", str(library)], capture_output=True, text=True, check=True).stdout
        assembly = subprocess.run([cc, *STRICT, "-O2", "-mfma", *define, "-S", "-o", "-", str(batch)], capture_output=True, text=True)
        assert assembly.returncode == 0 and not assembly.stderr, assembly.stderr
        fused = [len(FUSED.findall(text)) for text in (listing, assembly.stdout)]
        assert all(k == 0 for k in fused) if define else all(k > 50 for k in fused), (define, fused)
    if not _has_fma():
        return
    default, rounded = (CLibrary(libraries[d], "planar2r", 2) for d in ((), separate))
    rng = np.random.default_rng(4)
    differ = 0
    for q, qd, qdd, *_ in states(rng, 2, 20):
        p = rng.uniform(0.5, 2.0, len(dynamics.parameters))
        for function, args, cols in (("inverse_dynamics", (q, qd, qdd, None, p), 1), ("coriolis_matrix", (q, qd, p), 2),
                                     ("inverse_dynamics_derivatives", (q, qd, qdd, p), 4)):
            ours, theirs = default(function, *args, cols=cols), rounded(function, *args, cols=cols)
            assert_close(ours, theirs, rtol=1e-13, what=f"{cc} {function}, fused against separate roundings")
            differ += not np.array_equal(ours, theirs)
    assert differ, "the default build did not fuse"


def test_agrees_with_programs_and_closed_form(tmp_path):
    """planar2r with its parameter vector: C equals the programs' evaluators and Craig's closed form."""
    dynamics = derived("planar2r")
    lib = CLibrary(compile_shared(c.export(dynamics), tmp_path), "planar2r", 2)
    names = [s.name for s in dynamics.parameters]
    header = c.export(dynamics)["planar2r_dynamics.h"]
    enum = re.findall(r"PLANAR2R_P_(\w+) = (\d+)", header)
    assert [(k.lower(), int(i)) for k, i in enum] == [(n.lower(), i) for i, n in enumerate(names)]
    rng = np.random.default_rng(2)
    for q, qd, qdd, _, f_tip in states(rng, 2, 10):
        p = rng.uniform(0.5, 2.0, len(names))
        g, l1, l2, m1, m2 = (p[names.index(k)] for k in ("g", "l1", "l2", "m1", "m2"))
        c1, c2, s2, c12 = np.cos(q[0]), np.cos(q[1]), np.sin(q[1]), np.cos(q[0] + q[1])
        tau = [
            m2 * l2**2 * (qdd[0] + qdd[1]) + m2 * l1 * l2 * c2 * (2 * qdd[0] + qdd[1]) + (m1 + m2) * l1**2 * qdd[0]
            - m2 * l1 * l2 * s2 * qd[1] ** 2 - 2 * m2 * l1 * l2 * s2 * qd[0] * qd[1] + m2 * l2 * g * c12 + (m1 + m2) * l1 * g * c1,
            m2 * l1 * l2 * c2 * qdd[0] + m2 * l1 * l2 * s2 * qd[0] ** 2 + m2 * l2 * g * c12 + m2 * l2**2 * (qdd[0] + qdd[1]),
        ]
        assert_close(lib("inverse_dynamics", q, qd, qdd, None, p), tau, what="closed form")
        tip = np.array(dynamics.programs["tip_wrench"].evaluator()(q, f_tip, p), float).ravel()
        assert_close(lib("inverse_dynamics", q, qd, qdd, f_tip, p), np.array(tau) + tip, what="tip wrench")
        for term, inputs in (("mass_matrix", (q,)), ("coriolis_matrix", (q, qd)), ("gravity_vector", (q,))):
            expected = np.array(dynamics.programs[term].evaluator()(*inputs, p), float)
            got = lib(term, *inputs, p, cols=expected.shape[1] if expected.shape[1] > 1 else 1)
            assert_close(got, expected if expected.shape[1] > 1 else expected.ravel(), what=term)


@pytest.fixture(scope="module")
def ur5_library(tmp_path_factory):
    dynamics = derived("ur5_like")
    lib = CLibrary(compile_shared(c.export(dynamics), tmp_path_factory.mktemp("ur5_pin")), "ur5_like", 6)
    return lib, PinocchioOracle(dynamics.robot, dynamics.base_parameters.columns)


def test_every_function_agrees_with_pinocchio(ur5_library):
    """Every exported function by name against the oracle's method of the same name."""
    lib, pin = ur5_library
    for q, qd, qdd, tau, f_tip in states(np.random.default_rng(9), 6, 5):
        state = dict(q=q, qd=qd, qdd=qdd, tau=tau, f_tip=f_tip)
        for name in context.TREE_FUNCTIONS:
            expected = getattr(pin, name)(*[state[k] for k in inputs_of(name)])
            assert_close(call(lib, name, state, like=expected), expected, pin.tolerance(name, q), what=name)


def test_agrees_with_pinocchio(ur5_library):
    lib, pin = ur5_library
    for q, qd, qdd, _, f_tip in states(np.random.default_rng(3), 6, 20):
        assert_close(lib("mass_matrix", q, cols=6), pin.mass_matrix(q), what="M vs crba")
        assert_close(lib("coriolis_vector", q, qd), pin.coriolis_vector(q, qd), what="V")
        assert_close(lib("coriolis_matrix", q, qd, cols=6), pin.coriolis_matrix(q, qd), what="C vs computeCoriolisMatrix")
        assert_close(lib("gravity_vector", q), pin.gravity_vector(q), what="G vs computeGeneralizedGravity")
        assert_close(lib("friction", qd), pin.friction(qd), what="F")
        assert_close(lib("inverse_dynamics", q, qd, qdd, None), pin.inverse_dynamics(q, qd, qdd, np.zeros(6)), what="tau vs rnea")
        assert_close(lib("inverse_dynamics", q, qd, qdd, f_tip), pin.inverse_dynamics(q, qd, qdd, f_tip), what="tau with f_tip")
        tau_tip = lib("tip_wrench", q, f_tip)  # public: J_tool^T f_tip, what tau gains with f_tip
        assert_close(tau_tip, lib("tool_jacobian", q, rows=6, cols=6).T @ f_tip, what="tip_wrench vs J_tool^T f")
        assert_close(tau_tip, pin.tip_wrench(q, f_tip), what="tip_wrench vs Pinocchio LOCAL J^T f")
        assert_close(lib("inverse_dynamics", q, qd, qdd, f_tip) - lib("inverse_dynamics", q, qd, qdd, None), tau_tip,
                     what="tau(f_tip) - tau = tip_wrench")


def test_forward_dynamics_matches_aba_and_inverts_inverse_dynamics(ur5_library):
    lib, pin = ur5_library
    import pinocchio

    for q, qd, qdd, tau, f_tip in states(np.random.default_rng(4), 6, 20):
        for tip in (None, f_tip):
            applied = tau - pin.friction(qd) - (0 if tip is None else pin.tip_wrench(q, tip))
            aba = pinocchio.aba(pin.model, pin.data, q, qd, applied)
            assert_close(lib("forward_dynamics", q, qd, tau, tip), aba, what="qdd vs aba")
            assert_close(lib("forward_dynamics", q, qd, lib("inverse_dynamics", q, qd, qdd, tip), tip), qdd, what="round trip")


def test_comments_name_equation_and_operation_count():
    dynamics = derived("ur5_like")
    files = c.export(dynamics)
    header = files["ur5_like_dynamics.h"]
    for f in context.functions(dynamics):
        ops = f.operations()
        block = header.split(f"void ur5_like_{f.name}(")[0].rsplit("/*", 1)[1]
        assert f.doc in block
        assert f"Operations: {ops['mul']} mul, {ops['add']} add, {ops['fn']} fn" in block
    assert "row-major" in header and "NULL" in header
    assert "malloc" not in files["ur5_like_dynamics.c"] and "pow(" not in files["ur5_like_dynamics.c"]


def test_floats_are_repr_exact():
    source = c.export(derived("ur5_like"))["ur5_like_dynamics.c"]
    numbers = re.findall(r"(?<![\w.])(\d+\.\d+(?:e[-+]?\d+)?)", source)
    assert numbers and all(repr(float(x)) == x for x in numbers)


@pytest.mark.slow
def test_output_is_deterministic():
    robot = ur5_like(0, friction=True, rotor=True, tool=True)
    first = c.export(symdyn.derive(robot))
    assert first == c.export(symdyn.derive(robot)) == c.export(derived("ur5_like"))
    assert not any("/work" in text or "/tmp" in text for text in first.values())


def bad_robot() -> symdyn.Robot:
    """Hostile names everywhere: robot, joints (two of them sanitizing alike) and parameters that
    are C keywords, array names or comment breakers."""
    robot = random_chain(5, n=3)
    weird = [sp.Symbol(s, real=True) for s in ("double", "q", "mass */ x")]
    links = [
        link.replace(joint_name=name, mass=symbol)
        for link, name, symbol in zip(robot.links, ["shoulder pan*/", "shoulder-pan", "#define x"], weird)
    ]
    return robot.replace(name='bad name; /* */ \n#define', links=tuple(links))


@pytest.mark.parametrize("cc", COMPILERS)
def test_hostile_names_are_sanitized(tmp_path, cc):
    dynamics = symdyn.derive(bad_robot())
    files = c.export(dynamics)
    assert sorted(files) == ["bad_name_define_dynamics.c", "bad_name_define_dynamics.h", "bad_name_define_dynamics_batch.c"]
    for text in map(outside_strings, files.values()):  # the names stand verbatim in string literals only
        assert "bad name" not in text and "*/ x" not in text and "#define x" not in text and "pan*/" not in text
        assert text.count("/*") == text.count("*/")
    header = files["bad_name_define_dynamics.h"]
    write(files, tmp_path)
    (tmp_path / "names.c").write_text('#include <stdio.h>\n#include "bad_name_define_dynamics.h"\n'
                                      "int main(void) { static const char *names[] = BAD_NAME_DEFINE_JOINT_NAMES;\n"
                                      '    for (int i = 0; i < BAD_NAME_DEFINE_DOF; ++i)\n        printf("%s|", names[i]);\n    return 0;\n}\n')
    build = subprocess.run([cc, *STRICT, str(tmp_path / "names.c"), "-o", str(tmp_path / "names")], capture_output=True, text=True)
    assert build.returncode == 0 and not build.stderr, build.stderr
    printed = subprocess.run([str(tmp_path / "names")], capture_output=True, text=True, check=True).stdout
    assert printed.split("|")[:-1] == list(dynamics.robot.joint_names) == ["shoulder pan*/", "shoulder-pan", "#define x"]
    assert re.findall(r"(BAD_NAME_DEFINE_JOINT_\w+) =", header) == ["BAD_NAME_DEFINE_JOINT_SHOULDER_PAN", "BAD_NAME_DEFINE_JOINT_SHOULDER_PAN_2", "BAD_NAME_DEFINE_JOINT_DEFINE_X"]
    lib = CLibrary(compile_shared(files, tmp_path, cc), "bad_name_define", 3)
    module = load_module(numpy_code.export(dynamics))
    p = np.array([1.5, 2.0, 0.7])
    for q, qd, qdd, tau, f_tip in states(np.random.default_rng(5), 3, 3):
        state = dict(q=q, qd=qd, qdd=qdd, tau=tau, f_tip=f_tip)
        for function in context.TREE_FUNCTIONS:
            assert_close(*both(lib, module, function, state, p), what=function)


@pytest.mark.slow
def test_seven_joint_arm_compiles_at_O2(tmp_path):
    """The full set of functions of a 7-joint arm (compile time is reported, never asserted)."""
    files = c.export(symdyn.derive(random_chain(7, n=7)))
    lib = CLibrary(compile_shared(files, tmp_path, COMPILERS[0], ("-O2",)), "random7", 7)
    q = np.linspace(-1, 1, 7)
    M = lib("mass_matrix", q, cols=7)
    assert_close(M, M.T, what="M symmetric")
    assert np.all(np.linalg.eigvalsh(M) > 0)


HARNESS = r"""
#include <math.h>
#include <stdio.h>
#include "{header}"

static int check(const char *what, const double *got, const double *want, int size)
{{
    double error = 0.0, scale = 0.0;
    for (int i = 0; i < size; ++i) {{
        error = fmax(error, fabs(got[i] - want[i]));
        scale = fmax(scale, fabs(want[i]));
    }}
    if (error > 1e-12 * scale + 1e-14) {{
        printf("%s: error %g at scale %g\n", what, error, scale);
        return 1;
    }}
    return 0;
}}

int main(void)
{{
    const double q[6] = {{ {q} }}, qd[6] = {{ {qd} }}, qdd[6] = {{ {qdd} }}, f_tip[6] = {{ {f_tip} }};
    const double tau_want[6] = {{ {tau} }}, M_want[36] = {{ {M} }}, C_want[36] = {{ {C} }};
    double tau[6], M[36], C[36], V[6], G[6], F[6], back[6];
    int failures = 0;
    ur5_like_inverse_dynamics(q, qd, qdd, f_tip, tau);
    failures += check("tau", tau, tau_want, 6);
    ur5_like_mass_matrix(q, M);
    failures += check("M", M, M_want, 36);
    ur5_like_coriolis_matrix(q, qd, C);
    failures += check("C", C, C_want, 36);
    ur5_like_coriolis_vector(q, qd, V);
    ur5_like_gravity_vector(q, G);
    ur5_like_friction(qd, F);
    ur5_like_forward_dynamics(q, qd, tau, f_tip, back);
    failures += check("round trip", back, qdd, 6);
    ur5_like_inverse_dynamics(q, qd, qdd, NULL, tau);
    ur5_like_forward_dynamics(q, qd, tau, NULL, back);
    failures += check("round trip without f_tip", back, qdd, 6);
    printf("%d failures\n", failures);
    return failures != 0;
}}
"""


def test_sanitizers(tmp_path):
    """Compiled once with -fsanitize=address,undefined (gcc) and run: no memory error, no
    undefined behaviour, same numbers. Run by its own CI step (SYMDYN_SANITIZE=1, where a
    toolchain without the sanitizer runtimes is a failure), skipped in the default run."""
    if not os.environ.get("SYMDYN_SANITIZE"):
        pytest.skip("the sanitizer build runs in its own CI step: SYMDYN_SANITIZE=1 python -m pytest -k sanitizers")
    flags = ["-fsanitize=address,undefined", "-fno-sanitize-recover=all", "-fno-omit-frame-pointer", "-g", "-O1"]
    (tmp_path / "probe.c").write_text("int main(void) { return 0; }\n")
    probe = subprocess.run(["gcc", *flags, str(tmp_path / "probe.c"), "-o", str(tmp_path / "probe")], capture_output=True, text=True)
    if probe.returncode != 0:
        if os.environ.get("SYMDYN_SANITIZE") == "1":
            pytest.fail(f"gcc cannot build with sanitizers: {probe.stderr}")
        pytest.skip("gcc without sanitizer runtimes")
    dynamics = derived("ur5_like")
    files = c.export(dynamics)
    write(files, tmp_path)
    module = load_module(numpy_code.export(dynamics))
    q, qd, qdd, _, f_tip = next(states(np.random.default_rng(6), 6, 1))
    text = lambda x: ", ".join(repr(float(v)) for v in np.ravel(x))  # noqa: E731
    (tmp_path / "harness.c").write_text(
        HARNESS.format(
            header="ur5_like_dynamics.h", q=text(q), qd=text(qd), qdd=text(qdd), f_tip=text(f_tip),
            tau=text(module.inverse_dynamics(q, qd, qdd, f_tip)), M=text(module.mass_matrix(q)), C=text(module.coriolis_matrix(q, qd)),
        )
    )
    exe = tmp_path / "harness"
    build = subprocess.run(["gcc", *STRICT, *flags, str(tmp_path / "harness.c"), str(tmp_path / "ur5_like_dynamics.c"), "-o", str(exe), "-lm"], capture_output=True, text=True)
    assert build.returncode == 0 and build.stderr == "", build.stderr
    run = subprocess.run([str(exe)], capture_output=True, text=True, env={**os.environ, "ASAN_OPTIONS": "detect_leaks=0:abort_on_error=0", "UBSAN_OPTIONS": "print_stacktrace=1"})
    assert run.returncode == 0, run.stdout + run.stderr
    assert "0 failures" in run.stdout and "runtime error" not in run.stderr


URDF_ARMS = [
    # (file, tip, joints off the chain that Pinocchio locks at zero), as in tests/test_urdf.py; the
    # Panda (hand merged, fingers locked) takes about 5 s
    pytest.param("ur_description/urdf/ur5_robot.urdf", None, (), id="ur5", marks=pytest.mark.slow),
    pytest.param("panda_description/urdf/panda.urdf", "panda_hand_tcp",
                 ("panda_finger_joint1", "panda_finger_joint2"), id="panda", marks=pytest.mark.slow),
]


@pytest.mark.parametrize("relative, tip, locked", URDF_ARMS)
def test_real_urdf_arms_agree_with_pinocchio(relative, tip, locked, tmp_path):
    """The C of a URDF arm read by symdyn against Pinocchio built from the same file, to 1e-10:
    tau (rnea + friction), M (crba), C (computeCoriolisMatrix), G and qdd (aba)."""
    pin = pytest.importorskip("pinocchio")
    from casadi_pinocchio_helpers import friction
    from urdf_paths import robot_file

    path = str(robot_file(relative))
    robot = read_urdf(path, tip=tip)
    n = robot.dof
    lib = CLibrary(compile_shared(c.export(symdyn.derive(robot), "arm"), tmp_path), "arm", n)
    model = pin.buildModelFromUrdf(path)
    if locked:
        model = pin.buildReducedModel(model, [model.getJointId(name) for name in locked], pin.neutral(model))
    data = model.createData()
    assert model.nq == model.nv == n  # revolute joints only: the configuration is q
    assert list(model.names)[1:] == [link.joint_name for link in robot.links]
    rtol = 1e-10
    for q, qd, qdd, tau, _ in states(np.random.default_rng(8), n, 10):
        F = friction(robot, qd)  # the URDF's damping; Pinocchio's algorithms have none
        M = pin.crba(model, data, q).copy()
        C = pin.computeCoriolisMatrix(model, data, q, qd)
        assert_close(lib("inverse_dynamics", q, qd, qdd, None), pin.rnea(model, data, q, qd, qdd) + F, rtol, "tau vs rnea")
        assert_close(lib("mass_matrix", q, cols=n), np.triu(M) + np.triu(M, 1).T, rtol, "M vs crba")
        assert_close(lib("coriolis_matrix", q, qd, cols=n), C, rtol, "C vs computeCoriolisMatrix")
        assert_close(lib("gravity_vector", q), pin.computeGeneralizedGravity(model, data, q), rtol, "G")
        assert_close(lib("forward_dynamics", q, qd, tau, None), pin.aba(model, data, q, qd, tau - F), rtol, "qdd vs aba")
