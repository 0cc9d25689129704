"""Where example-robot-data keeps its URDFs (found from the installed package, never hard-coded),
and what comparing with Pinocchio on them needs: the file with the angles symdyn snaps, and
Pinocchio's configuration vector of joint angles."""

from __future__ import annotations

import math
import os
import sys
import sysconfig
from pathlib import Path

import numpy as np
import pytest


def robots_dir() -> Path:
    """The folder, or skip the test when example-robot-data is not installed."""
    path = find_robots_dir()
    if path is None:
        pytest.skip("example-robot-data is not installed")
    return path


def find_robots_dir() -> Path | None:
    candidates = []
    for key in ("purelib", "platlib", "data"):
        base = Path(sysconfig.get_paths()[key])
        candidates.append(base / "cmeel.prefix" / "share" / "example-robot-data" / "robots")
    candidates.append(Path(sys.prefix) / "share" / "example-robot-data" / "robots")
    for path in candidates:
        if path.is_dir():
            return path
    return None


def robot_file(relative: str) -> Path:
    path = robots_dir() / relative
    if not path.exists():
        pytest.skip(f"{relative} is not in this example-robot-data")
    return path


def snapped_copy(path: str, tmp_path, tolerance: float = 1e-6) -> str:
    """The URDF with every rpy angle and axis component that symdyn snaps written as its exact value
    (`symdyn.io.urdf.snapped`), so that Pinocchio sees the same kinematics."""
    from symdyn.io.urdf import snapped

    with open(path, encoding="utf-8") as file:
        text = snapped(file.read(), tolerance)
    (tmp_path / "snapped").mkdir(exist_ok=True)
    out = tmp_path / "snapped" / os.path.basename(path)
    out.write_text(text, encoding="utf-8")
    return str(out)


def configuration(model, q) -> np.ndarray:
    """Pinocchio's configuration of the joint angles q (a continuous joint takes (cos, sin))."""
    config = np.zeros(model.nq)
    for j in range(1, model.njoints):
        joint = model.joints[j]
        angle = q[joint.idx_v]
        if joint.nq == 2:
            config[joint.idx_q : joint.idx_q + 2] = (math.cos(angle), math.sin(angle))
        else:
            config[joint.idx_q] = angle
    return config
