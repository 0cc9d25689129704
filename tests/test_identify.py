"""`symdyn identify` and `symdyn.identify` on the bundled PUMA 560: noise-free samples from the
generated inverse dynamics give back the module's BASE_VALUES; bad input is refused in one line
with status 2 and nothing written. (The numerics themselves: tests/test_identification.py.)"""

from __future__ import annotations

import json

import numpy as np
import pytest
from cli_helpers import run_symdyn, snapshot

import symdyn
from symdyn import cli
from symdyn.identification import STANDARD_PARAMETERS, Samples, fourier_trajectory, random_fourier_coefficients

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
    n = samples.dof
    columns = {"t": samples.t}
    for prefix in ("q", "qd", "qdd", "tau"):
        columns.update({f"{prefix}{j + 1}": getattr(samples, prefix)[:, j] for j in range(n)})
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
    assert out.strip().splitlines()[-1].startswith("wrote 1 file to fit/")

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
    assert sorted(p.name for p in (tmp_path / "fit").iterdir()) == ["identified.json"]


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
        ([], "the following arguments are required: --data"),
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
