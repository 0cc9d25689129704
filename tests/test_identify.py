"""`symdyn identify` and `symdyn.identify` on the bundled PUMA 560: noise-free samples from the
generated inverse dynamics give back the module's BASE_VALUES; bad input is refused in one line
with status 2 and nothing written. (The numerics themselves: tests/test_identification.py.)"""

from __future__ import annotations

import json

import numpy as np
import pytest
from cli_helpers import run_symdyn, snapshot

import symdyn
from symdyn.commands import cli
from symdyn.identification.physical import STANDARD_PARAMETERS
from symdyn.identification.samples import Samples
from symdyn.identification.excitation import fourier_trajectory, random_fourier_coefficients

PARAMETERS_PER_JOINT = len(STANDARD_PARAMETERS) + 4  # and Ia, Fv, Fc, Fo
COLUMNS = ["t", *(f"{p}{j}" for p in ("q", "qd", "qdd", "tau") for j in range(1, 7))]  # of the PUMA's CSV


@pytest.fixture(scope="module")
def puma():
    dynamics = symdyn.derive(symdyn.load("puma560"))
    return dynamics, dynamics.numpy()


def excitation(n, seed=0, samples=300):
    rng = np.random.default_rng(seed)
    a, b = random_fourier_coefficients(n, rng, qd_max=1.5)
    t = np.linspace(0.0, 10.0, samples, endpoint=False)
    return (t, *fourier_trajectory(t, a, b, rng.uniform(-1, 1, n), frequency=0.1))


@pytest.fixture(scope="module")
def noise_free(puma):
    _, module = puma
    t, q, qd, qdd = excitation(module.DOF)
    return Samples(q=q, qd=qd, qdd=qdd, tau=module.inverse_dynamics(q, qd, qdd), t=t)


def write_csv(path, samples: Samples, order=None):
    """The samples as a CSV, written here (not by symdyn), columns in `order` (names)."""
    columns = {} if samples.t is None else {"t": samples.t}
    for prefix, name in (("q", "q"), ("qd", "qd"), ("qdd", "qdd"), ("tau", "tau"), ("f", "f_tip")):
        value = getattr(samples, name)
        if value is not None:
            columns.update({f"{prefix}{j + 1}": value[:, j] for j in range(value.shape[1])})
    names = list(order or columns)
    with open(path, "w", encoding="utf-8") as f:
        f.write(",".join(names) + "\n")
        f.writelines(",".join(repr(float(columns[c][k])) for c in names) + "\n" for k in range(samples.count))
    return path


def relative_error(estimates, values) -> float:
    return float(np.max(np.abs(np.asarray(estimates) - values)) / np.max(np.abs(values)))


