"""Shared fixtures: random physically valid robots and random states."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp

import symdyn
from symdyn.model.builders import DH


def random_inertia(rng: np.random.Generator, scale: float = 0.1) -> tuple[float, ...]:
    """A physically valid inertia about the COM (Ixx, Iyy, Izz, Ixy, Iyz, Ixz): R diag(d) R^T with
    principal moments from the triangle inequality."""
    a, b = rng.uniform(0.2, 1.0, 2) * scale
    c = rng.uniform(abs(a - b) + 0.01 * scale, a + b)
    A = rng.normal(size=(3, 3))
    Q, _ = np.linalg.qr(A)
    I = Q @ np.diag([a, b, c]) @ Q.T
    return (I[0, 0], I[1, 1], I[2, 2], I[0, 1], I[1, 2], I[0, 2])


def random_chain(seed: int, n: int = 6, convention: str = "dh", prismatic=()) -> symdyn.Robot:
    """A random DH chain with exact +-pi/2 or 0 twists, random lengths, masses, COMs, inertias."""
    rng = np.random.default_rng(seed)
    rows = []
    for i in range(n):
        joint = "prismatic" if i in prismatic else "revolute"
        rows.append(
            DH(
                a=float(rng.choice([0.0, rng.uniform(-0.5, 0.5)])),
                alpha=[0, sp.pi / 2, -sp.pi / 2][rng.integers(3)],
                d=float(rng.uniform(-0.3, 0.3)),
                theta=float(rng.uniform(-1, 1)) if rng.random() < 0.3 else 0,
                joint=joint,
                mass=float(rng.uniform(0.5, 5)),
                com=tuple(rng.uniform(-0.2, 0.2, 3)),
                inertia=random_inertia(rng),
            )
        )
    build = symdyn.from_dh if convention == "dh" else symdyn.from_mdh
    return build(rows, name=f"random{seed}", gravity=tuple(rng.normal(size=3) * 5), tool=None)


def random_screw_model(seed: int, n: int):
    """Random screw-axis chains in the library's form (unit revolute and prismatic axes)."""
    rng = np.random.default_rng(seed)
    Mlist, Glist, S = [], [], []
    T0 = np.eye(4)
    for i in range(n + 1):
        A = rng.normal(size=(3, 3))
        Q, _ = np.linalg.qr(A)
        Q *= np.sign(np.linalg.det(Q))
        T = np.eye(4)
        T[:3, :3], T[:3, 3] = Q, rng.uniform(-0.3, 0.3, 3)
        Mlist.append(T)
        if i == n:
            break
        T0 = T0 @ T
        w = rng.normal(size=3)
        w /= np.linalg.norm(w)
        if i == 1:  # one prismatic joint
            S.append(np.r_[0, 0, 0, w])
        else:
            point = T0[:3, 3] + rng.uniform(-0.1, 0.1, 3)
            S.append(np.r_[w, -np.cross(w, point)])
        Ixx, Iyy, Izz, Ixy, Iyz, Ixz = random_inertia(rng)
        G = np.zeros((6, 6))
        G[:3, :3] = [[Ixx, Ixy, Ixz], [Ixy, Iyy, Iyz], [Ixz, Iyz, Izz]]
        G[3:, 3:] = np.eye(3) * rng.uniform(0.5, 3)
        Glist.append(G)
    return np.array(Mlist), np.array(Glist), np.array(S).T


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(12345)


def evaluate(program, **groups):
    """Evaluate a program on numbers: groups by input name (q=..., qd=..., p=...)."""
    f = program.evaluator()
    args = [groups[name] for name, _ in program.inputs]
    return np.array(f(*args), dtype=float)
