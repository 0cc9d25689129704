"""Identification against an independent regressor: Pinocchio's joint torque regressor of the UR5
(example-robot-data), with rotor inertia, viscous and Coulomb friction and a Coulomb offset per
joint, on finite Fourier series trajectories. Real numbers throughout; noise is seeded."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from urdf_paths import robot_file

from symdyn.identification.samples import MIN_SAMPLES, Samples, estimate_derivatives, read_samples
from symdyn.identification.physical import STANDARD_PARAMETERS, physical_fit, pseudo_inertia, standard_names
from symdyn.identification.least_squares import base_columns, identify, stack
from symdyn.identification.excitation import fourier_trajectory, random_fourier_coefficients
from symdyn.identification.least_squares import least_squares
from symdyn.model.robot import ModelError

pin = pytest.importorskip("pinocchio")

# Pinocchio's per-body order (m, mc_x, mc_y, mc_z, Ixx, Ixy, Iyy, Ixz, Iyz, Izz) -> symdyn's
# (XX, XY, XZ, YY, YZ, ZZ, MX, MY, MZ, M)
TO_SYMDYN = [4, 5, 7, 6, 8, 9, 1, 2, 3, 0]
DRIVE = (("Ia", "rotor"), ("fv", "viscous"), ("fc", "coulomb"), ("fo", "offset"))


class Arm:
    """A Pinocchio model as a batched regressor in symdyn's column order, with drive columns
    (qdd_j, qd_j, sign qd_j, sign^2 qd_j) per joint after the 10 per link, and true parameters."""

    def __init__(self, model, drive_true):
        self.model = model
        self.data = model.createData()
        self.n = model.nv
        self.drive_columns = [(f"{p}{j + 1}", kind) for j in range(self.n) for p, kind in DRIVE]
        self.names = standard_names(self.n, self.drive_columns)
        rigid = [np.asarray(model.inertias[i].toDynamicParameters())[TO_SYMDYN] for i in range(1, model.njoints)]
        self.pi = np.concatenate(rigid + [np.asarray(drive_true, dtype=float).reshape(-1)])

    def rigid(self, q, qd, qdd):
        n = self.n
        out = np.empty((len(q), n, 10 * n))
        for k in range(len(q)):
            Y = pin.computeJointTorqueRegressor(self.model, self.data, q[k], qd[k], qdd[k])
            out[k] = Y.reshape(n, n, 10)[:, :, TO_SYMDYN].reshape(n, 10 * n)
        return out

    def regressor(self, q, qd, qdd):
        q, qd, qdd = (np.asarray(x, dtype=float) for x in (q, qd, qdd))
        s = np.sign(qd)
        drive = np.zeros((len(q), self.n, 4 * self.n))
        for j in range(self.n):
            drive[:, j, 4 * j:4 * j + 4] = np.stack([qdd[:, j], qd[:, j], s[:, j], s[:, j] ** 2], axis=1)
        return np.concatenate([self.rigid(q, qd, qdd), drive], axis=2)

    def torque(self, q, qd, qdd):
        return self.regressor(q, qd, qdd) @ self.pi


@pytest.fixture(scope="module")
def ur5():
    model = pin.buildModelFromUrdf(str(robot_file("ur_description/urdf/ur5_robot.urdf")))
    # rotor inertia, viscous, Coulomb, Coulomb offset (free sign) per joint
    drive = [[0.4, 3.0, 4.0, 0.5], [0.4, 3.0, 4.0, -0.4], [0.2, 1.5, 2.0, 0.3],
             [0.05, 0.4, 0.6, -0.1], [0.05, 0.4, 0.6, 0.1], [0.05, 0.4, 0.6, -0.05]]
    return Arm(model, drive)


@pytest.fixture(scope="module")
def base(ur5):
    """Base columns from the regressor stacked at random states (Gautier 1991)."""
    rng = np.random.default_rng(1)
    M = 100
    q = rng.uniform(-np.pi, np.pi, (M, ur5.n))
    W = ur5.regressor(q, rng.normal(size=(M, ur5.n)), rng.normal(size=(M, ur5.n))).reshape(M * ur5.n, -1)
    return base_columns(W)


def excitation(n, seed, *, duration=10.0, dt=0.02, frequency=0.1):
    """A random 5-harmonic Fourier trajectory (Swevers 1997), |qd| <= 2 rad/s, one base period."""
    rng = np.random.default_rng(seed)
    a, b = random_fourier_coefficients(n, rng, harmonics=5, qd_max=2.0)
    t = np.arange(0.0, duration, dt)
    return (t, *fourier_trajectory(t, a, b, rng.uniform(-1.0, 1.0, n), frequency=frequency))


def base_regressor(arm, base):
    return lambda q, qd, qdd: arm.regressor(q, qd, qdd)[:, :, base.independent]


def measured(arm, seed, *, noise=0.0, dt=0.02):
    """Samples on an excitation trajectory, torques with Gaussian noise of `noise` times each joint's
    RMS torque (a (n,) array gives a per-joint factor)."""
    t, q, qd, qdd = excitation(arm.n, seed, dt=dt)
    tau = arm.torque(q, qd, qdd)
    rng = np.random.default_rng(seed + 1000)
    sigma = np.broadcast_to(noise, (arm.n,)) * np.sqrt(np.mean(tau**2, axis=0))
    return Samples(q=q, qd=qd, qdd=qdd, tau=tau + rng.normal(size=tau.shape) * sigma, t=t), sigma


def held_out_error(arm, base, fit, seed=99):
    """Per-joint RMS error of the predicted torques on another trajectory, and the largest joint's RMS torque."""
    _, q, qd, qdd = excitation(arm.n, seed)
    tau = arm.torque(q, qd, qdd)
    predicted = fit.predict(arm.regressor(q, qd, qdd)[:, :, base.independent])
    return np.sqrt(np.mean((predicted - tau) ** 2, axis=0)), float(np.max(np.sqrt(np.mean(tau**2, axis=0))))