@pytest.mark.slow
def test_noise_free_csv_recovers_the_base_values(puma, noise_free, tmp_path):
    _, module = puma
    order = list(np.random.default_rng(1).permutation(COLUMNS))  # the columns in any order
    write_csv(tmp_path / "samples.csv", noise_free, order)
    result = run_symdyn("identify", "puma560", "--data", "samples.csv", "--out", "fit", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert "Traceback" not in result.stderr
    data = json.loads((tmp_path / "fit" / "identified.json").read_text(encoding="utf-8"))
    assert [p["name"] for p in data["parameters"]] == list(module.BASE_PARAMETERS)
    assert all({"name", "value", "std"} <= set(p) for p in data["parameters"])
    estimates = np.array([p["value"] for p in data["parameters"]])
    assert relative_error(estimates, module.BASE_VALUES) < 1e-8
    assert np.allclose([p["model"] for p in data["parameters"]], module.BASE_VALUES, rtol=1e-12, atol=0)
    assert data["parameters"][0]["expression"].startswith("Ia1 + YY2")  # ZZ1R
    assert data["method"] == "ols" and data["samples"] == 300 and data["robot"] == "puma560"
    assert len(data["residual_rms"]) == 6 and max(data["residual_rms"]) < 1e-9
    assert 1 < data["condition_number"] < 1e5
    out = result.stdout
    assert "58 base parameters, 300 samples from samples.csv" in out and "condition number" in out
    assert out.strip().splitlines()[-1].startswith("wrote ")

    # again into the same folder (recognized as symdyn's), weighted, with the physical fit
    assert cli.main(["identify", "puma560", "--data", str(tmp_path / "samples.csv"), "--out", str(tmp_path / "fit"),
                     "--method", "wls", "--physical", "--quiet"]) == 0
    again = json.loads((tmp_path / "fit" / "identified.json").read_text(encoding="utf-8"))
    assert again["method"] == "wls"
    assert relative_error([p["value"] for p in again["parameters"]], module.BASE_VALUES) < 1e-8
    physical = again["physical"]
    assert [p["name"] for p in physical["parameters"]] == list(module.STANDARD_PARAMETERS)
    assert all(m > 0 for m in physical["masses"]) and all(e > 0 for e in physical["min_eigenvalues"])
    assert physical["shift"]["relative"] < 1e-3  # exact data: physical parameters exist that fit them
    assert {p.name for p in (tmp_path / "fit").iterdir()} <= {"identified.json", "identification.png", "identification.svg"}


@pytest.mark.slow
def test_python_call_returns_the_fit(puma, noise_free):
    dynamics, module = puma
    fit = symdyn.identify(dynamics, noise_free)
    assert fit.names == tuple(module.BASE_PARAMETERS) and fit.physical is None
    assert relative_error(fit.estimates, module.BASE_VALUES) < 1e-8
    # the inertial parameters may be symbols: they are what is identified
    symbolic = symdyn.identify(symdyn.load("puma560").with_symbolic_inertia(), noise_free, method="wls")
    assert symbolic.names == fit.names
    assert relative_error(symbolic.estimates, module.BASE_VALUES) < 1e-8
    with pytest.raises(symdyn.ModelError, match="unknown method 'ml'"):
        symdyn.identify(dynamics, noise_free, method="ml")
    with pytest.raises(symdyn.ModelError, match="3 joints, the robot 'puma560' has 6"):
        symdyn.identify(dynamics, Samples(*(np.zeros((20, 3)),) * 4))


def good_rows(n, count=20):
    t, q, qd, qdd = excitation(n, samples=count)
    return Samples(q=q, qd=qd, qdd=qdd, tau=np.ones_like(q), t=t)


def bad_inputs(tmp_path):
    """(arguments, fragment of the one-line message) per bad input, files in tmp_path."""
    good = good_rows(6)
    write_csv(tmp_path / "text.csv", good)
    lines = (tmp_path / "text.csv").read_text().splitlines()
    lines[3] = lines[3].replace(lines[3].split(",")[2], "0.5rad", 1)
    (tmp_path / "text.csv").write_text("\n".join(lines) + "\n")
    write_csv(tmp_path / "columns.csv", good, [c for c in COLUMNS if c != "tau6"])
    nan = good_rows(6)
    nan.tau[4, 2] = 0.0
    write_csv(tmp_path / "nan.csv", nan)
    (tmp_path / "nan.csv").write_text((tmp_path / "nan.csv").read_text().replace(",0.0,", ",nan,", 1))
    write_csv(tmp_path / "few.csv", good_rows(6, count=5))
    write_csv(tmp_path / "planar.csv", good_rows(2))
    (tmp_path / "empty.csv").write_text("")
    return [
        (["--data", "absent.csv"], "absent.csv: no such file"),
        (["--data", "empty.csv"], "empty.csv: is empty"),
        (["--data", "text.csv"], "text.csv: line 4, column q2: '0.5rad' is not a number"),
        (["--data", "columns.csv"], "columns.csv: missing column(s) tau6"),
        (["--data", "nan.csv"], "nan.csv: line "),
        (["--data", "few.csv"], "few.csv: only 5 data row(s)"),
        (["planar2r", "--data", "planar.csv"], "identification needs numeric geometry and gravity, and the regressor depends on the symbol(s) l1, g:"),
        (["--data", "few.csv", "--method", "ml"], "argument --method: invalid choice: 'ml'"),
        ([], "symdyn identify: --data CSV is required"),
        (["--data", "few.csv", "--cutoff", "-1"], "argument --cutoff: expected a positive number"),
    ]


def test_bad_input_one_line_status_2_nothing_written(tmp_path, monkeypatch, capsys):
    cases = bad_inputs(tmp_path)
    monkeypatch.chdir(tmp_path)
    before = snapshot(tmp_path)
    for args, fragment in cases:
        command = ["identify", *(args if args[:1] == ["planar2r"] else ["puma560", *args])]
        status = cli.main(command)
        captured = capsys.readouterr()
        assert status == 2, (command, captured.err)
        assert captured.out == "" and captured.err.count("\n") == 1, (command, captured.err)
        assert fragment in captured.err, (command, captured.err)
        assert "Traceback" not in captured.err
        assert snapshot(tmp_path) == before, command  # no output folder, no temporary one


def test_a_folder_that_is_not_symdyns_is_not_replaced(tmp_path, monkeypatch, capsys):
    write_csv(tmp_path / "s.csv", good_rows(6))
    (tmp_path / "mine").mkdir()
    (tmp_path / "mine" / "notes.txt").write_text("keep")
    monkeypatch.chdir(tmp_path)
    assert cli.main(["identify", "puma560", "--data", "s.csv", "--out", "mine"]) == 2
    assert "mine: exists and is not a symdyn output folder" in capsys.readouterr().err
    assert (tmp_path / "mine" / "notes.txt").read_text() == "keep"


def test_standard_parameter_layout_matches_the_module(puma):
    """The physical fit reorders the regressor's columns (14 per joint) for `physical_fit` (10 per
    link, then the drives): the layout it assumes is the module's."""
    _, module = puma
    names = module.STANDARD_PARAMETERS
    assert len(names) == PARAMETERS_PER_JOINT * module.DOF
    assert names[:PARAMETERS_PER_JOINT] == ("XX1", "XY1", "XZ1", "YY1", "YZ1", "ZZ1", "MX1", "MY1", "MZ1", "m1",
                                           "Ia1", "Fv1", "Fc1", "Fo1")


def test_positions_only_with_a_cutoff(puma, tmp_path):
    """t, q, tau only: qd and qdd from the zero-phase filter, its cutoff passed through."""
    dynamics, module = puma
    t, q, qd, qdd = excitation(module.DOF, seed=3, samples=1000)
    samples = Samples(q=q, qd=qd, qdd=qdd, tau=module.inverse_dynamics(q, qd, qdd), t=t)
    path = write_csv(tmp_path / "positions.csv", samples, ["t", *(f"q{j}" for j in range(1, 7)), *(f"tau{j}" for j in range(1, 7))])
    fit = symdyn.identify(dynamics, path, cutoff=5.0)
    scale = np.sqrt(np.mean(samples.tau**2, axis=0)).max()
    assert np.max(fit.residual_rms) < 1e-3 * scale, fit.residual_rms
    with pytest.raises(symdyn.ModelError, match="positions.csv: cutoff must lie between 0 and half the sampling rate"):
        symdyn.identify(dynamics, path, cutoff=80.0)


# -- a floating base, and measured tip wrenches ------------------------------------------------------
FEET = ("l_shin", "r_shin")  # the biped's tips, in f_tip order


def pinocchio_samples(model, tips, count: int, seed: int) -> Samples:
    """Samples of Pinocchio's rnea on a free-flyer `model` with a random wrench at each tip, a
    (joint id, placement in the joint's frame) pair: Pinocchio's external force on the body is minus
    symdyn's f_tip (the wrench the tip exerts), moved to the joint by the placement. Random unit
    quaternions, joints in (-1.5, 1.5)."""
    pin = pytest.importorskip("pinocchio")
    data = model.createData()
    rng = np.random.default_rng(seed)
    rows = {name: [] for name in ("q", "qd", "qdd", "tau", "f_tip")}
    for _ in range(count):
        quaternion = rng.normal(size=4)
        q = np.concatenate([rng.uniform(-1, 1, 3), quaternion / np.linalg.norm(quaternion), rng.uniform(-1.5, 1.5, model.nq - 7)])
        v, a, f = rng.normal(size=model.nv), rng.normal(size=model.nv), rng.normal(size=6 * len(tips)) * 5
        fext = pin.StdVec_Force()
        for _ in range(model.njoints):
            fext.append(pin.Force.Zero())
        for k, (joint, placement) in enumerate(tips):
            fext[joint] += placement.act(pin.Force(-f[6 * k:6 * k + 6]))
        for name, value in zip(rows, (q, v, a, pin.rnea(model, data, q, v, a, fext).copy(), f)):
            rows[name].append(value)
    return Samples(**{name: np.array(value) for name, value in rows.items()})


def floating_biped_samples(tmp_path, count=150, seed=3):
    """The test biped on a free-flyer (tests/test_floating.py) and `pinocchio_samples` with a wrench
    at each shin's frame, its joint's (l_shin's first)."""
    pin = pytest.importorskip("pinocchio")
    from test_floating import BIPED, pinocchio_free_flyer

    path = tmp_path / "biped.urdf"
    path.write_text(BIPED)
    model, _ = pinocchio_free_flyer(path)
    tips = [(model.getJointId(knee), pin.SE3.Identity()) for knee in ("l_knee", "r_knee")]  # the shins' joints
    return path, pinocchio_samples(model, tips, count, seed)


def test_a_floating_biped_is_identified_from_pinocchios_torques_and_tip_wrenches(tmp_path):
    """Y_b beta = tau - J^T f on a free-flyer: the model's base values to 1e-9 from Pinocchio's
    rnea with an external force; leaving the wrench out misses them; the physical fit (the base
    body with its ten parameters, no drive) stays on them."""
    import dataclasses

    from symdyn.io import read_urdf
    from symdyn.identification.model import regressors

    path, samples = floating_biped_samples(tmp_path)
    reg = regressors(read_urdf(path, floating=True, all_joints=True, tips=FEET))
    assert (reg.nq, reg.dof, reg.robot.tip_names) == (11, 10, FEET)
    beta = reg.values("base")
    fit = symdyn.identify(reg, samples, physical=True)
    assert relative_error(fit.estimates, beta) < 1e-9
    assert len(fit.residual_rms) == 10 and max(fit.residual_rms) < 1e-9
    assert fit.physical is not None and fit.shift()["relative"] < 1e-4
    assert len(fit.physical.masses) == 5 and all(m > 0 for m in fit.physical.masses)
    without = symdyn.identify(reg, dataclasses.replace(samples, f_tip=None))
    assert relative_error(without.estimates, beta) > 1e-2
    with pytest.raises(symdyn.ModelError, match="f_tip has 24 columns, the robot 'test' has 2 tip"):
        symdyn.identify(reg, dataclasses.replace(samples, f_tip=np.hstack([samples.f_tip] * 2)))
    with pytest.raises(symdyn.ModelError, match="nq 10 and nv 10, the robot 'test' has nq 11 and nv 10"):
        symdyn.identify(reg, dataclasses.replace(samples, q=samples.q[:, 1:]))
    with pytest.raises(symdyn.ModelError, match="tau has 7 columns: give all 10, or the base's 6 alone"):
        symdyn.identify(reg, dataclasses.replace(samples, tau=samples.tau[:, :7]))
    with pytest.raises(symdyn.ModelError, match=r"tau1..tau6 alone \(the base's rows\) need the tips' wrenches f1..f12"):
        symdyn.identify(reg, dataclasses.replace(samples, tau=samples.tau[:, :6], f_tip=None))


def test_the_base_rows_alone_identify_every_base_parameter_but_the_drives(tmp_path):
    """Ayusawa, Venture & Nakamura (2014): a floating base's six equations (the net wrench on the
    base, balanced by the tip wrenches) see every base parameter of the rigid bodies, without joint
    torques. The fit of tau1..tau6 alone gives them back to 1e-9; the 16 drive parameters (rotor,
    friction of the four joints) are left out and named; the physical fit reports the 35."""
    import dataclasses

    from symdyn.io import read_urdf
    from symdyn.identification.model import regressors

    path, samples = floating_biped_samples(tmp_path, count=200)
    reg = regressors(read_urdf(path, floating=True, all_joints=True, tips=FEET))
    base_rows = dataclasses.replace(samples, tau=samples.tau[:, :6])
    fit = symdyn.identify(reg, base_rows, physical=True)
    unseen = [name for name in reg.names if name not in fit.names]
    assert unseen == [f"{p}{j}" for j in range(2, 6) for p in ("Ia", "Fv", "Fc", "Fo")]
    assert len(fit.names) == 51 - 16 and len(fit.residual_rms) == 6
    assert relative_error(fit.estimates, reg.values("base")[list(reg.seen(6))]) < 1e-9
    assert len(fit.physical.base_estimates) == 35 and len(fit.shift()["torque_gap_rms"]) == 6
    assert all(m > 0 for m in fit.physical.masses)


def test_the_command_identifies_a_floating_base_and_refuses_its_bad_files(tmp_path, monkeypatch, capsys):
    """q1..q11 (position, quaternion, joints), qd, qdd, tau1..tau10 and f1..f12 from a CSV; a
    quaternion off the unit sphere, a t, q, tau file (the filter cannot differentiate a quaternion)
    and a partial wrench are one line with status 2 and nothing written."""
    path, samples = floating_biped_samples(tmp_path)
    write_csv(tmp_path / "walk.csv", samples)
    monkeypatch.chdir(tmp_path)
    args = ["identify", "biped.urdf", "--floating", "--all-joints", "--tip", FEET[0], "--tip", FEET[1], "--out", "fit"]
    assert cli.main([*args, "--data", "walk.csv"]) == 0
    out = capsys.readouterr().out
    assert "test: a floating base and 4 joints (nq 11, nv 10), 51 base parameters, 150 samples from walk.csv" in out
    data = json.loads((tmp_path / "fit" / "identified.json").read_text(encoding="utf-8"))
    estimates = np.array([p["value"] for p in data["parameters"]])
    assert relative_error(estimates, [p["model"] for p in data["parameters"]]) < 1e-9
    assert data["dof"] == 10 and len(data["residual_rms"]) == 10

    base_rows = [*(f"{p}{j}" for p, n in (("q", 11), ("qd", 10), ("qdd", 10)) for j in range(1, n + 1)),
                 *(f"tau{j}" for j in range(1, 7)), *(f"f{j}" for j in range(1, 13))]
    write_csv(tmp_path / "base.csv", samples, base_rows)
    assert cli.main([*args, "--data", "base.csv"]) == 0
    assert "the base's six rows alone (no joint torques given) identify 35 of them; not the 16 of the drives: Ia2, Fv2" in capsys.readouterr().out
    data = json.loads((tmp_path / "fit" / "identified.json").read_text(encoding="utf-8"))
    assert len(data["parameters"]) == 35 and len(data["not_identified"]) == 16 and len(data["residual_rms"]) == 6
    assert relative_error([p["value"] for p in data["parameters"]], [p["model"] for p in data["parameters"]]) < 1e-9

    off = samples.q.copy()
    off[7, 3:7] *= 1.01
    write_csv(tmp_path / "off.csv", Samples(q=off, qd=samples.qd, qdd=samples.qdd, tau=samples.tau))
    timed = Samples(q=samples.q, qd=samples.qd, qdd=samples.qdd, tau=samples.tau, t=np.arange(samples.count) * 0.01)
    write_csv(tmp_path / "timed.csv", timed, ["t", *(f"q{j}" for j in range(1, 12)), *(f"tau{j}" for j in range(1, 11))])
    write_csv(tmp_path / "partial.csv", samples, [*(f"{p}{j}" for p, n in (("q", 11), ("qd", 10), ("qdd", 10), ("tau", 10))
                                                  for j in range(1, n + 1)), "f1", "f2", "f3"])
    write_csv(tmp_path / "tau7.csv", samples, [*base_rows, "tau7"])
    before = snapshot(tmp_path)
    for data_file, fragment in [("off.csv", "off.csv: line 9: the base quaternion q4..q7 has norm 1.01, not 1"),
                                ("tau7.csv", "tau7.csv: missing column(s) tau8, tau9, tau10"),
                                ("timed.csv", "timed.csv: missing column(s) qd1, "),
                                ("partial.csv", "partial.csv: missing column(s) f4, f5, f6, f7, f8, f9, f10, f11, f12")]:
        assert cli.main([*args, "--data", data_file]) == 2
        captured = capsys.readouterr()
        assert captured.out == "" and captured.err.count("\n") == 1 and fragment in captured.err, captured.err
        assert snapshot(tmp_path) == before
    assert "qd and qdd cannot be estimated from a quaternion" in (cli.main([*args, "--data", "timed.csv"]), capsys.readouterr().err)[1]



def test_a_wrist_wrench_on_a_fixed_arm_and_a_symbolic_tool_offset():
    """An arm pushing on the world with its tool: the base values from the generated
    inverse_dynamics(q, qd, qdd, f_tip) to 1e-8; the regressor does not see the tool offset, the tip
    wrench does, so with a tool at a symbolic distance d the same samples are refused."""
    import sympy as sp

    from symdyn.identification.model import regressors

    robot = symdyn.load("ur5")
    module = symdyn.derive(robot, ["tau"]).numpy()
    t, q, qd, qdd = excitation(6, samples=60)
    f_tip = np.random.default_rng(5).normal(size=(60, 6)) * 20
    samples = Samples(q=q, qd=qd, qdd=qdd, tau=module.inverse_dynamics(q, qd, qdd, f_tip), t=t, f_tip=f_tip)
    reg = regressors(robot)
    assert relative_error(symdyn.identify(reg, samples).estimates, reg.values("base")) < 1e-8
    d = sp.Symbol("d", real=True)
    offset = robot.replace(tool=sp.Matrix([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, d], [0, 0, 0, 1]]))
    with pytest.raises(symdyn.ModelError, match="the tip_wrench depends on the symbol"):
        symdyn.identify(offset, samples)


