"""The NumPy exporter: a plain module (numpy only), vectorized over batch axes, agreeing with the
programs and Pinocchio to 1e-12."""

from __future__ import annotations

import ast

import numpy as np
import pytest

import symdyn
from casadi_pinocchio_helpers import PinocchioOracle
from codegen_helpers import assert_close, derived, load_module, states
from symdyn.export import context, numpy_code


@pytest.fixture(scope="module")
def ur5():
    dynamics = derived("ur5_like")
    return dynamics, load_module(numpy_code.export(dynamics))


@pytest.fixture(scope="module")
def planar():
    dynamics = derived("planar2r")
    return dynamics, load_module(numpy_code.export(dynamics))


def test_module_imports_numpy_only(ur5):
    (text,) = numpy_code.export(ur5[0]).values()
    imports = [node for node in ast.walk(ast.parse(text)) if isinstance(node, (ast.Import, ast.ImportFrom))]
    assert [alias.name for node in imports for alias in node.names] == ["numpy"]
    module = ur5[1]
    assert module.DOF == 6 and module.PARAMETERS == () and len(module.JOINTS) == 6


def test_batch_equals_per_state(ur5):
    _, m = ur5
    rng = np.random.default_rng(7)
    shape = (3, 4)
    q, qd, qdd, tau = (rng.normal(size=shape + (6,)) for _ in range(4))
    f_tip = rng.normal(size=shape + (6,))
    batched = {
        "tau": m.inverse_dynamics(q, qd, qdd, f_tip),
        "M": m.mass_matrix(q),
        "V": m.coriolis_vector(q, qd),
        "C": m.coriolis_matrix(q, qd),
        "G": m.gravity_vector(q),
        "F": m.friction(qd),
        "qdd": m.forward_dynamics(q, qd, tau, f_tip),
    }
    for key, value in batched.items():
        assert value.dtype == np.float64
        assert value.shape == shape + ((6, 6) if key in ("M", "C") else (6,)), key
    for index in np.ndindex(*shape):
        one = {
            "tau": m.inverse_dynamics(q[index], qd[index], qdd[index], f_tip[index]),
            "M": m.mass_matrix(q[index]),
            "V": m.coriolis_vector(q[index], qd[index]),
            "C": m.coriolis_matrix(q[index], qd[index]),
            "G": m.gravity_vector(q[index]),
            "F": m.friction(qd[index]),
            "qdd": m.forward_dynamics(q[index], qd[index], tau[index], f_tip[index]),
        }
        for key, value in one.items():
            np.testing.assert_array_equal(batched[key][index], value, err_msg=key)


def test_batch_axes_broadcast(planar):
    dynamics, m = planar
    rng = np.random.default_rng(8)
    q = rng.normal(size=(5, 2))
    p = np.array([9.81, 1.0, 0.8, 2.0, 1.5])
    M = m.mass_matrix(q, p)
    assert M.shape == (5, 2, 2)
    np.testing.assert_array_equal(M[2], m.mass_matrix(q[2], p))
    P = np.stack([p, 2 * p])[:, None, :]  # parameters (2, 1, 5) against states (5,): (2, 5)
    assert m.gravity_vector(q, P).shape == (2, 5, 2)
    assert m.friction(q, p).shape == (5, 2)  # all zero, still batch-shaped
    assert not np.any(m.friction(q, p))


def test_agrees_with_programs(planar):
    dynamics, m = planar
    assert m.PARAMETERS == tuple(s.name for s in dynamics.parameters)
    rng = np.random.default_rng(9)
    for q, qd, qdd, _, f_tip in states(rng, 2, 10):
        p = rng.uniform(0.5, 2.0, 5)
        tau = dynamics.programs["inverse_dynamics"].evaluator()(q, qd, qdd, p)
        tip = dynamics.programs["tip_wrench"].evaluator()(q, f_tip, p)
        assert_close(m.inverse_dynamics(q, qd, qdd, p=p), np.ravel(tau), what="tau")
        assert_close(m.inverse_dynamics(q, qd, qdd, f_tip, p), np.ravel(tau) + np.ravel(tip), what="tau + J^T f")
        assert_close(m.coriolis_matrix(q, qd, p), dynamics.programs["coriolis_matrix"].evaluator()(q, qd, p), what="C")
        assert_close(m.forward_dynamics(q, qd, m.inverse_dynamics(q, qd, qdd, f_tip, p), f_tip, p), qdd, what="round trip")


