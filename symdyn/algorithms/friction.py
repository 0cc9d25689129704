"""Joint friction F(qd) = B qd + Coulomb friction (Craig 6.9), asymmetric levels allowed."""

from __future__ import annotations

import sympy as sp

__all__ = ["drive", "friction_expressions", "friction"]


def drive(link) -> dict[str, sp.Expr]:
    """The drive parameters of a link's joint: rotor inertia reflected through the gear
    Ia = G^2 J_m, viscous Fv = b, Coulomb Fc = (c+ - c-)/2 and its offset Fo = (c+ + c-)/2 for the
    levels c+ (qd > 0) and c- (qd < 0)."""
    return {
        "Ia": link.gear_ratio**2 * link.motor_inertia,
        "Fv": link.viscous,
        "Fc": (link.coulomb_pos - link.coulomb_neg) / 2,
        "Fo": (link.coulomb_pos + link.coulomb_neg) / 2,
    }


def friction_expressions(drives, qd) -> list[sp.Expr]:
    """F_i = Fv qd_i + Fc sign(qd_i) + Fo sign(qd_i)^2 (`drive`; Fo vanishes when symmetric)."""
    out = []
    for dr, v in zip(drives, qd):
        s = sp.sign(v)
        out.append(dr["Fv"] * v + dr["Fc"] * s + dr["Fo"] * s**2)
    return out


def friction(d):
    record = d.recorder()
    return d.program("friction", record, [record(record.lower(x)) for x in friction_expressions(d.drives, d.qd)])
