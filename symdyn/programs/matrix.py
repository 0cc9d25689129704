"""A small matrix for any scalar type: SymPy expressions, IR nodes (`symdyn.programs.ir`), numbers.

The recursions are written once with it (spatial_v2's "the recursion does not care what its
numbers are"): `*` is the matrix product (and a scalar one), `+`, `-`, `.T`, `dot`, `cross`,
`applyfunc`, slicing and block assignment read as with `sympy.Matrix`.

Storage is SymPy's own (its sparse DomainMatrix, `sympy.polys.matrices.sdm`): the non-zero entries
by row, in the order SymPy's operations put them, so that `applyfunc(record)` names a product's
entries in the order SymPy names them. An entry is stored when it is not an exact zero (`x != 0`;
assignment and results test `bool(x)`, as SymPy does); a sum of products is built in one step
(`total`: `sympy.Add(*terms)` for SymPy scalars, as `sympy.Matrix` does, `Graph.sum` for IR
nodes). A matrix converts to NumPy and SymPy through `__array__` (`sympy.Matrix(M)`).
"""

from __future__ import annotations

from typing import Callable, Iterator

import sympy as sp

from .ir import Node

__all__ = ["Matrix", "total"]


def total(terms: list):
    """The sum of `terms` in one step, as the scalars' type builds it: `sympy.Add(*terms)` for SymPy
    (what `sympy.Matrix` products build), `Graph.sum` for IR nodes (SymPy values among them
    lowered), else left to right."""
    for t in terms:
        if isinstance(t, Node):  # SymPy values among nodes are lowered into the nodes' graph
            g = t.g
            return g.sum([g.node(x) for x in terms])
    for t in terms:
        if isinstance(t, sp.Basic):
            return sp.Add(*terms)
    return sum(terms)


def _is_matrix(x) -> bool:
    """A matrix operand (this type, SymPy's, a 2-D array); scalars include NumPy's 0-d ones."""
    shape = getattr(x, "shape", None)
    return shape is not None and len(shape) == 2


def _ordered(keys) -> list:
    """Row or column indices in the order SymPy iterates its sets of them (ascending); a list of
    one key is not sorted (most rows here hold one to three keys)."""
    keys = list(keys)
    if len(keys) > 1:
        keys.sort()
    return keys


def _split(A: dict, B: dict) -> tuple[list, list, list]:
    """The keys of both, of A alone and of B alone, each `_ordered` (one pass over each dict)."""
    both, alone = [], []
    for k in A:
        (both if k in B else alone).append(k)
    other = [k for k in B if k not in A] if len(both) < len(B) else []
    return _ordered(both), _ordered(alone), _ordered(other)


