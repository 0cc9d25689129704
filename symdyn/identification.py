"""Identification of the dynamic parameters from measured motion and torque (numeric, NumPy + CasADi).

The dynamics are linear in the parameters,

    tau = Y(q, qd, qdd) pi = Y_b(q, qd, qdd) beta,

with `pi` the standard parameters (per link ``XX, XY, XZ, YY, YZ, ZZ, MX, MY, MZ, M``: inertia about the
link frame origin, first moment ``m c``, mass; then the drive parameters) and `beta` the base parameters,
the independent combinations that the torques can see. This module knows nothing about how `Y` is
derived: every function takes a *regressor*, a callable ``regressor(q, qd, qdd) -> (N, n, p)`` on
batches of N samples of an n-joint robot (what the generated NumPy module provides, or any other
source such as Pinocchio's ``computeJointTorqueRegressor`` wrapped in a loop). For a symdyn model,
`symdyn.identify` (`symdyn.model_identification`) plugs in its derived regressors.

The pipeline, one function a step:

    read_samples(path, dof)              measured q, qd, qdd, tau (qd, qdd estimated if absent);
                                         write_samples writes that CSV
    stack(regressor, samples)            observation matrix W and torques y
    base_columns(W)                      which columns of W are independent, and how the others depend
    least_squares(W, y, dof=n)           OLS or weighted LS, with standard deviations (Fit)
    identify(base_regressor, samples,    the three steps above for a base regressor
             names=...)
    physical_fit(regressor, samples,     standard parameters under physical consistency (IPOPT)
                 links=...)

Stacking is sample-major: row ``k * n + j`` of W (and entry of y) is joint j of sample k, so joint j's
equations are ``W[j::n]``. Every fault in the user's data raises `ModelError` (one line: where, what).

References: M. Gautier, "Numerical calculation of the base inertial parameters of robots" (1991);
J. Swevers, C. Ganseman, D. Tukel, J. De Schutter, H. Van Brussel, "Optimal robot excitation and
identification" (1997); M. Gautier, P. Poignet, "Extended Kalman filtering and weighted least squares
dynamic identification of robot" (2001); C. Rucker, P. M. Wensing, "Smooth parameterization of rigid
body inertia" (2022); T. Lee, P. M. Wensing, F. C. Park, "Geometric robot dynamic identification: a
convex programming approach" (2020); R. W. Schafer, "What is a Savitzky-Golay filter?" (2011).
"""

from __future__ import annotations

import csv
import dataclasses
import io
import json
import math
import re
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import NamedTuple

import numpy as np

from .model import ModelError

__all__ = [
    "DRIVE_KINDS",
    "MIN_SAMPLES",
    "STANDARD_PARAMETERS",
    "BaseColumns",
    "Fit",
    "PhysicalFit",
    "Samples",
    "base_columns",
    "estimate_derivatives",
    "fourier_trajectory",
    "identify",
    "least_squares",
    "physical_fit",
    "pseudo_inertia",
    "random_fourier_coefficients",
    "read_samples",
    "require_equations",
    "stack",
    "standard_names",
    "unit_quaternions",
    "write_samples",
]

#: The ten standard parameters of one link, in column order.
STANDARD_PARAMETERS = ("XX", "XY", "XZ", "YY", "YZ", "ZZ", "MX", "MY", "MZ", "M")

#: Drive parameter kinds and their lower bounds in `physical_fit` (None: free). Rotor inertia
#: multiplies qdd_j, viscous friction qd_j, Coulomb friction sign(qd_j); the Coulomb offset (the even
#: part of an asymmetric Coulomb law, sign(qd_j)^2) may have either sign.
DRIVE_KINDS = {"rotor": 0.0, "viscous": 0.0, "coulomb": 0.0, "offset": None}

#: The fewest samples (CSV data rows) accepted.
MIN_SAMPLES = 10

#: How far from 1 a floating base's quaternion may be (the samples' rounding); it is then normalized.
QUATERNION_TOLERANCE = 1e-6

Regressor = Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray]

# ---------------------------------------------------------------------------------------------------
# samples


@dataclass(frozen=True)
class Samples:
    """N measured samples of a robot with n velocity coordinates: qd, qdd each (N, n); q (N, nq),
    nq = n but on a floating base (its seven free-flyer coordinates, nq = n + 1); tau (N, r), the
    first r <= n rows of the equations (`rows`: all n, or a floating base's six when the joint
    torques are not measured); t (N,) or None; f_tip (N, 6 k) or None, the wrenches the robot's k
    tips exert, as the generated functions' f_tip (tau = Y beta + sum_k J_k^T f_k)."""

    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    tau: np.ndarray
    t: np.ndarray | None = None
    f_tip: np.ndarray | None = None

    def __post_init__(self):
        arrays = {}
        for name in ("q", "qd", "qdd", "tau", "f_tip"):
            if name == "f_tip" and self.f_tip is None:
                continue
            a = np.array(getattr(self, name), dtype=float)
            if a.ndim != 2:
                raise ModelError("samples", f"{name} must be an (N, n) array, got shape {a.shape}")
            if not np.all(np.isfinite(a)):
                raise ModelError("samples", f"{name} holds NaN or infinite values")
            arrays[name] = a
        shape = arrays["qd"].shape
        for name, a in arrays.items():
            if a.shape[0] != shape[0]:
                raise ModelError("samples", f"{name} has {a.shape[0]} rows, qd has {shape[0]}")
            if name == "qdd" and a.shape != shape:
                raise ModelError("samples", f"{name} has shape {a.shape}, qd has {shape}")
        if not 0 < arrays["tau"].shape[1] <= shape[1]:
            raise ModelError("samples", f"tau has {arrays['tau'].shape[1]} columns, qd has {shape[1]}")
        if arrays["q"].shape[1] < shape[1]:
            raise ModelError("samples", f"q has {arrays['q'].shape[1]} columns, fewer than qd's {shape[1]}")
        if "f_tip" in arrays and (arrays["f_tip"].shape[1] == 0 or arrays["f_tip"].shape[1] % 6):
            raise ModelError("samples", f"f_tip has {arrays['f_tip'].shape[1]} columns, not 6 per tip")
        for name, a in arrays.items():
            object.__setattr__(self, name, a)
        if self.t is not None:
            t = np.array(self.t, dtype=float)
            if t.shape != (shape[0],):
                raise ModelError("samples", f"t has shape {t.shape}, expected ({shape[0]},)")
            object.__setattr__(self, "t", t)

    @property
    def count(self) -> int:
        """N, the number of samples."""
        return self.qd.shape[0]

    @property
    def dof(self) -> int:
        """n, the number of velocity coordinates (of joints on a fixed base)."""
        return self.qd.shape[1]

    @property
    def nq(self) -> int:
        """The number of position coordinates (q's columns)."""
        return self.q.shape[1]

    @property
    def rows(self) -> int:
        """r, the equations per sample (tau's columns): the first r rows of the regressor."""
        return self.tau.shape[1]


_NUMBER = re.compile(r"[+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?")
_NAN = re.compile(r"[+-]?nan", re.IGNORECASE)
_INF = re.compile(r"[+-]?inf(?:inity)?", re.IGNORECASE)


def _columns(prefix: str, dof: int) -> list[str]:
    return [f"{prefix}{j}" for j in range(1, dof + 1)]


