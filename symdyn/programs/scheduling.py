"""The order of a program's assignments for few live values: what the printed code computes when.

A straight-line program's values outnumber the registers many times over (the xArm7's RNEA
derivatives hold about 120 intermediates live at once, against 32 vector registers), and the
compilers allocate registers in the order the statements are written: GCC and Clang do not move
a statement far within a block, so each value live across a long stretch is spilled to the stack
and loaded back. `register_order` reorders the assignments by greedy list scheduling for register
pressure (Muchnick, "Advanced Compiler Design and Implementation", ch. 17, with the aim of
Sethi-Ullman numbering, fewest values held, on a DAG instead of a tree): among the statements whose operands
are all defined, the next is the one that ends the most live ranges (its operands' last uses) less
the one it starts, ties to the earlier in the recorded order. Outputs that are a variable alone
are stored right after its definition by the C and C++ templates (`stores_after`), so such a
variable ends its range there; any other output keeps what it reads live to the end.

The operations are the same; only their order changes (the operation counts, the values and the
numbering of the intermediates do not). On the xArm7 URDF the RNEA derivatives' stack accesses
fall from 2116 to 1750 and the LDL^T forward dynamics' from 423 to 369 (gcc 12 -O3
-march=native); `bench/bench_pin_casadi.py` measures the time.
"""

from __future__ import annotations

import heapq

from . import ir

__all__ = ["register_order", "stores_after"]


def register_order(program: ir.Program) -> ir.Program:
    """`program` with its assignments in the greedy register-pressure order (module docstring)."""
    assignments = program.assignments
    n = len(assignments)
    if n < 3:
        return program
    position = {v.index: k for k, v in enumerate(assignments)}
    operands = [_assignments_read(v.b, position) for v in assignments]
    readers: list[list[int]] = [[] for _ in range(n)]
    for k, read in enumerate(operands):
        for d in read:
            readers[d].append(k)
    # uses not yet scheduled; an output other than a bare variable is a use that never ends
    remaining = [len(r) for r in readers]
    for x in program.output_list():
        if x.kind != ir.VAR:
            for k in _assignments_read(x, position):
                remaining[k] += 1
    waiting = [len(o) for o in operands]
    done = bytearray(n)
    score = [0] * n

    def scored(k: int) -> int:
        ends = sum(1 for d in operands[k] if remaining[d] == 1)
        return ends - (1 if remaining[k] else 0)

    heap = []
    for k in range(n):
        if not waiting[k]:
            score[k] = scored(k)
            heap.append((-score[k], k))
    heapq.heapify(heap)
    order = []
    while heap:
        s, k = heapq.heappop(heap)
        if done[k] or -s != score[k]:
            continue  # scheduled, or an entry from before its score rose
        done[k] = 1
        order.append(k)
        for d in operands[k]:
            remaining[d] -= 1
            if remaining[d] == 1:  # its last reader, if ready, now ends its range
                for u in readers[d]:
                    if not done[u] and not waiting[u]:
                        score[u] += 1
                        heapq.heappush(heap, (-score[u], u))
        for u in readers[k]:
            waiting[u] -= 1
            if not waiting[u]:
                score[u] = scored(u)
                heapq.heappush(heap, (-score[u], u))
    if order == list(range(n)):
        return program
    return ir.Program(program.name, program.graph, program.inputs, tuple(assignments[k] for k in order),
                      program.outputs, program.doc)


def _assignments_read(x: ir.Node, position: dict) -> list[int]:
    """The positions of the assignments whose variables x's tree reads, once each, in order."""
    return sorted(position[i] for i in ir._variables_read(x) if i in position)


def stores_after(program: ir.Program) -> tuple[tuple[int, ...], ...]:
    """Per assignment, the (row-major) output entries that are its variable alone: what a C body
    stores right after the definition, ending the variable's range there."""
    position = {v.index: k for k, v in enumerate(program.assignments)}
    stores: list[list[int]] = [[] for _ in program.assignments]
    for entry, x in enumerate(program.output_list()):
        if x.kind == ir.VAR and x.index in position:
            stores[position[x.index]].append(entry)
    return tuple(tuple(s) for s in stores)
