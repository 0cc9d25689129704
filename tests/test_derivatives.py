"""The derivative functions [dtau/dq dtau/dqd] and [dqdd/dq dqdd/dqd dqdd/dtau]: against Pinocchio's
computeRNEADerivatives and computeABADerivatives on real URDFs (friction and Coulomb levels from
the files' <dynamics>), against central differences of the generated C and NumPy functions,
against CasADi's jacobian of the CasADi functions, forward and reverse mode alike, and for
robots with mimic joints and base-parameter derivations."""

from __future__ import annotations

import numpy as np
import pytest

import symdyn
from casadi_pinocchio_helpers import ur5_like
from codegen_helpers import COMPILERS, derived
from pinocchio_urdf import reduced_pinocchio, relative_error
from symdyn.algorithms.derivatives import cost, inverse_dynamics_jacobian
from symdyn.io import read_urdf
from symdyn.dynamics.terms import Derivation
from urdf_fixtures import GRIPPER
from urdf_paths import robot_file

DERIVATIVES = ("inverse_dynamics_derivatives", "forward_dynamics_derivatives")
URDFS = [("ur_description/urdf/ur5_robot.urdf", None),
         pytest.param("xarm_description/urdf/xarm7.urdf", None, marks=pytest.mark.slow)]


def states(n, count, seed=0):
    rng = np.random.default_rng(seed)
    return [(rng.uniform(-np.pi, np.pi, n), rng.normal(size=n) * 2, rng.normal(size=n) * 3, rng.normal(size=n) * 10)
            for _ in range(count)]


def central(f, x, h=1e-6):
    """Columns df/dx_j by central differences."""
    return np.column_stack([(f(x + h * e) - f(x - h * e)) / (2 * h) for e in np.eye(len(x))])


@pytest.mark.parametrize("relative, tip", URDFS)
def test_derivatives_equal_pinocchio_on_real_urdfs(relative, tip):
    """Pinocchio's rigid-body derivatives plus the files' viscous damping (Coulomb friction, 1 N m
    on the xArm, has derivative 0 away from qd = 0), to 1e-9 relative."""
    pin = pytest.importorskip("pinocchio")
    path = robot_file(relative)
    robot = read_urdf(str(path), tip=tip)
    dynamics = symdyn.derive(robot, ["inverse_dynamics", "mass_matrix"])
    model = reduced_pinocchio(pin, path, robot)
    data = model.createData()
    n = robot.dof
    Fv = np.diag([float(link.viscous) for link in robot.links])
    Fc = np.array([float(link.coulomb_pos) for link in robot.links])
    dtau, dqdd = (dynamics.program(name) for name in DERIVATIVES)
    for q, qd, qdd, tau in states(n, 5):
        dq, dv, _ = pin.computeRNEADerivatives(model, data, q, qd, qdd)
        assert relative_error(dtau(q, qd, qdd), np.hstack([dq, dv + Fv])) < 1e-9
        F = Fv @ qd + Fc * np.sign(qd)
        pin.computeABADerivatives(model, data, q, qd, tau - F)
        Minv = np.triu(data.Minv) + np.triu(data.Minv, 1).T
        expected = np.hstack([data.ddq_dq, data.ddq_dv - Minv @ Fv, Minv])
        assert relative_error(dqdd(q, qd, tau), expected) < 1e-9


def test_forward_and_reverse_mode_agree_and_the_cheaper_is_kept():
    robot = ur5_like(1, friction=True, rotor=True)
    dynamics = symdyn.derive(robot, ["inverse_dynamics"])
    d = Derivation(robot, programs={"inverse_dynamics": dynamics.tau})
    modes = {mode: inverse_dynamics_jacobian(d, mode) for mode in ("forward", "reverse")}
    kept = min(modes.values(), key=cost)
    assert all(J.metadata["mode"] == mode for mode, J in modes.items())
    n = robot.dof
    for q, qd, qdd, _ in states(n, 3, seed=2):
        expected = np.hstack([central(lambda x: dynamics.tau(x, qd, qdd), q), central(lambda x: dynamics.tau(q, x, qdd), qd)])
        for J in modes.values():
            assert relative_error(J(q, qd, qdd), expected) < 1e-7
            assert relative_error(J(q, qd, qdd), kept(q, qd, qdd)) < 1e-12


