"""The batched targets: the C `_batch` functions (structures of arrays, vectorized across states)
equal the scalar functions to 1e-14; the JAX and PyTorch modules equal the NumPy module to 1e-12
in float64, keep float32, and differentiate: grad of the potential energy is G, the Jacobian of
inverse_dynamics is inverse_dynamics_derivatives."""

from __future__ import annotations

import ctypes
import platform
import subprocess
from pathlib import Path

import numpy as np
import pytest

import symdyn
from codegen_helpers import COMPILERS, STRICT, assert_close, derived, load_module, write
from symdyn.export import c, context, jax_code, numpy_code, torch_code

ROOT = Path(__file__).resolve().parents[1]


def inputs_of(name: str) -> tuple[str, ...]:
    term = symdyn.dynamics.registry.term(name)
    return term.inputs + (("f_tip",) if term.tip else ())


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
        source = next(folder / name for name in files if name.endswith(".c"))
        tag = "".join(ch for ch in "".join(flags) if ch.isalnum())  # dlopen keeps a path's first library
        self.path = folder / f"lib{source.stem}_{cc}_{tag}.so"
        run = subprocess.run([cc, *STRICT, *flags, "-shared", "-fPIC", str(source), "-o", str(self.path), "-lm"],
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


def assert_batch_equals_scalar(dynamics, lib: BatchLibrary, count: int, rtol: float = 1e-14):
    """Every exported function: the batch of `count` states (more than a block, not a multiple of
    it) against the scalar function, with f_tip absent and given, to `rtol` relative plus what the
    function itself moves when q moves by 4 ulp: libmvec's sin and cos are within 4 ulp of libm's,
    and even without them the scalar function's sincos (GCC fuses sin and cos of one angle) can
    differ from sin and cos in the last bit; an ill-conditioned solve (Lambda near a singularity)
    amplifies that."""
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
            what = f"{f.name} batch, f_tip {'given' if tip is not None else 'NULL'}"
            assert np.isfinite(actual).all() == np.isfinite(expected).all(), f"{what}: entries left unwritten"
            moved = lib.scalar(f.name, [(k, g * (1 + 2.0 ** -50) if k == "q" else g) for k, g in groups], size)
            error = np.max(np.abs(actual - expected))
            allowed = rtol * np.max(np.abs(expected)) + 1e-14 + np.max(np.abs(moved - expected))
            assert error <= allowed, f"{what}: error {error:.3g}, allowed {allowed:.3g}"


@pytest.mark.skipif(not COMPILERS, reason="no C compiler")
@pytest.mark.parametrize("cc", COMPILERS)
def test_c_batch_equals_scalar(cc, tmp_path):
    dynamics = derived("planar2r")  # symbolic parameters p, shared by every state
    files = c.export(dynamics)
    assert_batch_equals_scalar(dynamics, BatchLibrary(files, tmp_path, cc), count=131)
    scalar_trig = ("-O3", "-march=native", "-DPLANAR2R_NO_LIBMVEC")
    assert_batch_equals_scalar(dynamics, BatchLibrary(files, tmp_path, cc, scalar_trig), count=131)


@pytest.mark.skipif("gcc" not in COMPILERS, reason="no gcc")
def test_c_batch_compiles_as_plain_c99(tmp_path):
    """Without -O3 and -march the pragma is ignored, the loops stay scalar and still agree."""
    dynamics = derived("planar2r")
    assert_batch_equals_scalar(dynamics, BatchLibrary(c.export(dynamics), tmp_path, "gcc", flags=("-O0",)), count=70)


def _avx2() -> bool:
    try:
        return platform.machine() == "x86_64" and " avx2 " in Path("/proc/cpuinfo").read_text().replace("\n", " ")
    except OSError:
        return False


@pytest.mark.skipif("gcc" not in COMPILERS or not _avx2(), reason="needs gcc on an x86-64 CPU with AVX2")
def test_c_batch_vectorizes_with_libmvec(tmp_path):
    """gcc -O3 -march=native calls libmvec's 4-wide sin and cos in the batch loops (the scalar
    functions keep libm's), and the NO_LIBMVEC switch takes them out."""
    dynamics = derived("planar2r")
    files = c.export(dynamics)
    write(files, tmp_path)
    source = next(tmp_path / n for n in files if n.endswith(".c"))

    def symbols(*flags):
        obj = tmp_path / "batch.o"
        run = subprocess.run(["gcc", *STRICT, "-O3", "-march=native", *flags, "-c", str(source), "-o", str(obj)],
                             capture_output=True, text=True)
        assert run.returncode == 0 and not run.stderr, run.stderr
        return subprocess.run(["nm", "-u", str(obj)], capture_output=True, text=True, check=True).stdout.split()

    vector = symbols()
    assert {"_ZGVdN4v_sin", "_ZGVdN4v_cos"} <= set(vector) and {"sin", "cos"} <= set(vector), vector
    assert not any(s.startswith("_ZGV") for s in symbols("-DPLANAR2R_NO_LIBMVEC"))


@pytest.mark.slow
@pytest.mark.skipif("gcc" not in COMPILERS, reason="no gcc")
@pytest.mark.parametrize("robot", ["ur5", "solo12", "fourbar"])
def test_c_batch_of_bundled_robots(robot, tmp_path):
    """The checked-in C of a 6-joint arm, a floating base and a closed chain: every function's batch
    at -O3 -march=native equals the scalar one to 1e-14 relative."""
    dynamics = symdyn.derive(symdyn.load(robot), progress=False)
    files = c.export(dynamics)
    assert_batch_equals_scalar(dynamics, BatchLibrary(files, tmp_path, "gcc"), count=97)
    scalar_trig = ("-O3", "-march=native", f"-D{robot.upper()}_NO_LIBMVEC")
    assert_batch_equals_scalar(dynamics, BatchLibrary(files, tmp_path, "gcc", scalar_trig), count=97)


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
