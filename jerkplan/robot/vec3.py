"""Component-first batched 3-vector and 3x3 algebra for the vectorised dynamics.

Layout: a batch of 3-vectors has shape (3, B), a batch of 3x3 matrices (3, 3, B); constants
broadcast as (3, 1) and (3, 3, 1). Component-first keeps every elementwise operation on long
contiguous rows, which is what makes the batched dynamics fast in numpy.

The batched expressions draw their (B,) arrays from a caller-owned ``WorkArrays``: never reused
within one computation, reused by the next one on the same object (see ``WorkArrays``).
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]


def exp_so3(w: Array) -> Array:
    """Rotation matrices exp([w]x) for rotation vectors w of shape (..., 3); returns (..., 3, 3).

    Rodrigues' formula with series expansions below 1e-4 rad (error < 1e-17).
    """
    th2 = np.einsum("...i,...i->...", w, w)
    th = np.sqrt(th2)
    small = th < 1e-4
    ths = np.where(small, 1.0, th)
    a = np.where(small, 1.0 - th2 / 6.0, np.sin(ths) / ths)
    b = np.where(small, 0.5 - th2 / 24.0, (1.0 - np.cos(ths)) / (ths * ths))
    x, y, z = w[..., 0], w[..., 1], w[..., 2]
    zero = np.zeros_like(x)
    K = np.stack(
        (np.stack((zero, -z, y), -1), np.stack((z, zero, -x), -1), np.stack((-y, x, zero), -1)),
        -2,
    )
    K2 = K @ K
    eye = np.eye(3)
    return np.asarray(eye + a[..., None, None] * K + b[..., None, None] * K2)


def rotation_angle(R: Array) -> Array:
    """Angle in rad (0..pi) of rotation matrices R (..., 3, 3); returns (...).

    atan2 of the sine (from the skew part) and cosine (from the trace), accurate at small angles.
    """
    tr = R[..., 0, 0] + R[..., 1, 1] + R[..., 2, 2]
    sx = R[..., 2, 1] - R[..., 1, 2]
    sy = R[..., 0, 2] - R[..., 2, 0]
    sz = R[..., 1, 0] - R[..., 0, 1]
    s = 0.5 * np.sqrt(sx * sx + sy * sy + sz * sz)
    return np.asarray(np.arctan2(s, 0.5 * (tr - 1.0)))


# --- Structurally sparse components ------------------------------------------------------------
#
# A component ("entry") of a batched vector or matrix is None (identically zero), a Python float
# (the same for every sample) or a (B,) array. Expressions over entries fold constants and skip
# zeros, so the structure of a kinematic chain (axes along coordinate axes, planar motion, fixed
# or planar roots) removes work by itself, for any robot, without special cases. A returned array
# may be one of the inputs: entries are never modified in place unless freshly built by the caller.

Entry = float | Array | None
V3 = tuple[Entry, Entry, Entry]
M3 = tuple[V3, V3, V3]  # a 3x3 matrix by rows
Term = tuple[float, Entry, Entry]  # (c, x, y) stands for c x y

ZERO_TOL = 1e-15  # constants below this (rounding noise of rpy rotations) are taken as zeros


def const(x: float) -> Entry:
    """A constant entry: None when |x| < ZERO_TOL."""
    return None if abs(x) < ZERO_TOL else float(x)


def const3(v: Array) -> V3:
    return const(v[0]), const(v[1]), const(v[2])


def dense(x: Entry, B: int) -> Array:
    """The entry as a (B,) array (the entry itself if it is one)."""
    if isinstance(x, np.ndarray):
        return x
    return np.full(B, 0.0 if x is None else x)


# Terms of one component i of common vector expressions, scaled by c (for ``Algebra.lc``).


def cross_terms(a: V3, b: V3, i: int, c: float = 1.0) -> list[Term]:
    """Terms of c (a x b)_i."""
    j, k = _NEXT[i]
    return [(c, a[j], b[k]), (-c, a[k], b[j])]


def matvec_terms(M: M3, v: V3, i: int, c: float = 1.0) -> list[Term]:
    """Terms of c (M v)_i for M given by its rows."""
    r = M[i]
    return [(c, r[0], v[0]), (c, r[1], v[1]), (c, r[2], v[2])]


_NEXT = ((1, 2), (2, 0), (0, 1))


class WorkArrays:
    """Caller-owned float64 work arrays for batched entry expressions, reused across calls.

    ``begin(B)`` opens one computation and yields its ``Algebra``. Within a computation every
    array the algebra hands out is distinct from every other one it hands out (no reuse, so no
    liveness guess is ever needed); the next ``begin`` hands the same arrays out again and
    overwrites them. So an array obtained from a computation is valid only until the next
    ``begin`` on the same object: results meant to outlive it must be copied out (the dynamics
    functions of ``batch`` return copies). Arrays are allocated on first need and kept, at the
    largest B seen (a smaller B gets leading slices); ``clear`` frees them.

    Not thread-safe: use one object per thread. Nested or concurrent ``begin`` on the same
    object raises RuntimeError (best-effort detection of sharing).
    """

    def __init__(self) -> None:
        self._bufs: list[Array] = []
        self._cap = 0
        self._busy = False

    @property
    def nbytes(self) -> int:
        """Bytes held by the work arrays."""
        return 8 * self._cap * len(self._bufs)

    def clear(self) -> None:
        """Free every work array (the object stays usable)."""
        if self._busy:
            raise RuntimeError("WorkArrays.clear during a computation")
        self._bufs, self._cap = [], 0

    @contextlib.contextmanager
    def begin(self, B: int) -> Iterator[Algebra]:
        """Open a computation on batches of B samples; yields its ``Algebra``."""
        if self._busy:
            raise RuntimeError(
                "workspace already in use: one per thread, and no nested computations"
            )
        self._busy = True
        try:
            if self._cap < B:
                self._bufs, self._cap = [], B
            yield Algebra(B, self._cap, self._bufs)
        finally:
            self._busy = False


class Algebra:
    """Entry expressions on batches of B samples, drawing (B,) arrays from a ``WorkArrays``.

    Every array it returns is new to this computation (or one of the inputs, see ``lc``); none
    is written again during the computation. Obtain it from ``WorkArrays.begin``.
    """

    __slots__ = ("B", "_bufs", "_cap", "_n", "_tmp")

    def __init__(self, B: int, cap: int, bufs: list[Array]) -> None:
        self.B = B
        self._cap = cap
        self._bufs = bufs
        self._n = 0
        self._tmp: Array | None = None

    def take(self) -> Array:
        """A (B,) work array not handed out before in this computation (uninitialised)."""
        i = self._n
        self._n = i + 1
        if i < len(self._bufs):
            b = self._bufs[i]
        else:
            b = np.empty(self._cap)
            self._bufs.append(b)
        return b if self._cap == self.B else b[: self.B]

    def lc(self, *terms: Term) -> Entry:
        """sum c x y over ``terms``, folding constants and zeros (a new array, or the input
        itself for a single unit term)."""
        k = 0.0
        items: list[tuple[float, Array, Array | None]] = []
        for c, x, y in terms:
            if x is None or y is None or c == 0.0:
                continue
            if not isinstance(x, np.ndarray):
                if not isinstance(y, np.ndarray):
                    k += c * x * y
                    continue
                x, y = y, x
            if isinstance(y, np.ndarray):
                items.append((c, x, y))
            else:
                cy = c * y
                if cy != 0.0:
                    items.append((cy, x, None))
        if not items:
            return None if k == 0.0 else k
        first = -1
        for i, (c, _, y) in enumerate(items):
            if y is not None and (first < 0 or c == 1.0):
                first = i
                if c == 1.0:
                    break
        if first < 0:
            first = next((i for i, it in enumerate(items) if it[0] == 1.0), 0)
        c, x, y = items.pop(first)
        if y is None and not items and k == 0.0 and c == 1.0:
            return x
        acc = self.take()
        if y is not None:
            np.multiply(x, y, out=acc)
            if c != 1.0:
                acc *= c
        elif c == 1.0 and items and items[0][2] is None and items[0][0] in (1.0, -1.0):
            c2, x2, _ = items.pop(0)
            (np.add if c2 == 1.0 else np.subtract)(x, x2, out=acc)
        elif c == 1.0 and not items:
            np.add(x, k, out=acc)
            return acc
        elif c == -1.0:
            np.negative(x, out=acc)
        else:
            np.multiply(x, c, out=acc)
        for c, x, y in items:
            if y is None:
                if c == 1.0:
                    acc += x
                    continue
                if c == -1.0:
                    acc -= x
                    continue
                tmp = self._scratch()
                np.multiply(x, c, out=tmp)
            else:
                tmp = self._scratch()
                np.multiply(x, y, out=tmp)
                if c == -1.0:
                    acc -= tmp
                    continue
                if c != 1.0:
                    tmp *= c
            acc += tmp
        if k != 0.0:
            acc += k
        return acc

    def _scratch(self) -> Array:
        """The computation's one scratch array, private to ``lc`` (never returned)."""
        if self._tmp is None:
            self._tmp = self.take()
        return self._tmp

    def vec3(self, terms: list[list[Term]]) -> V3:
        """The 3-vector whose component i is the sum of ``terms[i]``."""
        return self.lc(*terms[0]), self.lc(*terms[1]), self.lc(*terms[2])

    def add3(self, a: V3, b: V3) -> V3:
        return self.vec3([[(1.0, a[i], 1.0), (1.0, b[i], 1.0)] for i in range(3)])

    def cross3(self, a: V3, b: V3) -> V3:
        """a x b."""
        return self.vec3([cross_terms(a, b, i) for i in range(3)])

    def matvec3(self, M: M3, v: V3) -> V3:
        """M v for a matrix given by its rows."""
        return self.vec3([matvec_terms(M, v, i) for i in range(3)])

    def div(self, a: Entry, b: Entry) -> Entry:
        """a / b for a non-zero b."""
        if a is None:
            return None
        assert b is not None
        if not isinstance(a, np.ndarray) and not isinstance(b, np.ndarray):
            return a / b
        out = self.take()
        np.divide(a, b, out=out)
        return out

    def sym_inverse3(self, M: M3) -> M3:
        """Inverse of a symmetric 3x3 matrix of entries (upper triangle read), by the adjugate."""
        a, b, c = M[0]
        d, e = M[1][1], M[1][2]
        f = M[2][2]
        lc = self.lc
        A = lc((1.0, d, f), (-1.0, e, e))
        B = lc((1.0, c, e), (-1.0, b, f))
        C = lc((1.0, b, e), (-1.0, c, d))
        D = lc((1.0, a, f), (-1.0, c, c))
        E = lc((1.0, b, c), (-1.0, a, e))
        F = lc((1.0, a, d), (-1.0, b, b))
        det = lc((1.0, a, A), (1.0, b, B), (1.0, c, C))
        A, B, C, D, E, F = (self.div(x, det) for x in (A, B, C, D, E, F))
        return (A, B, C), (B, D, E), (C, E, F)