# --------------------------------------------------------------------------------------------------
# the regressor, the base columns, the excitation


def test_regressor_reproduces_pinocchio_inverse_dynamics(ur5):
    """The oracle itself: Y pi is Pinocchio's RNEA (armature = rotor inertia) plus the friction."""
    rng = np.random.default_rng(0)
    q, qd, qdd = (rng.normal(size=(5, ur5.n)) for _ in range(3))
    model = ur5.model.copy()
    drive = ur5.pi[60:].reshape(ur5.n, 4)
    model.armature[:] = drive[:, 0]
    data = model.createData()
    for k in range(5):
        s = np.sign(qd[k])
        expected = pin.rnea(model, data, q[k], qd[k], qdd[k]) + drive[:, 1] * qd[k] + drive[:, 2] * s + drive[:, 3] * s**2
        assert np.allclose(ur5.torque(q[k:k + 1], qd[k:k + 1], qdd[k:k + 1])[0], expected, rtol=0, atol=1e-12)


def test_base_columns_of_the_ur5(ur5, base):
    """36 rigid-body base parameters (the reference's range for 6-joint arms is 36-43), plus the
    drive: 24 drive columns, of which Ia1 joins ZZ1's group and Ia2 joins YY2's (their axes are the
    link's own), leaving 22 on their own. The dependence is structural: it holds at fresh states."""
    assert len(base.independent) == 58
    assert len(base.independent) + len(base.dependent) == 84
    rng = np.random.default_rng(7)
    q, qd, qdd = rng.uniform(-3, 3, (50, 6)), rng.normal(size=(50, 6)), rng.normal(size=(50, 6))
    assert len(base_columns(ur5.rigid(q, qd, qdd).reshape(300, -1)).independent) == 36
    W = ur5.regressor(rng.uniform(-3, 3, (20, 6)), rng.normal(size=(20, 6)), rng.normal(size=(20, 6))).reshape(120, -1)
    assert np.max(np.abs(W[:, base.dependent] - W[:, base.independent] @ base.K)) < 1e-10 * np.max(np.abs(W))
    names = base.names(ur5.names)
    assert len(names) == 58 and any("Ia1" in name for name in names)


def planar_two_link(gravity):
    """Two revolute joints about z, links 0.5 m along x, random valid inertias."""
    model = pin.Model()
    rng = np.random.default_rng(3)
    parent = 0
    for i in range(2):
        placement = pin.SE3(np.eye(3), np.array([0.5 * i, 0.0, 0.0]))
        parent = model.addJoint(parent, pin.JointModelRZ(), placement, f"j{i + 1}")
        A = rng.normal(size=(3, 3))
        inertia = pin.Inertia(float(rng.uniform(1, 3)), rng.uniform(-0.2, 0.2, 3), A @ A.T * 0.01 + 0.01 * np.eye(3))
        model.appendBodyToJoint(parent, inertia, pin.SE3.Identity())
    model.gravity.linear = np.asarray(gravity, dtype=float)
    return model


