"""Measured samples: the CSV of t, q, qd, qdd, tau (and tip wrenches), checked line by line, and
velocities and accelerations estimated from sampled positions (Savitzky-Golay, Schafer 2011)."""

from __future__ import annotations

import csv
import io
import math
import re
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..model.robot import ModelError

#: The fewest samples (CSV data rows) accepted.
MIN_SAMPLES = 10

#: How far from 1 a floating base's quaternion may be (the samples' rounding); it is then normalized.
QUATERNION_TOLERANCE = 1e-6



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


def _delimiter(text: str) -> str:
    """The separator of the columns: a comma, or the semicolon or tab of a header line that has no
    comma (a spreadsheet's export in a locale with decimal commas)."""
    header = next((line for line in text.splitlines() if line.strip()), "")
    if "," not in header:
        for separator in (";", "\t"):
            if separator in header:
                return separator
    return ","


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

    Columns are separated by commas, or by semicolons or tabs when the header line holds no comma
    (numbers keep a decimal point either way). Blank lines are skipped. `t`, when present, must increase strictly. With `parameters`, the file must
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

    reader = csv.reader(io.StringIO(text, newline=""), delimiter=_delimiter(text))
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
