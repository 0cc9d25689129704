"""Approximate closed forms (symdyn.closed_forms.simplify, step 7): every entry within its certified bound of the
exact term on random states within the joint limits, the bound not vacuous, the terms fewer."""

from __future__ import annotations

import functools
import math

import numpy as np
import pytest
import sympy as sp

import symdyn
from symdyn.closed_forms.simplify import closed_forms, round_up

TERMS = ("mass_matrix", "coriolis_vector", "gravity_vector", "friction")
ARMS = ("puma560", "puma560_mdh", "ur5", "stanford")  # the bundled 6-joint arms


@functools.lru_cache(maxsize=None)
def derived(name: str):
    return symdyn.derive(symdyn.load(name), terms=TERMS)


def states(robot, rng, count: int):
    """(q, qd, qdd) within the joint limits (all angles without them), |qd|, |qdd| <= 1: V's
    bound is per unit velocity."""
    lo = np.array([link.limits[0] if link.limits else -math.pi for link in robot.links], dtype=float)
    hi = np.array([link.limits[1] if link.limits else math.pi for link in robot.links], dtype=float)
    for _ in range(count):
        yield rng.uniform(lo, hi), rng.uniform(-1, 1, robot.dof), rng.uniform(-1, 1, robot.dof)


def worst_errors(dynamics, forms, samples: int = 40, seed: int = 5):
    """Per term: the largest |approximate - exact| / bound over entries and states (must be <= 1),
    and the largest observed error."""
    rng = np.random.default_rng(seed)
    out = {}
    groups = {"q": 0, "qd": 1, "qdd": 2}
    for name, form in forms.items():
        program = dynamics.programs[name]
        exact = program.evaluator()
        f = sp.lambdify(program.input_symbols(), form.expressions().tolist(), modules=[{"sign": np.sign}, "math"])
        bounds = np.array(form.bounds, dtype=float)
        ratio = observed = 0.0
        for state in states(dynamics.robot, rng, samples):
            args = [list(state[groups[g]]) for g, _ in program.inputs]
            error = np.abs(np.array(f(*[x for a in args for x in a]), dtype=float) - np.array(exact(*args), dtype=float))
            observed = max(observed, float(error.max()))
            assert np.all(error <= bounds + 1e-9), (name, float(np.max(error - bounds)))
            ratio = max(ratio, float(np.max(np.where(bounds > 0, error / np.where(bounds > 0, bounds, 1), 0))))
        out[name] = (ratio, observed)
    return out


@pytest.mark.parametrize("tolerance", [0.01, 0.05])
@pytest.mark.parametrize("name", ARMS)
def test_approximate_entries_within_their_bounds(name, tolerance):
    dynamics = derived(name)
    exact = closed_forms(dynamics, TERMS)
    forms = closed_forms(dynamics, TERMS, tolerance=tolerance)
    worst_errors(dynamics, forms)
    for term, form in forms.items():
        assert form.term_count(kept=False) == exact[term].term_count()
        assert form.term_count() <= form.term_count(kept=False)
        for i, j in form.positions():  # not vacuous: below the entry's largest term
            assert form.bounds[i][j] < form.scales[i][j] or form.bounds[i][j] == 0, (term, i, j)
    assert forms["mass_matrix"].term_count() < exact["mass_matrix"].term_count()
    assert forms["coriolis_vector"].term_count() < exact["coriolis_vector"].term_count()


def test_puma560_mdh_at_one_percent():
    """Armstrong, Khatib & Burdick's PUMA 560: the counts at 1 % and 5 % (the issue's report)."""
    dynamics = derived("puma560_mdh")
    counts = {tol: {t: (f.term_count(kept=False), f.term_count()) for t, f in closed_forms(dynamics, TERMS, tolerance=tol).items()}
              for tol in (0.01, 0.05)}
    assert counts[0.01]["mass_matrix"] == (99, 49)
    assert counts[0.05]["mass_matrix"] == (99, 42)
    assert counts[0.01]["coriolis_vector"] == (374, 131)
    assert counts[0.01]["gravity_vector"] == (13, 8)
    forms = closed_forms(dynamics, ("mass_matrix",), tolerance=0.01)
    M11 = forms["mass_matrix"].items[0][0]
    assert M11[0].is_Number and len(M11) == 4  # 2.694 + 1.602 c2^2 + 0.7442 c2 s23 + 0.2984 s23^2