@pytest.mark.slow
def test_solo12_from_its_urdf_with_four_feet_wrenches(tmp_path):
    """ODRI's quadruped (the bundled solo12, example-robot-data's file): Pinocchio's rnea with a
    wrench at each foot frame (moved to its joint by the frame placement) gives back all 142 base
    values to 1e-9; the base rows alone the 94 that are not the drives'."""
    import dataclasses

    pin = pytest.importorskip("pinocchio")
    from test_floating import SOLO
    from urdf_paths import robot_file

    from symdyn.identification.model import regressors

    robot = symdyn.load("solo12")
    model = pin.buildModelFromUrdf(str(robot_file(SOLO)), pin.JointModelFreeFlyer())
    feet = [model.frames[model.getFrameId(name)] for name in robot.tip_names]  # FL_FOOT, FR_FOOT, HL_FOOT, HR_FOOT
    samples = pinocchio_samples(model, [(foot.parentJoint, foot.placement) for foot in feet], 120, 0)
    reg = regressors(robot)
    fit = symdyn.identify(reg, samples)
    assert len(fit.names) == 142 and relative_error(fit.estimates, reg.values("base")) < 1e-9
    base_rows = symdyn.identify(reg, dataclasses.replace(samples, tau=samples.tau[:, :6]))
    assert len(base_rows.names) == 94 and len(reg.unseen(base_rows)) == 48
    assert relative_error(base_rows.estimates, reg.values("base")[list(reg.seen(6))]) < 1e-9