@pytest.mark.parametrize("gravity, count", [((0.0, -9.81, 0.0), 6), ((0.0, 0.0, -9.81), 4)])
def test_base_columns_of_the_planar_two_link_arm(gravity, count):
    """The reference's counts: 6 base parameters with gravity in the plane, 4 along the joint axes."""
    model = planar_two_link(gravity)
    arm = Arm(model, np.zeros(8))
    rng = np.random.default_rng(4)
    M = 40
    W = arm.rigid(rng.uniform(-3, 3, (M, 2)), rng.normal(size=(M, 2)), rng.normal(size=(M, 2))).reshape(2 * M, -1)
    bc = base_columns(W)
    assert len(bc.independent) == count
    assert np.allclose(W[:, bc.dependent], W[:, bc.independent] @ bc.K, rtol=0, atol=1e-10 * np.abs(W).max())


def test_base_columns_drop_zero_columns_and_accept_a_tolerance():
    rng = np.random.default_rng(0)
    A = rng.normal(size=(30, 3))
    W = np.column_stack([A[:, 0], np.zeros(30), A[:, 1], A[:, 0] - 2 * A[:, 1], A[:, 2] * 1e-9])
    bc = base_columns(W)
    # pivoting takes the largest column first (column 3), then one of 0 and 2: three independent
    assert len(bc.independent) == 3 and 4 in bc.independent and 1 in bc.dependent
    assert np.allclose(W[:, bc.dependent], W[:, bc.independent] @ bc.K, atol=1e-12)
    assert np.allclose(bc.K[:, list(bc.dependent).index(1)], 0.0)  # the zero column depends on nothing
    pi = rng.normal(size=5)
    assert np.allclose(W @ pi, W[:, bc.independent] @ bc.beta(pi))
    coarse = base_columns(W, tol=1e-6)  # the 1e-9 column now counts as noise
    assert len(coarse.independent) == 2 and 4 in coarse.dependent
    with pytest.raises(ModelError, match="W is zero"):
        base_columns(np.zeros((4, 2)))


def test_fourier_trajectory_is_consistent_and_periodic():
    rng = np.random.default_rng(5)
    a, b = random_fourier_coefficients(3, rng, qd_max=0.8)
    assert np.allclose(np.abs(a).sum(1) + np.abs(b).sum(1), 0.8)
    t = np.linspace(0.0, 10.0, 20001)
    q, qd, qdd = fourier_trajectory(t, a, b, np.zeros(3), frequency=0.1)
    h = t[1] - t[0]
    assert np.allclose(np.gradient(q, h, axis=0)[1:-1], qd[1:-1], atol=1e-6)
    assert np.allclose(np.gradient(qd, h, axis=0)[1:-1], qdd[1:-1], atol=1e-5)
    assert np.allclose(q[0], q[-1], atol=1e-12) and np.allclose(qd[0], qd[-1], atol=1e-12)  # one period
    assert np.max(np.abs(qd)) <= 0.8 + 1e-12


# --------------------------------------------------------------------------------------------------
# least squares


def test_noise_free_data_recover_the_base_parameters(ur5, base):
    samples, _ = measured(ur5, seed=11)
    names = [ur5.names[i] for i in base.independent]
    fit = identify(base_regressor(ur5, base), samples, names=names)
    beta = base.beta(ur5.pi)
    error = np.linalg.norm(fit.estimates - beta) / np.linalg.norm(beta)
    assert error < 1e-8, error
    assert np.max(np.abs(fit.estimates - beta) / np.maximum(np.abs(beta), 1e-3)) < 1e-7
    assert fit.method == "ols" and fit.samples == 500
    # an exciting trajectory: the condition number of the stacked base regressor stays moderate
    assert 10 < fit.condition_number < 2000, fit.condition_number
    assert np.max(fit.residual_rms) < 1e-10