def test_the_bound_is_the_sum_of_the_dropped_terms():
    """G2 of the PUMA at 5 %: the bound is the sum of the dropped coefficients' magnitudes (each
    sine and cosine at most 1 over the limits), rounded up, and a state reaches most of it."""
    dynamics = derived("puma560_mdh")
    exact = closed_forms(dynamics, ("gravity_vector",))["gravity_vector"]
    form = closed_forms(dynamics, ("gravity_vector",), tolerance=0.05)["gravity_vector"]
    kept = set(sp.Add.make_args(form.entries[1, 0]))
    dropped = [t for t in sp.Add.make_args(exact.entries[1, 0]) if t not in kept]
    assert dropped
    assert form.bounds[1][0] == pytest.approx(sum(abs(float(t.as_coeff_Mul()[0])) for t in dropped), rel=1e-9)
    ratio, _ = worst_errors(dynamics, {"gravity_vector": form}, samples=400)["gravity_vector"]
    assert 0.3 < ratio <= 1


def test_round_up_keeps_a_bound():
    assert round_up(0.0712, 2) == 0.072
    assert round_up(0.07, 2) == 0.07
    assert round_up(123.01, 2) == 130
    assert round_up(0.0, 2) == 0.0
    for x in np.random.default_rng(1).uniform(1e-6, 1e3, 200):
        assert round_up(float(x), 2) >= x


def test_tolerance_needs_numbers():
    dynamics = symdyn.derive(symdyn.load("planar2r"), terms=("gravity_vector",))
    with pytest.raises(ValueError, match="numeric model"):
        closed_forms(dynamics, ("gravity_vector",), tolerance=0.01)


@pytest.mark.slow
def test_approximate_model_as_generated_code(tmp_path):
    """`approximate` (generate --approximate): the compiled C within the bounds its manifest lists,
    with fewer operations, the bound in every approximate function's comment."""
    import json

    from codegen_helpers import COMPILERS, CLibrary, compile_shared

    from symdyn.closed_forms.approximation import approximate
    from symdyn.export.manifest import manifest
    from symdyn.export.pipeline import generate_files

    if not COMPILERS:
        pytest.skip("no C compiler")
    exact = symdyn.derive(symdyn.load("puma560_mdh"))
    model = approximate(exact, 0.01)
    bounds = json.loads(manifest(model))["approximate"]["bounds"]
    assert set(bounds) == {"mass_matrix", "coriolis_vector", "gravity_vector"}  # F has nothing to drop, tau is shorter exact
    for name in bounds:
        ops, before = model.program(name).operations(), exact.program(name).operations()
        assert ops["mul"] + ops["add"] < before["mul"] + before["add"], name
    files = {k: v.decode() for k, v in generate_files(model, ["c"]).items() if k.endswith((".c", ".h"))}
    assert files["puma560_mdh_dynamics.h"].count("Approximate: the terms below 1% of each entry's largest left out; |error| <= ") == 3
    c = CLibrary(compile_shared(files, tmp_path, COMPILERS[0]), "puma560_mdh", 6)  # warnings as errors
    reference = {name: exact.programs[name].evaluator() for name in bounds}
    rng = np.random.default_rng(4)
    for q, qd, _ in states(exact.robot, rng, 50):
        for name, args, cols in (("mass_matrix", (q,), 6), ("coriolis_vector", (q, qd), 1), ("gravity_vector", (q,), 1)):
            expected = np.array(reference[name](*map(list, args)), dtype=float).reshape(6, cols)
            error = np.abs(c(name, *args, cols=cols).reshape(6, cols) - expected)
            assert np.all(error.reshape(-1) <= np.asarray(bounds[name], dtype=float).reshape(-1) + 1e-12), name


def test_the_approximate_inverse_dynamics_of_one_joint_keeps_m_qdd():
    """A 1-joint arm's M is 1 x 1: the approximate tau is still M qdd + V + G + F (its M entry
    times qdd), and equals the exact tau where nothing was dropped."""
    from symdyn.closed_forms.approximation import approximate
    from symdyn.model.builders import DH

    arm = symdyn.from_mdh([DH(mass=2.0, com=(0.3, 0, 0), inertia=(0.01, 0.02, 0.03, 0, 0, 0), viscous=0.1)],
                          name="one", gravity=(0, -9.81, 0))
    exact = symdyn.derive(arm, ["M", "V", "G", "F", "tau"], progress=False)
    approximated = approximate(exact, 0.01).programs["inverse_dynamics"]
    q, qd, qdd = exact.q[0], exact.qd[0], exact.qdd[0]
    tau = sp.expand(approximated.inlined()[0].xreplace(exact.trig))
    assert tau.coeff(qdd) != 0
    for state in ([0.3, -0.5, 1.7], [1.1, 0.2, -2.0]):
        values = dict(zip((q, qd, qdd), state))
        assert float(tau.subs(values)) == pytest.approx(float(exact.tau.inlined()[0].xreplace(exact.trig).subs(values)))