def _name_list(names) -> str:
    return ", ".join(names)


def read_samples(path, dof: int, *, parameters: int | None = None, cutoff: float | None = None,
                 nq: int | None = None, tips: int = 0) -> Samples:
    """Measured samples from a CSV file with a header line.

    Two layouts are accepted (column order is free; names are exact, surrounding spaces ignored):

    - ``q1..qn, qd1..qdn, qdd1..qddn, tau1..taun`` and optionally ``t``;
    - ``t, q1..qn, tau1..taun`` only: qd and qdd are then estimated from q by `estimate_derivatives`
      (Savitzky-Golay, zero phase; `cutoff` in Hz, default a twentieth of the sampling rate), and q is
      replaced by its smoothed value so that q, qd, qdd come from the same local fits. t must then be
      uniformly sampled (every step within 1 % of the mean step).

    With `nq` (a floating base: nq position coordinates, `dof` velocity ones), q has ``q1..q<nq>``
    and only the first layout is accepted: the filter does not differentiate a quaternion (q4..q7,
    refused off the unit sphere by more than `QUATERNION_TOLERANCE`, else normalized); tau may
    then be ``tau1..tau6`` alone, the base's rows, when the joint torques were not measured. With
    `tips`, the columns ``f1..f<6 tips>`` (the tips' wrenches, `Samples.f_tip`) may be given too.

    Blank lines are skipped. `t`, when present, must increase strictly. With `parameters`, the file must
    give more equations (rows x dof) than there are parameters. The text is parsed with the csv module
    and plain decimal numbers only; nothing is evaluated. Every fault raises `ModelError` naming the file
    and the line or column.
    """
    where = str(path)
    if isinstance(dof, bool) or not isinstance(dof, int) or dof < 1:
        raise ModelError(where, f"dof must be a positive integer, got {dof!r}")
    try:
        text = Path(path).read_text(encoding="utf-8-sig")
    except FileNotFoundError:
        raise ModelError(where, "no such file") from None
    except IsADirectoryError:
        raise ModelError(where, "is a folder, not a CSV file") from None
    except UnicodeDecodeError:
        raise ModelError(where, "is not UTF-8 text") from None
    except OSError as e:
        raise ModelError(where, f"cannot be read ({e.strerror or e})") from None

    reader = csv.reader(io.StringIO(text, newline=""))
    header = None
    header_line = 0
    rows: list[tuple[int, list[str]]] = []
    try:
        for row in reader:
            cells = [c.strip() for c in row]
            if not any(cells):
                continue
            if header is None:
                header, header_line = cells, reader.line_num
            else:
                rows.append((reader.line_num, cells))
    except csv.Error as e:
        raise ModelError(where, f"line {reader.line_num}: not valid CSV ({e})") from None
    if header is None:
        raise ModelError(where, "is empty: expected a header line naming the columns")

    qd_cols, qdd_cols, tau_cols = (_columns(p, dof) for p in ("qd", "qdd", "tau"))
    floating = nq is not None and nq != dof
    q_cols = _columns("q", nq if floating else dof)
    f_cols = _columns("f", 6 * tips)
    expected = f"t, {q_cols[0]}..{q_cols[-1]}, {qd_cols[0]}..{qd_cols[-1]}, {qdd_cols[0]}..{qdd_cols[-1]}, {tau_cols[0]}..{tau_cols[-1]}"
    if f_cols:
        expected += f", optionally {f_cols[0]}..{f_cols[-1]}"
    if all(_NUMBER.fullmatch(c) or _NAN.fullmatch(c) or _INF.fullmatch(c) for c in header):
        raise ModelError(where, f"no header: line {header_line} holds numbers; the first line must name the columns ({expected})")
    for k, name in enumerate(header):
        if not name:
            raise ModelError(where, f"line {header_line}: column {k + 1} of the header has no name")
    seen, duplicates = set(), []
    for name in header:
        if name in seen and name not in duplicates:
            duplicates.append(name)
        seen.add(name)
    if duplicates:
        raise ModelError(where, f"duplicate column(s) {_name_list(duplicates)}")
    known = {"t", *q_cols, *qd_cols, *qdd_cols, *tau_cols, *f_cols}
    unknown = [name for name in header if name not in known]
    if unknown:
        size = f"{len(q_cols)} position and {dof} velocity coordinates" if floating else f"{dof} joints"
        raise ModelError(where, f"unknown column(s) {_name_list(unknown)} for {size} (expected {expected})")
    if floating and not any(name in seen for name in tau_cols[6:]):
        tau_cols = tau_cols[:6]  # the base's six rows alone: the joint torques were not measured
    derivatives_given = floating or any(name in seen for name in (*qd_cols, *qdd_cols))
    forces_given = any(name in seen for name in f_cols)
    required = [*q_cols, *qd_cols, *qdd_cols, *tau_cols] if derivatives_given else ["t", *q_cols, *tau_cols]
    required += f_cols if forces_given else []
    missing = [name for name in required if name not in seen]
    if missing:
        if floating and not any(name in seen for name in (*qd_cols, *qdd_cols)):
            problem = (f"missing column(s) {_name_list(missing)}: a floating base needs q, qd, qdd and tau (qd and "
                       "qdd cannot be estimated from a quaternion by the filter)")
        elif derivatives_given:
            problem = f"missing column(s) {_name_list(missing)}"
        else:
            problem = (f"missing column(s) {_name_list(missing)}: give q, qd, qdd and tau, or t, q and tau "
                       "(qd and qdd are then estimated from t and q)")
        raise ModelError(where, problem)

    values = np.empty((len(rows), len(header)))
    for i, (line, cells) in enumerate(rows):
        if len(cells) != len(header):
            raise ModelError(where, f"line {line}: {len(cells)} cells, the header has {len(header)}")
        for k, cell in enumerate(cells):
            at = f"line {line}, column {header[k]}"
            if not cell:
                raise ModelError(where, f"{at}: empty cell")
            if _NAN.fullmatch(cell):
                raise ModelError(where, f"{at}: NaN")
            if _INF.fullmatch(cell):
                raise ModelError(where, f"{at}: infinite value {cell!r}")
            if not _NUMBER.fullmatch(cell):
                raise ModelError(where, f"{at}: {cell!r} is not a number")
            value = float(cell)
            if not math.isfinite(value):
                raise ModelError(where, f"{at}: {cell!r} overflows to an infinite value")
            values[i, k] = value

    N = len(rows)
    if N < MIN_SAMPLES:
        raise ModelError(where, f"only {N} data row(s); at least {MIN_SAMPLES} are needed")
    if parameters is not None:
        require_equations(N, len(tau_cols), parameters, where)

    index = {name: k for k, name in enumerate(header)}

    def take(names):
        return values[:, [index[n] for n in names]]

    t = values[:, index["t"]] if "t" in index else None
    if t is not None:
        steps = np.diff(t)
        bad = np.flatnonzero(steps <= 0)
        if bad.size:
            i = int(bad[0]) + 1
            raise ModelError(where, f"line {rows[i][0]}: t = {float(t[i])!r} does not increase (the previous row has t = {float(t[i - 1])!r})")
    q, tau = take(q_cols), take(tau_cols)
    if floating:
        q = unit_quaternions(q, where, lambda i: f"line {rows[i][0]}")
    f_tip = take(f_cols) if forces_given else None
    if derivatives_given:
        return Samples(q=q, qd=take(qd_cols), qdd=take(qdd_cols), tau=tau, t=t, f_tip=f_tip)
    mean = (t[-1] - t[0]) / (N - 1)
    off = np.flatnonzero(np.abs(steps - mean) > 0.01 * mean)
    if off.size:
        i = int(off[0]) + 1
        raise ModelError(where, f"t is not uniformly sampled (needed to estimate qd, qdd): the step to line {rows[i][0]} is {float(steps[i - 1])!r}, the mean step {float(mean)!r}")
    try:
        q, qd, qdd = estimate_derivatives(t, q, cutoff=cutoff)
    except ModelError as e:
        raise ModelError(where, e.problem) from None
    return Samples(q=q, qd=qd, qdd=qdd, tau=tau, t=t, f_tip=f_tip)