def test_one_percent_noise_predicts_held_out_torques_within_two_percent(ur5, base):
    samples, sigma = measured(ur5, seed=12, noise=0.01)
    fit = identify(base_regressor(ur5, base), samples, names=[ur5.names[i] for i in base.independent])
    error, scale = held_out_error(ur5, base, fit)
    assert np.max(error) < 0.02 * scale, (error, scale)
    # the per-joint noise estimate (each joint's equations fitted alone) finds the noise
    assert np.allclose(fit.joint_sigma, sigma, rtol=0.15), (fit.joint_sigma, sigma)
    # and the standard deviations cover the actual errors
    z = (fit.estimates - base.beta(ur5.pi)) / fit.std
    assert np.sqrt(np.mean(z**2)) < 2.0


def test_weighted_least_squares_estimates_per_joint_noise(ur5, base):
    """Noise 5 % on joints 1-3, 0.5 % on the wrist: WLS finds the per-joint sigmas and weights by them."""
    factors = np.array([0.05, 0.05, 0.05, 0.005, 0.005, 0.005])
    samples, sigma = measured(ur5, seed=13, noise=factors)
    names = [ur5.names[i] for i in base.independent]
    ols = identify(base_regressor(ur5, base), samples, names=names)
    wls = identify(base_regressor(ur5, base), samples, names=names, method="wls")
    assert wls.method == "wls"
    assert np.allclose(wls.joint_sigma, sigma, rtol=0.15), (wls.joint_sigma, sigma)
    assert wls.condition_number != ols.condition_number
    beta = base.beta(ur5.pi)
    err_ols = np.linalg.norm((ols.estimates - beta) / ols.std)
    err_wls = np.linalg.norm((wls.estimates - beta) / wls.std)
    assert err_wls < 2.0 * math.sqrt(len(beta)) and err_ols < 2.0 * math.sqrt(len(beta))
    wrist = slice(3, 6)  # the wrist's torques are far better predicted once weighted
    e_ols, _ = held_out_error(ur5, base, ols)
    e_wls, scale = held_out_error(ur5, base, wls)
    assert np.max(e_wls) < 0.02 * scale
    assert np.all(e_wls[wrist] < e_ols[wrist])
    assert "weighted least squares" in wls.summary() and "noise std per joint" in wls.summary()


def test_least_squares_refuses_rank_deficient_and_mismatched_input(ur5):
    samples, _ = measured(ur5, seed=14)
    W, y = stack(ur5.regressor, samples)
    with pytest.raises(ModelError, match="rank 58 < 84"):
        least_squares(W, y, dof=6)
    with pytest.raises(ModelError, match="3 names for 84"):
        least_squares(W, y, dof=6, names=["a", "b", "c"])
    with pytest.raises(ModelError, match="not more than"):
        least_squares(W[:60], y[:60], dof=6)
    with pytest.raises(ModelError, match="dof"):
        least_squares(W, y, dof=7)
    with pytest.raises(ModelError, match="unknown method"):
        identify(ur5.regressor, samples, names=ur5.names, method="ml")
    with pytest.raises(ModelError, match=r"returned shape \(500, 6, 3\) for 500 samples of 7 joints"):
        stack(lambda q, qd, qdd: np.zeros((len(q), 6, 3)), Samples(*(np.zeros((500, 7)),) * 4))


def test_fit_json_and_summary():
    rng = np.random.default_rng(2)
    W = rng.normal(size=(60, 3))
    y = W @ [1.0, -2.0, 0.0] + 0.01 * rng.normal(size=60)
    y[::2] += 0.05 * rng.normal(size=30)
    fit = least_squares(W, y, dof=2, names=["zeta", "alpha", "mid"], weights="joint")
    text = fit.to_json()
    assert text == fit.to_json()
    data = json.loads(text)
    assert list(data) == sorted(data) == ["condition_number", "method", "parameters", "residual_rms", "samples"]
    assert [p["name"] for p in data["parameters"]] == ["zeta", "alpha", "mid"]
    assert all(list(p) == ["name", "relative_std", "std", "value"] for p in data["parameters"])
    assert data["samples"] == 30 and data["method"] == "wls" and len(data["residual_rms"]) == 2
    assert data["parameters"][1]["value"] == float(fit.estimates[1])  # repr round-trips exactly
    assert data["parameters"][0]["relative_std"] == pytest.approx(100 * fit.std[0] / abs(fit.estimates[0]))
    summary = fit.summary()
    assert summary.splitlines()[0].split() == ["parameter", "value", "std", "%std"]
    assert "alpha" in summary and "condition number" in summary and "residual RMS per joint" in summary