def test_parameter_vector_is_required(planar):
    _, m = planar
    q = np.zeros(2)
    with pytest.raises(TypeError, match="PARAMETERS"):
        m.inverse_dynamics(q, q, q)
    with pytest.raises(TypeError):
        m.mass_matrix(q)


def test_wrong_shapes_are_rejected(ur5):
    _, m = ur5
    with pytest.raises(ValueError, match=r"q must have shape \(\.\.\., 6\)"):
        m.mass_matrix(np.zeros(5))
    with pytest.raises(ValueError, match="f_tip"):
        m.inverse_dynamics(np.zeros(6), np.zeros(6), np.zeros(6), np.zeros(3))


def test_agrees_with_pinocchio(ur5):
    dynamics, m = ur5
    import pinocchio

    pin = PinocchioOracle(dynamics.robot)
    rng = np.random.default_rng(10)
    batch = list(states(rng, 6, 20))
    q, qd, qdd, tau, f_tip = (np.array(x) for x in zip(*batch))
    M, C, tau_id, qdd_fd = m.mass_matrix(q), m.coriolis_matrix(q, qd), m.inverse_dynamics(q, qd, qdd, f_tip), m.forward_dynamics(q, qd, tau, f_tip)
    for k in range(len(batch)):
        assert_close(M[k], pin.mass_matrix(q[k]), what="M")
        assert_close(C[k], pin.coriolis_matrix(q[k], qd[k]), what="C")
        assert_close(tau_id[k], pin.inverse_dynamics(q[k], qd[k], qdd[k], f_tip[k]), what="tau")
        applied = tau[k] - pin.friction(qd[k]) - pin.tip_wrench(q[k], f_tip[k])
        assert_close(qdd_fd[k], pinocchio.aba(pin.model, pin.data, q[k], qd[k], applied), what="qdd vs aba")


def test_every_function_agrees_with_pinocchio(ur5):
    """Every exported function by name, batched, against the oracle's method of the same name."""
    dynamics, m = ur5
    pin = PinocchioOracle(dynamics.robot, dynamics.base_parameters.columns)
    batch = list(states(np.random.default_rng(11), 6, 5))
    columns = dict(zip(("q", "qd", "qdd", "tau", "f_tip"), (np.array(x) for x in zip(*batch))))
    for name in context.TREE_FUNCTIONS:
        groups = symdyn.dynamics.registry.term(name).inputs + (("f_tip",) if symdyn.dynamics.registry.term(name).tip else ())
        got = getattr(m, name)(*[columns[g] for g in groups])
        for k in range(len(batch)):
            expected = getattr(pin, name)(*[columns[g][k] for g in groups])
            assert_close(got[k], expected, pin.tolerance(name, columns["q"][k]), what=name)


def test_output_is_deterministic(ur5):
    dynamics, _ = ur5
    first = numpy_code.export(dynamics)
    assert first == numpy_code.export(dynamics)
    assert list(first) == ["ur5_like_dynamics.py"]
    assert "/tmp" not in first["ur5_like_dynamics.py"]


def test_functions_document_equation_and_operations(ur5):
    dynamics, m = ur5
    for f in context.functions(dynamics):
        doc = getattr(m, f.name).__doc__
        ops = f.operations()
        assert f.doc in doc and f"Operations: {ops['mul']} mul, {ops['add']} add, {ops['fn']} fn" in doc