@pytest.mark.skipif(not COMPILERS, reason="no C compiler")
def test_generated_c_derivatives_equal_central_differences_and_numpy(tmp_path, monkeypatch):
    """planar 2R with free parameters p: the compiled C and the NumPy module (batched) of the
    derivative functions against central differences of their own inverse and forward dynamics."""
    monkeypatch.setenv("SYMDYN_CACHE", str(tmp_path))
    dynamics = derived("planar2r")
    c, m = dynamics.compiled(), dynamics.numpy()
    rng = np.random.default_rng(3)
    n = c.DOF
    p = rng.uniform(0.5, 1.5, len(c.PARAMETERS))
    batch = states(n, 4, seed=4)
    for q, qd, qdd, tau in batch:
        dtau = c.inverse_dynamics_derivatives(q, qd, qdd, p=p)
        assert dtau.shape == (n, 2 * n)
        expected = np.hstack([central(lambda x: c.inverse_dynamics(x, qd, qdd, p=p), q),
                              central(lambda x: c.inverse_dynamics(q, x, qdd, p=p), qd)])
        assert relative_error(dtau, expected) < 1e-7
        dqdd = c.forward_dynamics_derivatives(q, qd, tau, p=p)
        assert dqdd.shape == (n, 3 * n)
        expected = np.hstack([central(lambda x: c.forward_dynamics(x, qd, tau, p=p), q),
                              central(lambda x: c.forward_dynamics(q, x, tau, p=p), qd),
                              central(lambda x: c.forward_dynamics(q, qd, x, p=p), tau)])
        assert relative_error(dqdd, expected) < 1e-7
        assert np.allclose(dqdd[:, 2 * n:] @ c.mass_matrix(q, p=p), np.eye(n), atol=1e-12)  # dqdd/dtau = M^-1
    q, qd, qdd, tau = (np.array(x) for x in zip(*batch))
    for name, third in zip(DERIVATIVES, (qdd, tau)):
        batched = getattr(m, name)(q, qd, third, p=p)
        assert batched.shape == (len(batch), n, (2 if third is qdd else 3) * n)
        assert np.allclose(batched, getattr(c, name)(q, qd, third, p=p), rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("name", ["planar2r", pytest.param("ur5_like", marks=pytest.mark.slow)])
def test_casadi_functions_equal_casadis_own_jacobian(name):
    ca = pytest.importorskip("casadi")
    from symdyn.export.casadi_export import to_casadi

    dynamics = derived(name)
    f = to_casadi(dynamics)
    n = dynamics.robot.dof
    zero_tip = ca.DM.zeros(6)
    extra = [ca.DM(np.random.default_rng(5).uniform(0.5, 1.5, len(dynamics.parameters)))] if dynamics.parameters else []
    q, qd, qdd, tau = (ca.SX.sym(s, n) for s in ("q", "qd", "qdd", "tau"))
    p = [ca.SX.sym("p", len(dynamics.parameters))] if dynamics.parameters else []
    tau_expr = f["inverse_dynamics"](q, qd, qdd, zero_tip, *p)
    qdd_expr = f["forward_dynamics"](q, qd, tau, zero_tip, *p)
    own_id = ca.Function("J", [q, qd, qdd] + p, [ca.jacobian(tau_expr, ca.vertcat(q, qd))])
    own_fd = ca.Function("J", [q, qd, tau] + p, [ca.jacobian(qdd_expr, ca.vertcat(q, qd, tau))])
    for x in states(n, 3, seed=6):
        a, b, c_, t = (ca.DM(v) for v in x)
        ours = np.array(f["inverse_dynamics_derivatives"](a, b, c_, *extra))
        assert relative_error(ours, np.array(own_id(a, b, c_, *extra))) < 1e-12
        ours = np.array(f["forward_dynamics_derivatives"](a, b, t, *extra))
        assert relative_error(ours, np.array(own_fd(a, b, t, *extra))) < 1e-10


def _against_differences(dynamics):
    tau, qdd_of = dynamics.tau, dynamics.program("forward_dynamics")
    dtau, dqdd = (dynamics.program(name) for name in DERIVATIVES)
    n = dynamics.robot.dof
    p = {s.name: v for s, v in zip(dynamics.parameters, np.random.default_rng(7).uniform(0.5, 1.5, len(dynamics.parameters)))}
    extra = {"p": p} if p else {}
    for q, qd, qdd, t in states(n, 3, seed=8):
        expected = np.hstack([central(lambda x: tau(x, qd, qdd, **extra), q), central(lambda x: tau(q, x, qdd, **extra), qd)])
        assert relative_error(dtau(q, qd, qdd, **extra), expected) < 1e-7
        expected = np.hstack([central(lambda x: qdd_of(x, qd, t, **extra), q), central(lambda x: qdd_of(q, x, t, **extra), qd),
                              central(lambda x: qdd_of(q, qd, x, **extra), t)])
        assert relative_error(dqdd(q, qd, t, **extra), expected) < 1e-7


def test_a_robot_with_mimic_joints_has_derivatives_in_its_coordinates(tmp_path):
    path = tmp_path / "gripper.urdf"
    path.write_text(GRIPPER)
    robot = read_urdf(str(path), tip="fingertip")
    assert robot.mimic
    dynamics = symdyn.derive(robot, ["inverse_dynamics", "mass_matrix"])
    _against_differences(dynamics)


def test_a_base_parameter_derivation_has_derivatives_in_beta():
    dynamics = symdyn.derive(symdyn.load("planar2r"), ["inverse_dynamics", "mass_matrix"], parameters="base")
    _against_differences(dynamics)
    assert {s.name for s in dynamics.program("inverse_dynamics_derivatives").input_symbols()} >= {s.name for s in dynamics.base_parameters.symbols}


def test_both_modes_give_the_same_program_in_every_process():
    """The sweeps visit symbols in a fixed order: the same program whatever the string hash seed."""
    import os
    import subprocess
    import sys

    script = ("import symdyn\nfrom symdyn.algorithms.derivatives import inverse_dynamics_jacobian\n"
              "from symdyn.dynamics.terms import Derivation\nr = symdyn.load('puma560')\nd = symdyn.derive(r, ['inverse_dynamics'])\n"
              "D = Derivation(r, programs={'inverse_dynamics': d.tau})\n"
              "print([repr((J.assignments, J.outputs)) for J in (inverse_dynamics_jacobian(D, m) for m in ('forward', 'reverse'))])\n")
    outputs = set()
    for seed in ("1", "2"):
        env = dict(os.environ, PYTHONHASHSEED=seed)
        outputs.add(subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, check=True, env=env).stdout)
    assert len(outputs) == 1