# --------------------------------------------------------------------------------------------------
# CSV input


def write_csv(path, header, rows):
    with open(path, "w", encoding="utf-8", newline="") as f:
        f.write(",".join(header) + "\n")
        f.writelines(",".join(repr(float(x)) if not isinstance(x, str) else x for x in row) + "\n" for row in rows)
    return path


def full_header(n, t=True):
    return (["t"] if t else []) + [f"{p}{j}" for p in ("q", "qd", "qdd", "tau") for j in range(1, n + 1)]


def test_full_csv_round_trip(ur5, tmp_path):
    samples, _ = measured(ur5, seed=15, noise=0.01)
    data = np.column_stack([samples.t, samples.q, samples.qd, samples.qdd, samples.tau])
    header = full_header(6)
    order = np.random.default_rng(0).permutation(len(header))  # columns in any order
    path = write_csv(tmp_path / "run.csv", [f" {header[k]} " for k in order], data[:, order])
    read = read_samples(path, 6, parameters=58)
    for name in ("t", "q", "qd", "qdd", "tau"):
        assert np.array_equal(getattr(read, name), getattr(samples, name))
    no_t = write_csv(tmp_path / "no_t.csv", full_header(6, t=False), data[:, 1:])
    assert read_samples(no_t, 6).t is None
    for separator in (";", "\t"):  # a spreadsheet's export where the comma is the decimal mark
        other = tmp_path / "other.csv"
        other.write_text(path.read_text().replace(",", separator))
        assert np.array_equal(read_samples(other, 6).tau, samples.tau)


def bad_cases():
    """(file name, header, rows, message fragment) for dof = 2."""
    good = [[0.01 * k, 0.1, 0.2, 0.0, 0.0, 0.0, 0.0, 1.0, 2.0] for k in range(12)]
    h = full_header(2)

    def with_cell(r, c, value):
        rows = [list(row) for row in good]
        rows[r][c] = value
        return rows

    return [
        ("noheader.csv", [repr(x) for x in good[0]], good, "no header"),
        ("unknown.csv", h + ["q3", "speed"], [row + [0.0, 0.0] for row in good], "unknown column(s) q3, speed"),
        ("duplicate.csv", h + ["tau2"], [row + [0.0] for row in good], "duplicate column(s) tau2"),
        ("missing.csv", [c for c in h if c not in ("qdd2", "tau1")], [row[:6] + row[8:] for row in good], "missing column(s) qdd2, tau1"),
        ("missing_t.csv", ["q1", "q2", "tau1", "tau2"], [row[1:3] + row[7:] for row in good], "missing column(s) t"),
        ("text.csv", h, with_cell(3, 2, "0.5rad"), "line 5, column q2: '0.5rad' is not a number"),
        ("expression.csv", h, with_cell(2, 1, "__import__('os')"), "line 4, column q1"),
        ("underscore.csv", h, with_cell(2, 1, "1_000"), "is not a number"),
        ("empty_cell.csv", h, with_cell(6, 8, ""), "line 8, column tau2: empty cell"),
        ("nan.csv", h, with_cell(4, 3, "nan"), "line 6, column qd1: NaN"),
        ("inf.csv", h, with_cell(5, 4, "-inf"), "line 7, column qd2: infinite"),
        ("overflow.csv", h, with_cell(5, 4, "1e999"), "line 7, column qd2"),
        ("short_row.csv", h, good[:5] + [good[5][:4]] + good[6:], "line 7: 4 cells, the header has 9"),
        ("few.csv", h, good[:MIN_SAMPLES - 1], f"only {MIN_SAMPLES - 1} data row(s)"),
        ("time.csv", h, with_cell(7, 0, 0.05), "line 9: t = 0.05 does not increase"),
    ]


@pytest.mark.parametrize("name, header, rows, fragment", bad_cases(), ids=[case[0] for case in bad_cases()])
def test_bad_csv_raises_model_error_naming_the_file(tmp_path, name, header, rows, fragment):
    path = write_csv(tmp_path / name, header, rows)
    with pytest.raises(ModelError) as info:
        read_samples(path, 2)
    message = str(info.value)
    assert name in message and fragment in message, message


