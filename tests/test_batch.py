"""The batched targets: the C `_batch` functions (structures of arrays, vectorized across states)
equal the scalar functions to 1e-14; the JAX and PyTorch modules equal the NumPy module to 1e-12
in float64, keep float32, and differentiate: grad of the potential energy is G, the Jacobian of
inverse_dynamics is inverse_dynamics_derivatives."""

from __future__ import annotations

import ctypes
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

import symdyn
from codegen_helpers import COMPILERS, STRICT, assert_close, derived, inputs_of, load_module, write
from symdyn.export import c, context, jax_code, numpy_code, torch_code



def batch_states(dynamics, count: int, seed: int = 3) -> dict:
    """`count` random states, each group an array (count, size); a floating base's quaternion unit."""
    rng = np.random.default_rng(seed)
    robot = dynamics.robot
    q = rng.uniform(-np.pi, np.pi, (count, robot.nq))
    if robot.floating:
        q[:, 3:7] /= np.linalg.norm(q[:, 3:7], axis=1, keepdims=True)
    n = robot.nv
    return dict(q=q, qd=2 * rng.normal(size=(count, n)), qdd=3 * rng.normal(size=(count, n)),
                tau=10 * rng.normal(size=(count, n)), f_tip=5 * rng.normal(size=(count, len(dynamics.f_tip))),
                baumgarte=rng.uniform(0.5, 2.0, 2))


def parameters_of(dynamics):
    return np.random.default_rng(4).uniform(0.5, 2.0, len(dynamics.parameters)) if dynamics.parameters else None


# ------------------------------------------------------------------------------------------- C


class BatchLibrary:
    """The generated C compiled as a shared library: each function per state (arrays of states one
    after another, called state by state) and as its `_batch` twin (structures of arrays)."""

    SHARED = ("p", "baumgarte")

    def __init__(self, files: dict[str, str], folder: Path, cc: str, flags=("-O3", "-march=native")):
        write(files, folder)
        sources = [folder / name for name in files if name.endswith(".c")]  # the functions and their batches
        source = sources[0]
        tag = "".join(ch for ch in "".join(flags) if ch.isalnum())  # dlopen keeps a path's first library
        self.path = folder / f"lib{source.stem}_{cc}_{tag}.so"
        run = subprocess.run([cc, *STRICT, *flags, "-shared", "-fPIC", *map(str, sources), "-o", str(self.path), "-lm"],
                             capture_output=True, text=True)
        assert run.returncode == 0 and not run.stderr, run.stderr
        self.lib = ctypes.CDLL(str(self.path))
        self.prefix = source.stem.removesuffix("_dynamics")

    @staticmethod
    def _pointer(a):
        return None if a is None else a.ctypes.data_as(ctypes.POINTER(ctypes.c_double))

    def scalar(self, name, groups, size):
        """The function called once per state: groups of shape (count, n) (or shared vectors)."""
        f = getattr(self.lib, f"{self.prefix}_{name}")
        f.restype = None
        count = next(len(g) for k, g in groups if g is not None and k not in self.SHARED)
        out = np.full((count, size), np.nan)
        for k in range(count):
            args = [None if g is None else np.ascontiguousarray(g if key in self.SHARED else g[k], dtype=float)
                    for key, g in groups]
            f(*[self._pointer(a) for a in args], self._pointer(out[k]))
        return out

    def batch(self, name, groups, size):
        """The `_batch` function: each group transposed to size x count, the result back to (count, size)."""
        f = getattr(self.lib, f"{self.prefix}_{name}_batch")
        f.restype = None
        count = next(len(g) for k, g in groups if g is not None and k not in self.SHARED)
        out = np.full((size, count), np.nan)
        args = [None if g is None else np.ascontiguousarray(g if key in self.SHARED else np.transpose(g), dtype=float)
                for key, g in groups]
        f(ctypes.c_int(count), *[self._pointer(a) for a in args], self._pointer(out))
        return out.T


