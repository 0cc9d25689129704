"""The mass matrix M(q) (Craig 6.8), by whichever of two programs is shorter, plus the rotor
inertia G_r^2 J_m on the diagonal (K^T diag(G_r^2 J_m) K with a coupled transmission,
`symdyn.algorithms.friction`):

- recursion columns: column j = tau(q, 0, e_j) with gravity off, rows i >= j (M symmetric);
- the composite rigid body algorithm (Featherstone 6.2, `crba`), for Craig's recursion.

CRBA wins on arms with full inertia tensors such as the Panda, the columns on sparse ones such as
the UR5."""

from __future__ import annotations

from . import crba
from .friction import rotor_matrix
from ..programs.matrix import Matrix

__all__ = ["METHODS", "mass_matrix"]

METHODS = (
    "M(q), column j = tau(q, 0, e_j) without gravity, plus G_r^2 J_m on the diagonal (Craig 6.8)",
    "M(q) by the composite rigid body algorithm (Featherstone 6.2), plus G_r^2 J_m on the diagonal",
)


def mass_matrix(d):
    n = d.n
    record = d.recorder()
    M = Matrix.zeros(n, n)
    for j in range(n):
        d.report(f"mass_matrix (column {j + 1}/{n})")
        e_j = [1 if k == j else 0 for k in range(n)]
        column = d.run(record, d.zeros, e_j, gravity=False)
        for i in range(j, n):
            M[i, j] = M[j, i] = column[i]
    candidates = [(record, M)]
    if d.method == "craig":
        d.report("mass_matrix (composite rigid body algorithm)")
        other = d.recorder()
        candidates.append((other, crba.mass_matrix(d.dynamic, d.q, other, d.shared_kinematics(other), bodies=d.inertias(other))))

    def finish(recorder, matrix, doc):
        matrix = Matrix(matrix)
        for (i, j), value in sorted(rotor_matrix(d.drives, d.coupling).items()):
            matrix[i, j] = recorder(matrix[i, j] + recorder.lower(value))
        if d.coupling is not None:
            doc = doc.replace("G_r^2 J_m on the diagonal", "the rotors' K^T diag(G_r^2 J_m) K (a coupled transmission)")
        program = d.program("mass_matrix", recorder, matrix, doc=doc)
        size = program.operations()
        return size["mul"] + size["add"], program

    sizes = [finish(r, m, doc) for (r, m), doc in zip(candidates, METHODS)]
    return min(sizes, key=lambda s: s[0])[1]