def test_bad_files_and_sizes(tmp_path):
    cases = {
        "absent.csv": "no such file",
        "empty.csv": "is empty",
        "folder.csv": "is a folder",
        "latin1.csv": "not UTF-8",
    }
    (tmp_path / "empty.csv").write_text("\n\n", encoding="utf-8")
    (tmp_path / "folder.csv").mkdir()
    (tmp_path / "latin1.csv").write_bytes("q1,qd1,qdd1,tau1\n0,0,0,\xe9\n".encode("latin-1"))
    for name, fragment in cases.items():
        with pytest.raises(ModelError, match=fragment) as info:
            read_samples(tmp_path / name, 1)
        assert name in str(info.value)
    rows = [[0.01 * k, 0.0, 0.0, 0.0, 1.0] for k in range(20)]
    small = write_csv(tmp_path / "small.csv", full_header(1), rows)
    with pytest.raises(ModelError, match="20 rows x 1 joints = 20 equations, not more than the 20 parameters") as info:
        read_samples(small, 1, parameters=20)
    assert "small.csv" in str(info.value)
    assert read_samples(small, 1, parameters=19).count == 20
    uneven = write_csv(tmp_path / "uneven.csv", ["t", "q1", "tau1"], [[0.01 * k + (0.003 if k == 9 else 0.0), 0.0, 0.0] for k in range(40)])
    with pytest.raises(ModelError, match="uneven.csv: t is not uniformly sampled"):
        read_samples(uneven, 1)
    short = write_csv(tmp_path / "short.csv", ["t", "q1", "tau1"], [[0.01 * k, 0.0, 0.0] for k in range(12)])
    with pytest.raises(ModelError, match="short.csv: 12 rows are too few to estimate qd, qdd"):
        read_samples(short, 1)


def test_derivatives_estimated_from_positions(ur5, base, tmp_path):
    """t, q, tau only at 100 Hz, q with 1e-5 rad noise (a 19-bit encoder) and 1 % torque noise: the
    zero-phase filter's qd, qdd are accurate, and identification from them still predicts held-out
    torques within a few percent of the largest joint's RMS torque."""
    t, q, qd, qdd = excitation(6, seed=16, dt=0.01)
    tau = ur5.torque(q, qd, qdd)
    rng = np.random.default_rng(3)
    tau_noisy = tau + 0.01 * np.sqrt(np.mean(tau**2, axis=0)) * rng.normal(size=tau.shape)
    q_noisy = q + 1e-5 * rng.normal(size=q.shape)
    header = ["t"] + [f"q{j}" for j in range(1, 7)] + [f"tau{j}" for j in range(1, 7)]
    path = write_csv(tmp_path / "positions.csv", header, np.column_stack([t, q_noisy, tau_noisy]))
    samples = read_samples(path, 6, parameters=58)
    assert samples.count == len(t) and np.array_equal(samples.t, t)

    def relative(est, true):
        return float(np.max(np.sqrt(np.mean((est - true) ** 2, axis=0)) / np.sqrt(np.mean(true**2, axis=0))))

    assert relative(samples.qd, qd) < 2e-3
    assert relative(samples.qdd, qdd) < 2e-2
    assert relative(samples.q, q) < 1e-4
    fit = identify(base_regressor(ur5, base), samples, names=[ur5.names[i] for i in base.independent])
    error, scale = held_out_error(ur5, base, fit)
    assert np.max(error) < 0.03 * scale, (error, scale)


def test_estimate_derivatives_of_a_polynomial_is_exact():
    """Degree-4 polynomials pass the Savitzky-Golay fits unchanged, edges included."""
    t = np.linspace(0.0, 2.0, 201)
    q = np.column_stack([1 + t - 0.5 * t**2 + 0.1 * t**4, np.sin(0.0) + t**3])
    qs, qd, qdd = estimate_derivatives(t, q, cutoff=5.0)
    assert np.allclose(qs, q, atol=1e-11)
    assert np.allclose(qd, np.column_stack([1 - t + 0.4 * t**3, 3 * t**2]), atol=1e-9)
    assert np.allclose(qdd, np.column_stack([-1 + 1.2 * t**2, 6 * t]), atol=1e-7)
    with pytest.raises(ModelError, match="cutoff must lie"):
        estimate_derivatives(t, q, cutoff=60.0)


# --------------------------------------------------------------------------------------------------
# physically consistent estimation


def perturbed_prior(ur5, seed):
    """A CAD-like prior: the true parameters, each off by up to 20 %."""
    rng = np.random.default_rng(seed)
    return ur5.pi * rng.uniform(0.8, 1.2, ur5.pi.shape)