def assert_batch_equals_scalar(dynamics, lib: BatchLibrary, count: int):
    """Every exported function: the batch of `count` states (more than a block, not a multiple of
    it) against the scalar function (the batches' sines and cosines, all of its angles at
    once), with f_tip absent and given, to 1e-14 relative: the same IEEE operations, vectorized
    (bit for bit at -O3 without -march; with AVX2, a few entries in 10^4 differ in the last bit)."""
    states = batch_states(dynamics, count)
    p = parameters_of(dynamics)
    module = load_module(numpy_code.export(dynamics))
    for f in context.functions(dynamics):
        size = int(np.prod(np.shape(getattr(module, f.name)(*[states[k][0] if k not in BatchLibrary.SHARED else states[k]
                                                             for k in inputs_of(f.name)],
                                                           **({"p": p} if p is not None else {}))), dtype=int))
        for tip in ((None, states["f_tip"]) if f.tip else (states["f_tip"],)):
            given = {**states, "f_tip": tip}
            groups = [(k, given[k]) for k in inputs_of(f.name)] + ([("p", p)] if p is not None else [])
            expected = lib.scalar(f.name, groups, size)
            actual = lib.batch(f.name, groups, size)
            what = f"{f.name} batch" + (f", f_tip {'given' if tip is not None else 'NULL'}" if f.tip else "")
            assert_close(actual, expected, 1e-14, what=what)


@pytest.mark.skipif(not COMPILERS, reason="no C compiler")
@pytest.mark.parametrize("cc", COMPILERS)
def test_c_batch_equals_scalar(cc, tmp_path):
    dynamics = derived("planar2r")  # symbolic parameters p, shared by every state
    assert_batch_equals_scalar(dynamics, BatchLibrary(c.export(dynamics), tmp_path, cc), count=131)


@pytest.mark.skipif("gcc" not in COMPILERS, reason="no gcc")
def test_c_batch_compiles_as_plain_c99(tmp_path):
    """Without -O3 and -march the pragma is ignored, the loops stay scalar and still agree."""
    dynamics = derived("planar2r")
    assert_batch_equals_scalar(dynamics, BatchLibrary(c.export(dynamics), tmp_path, "gcc", flags=("-O0",)), count=70)