class Matrix:
    """A rows x cols matrix of any scalars (see the module docstring).

    Matrix(rows) from nested lists, Matrix(entries) a column from a flat sequence, Matrix(r, c,
    entries) from a flat row-major sequence or a function of (i, j), Matrix(M) a copy of a matrix
    (this type, SymPy's, or anything with a 2-D `shape` and [i, j] indexing)."""

    __slots__ = ("rows", "cols", "_d")
    __hash__ = None
    __array_ufunc__ = None  # NumPy scalars and arrays defer to these operators

    def __init__(self, *args):
        if len(args) == 3:
            rows, cols, entries = args
            flat = [entries(i, j) for i in range(rows) for j in range(cols)] if callable(entries) else list(entries)
        elif len(args) == 1:
            (data,) = args
            shape = getattr(data, "shape", None)
            if shape is not None and len(shape) == 2:
                rows, cols = shape
                flat = [data[i, j] for i in range(rows) for j in range(cols)]
            else:
                data = list(data)
                if not data:
                    rows, cols, flat = 0, 0, []
                elif isinstance(data[0], (list, tuple)):
                    rows, cols = len(data), len(data[0])
                    if any(len(r) != cols for r in data):
                        raise ValueError("the rows differ in length")
                    flat = [x for r in data for x in r]
                else:
                    rows, cols, flat = len(data), 1, data
        else:
            raise TypeError("Matrix(rows), Matrix(entries) or Matrix(rows, cols, entries)")
        if len(flat) != rows * cols:
            raise ValueError(f"{len(flat)} entries for a {rows}x{cols} matrix")
        self.rows, self.cols = rows, cols
        d: dict = {}
        for k, x in enumerate(flat):
            if x != 0:
                i, j = divmod(k, cols)
                row = d.get(i)
                if row is None:
                    d[i] = {j: x}
                else:
                    row[j] = x
        self._d = d

    @classmethod
    def _new(cls, rows: int, cols: int, d: dict) -> "Matrix":
        M = cls.__new__(cls)
        M.rows, M.cols, M._d = rows, cols, d
        return M

    @classmethod
    def zeros(cls, rows: int, cols: int | None = None) -> "Matrix":
        return cls._new(rows, rows if cols is None else cols, {})

    @classmethod
    def eye(cls, n: int) -> "Matrix":
        return cls._new(n, n, {i: {i: 1} for i in range(n)})

    @classmethod
    def of(cls, x) -> "Matrix":
        """`x` as this type (a copy only when it is not one already)."""
        return x if isinstance(x, cls) else cls(x)

    def copy(self) -> "Matrix":
        return self._new(self.rows, self.cols, {i: dict(r) for i, r in self._d.items()})

    # -- shape and entries
    @property
    def shape(self) -> tuple[int, int]:
        return self.rows, self.cols

    def __len__(self) -> int:
        return self.rows * self.cols

    def __iter__(self) -> Iterator:
        d, cols = self._d, self.cols
        for i in range(self.rows):
            row = d.get(i)
            if row is None:
                yield from (0,) * cols
            else:
                for j in range(cols):
                    yield row.get(j, 0)

    def tolist(self) -> list[list]:
        d = self._d
        return [[d.get(i, {}).get(j, 0) for j in range(self.cols)] for i in range(self.rows)]

    def __array__(self, dtype=None, copy=None):
        import numpy

        out = numpy.empty(self.shape, dtype=object)
        for i, row in enumerate(self.tolist()):
            out[i, :] = row
        return out if dtype is None else out.astype(dtype)

    def _index(self, k: int, n: int) -> int:
        if not -n <= k < n:
            raise IndexError(f"index {k} out of range for {n}")
        return k % n

    def _flat(self, k: int) -> tuple[int, int]:
        return divmod(self._index(k, len(self)), self.cols)

    def _range(self, key, n: int) -> list[int]:
        if isinstance(key, slice):
            return list(range(n)[key])
        if isinstance(key, (list, tuple)):
            return [self._index(k, n) for k in key]
        return [self._index(key, n)]

    def __getitem__(self, key):
        """M[k] (row-major), M[a:b] (a list), M[i, j], and submatrices M[:3, :3], M[:, j], M[rows, cols]."""
        if isinstance(key, tuple):
            i, j = key
            if isinstance(i, int) and isinstance(j, int):
                return self._d.get(self._index(i, self.rows), {}).get(self._index(j, self.cols), 0)
            return self._extract(self._range(i, self.rows), self._range(j, self.cols))
        if isinstance(key, slice):
            flat = list(self)
            return flat[key]
        i, j = self._flat(key)
        return self._d.get(i, {}).get(j, 0)

    def _extract(self, rows: list[int], cols: list[int]) -> "Matrix":
        """The submatrix of `rows` x `cols` (SymPy's `SDM.extract`)."""
        rowmap: dict = {}
        colmap: dict = {}
        for i2, i1 in enumerate(rows):
            rowmap.setdefault(i1, []).append(i2)
        for j2, j1 in enumerate(cols):
            colmap.setdefault(j1, []).append(j2)
        d = {}
        for i1 in _ordered(k for k in rowmap if k in self._d):
            row1 = self._d[i1]
            row2 = {}
            for j1 in _ordered(k for k in colmap if k in row1):
                for j2 in colmap[j1]:
                    row2[j2] = row1[j1]
            if row2:
                for i2 in rowmap[i1]:
                    d[i2] = dict(row2)
        return self._new(len(rows), len(cols), d)

    def _set(self, i: int, j: int, x) -> None:
        """One entry (SymPy's `SDM.setitem`: a falsy value removes it)."""
        d = self._d
        if x:
            row = d.get(i)
            if row is None:
                d[i] = {j: x}
            else:
                row[j] = x
        else:
            row = d.get(i)
            if row is not None and j in row:
                del row[j]
                if not row:
                    del d[i]

    def __setitem__(self, key, value):
        """M[k] = x, M[i, j] = x, and blocks M[:3, :3] = A, M[:3, j] = v (entries copied row-major)."""
        if isinstance(key, tuple):
            i, j = key
            if isinstance(i, int) and isinstance(j, int):
                self._set(self._index(i, self.rows), self._index(j, self.cols), value)
                return
            rows, cols = self._range(i, self.rows), self._range(j, self.cols)
            block = Matrix.of(value)
            if block.shape != (len(rows), len(cols)):
                raise ValueError(f"a {block.rows}x{block.cols} block for {len(rows)}x{len(cols)} entries")
            for a, r in enumerate(rows):
                for b, c in enumerate(cols):
                    self._set(r, c, block[a, b])
            return
        self._set(*self._flat(key), value)

    # -- structure
    @property
    def T(self) -> "Matrix":
        out: dict = {}
        for i, row in self._d.items():
            for j, x in row.items():
                r = out.get(j)
                if r is None:
                    out[j] = {i: x}
                else:
                    r[i] = x
        return self._new(self.cols, self.rows, out)

    def applyfunc(self, f: Callable) -> "Matrix":
        """f of every entry: of the stored ones in storage order (SymPy's `applyfunc`), then once of 0
        for the others."""
        d = {}
        for i, row in self._d.items():
            r = {}
            for j, x in row.items():
                y = f(x)
                if y != 0:
                    r[j] = y
            if r:
                d[i] = r
        if sum(len(r) for r in self._d.values()) < len(self):
            zero = f(0)
            if zero != 0:
                stored = self._d
                return Matrix(self.rows, self.cols, lambda i, j: d.get(i, {}).get(j, 0) if j in stored.get(i, {}) else zero)
        return self._new(self.rows, self.cols, d)

    def row_join(self, other) -> "Matrix":
        """[self, other] (SymPy's `SDM.hstack`)."""
        other = Matrix.of(other)
        if self.cols == 0 and self.rows != other.rows:
            return other.copy()
        if self.rows != other.rows:
            raise ValueError("row_join of matrices with different numbers of rows")
        d = {i: dict(r) for i, r in self._d.items()}
        for i, row in other._d.items():
            r = d.get(i)
            if r is None:
                d[i] = r = {}
            for j, x in row.items():
                r[j + self.cols] = x
        return self._new(self.rows, self.cols + other.cols, d)

    def col_join(self, other) -> "Matrix":
        """[self; other] (SymPy's `SDM.vstack`)."""
        other = Matrix.of(other)
        if self.rows == 0 and self.cols != other.cols:
            return other.copy()
        if self.cols != other.cols:
            raise ValueError("col_join of matrices with different numbers of columns")
        d = {i: dict(r) for i, r in self._d.items()}
        for i, row in other._d.items():
            d[i + self.rows] = dict(row)
        return self._new(self.rows + other.rows, self.cols, d)

    @classmethod
    def hstack(cls, *blocks) -> "Matrix":
        out = cls.of(blocks[0])
        for b in blocks[1:]:
            out = out.row_join(b)
        return out

    @classmethod
    def vstack(cls, *blocks) -> "Matrix":
        out = cls.of(blocks[0])
        for b in blocks[1:]:
            out = out.col_join(b)
        return out

    # -- arithmetic
    def _map(self, f: Callable) -> "Matrix":
        d = {}
        for i, row in self._d.items():
            r = {}
            for j, x in row.items():
                y = f(x)
                if y:
                    r[j] = y
            if r:
                d[i] = r
        return self._new(self.rows, self.cols, d)

    def __add__(self, other) -> "Matrix":
        """Entrywise sums (SymPy's `binop_dict`: rows and columns both have first, then each alone)."""
        if not _is_matrix(other):
            return NotImplemented
        other = Matrix.of(other)
        if self.shape != other.shape:
            raise ValueError(f"adding a {self.rows}x{self.cols} and a {other.rows}x{other.cols} matrix")
        A, B = self._d, other._d
        d = {}

        def keep(i, r):
            if r:
                d[i] = r

        rows_both, rows_a, rows_b = _split(A, B)
        for i in rows_both:
            Ai, Bi = A[i], B[i]
            r = {}
            both, alone, other = _split(Ai, Bi)
            for j in both:
                x = Ai[j] + Bi[j]
                if x:
                    r[j] = x
            for j in alone:
                if Ai[j]:
                    r[j] = Ai[j]
            for j in other:
                if Bi[j]:
                    r[j] = Bi[j]
            keep(i, r)
        for i in rows_a:
            keep(i, {j: x for j, x in A[i].items() if x})
        for i in rows_b:
            keep(i, {j: x for j, x in B[i].items() if x})
        return self._new(self.rows, self.cols, d)

    def __neg__(self) -> "Matrix":
        return self._map(lambda x: -x)

    def __sub__(self, other) -> "Matrix":
        if not _is_matrix(other):
            return NotImplemented
        return self + (-Matrix.of(other))

    def __mul__(self, other) -> "Matrix":
        """The matrix product (SymPy's `sdm_matmul_exraw`: entry (i, j) the one-step `total` of the
        products of the stored pairs, k ascending), or every entry times a scalar."""
        if not _is_matrix(other):
            return self._map(lambda x: x * other)
        B = Matrix.of(other)
        if self.cols != B.rows:
            raise ValueError(f"multiplying a {self.rows}x{self.cols} by a {B.rows}x{B.cols} matrix")
        Bd = B._d
        d = {}
        for i, Ai in self._d.items():
            terms: dict = {}
            for k in _ordered([k for k in Ai if k in Bd]):
                a = Ai[k]
                for j, b in Bd[k].items():
                    t = terms.get(j)
                    if t is None:
                        terms[j] = [a * b]
                    else:
                        t.append(a * b)
            r = {}
            for j, t in terms.items():
                x = t[0] if len(t) == 1 else total(t)
                if x:
                    r[j] = x
            if r:
                d[i] = r
        return self._new(self.rows, B.cols, d)

    def __rmul__(self, other) -> "Matrix":
        return self._map(lambda x: other * x)

    def __truediv__(self, other) -> "Matrix":
        return self._map(lambda x: x / other)

    def dot(self, other):
        """sum_k a_k b_k of two vectors (any orientation), in one step (`total`)."""
        b = list(Matrix.of(other))
        a = list(self)
        if len(a) != len(b) or 1 not in self.shape:
            raise ValueError("dot of vectors of different lengths")
        terms = [x * y for x, y in zip(a, b) if x != 0 and y != 0]
        if not terms:
            return 0
        s = terms[0] if len(terms) == 1 else total(terms)
        return s if s else 0

    def cross(self, other) -> "Matrix":
        """a x b of two 3-vectors, in the shape of `self`."""
        b = Matrix.of(other)
        if len(self) != 3 or len(b) != 3:
            raise ValueError("cross product of vectors that are not 3-vectors")
        a0, a1, a2 = self._components()
        b0, b1, b2 = b._components()
        return Matrix(self.rows, self.cols, (a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0))

    def _components(self) -> list:
        """The entries of a vector (either orientation) in order, 0 where none is stored."""
        d = self._d
        if self.cols == 1:
            return [d[i].get(0, 0) if i in d else 0 for i in range(self.rows)]
        row = d.get(0, {})
        return [row.get(j, 0) for j in range(self.cols)]

    # -- comparison and printing
    def __eq__(self, other) -> bool:
        if not _is_matrix(other):
            return NotImplemented
        other = Matrix.of(other)
        return self.shape == other.shape and all(x == y for x, y in zip(self, other))

    def __repr__(self) -> str:
        return f"Matrix({self.tolist()!r})"