def write_samples(path, samples: Samples) -> None:
    """Write samples as the CSV `read_samples` reads (t first when known, then q, qd, qdd, tau per
    coordinate, then f_tip when given, read back with `nq` and `tips`; numbers as Python's shortest
    repr, so that reading them back gives the same floats)."""
    names = ["t"] if samples.t is not None else []
    columns = [samples.t[:, None]] if samples.t is not None else []
    for prefix, name in (("q", "q"), ("qd", "qd"), ("qdd", "qdd"), ("tau", "tau"), ("f", "f_tip")):
        value = getattr(samples, name)
        if value is not None:
            names += _columns(prefix, value.shape[1])
            columns.append(value)
    rows = np.hstack(columns)
    with open(path, "w", encoding="utf-8", newline="") as f:
        f.write(",".join(names) + "\n")
        f.writelines(",".join(map(repr, map(float, row))) + "\n" for row in rows)


def unit_quaternions(q: np.ndarray, where: str, label: Callable[[int], str] = lambda i: f"sample {i + 1}") -> np.ndarray:
    """q (N, nq) of a floating base with its quaternion q4..q7 (x y z w, the free-flyer's) normalized;
    one off by more than `QUATERNION_TOLERANCE` raises `ModelError` at `where`, naming `label(i)` of
    the first such sample i."""
    norm = np.linalg.norm(q[:, 3:7], axis=1)
    bad = np.flatnonzero(np.abs(norm - 1) > QUATERNION_TOLERANCE)
    if bad.size:
        i = int(bad[0])
        raise ModelError(where, f"{label(i)}: the base quaternion q4..q7 has norm {float(norm[i]):.9g}, not 1")
    q = q.copy()
    q[:, 3:7] /= norm[:, None]
    return q


def require_equations(rows: int, dof: int, parameters: int, where: str) -> None:
    """Raise `ModelError` (at `where`) unless `rows` samples of `dof` joints give more equations
    than `parameters`."""
    if rows * dof <= parameters:
        raise ModelError(where, f"{rows} rows x {dof} joints = {rows * dof} equations, not more than the {parameters} parameters to identify")


# ---------------------------------------------------------------------------------------------------
# velocity and acceleration from sampled positions

#: Polynomial order of the Savitzky-Golay fits in `estimate_derivatives`.
SAVGOL_ORDER = 4


def _savgol_cutoff(half: int, order: int) -> float:
    """The -3 dB frequency (fraction of the sampling rate) of the Savitzky-Golay smoother."""
    k = np.arange(-half, half + 1) / half
    h = np.linalg.pinv(k[:, None] ** np.arange(order + 1))[0]
    f = np.linspace(0.0, 0.5, 4001)
    H = np.abs(np.cos(2 * np.pi * f[:, None] * np.arange(-half, half + 1)) @ h)
    below = np.flatnonzero(H < 1 / np.sqrt(2))
    return float(f[below[0]]) if below.size else 0.5