@pytest.mark.skipif("gcc" not in COMPILERS, reason="no gcc")
def test_c_batch_loops_vectorize(tmp_path):
    """gcc -O3 vectorizes every loop over states of the _batch functions: the sincos loop and the
    body (-fopt-info-vec names each loop it vectorized by its line)."""
    dynamics = derived("planar2r")
    files = c.export(dynamics)
    write(files, tmp_path)
    source = next(tmp_path / n for n in files if n.endswith("_batch.c"))
    # no identical-code folding (tip_poses is forward_kinematics with one tip) nor memset for all-zero loops
    flags = ["-O3", "-march=native", "-fno-ipa-icf", "-fno-tree-loop-distribute-patterns", "-fopt-info-vec-optimized"]
    run = subprocess.run(["gcc", *STRICT, *flags, "-c", str(source),
                          "-o", str(tmp_path / "batch.o")], capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    vectorized = {int(line.split(":")[1]) for line in run.stderr.splitlines() if "optimized: loop vectorized" in line}
    lines = source.read_text().splitlines()
    loops = [k + 2 for k, line in enumerate(lines) if line.strip() == "PLANAR2R_VECTORIZE"]  # the loop's line, 1-based
    assert loops and all(lines[k - 1].strip().startswith("for (int k = 0; k < block; ++k)") for k in loops)
    assert set(loops) <= vectorized, f"loops at lines {sorted(set(loops) - vectorized)} not vectorized"


@pytest.mark.skipif("gcc" not in COMPILERS, reason="no gcc")
def test_c_sincos_agrees_with_libm(tmp_path):
    """The C functions' sincos, over angles from 1e-9 to 1e5, multiples of pi/2 and pi/4 (the
    reduction's ends), negative zero, and beyond its range (1e7, where libm's is taken), NaN and
    infinity: the planar arm's tool pose (sums of products of sines and cosines, link lengths 1)
    agrees with NumPy's (libm's sin and cos) to 1e-15 (Cephes' polynomials are within 2.3e-16 of
    libm's), scalar and batch alike."""
    dynamics = derived("planar2r")
    lib = BatchLibrary(c.export(dynamics), tmp_path, "gcc")  # the scalar functions on the sincos too
    module = load_module(numpy_code.export(dynamics))
    rng = np.random.default_rng(9)
    angles = np.concatenate([rng.uniform(-1e5, 1e5, 400), rng.uniform(-10, 10, 400), 10.0 ** rng.uniform(-9, 0, 100),
                             np.arange(-400, 400) * np.pi / 4, np.arange(-400, 400) * np.pi / 2, [-0.0, 0.0, 1e7, -3e9]])
    q = np.stack([angles, rng.permutation(angles)], axis=1)
    p = np.ones(len(dynamics.parameters))
    with np.errstate(invalid="ignore"):
        expected = module.forward_kinematics(q, p).reshape(len(q), 16)
    for actual in (lib.scalar("forward_kinematics", [("q", q), ("p", p)], 16),
                   lib.batch("forward_kinematics", [("q", q), ("p", p)], 16)):
        assert np.max(np.abs(actual - expected)) <= 1e-15
    q_bad = np.array([[np.nan, 1.0], [np.inf, 1.0], [1.0, -np.inf]] * 30)
    bad = lib.batch("forward_kinematics", [("q", q_bad), ("p", p)], 16)
    with np.errstate(invalid="ignore"):
        reference = module.forward_kinematics(q_bad, p).reshape(len(q_bad), 16)
    np.testing.assert_array_equal(np.isnan(bad), np.isnan(reference))


@pytest.mark.slow
@pytest.mark.skipif("gcc" not in COMPILERS, reason="no gcc")
@pytest.mark.parametrize("robot", ["ur5", "solo12", "fourbar"])
def test_c_batch_of_bundled_robots(robot, tmp_path):
    """A 6-joint arm, a floating base and a closed chain: every function's batch at -O3
    -march=native equals the scalar one to 1e-14 relative (197 states: a full block and a partial one)."""
    dynamics = symdyn.derive(symdyn.load(robot), progress=False)
    assert_batch_equals_scalar(dynamics, BatchLibrary(c.export(dynamics), tmp_path, "gcc"), count=197)


# ---------------------------------------------------------------------------------- JAX, PyTorch


@pytest.fixture(scope="module")
def jax_module():
    jax = pytest.importorskip("jax", reason="JAX is not installed (pip install 'symdyn[jax]')")
    jax.config.update("jax_enable_x64", True)
    dynamics = derived("ur5_like")
    return jax, dynamics, load_module(jax_code.export(dynamics)), load_module(numpy_code.export(dynamics))


@pytest.fixture(scope="module")
def torch_module():
    torch = pytest.importorskip("torch", reason="PyTorch is not installed (pip install 'symdyn[torch]')")
    dynamics = derived("ur5_like")
    return torch, dynamics, load_module(torch_code.export(dynamics)), load_module(numpy_code.export(dynamics))


def _arguments(name, states, index=slice(None)):
    return [states[k][index] for k in inputs_of(name)]


@pytest.mark.frameworks
@pytest.mark.parametrize("framework", ["jax", "torch"])
def test_framework_module_equals_numpy(framework, request):
    lib, dynamics, module, reference = request.getfixturevalue(f"{framework}_module")
    states = batch_states(dynamics, 4)
    convert = (lambda x: lib.numpy.asarray(x)) if framework == "jax" else lib.as_tensor
    assert module.JOINTS == reference.JOINTS and module.TIPS == reference.TIPS and module.DOF == reference.DOF
    assert module.BASE_PARAMETERS == reference.BASE_PARAMETERS
    np.testing.assert_array_equal(np.asarray(module.BASE_VALUES), reference.BASE_VALUES)
    for f in context.functions(dynamics):
        expected = getattr(reference, f.name)(*_arguments(f.name, states))
        actual = getattr(module, f.name)(*[convert(x) for x in _arguments(f.name, states)])
        assert str(actual.dtype).endswith("float64"), f"{f.name}: {actual.dtype}"
        assert_close(np.asarray(actual), expected, 1e-12, what=f"{framework} {f.name}")
    # f_tip optional, batch axes broadcast (q of (2, 4, n) against qd of (4, n)), float32 kept
    q = states["q"][None].repeat(2, axis=0)
    tau = module.inverse_dynamics(convert(q), convert(states["qd"]), convert(states["qdd"]))
    assert tuple(tau.shape) == (2, 4, dynamics.robot.nv)
    assert_close(np.asarray(tau[1]), reference.inverse_dynamics(states["q"], states["qd"], states["qdd"]), 1e-12)
    single = module.mass_matrix(convert(states["q"].astype(np.float32)))
    assert str(single.dtype).endswith("float32")
    assert_close(np.asarray(single), reference.mass_matrix(states["q"]), 1e-5, what="float32 M")
    with pytest.raises(ValueError, match=r"q must have shape \(\.\.\., 6\)"):
        module.mass_matrix(convert(np.zeros(4)))


@pytest.mark.frameworks
def test_jax_transforms(jax_module):
    jax, dynamics, module, reference = jax_module
    states = batch_states(dynamics, 8)
    q, qd, qdd = (jax.numpy.asarray(states[k]) for k in ("q", "qd", "qdd"))
    M = jax.jit(jax.vmap(module.mass_matrix))(q)
    assert_close(np.asarray(M), reference.mass_matrix(states["q"]), 1e-12, what="jit(vmap(M))")
    qdd_fd = jax.jit(module.forward_dynamics)(q, qd, jax.numpy.asarray(states["tau"]))
    assert_close(np.asarray(qdd_fd), reference.forward_dynamics(states["q"], states["qd"], states["tau"]), 1e-12)
    # the potential energy's gradient is G; the Jacobian of tau(q, qd, qdd) is dtau/d(q, qd)
    gradient = jax.vmap(jax.grad(lambda x: module.potential_energy(x)[0]))(q)
    assert_close(np.asarray(gradient), reference.gravity_vector(states["q"]), 1e-12, what="grad U")
    dq, dqd = jax.vmap(jax.jacfwd(module.inverse_dynamics, argnums=(0, 1)))(q, qd, qdd)
    assert_close(np.concatenate([np.asarray(dq), np.asarray(dqd)], axis=-1),
                 reference.inverse_dynamics_derivatives(states["q"], states["qd"], states["qdd"]), 1e-12,
                 what="jacfwd tau")


@pytest.mark.frameworks
def test_torch_autograd(torch_module):
    torch, dynamics, module, reference = torch_module
    states = batch_states(dynamics, 8)
    q = torch.tensor(states["q"], requires_grad=True)
    module.potential_energy(q).sum().backward()
    assert_close(q.grad.numpy(), reference.gravity_vector(states["q"]), 1e-12, what="grad U")
    jacobian = torch.func.vmap(torch.func.jacfwd(module.inverse_dynamics, argnums=(0, 1)))
    dq, dqd = jacobian(*(torch.as_tensor(states[k]) for k in ("q", "qd", "qdd")))
    assert_close(torch.cat([dq, dqd], dim=-1).numpy(),
                 reference.inverse_dynamics_derivatives(states["q"], states["qd"], states["qdd"]), 1e-12,
                 what="jacfwd tau")


@pytest.mark.frameworks
@pytest.mark.parametrize("framework", ["jax", "torch"])
def test_framework_module_with_parameters(framework):
    """A model with free symbols takes p as an array or by name, as the NumPy module does."""
    lib = pytest.importorskip(framework, reason=f"{framework} is not installed")
    if framework == "jax":
        lib.config.update("jax_enable_x64", True)
    dynamics = derived("planar2r")
    exporter = jax_code if framework == "jax" else torch_code
    module, reference = load_module(exporter.export(dynamics)), load_module(numpy_code.export(dynamics))
    states, p = batch_states(dynamics, 5), parameters_of(dynamics)
    by_name = dict(zip(reference.PARAMETERS, p))
    convert = (lambda x: lib.numpy.asarray(x)) if framework == "jax" else lib.as_tensor
    expected = reference.forward_dynamics(states["q"], states["qd"], states["tau"], states["f_tip"], p)
    for given in (convert(p), by_name):
        actual = module.forward_dynamics(*(convert(states[k]) for k in ("q", "qd", "tau", "f_tip")), p=given)
        assert_close(np.asarray(actual), expected, 1e-12, what=f"{framework} qdd with p")
    with pytest.raises(TypeError, match=r"forward_dynamics\(\) needs the parameters p"):
        module.forward_dynamics(*(convert(states[k]) for k in ("q", "qd", "tau")))


SANITIZED = r"""
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include "planar2r_dynamics.h"

enum {{ COUNT = {count}, N = PLANAR2R_DOF, NP = PLANAR2R_NUM_PARAMETERS }};

static double *array(int size, double scale)
{{
    double *x = malloc(sizeof(double) * (size_t)size); /* exactly sized: an overrun is reported */
    for (int i = 0; i < size; ++i) {{
        x[i] = scale * sin(0.37 * i + 0.1);
    }}
    return x;
}}

int main(void)
{{
    double *q = array(N * COUNT, 3.0), *qd = array(N * COUNT, 2.0), *qdd = array(N * COUNT, 1.0);
    double *f_tip = array(6 * COUNT, 5.0), *p = array(NP, 0.0), *out = array(N * N * COUNT, 0.0);
    for (int i = 0; i < NP; ++i) {{
        p[i] = 1.0 + 0.1 * i;
    }}
    int failures = 0;
    for (int tip = 0; tip < 2; ++tip) {{
        planar2r_mass_matrix_batch(COUNT, q, p, out);
        planar2r_inverse_dynamics_batch(COUNT, q, qd, qdd, tip ? f_tip : NULL, p, out);
        planar2r_forward_dynamics_batch(COUNT, q, qd, qdd, tip ? f_tip : NULL, p, out);
        for (int k = 0; k < COUNT; ++k) {{
            double qk[N], qdk[N], tk[N], fk[6], one[N];
            for (int i = 0; i < N; ++i) {{
                qk[i] = q[i * COUNT + k]; qdk[i] = qd[i * COUNT + k]; tk[i] = qdd[i * COUNT + k];
            }}
            for (int i = 0; i < 6; ++i) {{
                fk[i] = f_tip[i * COUNT + k];
            }}
            planar2r_forward_dynamics(qk, qdk, tk, tip ? fk : NULL, p, one);
            for (int i = 0; i < N; ++i) {{
                failures += !(fabs(one[i] - out[i * COUNT + k]) <= 1e-12 * (1.0 + fabs(one[i])));
            }}
        }}
    }}
    printf("%d failures\n", failures);
    free(q); free(qd); free(qdd); free(f_tip); free(p); free(out);
    return failures != 0;
}}
"""


def test_batch_sanitizers(tmp_path):
    """The _batch source under -fsanitize=address,undefined (gcc), on exactly sized heap arrays of
    a count that is not a multiple of the block: no overrun, no undefined behaviour, the scalar
    function's numbers. Run by the sanitizer CI step (SYMDYN_SANITIZE=1)."""
    if not os.environ.get("SYMDYN_SANITIZE"):
        pytest.skip("the sanitizer build runs in its own CI step: SYMDYN_SANITIZE=1 python -m pytest -k sanitizers")
    dynamics = derived("planar2r")
    files = c.export(dynamics)
    write(files, tmp_path)
    (tmp_path / "harness.c").write_text(SANITIZED.format(count=131))
    flags = ["-fsanitize=address,undefined", "-fno-sanitize-recover=all", "-fno-omit-frame-pointer", "-g", "-O2"]
    sources = [str(tmp_path / name) for name in files if name.endswith(".c")]
    exe = tmp_path / "harness"
    build = subprocess.run(["gcc", *STRICT, *flags, str(tmp_path / "harness.c"), *sources, "-o", str(exe), "-lm"],
                           capture_output=True, text=True)
    assert build.returncode == 0 and build.stderr == "", build.stderr
    run = subprocess.run([str(exe)], capture_output=True, text=True,
                         env={**os.environ, "ASAN_OPTIONS": "detect_leaks=1", "UBSAN_OPTIONS": "print_stacktrace=1"})
    assert run.returncode == 0 and "0 failures" in run.stdout, run.stdout + run.stderr
    assert "runtime error" not in run.stderr
