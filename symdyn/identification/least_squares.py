"""The base columns of a stacked regressor (Gautier 1991) and their ordinary or weighted least-squares
estimate with statistics (Gautier & Poignet 2001)."""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from ..model.robot import ModelError
from .samples import Samples

if TYPE_CHECKING:
    from .physical import PhysicalFit

Regressor = Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray]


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


def default_tol(W: np.ndarray) -> float:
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
    tol = default_tol(W) if tol is None else float(tol)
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
    measured: np.ndarray | None = None  # (N, rows) the torques fitted (the tip wrenches taken out)
    predicted: np.ndarray | None = None  # (N, rows) Y_b beta at this estimate
    t: np.ndarray | None = None  # (N,) the samples' times, when the data have them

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

    def summary(self, model=None) -> str:
        """A table of name, value, std, %std (and the model's own value beside them, `model` in the
        order of `names`), then the statistics, for the terminal."""
        width = max([len("parameter")] + [len(n) for n in self.names])
        lines = [f"{'parameter':<{width}}  {'value':>14}  {'std':>10}  {'%std':>8}" + (f"  {'model':>14}" if model is not None else "")]
        for k, (n, v, s, r) in enumerate(zip(self.names, self.estimates, self.std, self.relative_std)):
            rel = f"{r:8.2f}" if math.isfinite(r) and r < 1e6 else f"{'>1e6' if math.isfinite(r) or r > 0 else 'inf':>8}"
            lines.append(f"{n:<{width}}  {v:>14.6g}  {s:>10.3g}  {rel}" + (f"  {model[k]:>14.6g}" if model is not None else ""))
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


def per_joint_rms(r: np.ndarray, dof: int) -> np.ndarray:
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
    tol = default_tol(W)
    theta, r, std, cond = _solve(W, y, tol)
    joint_sigma = _joint_sigma(W, y, dof, tol)
    method = "ols"
    if weights is not None:
        if isinstance(weights, str):
            if weights != "joint":
                raise ModelError("identification", f"unknown weights {weights!r} (expected None, 'joint' or an array)")
            floor = 1e-9 * max(float(np.max(per_joint_rms(y, dof))), np.finfo(float).tiny)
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
    return Fit(names, theta, std, relative, cond, per_joint_rms(r, dof), joint_sigma, method, N,
               measured=y.reshape(N, dof), predicted=(W @ theta).reshape(N, dof))


def identify(base_regressor: Regressor, samples: Samples, *, names: Sequence[str], method: str = "ols") -> Fit:
    """Base parameters from samples: stack the base regressor, then OLS (``"ols"``) or Gautier &
    Poignet's weighted LS (``"wls"``). `names` name the regressor's columns, in order."""
    if method not in ("ols", "wls"):
        raise ModelError("identification", f"unknown method {method!r} (expected 'ols' or 'wls')")
    W, y = stack(base_regressor, samples)
    return least_squares(W, y, dof=samples.rows, weights="joint" if method == "wls" else None, names=names)
