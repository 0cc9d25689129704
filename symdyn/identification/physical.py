"""Physically consistent standard parameters: pseudo-inertias positive definite by a log-Cholesky
parameterization (Rucker & Wensing 2022), fitted with IPOPT (Lee, Wensing & Park 2020)."""

from __future__ import annotations

import dataclasses
import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from ..model.robot import ModelError
from .least_squares import BaseColumns, Fit, Regressor, default_tol, per_joint_rms, stack
from .samples import Samples

#: The ten standard parameters of one link, in column order.
STANDARD_PARAMETERS = ("XX", "XY", "XZ", "YY", "YZ", "ZZ", "MX", "MY", "MZ", "M")

#: Drive parameter kinds and their lower bounds in `physical_fit` (None: free). Rotor inertia
#: multiplies qdd_j, viscous friction qd_j, Coulomb friction sign(qd_j); the Coulomb offset (the even
#: part of an asymmetric Coulomb law, sign(qd_j)^2) may have either sign.
DRIVE_KINDS = {"rotor": 0.0, "viscous": 0.0, "coulomb": 0.0, "offset": None}
BOUND_TOLERANCE = 1e-6  # SI units (kg m^2, N m s, N m): a drive parameter this close to its bound is on it (IPOPT stops within about 1e-7 of it)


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
    lower_bounds: tuple = ()  # per parameter its lower bound (None: free), the links' ten free

    def renamed(self, names: Sequence[str], order: Sequence[int]) -> PhysicalFit:
        """The same fit with the parameters in another order: parameter k of the result is
        parameter order[k] of this one, named names[k]."""
        order = list(order)
        if len(names) != len(self.names) or sorted(order) != list(range(len(self.names))):
            raise ModelError("physical fit", f"renamed needs {len(self.names)} names and a permutation of as many columns")
        bounds = tuple(self.lower_bounds[k] for k in order) if self.lower_bounds else ()
        return dataclasses.replace(self, names=tuple(names), parameters=self.parameters[order].copy(), lower_bounds=bounds)

    def on_bounds(self) -> tuple[str, ...]:
        """The drive parameters the fit leaves on their lower bound 0 (within `BOUND_TOLERANCE`,
        IPOPT's interior point stops just off it): the data do not pull them off it, so their
        value is the bound's, not a measurement."""
        return tuple(n for n, v, lower in zip(self.names, self.parameters, self.lower_bounds)
                     if lower is not None and v - lower <= BOUND_TOLERANCE)

    def to_dict(self) -> dict:
        return {
            "parameters": [{"name": n, "value": float(v)} for n, v in zip(self.names, self.parameters)],
            "on_bounds": list(self.on_bounds()),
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
        bounded = set(self.on_bounds())
        lines = [f"{'parameter':<{width}}  {'value':>14}"]
        lines += [f"{n:<{width}}  {v:>14.6g}" if n not in bounded else f"{n:<{width}}  {0:>14g}  on its bound (>= 0)"
                  for n, v in zip(self.names, self.parameters)]
        lines += [
            "",
            f"solver:                          IPOPT, {self.status}, {self.iterations} iterations, regularization {self.regularization:g}",
            f"samples:                         {self.samples}",
            "smallest pseudo-inertia eigenvalue per link: " + "  ".join(f"{x:.3g}" for x in self.min_eigenvalues),
            "residual RMS per joint, physical: " + "  ".join(f"{x:.4g}" for x in self.residual_rms),
            "residual RMS per joint, LS:       " + "  ".join(f"{x:.4g}" for x in self.ls_residual_rms),
            "RMS of physical - LS torque:      " + "  ".join(f"{x:.4g}" for x in self.prediction_gap_rms),
        ]
        if bounded:
            names = [n for n in self.names if n in bounded]
            it = "it" if len(names) == 1 else "them"
            lines.append(f"warning: {', '.join(names)} on the bound 0: the samples do not determine {it} (excite "
                         f"those joints more, or fix {it} to known values)")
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
    s_r = float(np.min(sv[sv > default_tol(W) * sv[0]]))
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
        residual_rms=per_joint_rms(y - tau, dof),
        ls_residual_rms=per_joint_rms(y - tau_ls, dof),
        prediction_gap_rms=per_joint_rms(tau - tau_ls, dof),
        status=str(stats.get("return_status", "")),
        iterations=int(stats.get("iter_count", 0)),
        samples=N,
        regularization=used,
        base_estimates=base.beta(estimate) if base is not None else None,
        lower_bounds=(None,) * (10 * L) + tuple(lower),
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