def test_physical_fit_on_noise_free_data(ur5, base):
    samples, _ = measured(ur5, seed=17)
    fit = physical_fit(ur5.regressor, samples, links=6, drive_columns=ur5.drive_columns, prior=perturbed_prior(ur5, 1))
    assert fit.names == tuple(ur5.names) and fit.status == "Solve_Succeeded"
    assert np.all(fit.masses > 0)
    assert np.all(fit.min_eigenvalues > 0)
    assert all(np.all(np.linalg.eigvalsh(pseudo_inertia(fit.parameters[10 * k:10 * k + 10])) > 0) for k in range(6))
    drive = fit.parameters[60:].reshape(6, 4)
    assert np.all(drive[:, :3] >= 0)
    # the LS torques are exact here; the physical ones are within 1e-6 of the torque scale
    scale = float(np.max(np.sqrt(np.mean(samples.tau**2, axis=0))))
    assert np.max(fit.ls_residual_rms) < 1e-10 * scale
    assert np.max(fit.residual_rms) < 1e-6 * scale, fit.residual_rms
    assert np.max(fit.prediction_gap_rms) < 1e-6 * scale
    beta = base.beta(ur5.pi)
    assert np.linalg.norm(base.beta(fit.parameters) - beta) / np.linalg.norm(beta) < 1e-5
    assert json.loads(fit.to_json())["status"] == "Solve_Succeeded"
    again = physical_fit(ur5.regressor, samples, links=6, drive_columns=ur5.drive_columns, prior=perturbed_prior(ur5, 1))
    assert again.to_json() == fit.to_json()  # deterministic
    assert "RMS of physical - LS torque" in fit.summary()


def test_physical_fit_from_a_noisy_base_fit(ur5, base):
    """With 1 % noise, started from the OLS base estimate mapped to standard parameters: physical,
    and its torques nearly as close to the data as least squares' (which is the optimum)."""
    samples, _ = measured(ur5, seed=18, noise=0.01)
    ols = identify(base_regressor(ur5, base), samples, names=[ur5.names[i] for i in base.independent])
    fit = physical_fit(ur5.regressor, samples, links=6, drive_columns=ur5.drive_columns, base_fit=ols, base=base,
                       prior=perturbed_prior(ur5, 2))
    assert np.all(fit.masses > 0) and np.all(fit.min_eigenvalues > 0)
    assert np.allclose(fit.ls_residual_rms, ols.residual_rms, rtol=1e-9)
    # LS minimizes the total squared residual (not each joint's): the physical total is at least it
    total, total_ls = np.sum(fit.residual_rms**2), np.sum(fit.ls_residual_rms**2)
    assert total_ls * (1 - 1e-9) <= total <= total_ls * 1.01, (total, total_ls)
    scale = float(np.max(np.sqrt(np.mean(samples.tau**2, axis=0))))
    assert np.max(fit.prediction_gap_rms) < 0.01 * scale
    drive = fit.parameters[60:].reshape(6, 4)
    assert np.all(drive[:, :3] >= 0)
    # viscous and Coulomb friction of the three big joints are identifiable on their own
    assert np.allclose(drive[:3, 1:3], ur5.pi[60:].reshape(6, 4)[:3, 1:3], rtol=0.1)


def test_physical_fit_input_errors(ur5):
    samples, _ = measured(ur5, seed=19)
    with pytest.raises(ModelError, match="84 columns, 6 links and 0 drive columns make 60"):
        physical_fit(ur5.regressor, samples, links=6)
    with pytest.raises(ModelError, match="unknown kind 'stiction'"):
        physical_fit(ur5.regressor, samples, links=6, drive_columns=[("x", "stiction")])
    with pytest.raises(ModelError, match="base_fit needs base"):
        physical_fit(ur5.regressor, samples, links=6, drive_columns=ur5.drive_columns,
                     base_fit=least_squares(np.eye(3).repeat(2, 0), np.ones(6), dof=1))


def test_standard_names():
    assert standard_names(1) == [f"{p}1" for p in STANDARD_PARAMETERS]
    assert standard_names(1)[:3] == ["XX1", "XY1", "XZ1"]
    assert standard_names(["base", "arm"], {"fv1": "viscous"})[-2:] == ["M_arm", "fv1"]
