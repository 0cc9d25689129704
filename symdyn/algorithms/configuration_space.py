"""Craig's configuration-space form of the velocity terms (Craig 6.8, eq. 6.60):

    V(q, qd) = B(q) [qd qd] + C(q) [qd^2]

with [qd qd] = (qd1 qd2, qd1 qd3, ..., qd(n-1) qdn) and [qd^2] = (qd1^2, ..., qdn^2). Column j of
the centrifugal matrix C is V(q, e_j); the Coriolis column of the pair (j, k), j < k, is twice the
symmetric bilinear form of the recursion's velocity products at (e_j, e_k) (`craig`'s `qd2`), so
both come from the same recursion as V, with exact zeros for every other velocity."""

from __future__ import annotations

from . import rnea
from ..programs.matrix import Matrix

__all__ = ["pairs", "coriolis_b", "centrifugal_c"]


def pairs(n: int) -> list[tuple[int, int]]:
    """The velocity products of [qd qd] in order: (0, 1), (0, 2), ..., (n - 2, n - 1)."""
    return [(j, k) for j in range(n) for k in range(j + 1, n)]


def _supports(robot, i: int) -> set:
    """Link i and its ancestors: the links whose velocities reach link i."""
    out = {i}
    while robot.links[i].parent >= 0:
        i = robot.links[i].parent
        out.add(i)
    return out


def _unit(n: int, j: int) -> list:
    return [1 if i == j else 0 for i in range(n)]


def coriolis_b(d):
    """B(q), n x n(n-1)/2. Column (j, k) is twice the bilinear pass at (e_j, e_k), which is zero
    outside k's subtree, and is an exact zero column when j's link is not k's or one of its
    ancestors (the two velocities meet in no link); for a one-velocity joint k inside it the pass
    is linear in the angular velocity a_j that e_j gives k's parent (the only trace of e_j there), so when fewer axes than
    such j carry a non-zero a_j the passes run once per axis (`craig`'s `carry`) and column (j, k)
    is their combination with a_j's entries: at most 3 passes per k instead of one per pair."""
    record = d.recorder()
    n = d.n
    robot = d.dynamic
    link_of = [i for i, link in enumerate(robot.links) for _ in range(link.joint_model.nv)]
    w = {}  # per velocity j, the angular velocity of every link under qd = e_j

    def angular(j):
        if j not in w:
            w[j] = rnea.angular_velocities(robot, _unit(n, j), d.shared_kinematics(record), record)
        return w[j]

    columns = {}
    for k in range(n):
        i = link_of[k]
        p = robot.links[i].parent
        reach = _supports(robot, i)
        js = [j for j in range(k) if link_of[j] in reach]
        columns.update({(j, k): [0] * n for j in range(k) if link_of[j] not in reach})
        if robot.links[i].joint_model.nv == 1 and p >= 0 and d.method == "craig":
            carried = {j: angular(j)[p] for j in js}
            carried = {j: a for j, a in carried.items() if any(x != 0 for x in a)}
            used = [x for x in range(3) if any(a[x] != 0 for a in carried.values())]
            if len(used) < len(carried):
                d.report(f"coriolis_b (qd{k + 1}, by axis)")
                axes = {x: d.run(record, d.zeros, d.zeros, gravity=False, qd2=_unit(n, k), carry={i: _unit(3, x)})
                        for x in used}
                for j in js:
                    if j not in carried:
                        columns[j, k] = [0] * n
                        continue
                    a = [record(2 * x) for x in carried[j]]
                    columns[j, k] = [record(sum(axes[x][r] * a[x] for x in used)) for r in range(n)]
                continue
        for j in js:
            d.report(f"coriolis_b (qd{j + 1} qd{k + 1})")
            half = d.run(record, _unit(n, j), d.zeros, gravity=False, qd2=_unit(n, k))
            columns[j, k] = [record(2 * x) for x in half]
    ordered = [columns[pair] for pair in pairs(n)]
    B = Matrix(n, len(ordered), lambda r, c: ordered[c][r]) if ordered else Matrix.zeros(n, 1)
    return d.program("coriolis_b", record, B)


def centrifugal_c(d):
    """C(q), n x n: column j = V(q, e_j)."""
    record = d.recorder()
    n = d.n
    columns = [d.run(record, _unit(n, j), d.zeros, gravity=False) for j in range(n)]
    return d.program("centrifugal_c", record, Matrix(n, n, lambda i, j: columns[j][i]))