def test_the_summary_sets_the_model_beside_the_fit_and_the_figure_shows_the_residuals(tmp_path):
    """A frictionless, rotorless arm identified with --physical from exact torques: the summary
    has the model's value beside each estimate; the rotor inertias and friction, zero in the
    model, end on their bound 0 and are said to be (printed as 0 with a warning, listed in the
    JSON), not shown as fitted values; identification.png and .svg plot measured against
    predicted torque and the residual per joint."""
    dynamics = symdyn.derive(symdyn.load("mr3link"))
    module = dynamics.numpy()
    t, q, qd, qdd = excitation(module.DOF, seed=3, samples=400)
    write_csv(tmp_path / "samples.csv", Samples(q=q, qd=qd, qdd=qdd, tau=module.inverse_dynamics(q, qd, qdd), t=t))
    result = run_symdyn("identify", "mr3link", "--data", "samples.csv", "--physical", "--out", "fit", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    header = next(line for line in result.stdout.splitlines() if line.startswith("parameter"))
    assert header.split() == ["parameter", "value", "std", "%std", "model"]
    data = json.loads((tmp_path / "fit" / "identified.json").read_text(encoding="utf-8"))
    on_bounds = data["physical"]["on_bounds"]
    assert {"Fv1", "Fc1", "Fv2", "Fc2", "Fv3", "Fc3"} <= set(on_bounds), on_bounds  # zero in the model
    assert all(n.startswith(("Ia", "Fv", "Fc")) for n in on_bounds)
    assert "on the bound 0: the samples do not determine them" in result.stdout
    assert "on its bound (>= 0)" in result.stdout
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        assert "pip install 'symdyn[plot]'" in result.stdout
    else:
        assert (tmp_path / "fit" / "identification.png").stat().st_size > 10_000
        assert b"residual" in (tmp_path / "fit" / "identification.svg").read_bytes()