def _savgol_half_width(fs: float, cutoff: float, order: int) -> int:
    """The shortest half-width whose smoother's -3 dB frequency is at most `cutoff` (Hz)."""
    target = cutoff / fs
    # Schafer (2011): f_c / (fs/2) ~ (order + 1) / (3.2 M - 4.6); start a little below and step up.
    guess = ((order + 1) / (2 * target) + 4.6) / 3.2
    half = max(order // 2 + 1, int(0.8 * guess))
    while _savgol_cutoff(half, order) > target:
        half += 1
    return half


def estimate_derivatives(t, q, *, cutoff: float | None = None, order: int = SAVGOL_ORDER):
    """Smoothed q and its first two derivatives from uniformly sampled positions (zero phase).

    A Savitzky-Golay filter: around each sample, a polynomial of degree `order` is fitted by least
    squares to the 2M+1 samples centred on it and differentiated there; the first and last M samples
    use the first and last window, evaluated off centre. Being symmetric, the filter has no phase lag.
    The half-width M is the smallest whose smoothing filter has its -3 dB frequency at or below
    `cutoff` (Hz). The default cutoff, a twentieth of the sampling rate, follows the usual rule for
    identification data (cut at five to ten times the bandwidth of the motion, well below the
    sampling rate): choose it above the highest frequency of the trajectory (5 harmonics of a 0.1 Hz
    base reach 0.5 Hz) and as low as that allows, since noise in qdd grows as the cutoff squared.

    Returns (q_smooth, qd, qdd), each (N, n).
    """
    t = np.asarray(t, dtype=float)
    q = np.asarray(q, dtype=float)
    if q.ndim == 1:
        q = q[:, None]
    N = q.shape[0]
    if t.shape != (N,) or N < 2:
        raise ModelError("samples", f"t must have one entry per row of q ({N}), got shape {t.shape}")
    dt = (t[-1] - t[0]) / (N - 1)
    if not dt > 0:
        raise ModelError("samples", "t must increase")
    fs = 1.0 / dt
    if cutoff is None:
        cutoff = fs / 20
    if not (isinstance(cutoff, (int, float)) and 0 < cutoff < fs / 2):
        raise ModelError("samples", f"cutoff must lie between 0 and half the sampling rate ({fs / 2!r} Hz), got {cutoff!r}")
    half = _savgol_half_width(fs, cutoff, order)
    width = 2 * half + 1
    if N < width:
        raise ModelError("samples", f"{N} rows are too few to estimate qd, qdd with a cutoff of {cutoff!r} Hz "
                         f"(the filter spans {width} samples): record longer or raise the cutoff")
    k = np.arange(-half, half + 1) / half
    C = np.linalg.pinv(k[:, None] ** np.arange(order + 1))  # (order+1, width): coefficients from a window
    windows = np.lib.stride_tricks.sliding_window_view(q, width, axis=0)  # (N-2M, n, width)
    coef = windows @ C.T  # (N-2M, n, order+1), in powers of (time offset / (M dt))
    j = np.arange(order + 1)
    scale = half * dt

    def evaluate(c, x):  # c (n, order+1), x offsets in window units: values, first, second derivative
        x = np.asarray(x, dtype=float)[:, None]
        p0 = x**j
        p1 = j * np.where(j >= 1, x ** np.maximum(j - 1, 0), 0.0)
        p2 = j * (j - 1) * np.where(j >= 2, x ** np.maximum(j - 2, 0), 0.0)
        return p0 @ c.T, p1 @ c.T / scale, p2 @ c.T / scale**2

    qs = np.empty_like(q)
    qd = np.empty_like(q)
    qdd = np.empty_like(q)
    centre = slice(half, N - half)
    qs[centre], qd[centre], qdd[centre] = coef[..., 0], coef[..., 1] / scale, 2 * coef[..., 2] / scale**2
    edge = (np.arange(half) - half) / half
    qs[:half], qd[:half], qdd[:half] = evaluate(coef[0], edge)
    qs[N - half:], qd[N - half:], qdd[N - half:] = evaluate(coef[-1], -edge[::-1])
    return qs, qd, qdd


# ---------------------------------------------------------------------------------------------------
# excitation


def fourier_trajectory(t, a, b, q0, *, frequency: float):
    """A finite Fourier series excitation trajectory (Swevers et al. 1997), with its derivatives.

        q_i(t)   = q0_i + sum_l  a_il / (w l) sin(w l t) - b_il / (w l) cos(w l t)
        qd_i(t)  =        sum_l  a_il cos(w l t) + b_il sin(w l t)
        qdd_i(t) =        sum_l -a_il w l sin(w l t) + b_il w l cos(w l t)

    with w = 2 pi `frequency` (the base frequency in Hz; the motion is periodic with period
    1/frequency) and l = 1..H. `a`, `b` are (n, H), `q0` (n,), `t` (N,). Returns q, qd, qdd, each (N, n).
    """
    t = np.asarray(t, dtype=float).reshape(-1)
    a = np.atleast_2d(np.asarray(a, dtype=float))
    b = np.atleast_2d(np.asarray(b, dtype=float))
    q0 = np.asarray(q0, dtype=float).reshape(-1)
    if a.shape != b.shape or a.shape[0] != q0.shape[0]:
        raise ModelError("trajectory", f"a {a.shape} and b {b.shape} must both be (n, H) with n = len(q0) = {q0.shape[0]}")
    if not frequency > 0:
        raise ModelError("trajectory", f"frequency must be positive, got {frequency!r}")
    w = 2 * np.pi * frequency
    wl = w * np.arange(1, a.shape[1] + 1)  # (H,)
    s, c = np.sin(np.outer(t, wl)), np.cos(np.outer(t, wl))  # (N, H)
    q = q0 + s @ (a / wl).T - c @ (b / wl).T
    qd = c @ a.T + s @ b.T
    qdd = -s @ (a * wl).T + c @ (b * wl).T
    return q, qd, qdd


def random_fourier_coefficients(dof: int, rng: np.random.Generator, *, harmonics: int = 5, qd_max: float = 1.0):
    """Random Fourier coefficients (a, b), each (dof, harmonics), scaled so that sum_l |a_il| + |b_il|
    equals `qd_max`: every joint speed then stays within qd_max (and reaches a good part of it)."""
    a = rng.normal(size=(dof, harmonics))
    b = rng.normal(size=(dof, harmonics))
    total = np.abs(a).sum(axis=1, keepdims=True) + np.abs(b).sum(axis=1, keepdims=True)
    return a * qd_max / total, b * qd_max / total


# ---------------------------------------------------------------------------------------------------
# stacking and base columns


def stack(regressor: Regressor, samples: Samples):
    """The observation matrix W (N r x p) and torques y (N r), sample-major: row k r + j is joint j of
    sample k (joint j's rows are W[j::r]), r = `Samples.rows` (n unless fewer torques were
    measured: then the regressor's first r rows). `regressor(q, qd, qdd)` takes q (N, nq) and qd,
    qdd (N, n) and returns (N, n, p)."""
    N, n, r = samples.count, samples.dof, samples.rows
    Y = np.asarray(regressor(samples.q, samples.qd, samples.qdd), dtype=float)
    if Y.ndim != 3 or Y.shape[:2] != (N, n):
        raise ModelError("regressor", f"returned shape {Y.shape} for {N} samples of {n} joints, expected ({N}, {n}, p)")
    Y = Y[:, :r]
    if not np.all(np.isfinite(Y)):
        raise ModelError("regressor", "returned NaN or infinite values")
    return Y.reshape(N * r, Y.shape[2]), samples.tau.reshape(N * r).copy()


def _default_tol(W: np.ndarray) -> float:
    return max(W.shape) * np.finfo(float).eps * 1e3


class BaseColumns(NamedTuple):
    """Independent columns of W and the dependence of the others: W[:, dependent] = W[:, independent] K,
    so W pi = W[:, independent] beta with beta = pi[independent] + K pi[dependent]."""

    independent: np.ndarray  # (b,) column indices, ascending
    dependent: np.ndarray  # (p - b,) column indices, ascending (zero columns included)
    K: np.ndarray  # (b, p - b)

    def beta(self, pi) -> np.ndarray:
        """The base parameters of standard parameters pi (p,)."""
        pi = np.asarray(pi, dtype=float)
        return pi[self.independent] + self.K @ pi[self.dependent]

    def names(self, names: Sequence[str], *, digits: int = 6) -> list[str]:
        """Readable base-parameter names: the independent name plus its dependent combination,
        e.g. ``ZZ1 + 1.0*Ia1``."""
        out = []
        for r, i in enumerate(self.independent):
            terms = [names[i]]
            for c, d in enumerate(self.dependent):
                k = self.K[r, c]
                if abs(k) > 10 ** (-digits):
                    terms.append(f"{'-' if k < 0 else '+'} {abs(k):.{digits}g}*{names[d]}")
            out.append(" ".join(terms))
        return out


def base_columns(W, tol: float | None = None) -> BaseColumns:
    """Base columns by QR with column pivoting (Gautier 1991).

    Householder QR of W with the largest remaining column moved to the front at each step
    (Businger-Golub). The rank r counts the |R_ii| above `tol` times the largest (default
    ``1e3 * max(W.shape) * eps``); the first r pivots are the independent columns, and with
    R = [[R1, R2], [0, ~0]], K = R1^-1 R2 expresses the others. W should stack the regressor at many
    random states (positions, speeds, accelerations) so that only structural dependences remain.
    """
    W = np.array(W, dtype=float)
    if W.ndim != 2 or W.shape[0] < 1 or W.shape[1] < 1:
        raise ModelError("regressor", f"W must be a non-empty 2-D array, got shape {W.shape}")
    if not np.all(np.isfinite(W)):
        raise ModelError("regressor", "W holds NaN or infinite values")
    m, p = W.shape
    tol = _default_tol(W) if tol is None else float(tol)
    A = W.copy()
    perm = np.arange(p)
    steps = min(m, p)
    for k in range(steps):
        norms = np.einsum("ij,ij->j", A[k:, k:], A[k:, k:])
        j = k + int(np.argmax(norms))
        if j != k:
            A[:, [k, j]] = A[:, [j, k]]
            perm[[k, j]] = perm[[j, k]]
        x = A[k:, k]
        alpha = np.linalg.norm(x)
        if alpha == 0.0:
            break
        v = x.copy()
        v[0] += math.copysign(alpha, x[0])
        v /= np.linalg.norm(v)
        A[k:, k:] -= 2.0 * np.outer(v, v @ A[k:, k:])
    diag = np.abs(np.diag(A[:steps, :steps]))
    top = diag[0] if diag.size else 0.0
    if top == 0.0:
        raise ModelError("regressor", "W is zero: no parameter acts on the torques")
    r = int(np.sum(diag > tol * top))
    # pivoting makes |R_ii| non-increasing, so the independent ones come first
    R1, R2 = np.triu(A[:r, :r]), A[:r, r:]
    K = np.linalg.solve(R1, R2) if p > r else np.zeros((r, 0))
    ind, dep = perm[:r], perm[r:]
    oi, od = np.argsort(ind), np.argsort(dep)
    return BaseColumns(ind[oi].copy(), dep[od].copy(), K[np.ix_(oi, od)].copy())


# ---------------------------------------------------------------------------------------------------
# least squares


def _finite_or_none(x: float):
    x = float(x)
    return x if math.isfinite(x) else None


@dataclass(frozen=True)
class Fit:
    """A least-squares estimate with its statistics.

    `std` is sqrt(diag(sigma^2 (W^T W)^-1)) with sigma^2 = ||r||^2 / (rows - p), on the weighted
    system for WLS; `relative_std` is 100 std / |estimate| (inf where the estimate is 0);
    `condition_number` is that of W as given (of the row-scaled W for WLS, no column scaling);
    `residual_rms` is the RMS of the (unweighted) torque residual per joint; `joint_sigma` the
    per-joint noise standard deviation estimated by OLS on each joint's equations alone (the WLS
    weights are its inverse). `physical`, when set, is the physically consistent fit of the same
    samples (`physical_fit` with this fit as its `base_fit`), compared with this one by `shift`."""

    names: tuple[str, ...]
    estimates: np.ndarray
    std: np.ndarray
    relative_std: np.ndarray
    condition_number: float
    residual_rms: np.ndarray
    joint_sigma: np.ndarray
    method: str
    samples: int
    physical: PhysicalFit | None = None

    def shift(self) -> dict | None:
        """How far the physical fit moves from this one, None without it: the base parameters of
        the physical estimate against these, as `relative` (||beta_phys - beta|| / ||beta||) and
        `largest_std` (the largest |beta_phys - beta| / std, at parameter `at`); and
        `torque_gap_rms`, the per-joint RMS of the difference of their predicted torques."""
        physical = self.physical
        if physical is None or physical.base_estimates is None:
            return None
        delta = physical.base_estimates - self.estimates
        with np.errstate(divide="ignore", invalid="ignore"):
            in_std = np.where(self.std > 0, np.abs(delta) / np.where(self.std > 0, self.std, 1.0), np.inf)
        k = int(np.argmax(in_std))
        scale = float(np.linalg.norm(self.estimates))
        return {
            "relative": _finite_or_none(np.linalg.norm(delta) / scale) if scale > 0 else None,
            "largest_std": _finite_or_none(in_std[k]),
            "at": self.names[k],
            "torque_gap_rms": [float(x) for x in physical.prediction_gap_rms],
        }

    def predict(self, regressor_values) -> np.ndarray:
        """Torques from regressor values: (N, n, p) gives (N, n); (rows, p) gives (rows,)."""
        return np.asarray(regressor_values, dtype=float) @ self.estimates

    def to_dict(self) -> dict:
        return {
            "parameters": [
                {"name": n, "value": float(v), "std": _finite_or_none(s), "relative_std": _finite_or_none(r)}
                for n, v, s, r in zip(self.names, self.estimates, self.std, self.relative_std)
            ],
            "method": self.method,
            "condition_number": _finite_or_none(self.condition_number),
            "residual_rms": [float(x) for x in self.residual_rms],
            "samples": int(self.samples),
        } | ({"physical": {**self.physical.to_dict(), "shift": self.shift()}} if self.physical is not None else {})

    def to_json(self) -> str:
        """JSON with sorted keys; floats as Python's shortest repr, non-finite ones as null."""
        return json.dumps(self.to_dict(), sort_keys=True, indent=2) + "\n"

    def summary(self) -> str:
        """A table of name, value, std, %std, then the statistics, for the terminal."""
        width = max([len("parameter")] + [len(n) for n in self.names])
        lines = [f"{'parameter':<{width}}  {'value':>14}  {'std':>10}  {'%std':>8}"]
        for n, v, s, r in zip(self.names, self.estimates, self.std, self.relative_std):
            rel = f"{r:8.2f}" if math.isfinite(r) and r < 1e6 else f"{'>1e6' if math.isfinite(r) or r > 0 else 'inf':>8}"
            lines.append(f"{n:<{width}}  {v:>14.6g}  {s:>10.3g}  {rel}")
        title = {"ols": "ordinary least squares", "wls": "weighted least squares (Gautier & Poignet)"}.get(self.method, self.method)
        lines += [
            "",
            f"method:                 {self.method}: {title}",
            f"samples:                {self.samples} ({self.samples * len(self.residual_rms)} equations, {len(self.names)} parameters)",
            f"condition number:       {self.condition_number:.4g}",
            "residual RMS per joint: " + "  ".join(f"{x:.4g}" for x in self.residual_rms),
            "noise std per joint:    " + "  ".join(f"{x:.4g}" for x in self.joint_sigma),
        ]
        text = "\n".join(lines) + "\n"
        if self.physical is None:
            return text
        text += "\nphysically consistent fit (standard parameters, log-Cholesky, IPOPT):\n\n" + self.physical.summary()
        shift = self.shift()
        if shift is not None:
            relative = "n/a" if shift["relative"] is None else f"{100 * shift['relative']:.3g} %"
            largest = "inf" if shift["largest_std"] is None else f"{shift['largest_std']:.3g}"
            text += (f"moved from least squares: base parameters by {relative} (norm), at most {largest} std ({shift['at']})\n")
        return text


def _per_joint_rms(r: np.ndarray, dof: int) -> np.ndarray:
    return np.sqrt(np.mean(r.reshape(-1, dof) ** 2, axis=0))


def _solve(W: np.ndarray, y: np.ndarray, tol: float):
    """lstsq estimate, residual, std and condition number; refuses a rank-deficient W."""
    rows, p = W.shape
    _, s, Vt = np.linalg.svd(W, full_matrices=False)
    if s[-1] <= tol * s[0]:
        rank = int(np.sum(s > tol * s[0]))
        raise ModelError("identification", f"the observation matrix has rank {rank} < {p} columns: use base parameters "
                         "(base_columns) or a more exciting trajectory")
    theta = np.linalg.lstsq(W, y, rcond=None)[0]
    r = y - W @ theta
    sigma2 = float(r @ r) / (rows - p)
    std = np.sqrt(sigma2 * np.sum((Vt / s[:, None]) ** 2, axis=0))
    return theta, r, std, float(s[0] / s[-1])


def _joint_sigma(W: np.ndarray, y: np.ndarray, dof: int, tol: float) -> np.ndarray:
    """Per-joint noise std, Gautier & Poignet: OLS on each joint's equations alone (W[j::n], y[j::n],
    rank-deficient in general: minimum-norm solution), sigma_j^2 = ||r_j||^2 / (N - rank_j). Fitting
    joint j's equations on their own keeps the large joints' noise out of the small joints' estimate."""
    sigma = np.empty(dof)
    for j in range(dof):
        Wj, yj = W[j::dof], y[j::dof]
        theta, _, rank, _ = np.linalg.lstsq(Wj, yj, rcond=tol)
        if Wj.shape[0] <= rank:
            raise ModelError("identification", f"joint {j + 1}: {Wj.shape[0]} samples are too few to estimate its noise")
        rj = yj - Wj @ theta
        sigma[j] = math.sqrt(float(rj @ rj) / (Wj.shape[0] - rank))
    return sigma


def least_squares(W, y, *, dof: int, weights=None, names: Sequence[str] | None = None) -> Fit:
    """Ordinary or weighted least squares for y = W theta.

    `weights`: None for OLS; ``"joint"`` for the weighted LS of Gautier & Poignet (each joint's noise
    std sigma_j estimated by OLS on that joint's equations alone, sigma_j^2 = ||r_j||^2 / (N - rank_j),
    rows of joint j scaled by 1/sigma_j, re-solved); or an array of per-joint (n,) or per-row (rows,)
    weights that multiply the rows. W, y are sample-major (`stack`), `dof` the number of joints n. The estimate
    comes from numpy.linalg.lstsq (SVD), never from an inverse of W^T W.
    """
    W = np.asarray(W, dtype=float)
    y = np.asarray(y, dtype=float).reshape(-1)
    if W.ndim != 2 or W.shape[0] != y.shape[0]:
        raise ModelError("identification", f"W {W.shape} and y {y.shape} do not match")
    rows, p = W.shape
    if isinstance(dof, bool) or not isinstance(dof, int) or dof < 1 or rows % dof:
        raise ModelError("identification", f"dof must be a positive integer dividing the {rows} rows, got {dof!r}")
    if rows <= p:
        raise ModelError("identification", f"{rows} equations are not more than the {p} parameters: record more samples")
    if not (np.all(np.isfinite(W)) and np.all(np.isfinite(y))):
        raise ModelError("identification", "W or y holds NaN or infinite values")
    names = tuple(names) if names is not None else tuple(f"p{i + 1}" for i in range(p))
    if len(names) != p:
        raise ModelError("identification", f"{len(names)} names for {p} parameters")
    N = rows // dof
    tol = _default_tol(W)
    theta, r, std, cond = _solve(W, y, tol)
    joint_sigma = _joint_sigma(W, y, dof, tol)
    method = "ols"
    if weights is not None:
        if isinstance(weights, str):
            if weights != "joint":
                raise ModelError("identification", f"unknown weights {weights!r} (expected None, 'joint' or an array)")
            floor = 1e-9 * max(float(np.max(_per_joint_rms(y, dof))), np.finfo(float).tiny)
            w_joint = 1.0 / np.maximum(joint_sigma, floor)
            w = np.tile(w_joint, N)
        else:
            w = np.asarray(weights, dtype=float).reshape(-1)
            if w.shape == (dof,):
                w = np.tile(w, N)
            if w.shape != (rows,) or not np.all(np.isfinite(w)) or np.any(w <= 0):
                raise ModelError("identification", f"weights must be positive and finite, one per joint ({dof}) or per row ({rows})")
        theta, _, std, cond = _solve(W * w[:, None], y * w, tol)
        r = y - W @ theta
        method = "wls"
    with np.errstate(divide="ignore"):
        relative = np.where(theta != 0, 100.0 * std / np.where(theta != 0, np.abs(theta), 1.0), np.inf)
    return Fit(names, theta, std, relative, cond, _per_joint_rms(r, dof), joint_sigma, method, N)


def identify(base_regressor: Regressor, samples: Samples, *, names: Sequence[str], method: str = "ols") -> Fit:
    """Base parameters from samples: stack the base regressor, then OLS (``"ols"``) or Gautier &
    Poignet's weighted LS (``"wls"``). `names` name the regressor's columns, in order."""
    if method not in ("ols", "wls"):
        raise ModelError("identification", f"unknown method {method!r} (expected 'ols' or 'wls')")
    W, y = stack(base_regressor, samples)
    return least_squares(W, y, dof=samples.rows, weights="joint" if method == "wls" else None, names=names)


# ---------------------------------------------------------------------------------------------------
# physically consistent standard parameters


def standard_names(links, drive_columns=()) -> list[str]:
    """Column names of the standard regressor: ``XX1 .. M1, XX2 ..`` (or ``XX_<name>`` for named
    links), then the drive columns' names."""
    labels = [str(k) for k in range(1, links + 1)] if isinstance(links, int) else [f"_{name}" for name in links]
    return [f"{p}{label}" for label in labels for p in STANDARD_PARAMETERS] + [name for name, _ in _drive_list(drive_columns)]


def _drive_list(drive_columns) -> list[tuple[str, str]]:
    items = list(drive_columns.items()) if isinstance(drive_columns, Mapping) else list(drive_columns)
    out = []
    for item in items:
        if not (isinstance(item, (tuple, list)) and len(item) == 2 and isinstance(item[0], str)):
            raise ModelError("drive columns", f"expected (name, kind) pairs, got {item!r}")
        if item[1] not in DRIVE_KINDS:
            raise ModelError("drive columns", f"{item[0]}: unknown kind {item[1]!r} (expected {', '.join(DRIVE_KINDS)})")
        out.append((item[0], item[1]))
    return out


def pseudo_inertia(pi10) -> np.ndarray:
    """The 4x4 pseudo-inertia J = [[tr(I)/2 1 - I, h], [h^T, m]] of one link's ten parameters
    (XX, XY, XZ, YY, YZ, ZZ, MX, MY, MZ, M). The link is physically consistent iff J > 0."""
    XX, XY, XZ, YY, YZ, ZZ, MX, MY, MZ, M = np.asarray(pi10, dtype=float)
    I = np.array([[XX, XY, XZ], [XY, YY, YZ], [XZ, YZ, ZZ]])
    J = np.empty((4, 4))
    J[:3, :3] = 0.5 * np.trace(I) * np.eye(3) - I
    J[:3, 3] = J[3, :3] = (MX, MY, MZ)
    J[3, 3] = M
    return J


def _log_cholesky(J: np.ndarray) -> np.ndarray:
    """theta = (alpha, d1, d2, d3, s12, s23, s13, t1, t2, t3) with J = U U^T (Rucker & Wensing 2022)."""
    P = np.eye(4)[::-1]
    U = P @ np.linalg.cholesky(P @ J @ P) @ P  # upper triangular, J = U U^T
    e = U[3, 3]
    return np.array([np.log(e), np.log(U[0, 0] / e), np.log(U[1, 1] / e), np.log(U[2, 2] / e),
                     U[0, 1] / e, U[1, 2] / e, U[0, 2] / e, U[0, 3] / e, U[1, 3] / e, U[2, 3] / e])


def _parameters_of(J: np.ndarray) -> np.ndarray:
    """The ten standard parameters of a pseudo-inertia (the inverse of `pseudo_inertia`)."""
    S = np.asarray(J, dtype=float)[:3, :3]
    I = np.trace(S) * np.eye(3) - S
    return np.array([I[0, 0], I[0, 1], I[0, 2], I[1, 1], I[1, 2], I[2, 2], J[0, 3], J[1, 3], J[2, 3], J[3, 3]])


def _pseudo_inertia_ca(pk, ca):
    """The pseudo-inertia (CasADi expression) of ten standard parameters: linear in them."""
    I = ca.vertcat(ca.horzcat(pk[0], pk[1], pk[2]), ca.horzcat(pk[1], pk[3], pk[4]), ca.horzcat(pk[2], pk[4], pk[5]))
    S = 0.5 * ca.trace(I) * ca.DM.eye(3) - I
    return ca.vertcat(ca.horzcat(S, pk[6:9]), ca.horzcat(pk[6:9].T, pk[9]))


def _make_physical(pi10: np.ndarray, floor: float = 1e-4) -> np.ndarray:
    """The pseudo-inertia of pi10 if it is positive definite, else the nearest one with its
    eigenvalues raised to `floor` times the largest magnitude."""
    J = pseudo_inertia(pi10)
    lam, V = np.linalg.eigh(J)
    if lam[0] > 0:
        return J
    lam = np.maximum(lam, floor * max(float(np.max(np.abs(lam))), 1e-9))
    return V @ np.diag(lam) @ V.T


@dataclass(frozen=True)
class PhysicalFit:
    """Physically consistent standard parameters and how they compare with least squares on the same
    samples: `residual_rms` (this fit) and `ls_residual_rms` (the LS fit) per joint, and
    `prediction_gap_rms`, the per-joint RMS of the difference of the two predicted torques."""

    names: tuple[str, ...]
    parameters: np.ndarray  # (p,) standard parameters, links then drive
    masses: np.ndarray  # (links,)
    pseudo_inertias: np.ndarray  # (links, 4, 4)
    min_eigenvalues: np.ndarray  # (links,) smallest eigenvalue of each pseudo-inertia
    residual_rms: np.ndarray
    ls_residual_rms: np.ndarray
    prediction_gap_rms: np.ndarray
    status: str
    iterations: int
    samples: int
    regularization: float  # the one used (raised if IPOPT failed with the one asked for)
    base_estimates: np.ndarray | None = None  # the base parameters of `parameters`, with `base` given

    def renamed(self, names: Sequence[str], order: Sequence[int]) -> PhysicalFit:
        """The same fit with the parameters in another order: parameter k of the result is
        parameter order[k] of this one, named names[k]."""
        order = list(order)
        if len(names) != len(self.names) or sorted(order) != list(range(len(self.names))):
            raise ModelError("physical fit", f"renamed needs {len(self.names)} names and a permutation of as many columns")
        return dataclasses.replace(self, names=tuple(names), parameters=self.parameters[order].copy())

    def to_dict(self) -> dict:
        return {
            "parameters": [{"name": n, "value": float(v)} for n, v in zip(self.names, self.parameters)],
            "regularization": self.regularization,
            "masses": [float(x) for x in self.masses],
            "min_eigenvalues": [float(x) for x in self.min_eigenvalues],
            "residual_rms": [float(x) for x in self.residual_rms],
            "ls_residual_rms": [float(x) for x in self.ls_residual_rms],
            "prediction_gap_rms": [float(x) for x in self.prediction_gap_rms],
            "status": self.status,
            "samples": int(self.samples),
        } | ({"base_parameters": [float(x) for x in self.base_estimates]} if self.base_estimates is not None else {})

    def to_json(self) -> str:
        return json.dumps(self.to_dict(), sort_keys=True, indent=2) + "\n"

    def summary(self) -> str:
        width = max([len("parameter")] + [len(n) for n in self.names])
        lines = [f"{'parameter':<{width}}  {'value':>14}"]
        lines += [f"{n:<{width}}  {v:>14.6g}" for n, v in zip(self.names, self.parameters)]
        lines += [
            "",
            f"solver:                          IPOPT, {self.status}, {self.iterations} iterations, regularization {self.regularization:g}",
            f"samples:                         {self.samples}",
            "smallest pseudo-inertia eigenvalue per link: " + "  ".join(f"{x:.3g}" for x in self.min_eigenvalues),
            "residual RMS per joint, physical: " + "  ".join(f"{x:.4g}" for x in self.residual_rms),
            "residual RMS per joint, LS:       " + "  ".join(f"{x:.4g}" for x in self.ls_residual_rms),
            "RMS of physical - LS torque:      " + "  ".join(f"{x:.4g}" for x in self.prediction_gap_rms),
        ]
        return "\n".join(lines) + "\n"


def physical_fit(
    standard_regressor: Regressor,
    samples: Samples,
    *,
    links,
    drive_columns=(),
    base_fit: Fit | None = None,
    base: BaseColumns | None = None,
    prior=None,
    regularization: float = 1e-6,
) -> PhysicalFit:
    """Standard parameters that fit the torques and are physically consistent.

    `standard_regressor(q, qd, qdd) -> (N, n, p)` has 10 columns per link (`STANDARD_PARAMETERS`
    order; `links` is their number or their names), then the drive columns, described by
    `drive_columns`: (name, kind) pairs (or a dict) in column order, kind one of `DRIVE_KINDS`.

    Each link's pseudo-inertia is J = U U^T with U its log-Cholesky factor (Rucker & Wensing 2022),
    U = e^alpha [[e^d1, s12, s13, t1], [0, e^d2, s23, t2], [0, 0, e^d3, t3], [0, 0, 0, 1]], so that
    every iterate has m > 0 and J > 0 (the density-realizable links). Rotor inertia, viscous and
    Coulomb friction are bounded below by 0, the Coulomb offset is free. IPOPT (through CasADi Opti,
    silent, deterministic) minimizes

        ||W pi - y||^2 + gamma sum_links lambda_max(J_ref)^2 D(J || J_ref) + gamma ||drive - drive_ref||^2

    where D(J || J_ref) = -log det(J_ref^-1 J) + tr(J_ref^-1 J) - 4 is the entropic (log-det) divergence
    of the pseudo-inertias (Lee & Wensing 2020), and gamma = `regularization` s_r^2, s_r the smallest
    non-zero singular value of W: the regularizer is at least as stiff as gamma ||pi - pi_ref||^2 near
    the reference, which pins the directions the data cannot see, yet moves the identifiable ones by
    only about `regularization` relative; and because -log det J grows without bound at the boundary,
    the optimum stays strictly inside (J > 0) even when least squares is not physical. The problem is
    solved in lifted form (pi and the log-Cholesky parameters both variables, tied by the equality
    J(pi) = U U^T), which converges in tens of iterations where the composed one needs hundreds; the
    returned link parameters are those of U U^T, positive definite by construction.

    The reference pi_ref: with `base_fit` (an OLS/WLS fit of the base parameters) and `base` (its
    `BaseColumns`), the LS estimate mapped to standard parameters (dependent ones from `prior`, or 0;
    independent ones beta - K pi_dependent); else `prior` (e.g. CAD values); else the minimum-norm LS
    solution. Links whose reference is not physical are moved to the nearest physical one first.
    Without a prior, what the data cannot see (the mass of a link turning about a vertical axis, say)
    takes arbitrary physical values: give a prior for meaningful standard parameters. The LS torques
    compared against are those of `base_fit` if given, else of the minimum-norm LS solution (the same
    torques as any base-parameter LS fit on these samples). With `base`, the result also carries
    the base parameters of its estimate (`base_estimates`), which `Fit.shift` compares with LS.
    """
    L = links if isinstance(links, int) else len(list(links))
    if isinstance(L, bool) or L < 1:
        raise ModelError("physical fit", f"links must be a positive count or a list of names, got {links!r}")
    drives = _drive_list(drive_columns)
    names = tuple(standard_names(links, drives))
    p = 10 * L + len(drives)
    W, y = stack(standard_regressor, samples)
    dof, N = samples.rows, samples.count
    if W.shape[1] != p:
        raise ModelError("physical fit", f"the regressor has {W.shape[1]} columns, {L} links and {len(drives)} drive columns make {p}")
    if W.shape[0] <= p:
        raise ModelError("physical fit", f"{W.shape[0]} equations are not more than the {p} parameters: record more samples")
    if not (isinstance(regularization, (int, float)) and regularization > 0):
        raise ModelError("physical fit", f"regularization must be a positive number, got {regularization!r}")

    if prior is not None:
        prior = np.asarray(prior, dtype=float).reshape(-1)
        if prior.shape != (p,) or not np.all(np.isfinite(prior)):
            raise ModelError("physical fit", f"prior must be {p} finite numbers")
    if base is not None and len(base.independent) + len(base.dependent) != p:
        raise ModelError("physical fit", f"base covers {len(base.independent) + len(base.dependent)} columns, the regressor has {p}")
    if base_fit is not None:
        if base is None:
            raise ModelError("physical fit", "base_fit needs base (the BaseColumns it was made with) to map it to standard parameters")
        if len(base_fit.estimates) != len(base.independent) or len(base.independent) + len(base.dependent) != p:
            raise ModelError("physical fit", "base_fit and base do not match the regressor")
        pi_ref = np.zeros(p)
        if prior is not None:
            pi_ref[base.dependent] = prior[base.dependent]
            pi_ref[base.independent] = base_fit.estimates - base.K @ prior[base.dependent]
        else:  # the smallest pi with these base parameters
            B = np.zeros((len(base.independent), p))
            B[:, base.independent] = np.eye(len(base.independent))
            B[:, base.dependent] = base.K
            pi_ref = np.linalg.lstsq(B, base_fit.estimates, rcond=None)[0]
        tau_ls = W[:, base.independent] @ base_fit.estimates
    else:
        pi_ls = np.linalg.lstsq(W, y, rcond=None)[0]
        tau_ls = W @ pi_ls
        pi_ref = prior if prior is not None else pi_ls

    Q, R = np.linalg.qr(W)  # ||W pi - y||^2 = ||R pi - Q^T y||^2 + const
    z = Q.T @ y
    sv = np.linalg.svd(W, compute_uv=False)
    s_r = float(np.min(sv[sv > _default_tol(W) * sv[0]]))
    lower = [DRIVE_KINDS[kind] for _, kind in drives]
    used = float(regularization)
    for attempt in range(3):  # should IPOPT fail, a 100 times stiffer regularization, twice at most
        result = _physical_solve(R, z, s_r, L, lower, pi_ref, used)
        if result is not None:
            break
        used *= 100.0
    else:
        raise ModelError("physical fit", f"IPOPT did not converge, even with the regularization raised to {used / 100:g}")
    links_pi, drive, stats = result
    estimate = np.concatenate([links_pi.reshape(-1), drive])
    Js = np.array([pseudo_inertia(x) for x in links_pi])
    tau = W @ estimate
    return PhysicalFit(
        names=names,
        parameters=estimate,
        masses=links_pi[:, 9].copy(),
        pseudo_inertias=Js,
        min_eigenvalues=np.array([np.linalg.eigvalsh(j)[0] for j in Js]),
        residual_rms=_per_joint_rms(y - tau, dof),
        ls_residual_rms=_per_joint_rms(y - tau_ls, dof),
        prediction_gap_rms=_per_joint_rms(tau - tau_ls, dof),
        status=str(stats.get("return_status", "")),
        iterations=int(stats.get("iter_count", 0)),
        samples=N,
        regularization=used,
        base_estimates=base.beta(estimate) if base is not None else None,
    )


def _physical_solve(R, z, s_r, L, lower, pi_ref, regularization):
    """One IPOPT solve of `physical_fit`'s problem; (link parameters (L, 10), drive, stats) or None."""
    import casadi as ca

    p = R.shape[1]
    gamma = regularization * s_r**2
    J_ref = [_make_physical(pi_ref[10 * k:10 * k + 10]) for k in range(L)]
    # start at the minimizer of the quadratic version (exact LS fit, pi_ref where the data are blind),
    # each link moved to the nearest physical one
    pi_start = np.linalg.lstsq(np.vstack([R, math.sqrt(gamma) * np.eye(p)]),
                               np.concatenate([z, math.sqrt(gamma) * pi_ref]), rcond=None)[0]
    opti = ca.Opti()
    theta = opti.variable(10 * L)
    pi = opti.variable(p)
    links_of_theta = []
    regularizer = 0
    for k in range(L):
        th = theta[10 * k:10 * k + 10]
        alpha, d1, d2, d3, s12, s23, s13, t1, t2, t3 = (th[i] for i in range(10))
        U = ca.exp(alpha) * ca.vertcat(
            ca.horzcat(ca.exp(d1), s12, s13, t1),
            ca.horzcat(0, ca.exp(d2), s23, t2),
            ca.horzcat(0, 0, ca.exp(d3), t3),
            ca.horzcat(0, 0, 0, 1),
        )
        J = ca.mtimes(U, U.T)
        opti.subject_to(_pseudo_inertia_ca(pi[10 * k:10 * k + 10], ca) == J)
        links_of_theta.append(J)
        lam_max = float(np.linalg.eigvalsh(J_ref[k])[-1])
        log_det = 2 * (4 * alpha + d1 + d2 + d3)  # log det U U^T, linear in theta
        trace = ca.trace(ca.mtimes(ca.DM(np.linalg.inv(J_ref[k])), _pseudo_inertia_ca(pi[10 * k:10 * k + 10], ca)))
        regularizer += gamma * lam_max**2 * (trace - log_det)
        start = _make_physical(pi_start[10 * k:10 * k + 10])
        opti.set_initial(th, _log_cholesky(start))
        opti.set_initial(pi[10 * k:10 * k + 10], _parameters_of(start))
    if len(lower):
        drive = pi[10 * L:]
        regularizer += gamma * ca.sumsqr(drive - ca.DM(pi_ref[10 * L:]))
        start = pi_start[10 * L:].copy()
        for i, bound in enumerate(lower):
            if bound is not None:
                opti.subject_to(drive[i] >= bound)
                start[i] = max(start[i], bound + 1e-6)
        opti.set_initial(drive, start)
    residual = ca.mtimes(ca.DM(R), pi) - ca.DM(z)
    opti.minimize((ca.sumsqr(residual) + regularizer) / s_r**2)
    opti.solver("ipopt", {"print_time": False, "ipopt.sb": "yes", "show_eval_warnings": False},
                {"print_level": 0, "tol": 1e-10, "max_iter": 500})
    try:
        sol = opti.solve()
    except RuntimeError:
        stats = opti.stats()
        if stats.get("return_status") != "Solved_To_Acceptable_Level":
            return None
        value = opti.debug.value
    else:
        value, stats = sol.value, sol.stats()
    links_pi = np.array([_parameters_of(np.array(value(J), dtype=float)) for J in links_of_theta])
    drive_values = np.array(value(pi), dtype=float).reshape(-1)[10 * L:]
    if not (np.all(np.isfinite(links_pi)) and np.all(np.isfinite(drive_values))):
        return None
    return links_pi, drive_values, stats
