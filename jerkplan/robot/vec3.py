"""Component-first batched 3-vector and 3x3 algebra for the vectorised dynamics.

Layout: a batch of 3-vectors has shape (3, B), a batch of 3x3 matrices (3, 3, B); constants
broadcast as (3, 1) and (3, 3, 1). Component-first keeps every elementwise operation on long
contiguous rows, which is what makes the batched dynamics fast in numpy.
"""

from __future__ import annotations

import threading
from sys import getrefcount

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
Term = tuple[float, Entry, Entry]  # (c, x, y) stands for c x y

ZERO_TOL = 1e-15  # constants below this (rounding noise of rpy rotations) are taken as zeros


def const(x: float) -> Entry:
    """A constant entry: None when |x| < ZERO_TOL."""
    return None if abs(x) < ZERO_TOL else float(x)


def const3(v: Array) -> V3:
    return const(v[0]), const(v[1]), const(v[2])


class _Pool(threading.local):
    """Per-thread recycled (B,) work arrays for entry expressions.

    A computation at B = 10^4 samples makes thousands of 80 kB temporaries; fresh ones cost
    page faults each call (the allocator returns the freed heap to the system), which
    is as much time as the arithmetic. The pool keeps the arrays and hands one out again once
    nothing but the pool refers to it (CPython reference count), so a buffer still referenced
    (by a result, a view or a caller) is never reused. Arrays of the pool never leave the
    module's callers as results: outputs are copied into fresh arrays.
    """

    def __init__(self) -> None:
        self.B = -1
        self.bufs: list[Array] = []
        self.free: list[Array] = []

    def take(self, B: int) -> Array:
        if B != self.B:
            self.B, self.bufs, self.free = B, [], []
        if not self.free:
            self.free = [b for b in self.bufs if getrefcount(b) == _FREE_REFS]
            if len(self.free) < 8:
                more = [np.empty(B) for _ in range(max(8, len(self.bufs) // 4))]
                self.bufs.extend(more)
                self.free.extend(more)
        return self.free.pop()


def _free_refs() -> int:
    """The reference count of an unreferenced pooled array seen by the scan in ``take``
    (the list, the loop name, the argument), measured the same way."""
    (n,) = [getrefcount(b) for b in [np.empty(1)]]
    return n


_FREE_REFS = _free_refs()
_POOL = _Pool()


def work(B: int) -> Array:
    """A (B,) float64 work array of this thread's pool (uninitialised)."""
    return _POOL.take(B)


def release_work() -> None:
    """Drop this thread's pooled arrays."""
    _POOL.B, _POOL.bufs, _POOL.free = -1, [], []


def lc(*terms: Term) -> Entry:
    """sum c x y over ``terms``, folding constants and zeros (a pooled array, or the input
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
    acc = _POOL.take(x.shape[0])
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
    tmp: Array | None = None
    for c, x, y in items:
        if y is None:
            if c == 1.0:
                acc += x
                continue
            if c == -1.0:
                acc -= x
                continue
            if tmp is None:
                tmp = _POOL.take(x.shape[0])
            np.multiply(x, c, out=tmp)
        else:
            if tmp is None:
                tmp = _POOL.take(x.shape[0])
            np.multiply(x, y, out=tmp)
            if c == -1.0:
                acc -= tmp
                continue
            if c != 1.0:
                tmp *= c
        acc += tmp
    if tmp is not None:
        _POOL.free.append(tmp)  # unreferenced from here on: reuse it while it is in cache
    if k != 0.0:
        acc += k
    return acc


def add(a: Entry, b: Entry) -> Entry:
    return lc((1.0, a, 1.0), (1.0, b, 1.0))


def sub(a: Entry, b: Entry) -> Entry:
    return lc((1.0, a, 1.0), (-1.0, b, 1.0))


def mul(a: Entry, b: Entry) -> Entry:
    return lc((1.0, a, b))


def div(a: Entry, b: Entry) -> Entry:
    """a / b for a non-zero b."""
    if a is None:
        return None
    assert b is not None
    if not isinstance(a, np.ndarray) and not isinstance(b, np.ndarray):
        return a / b
    x = a if isinstance(a, np.ndarray) else b
    assert isinstance(x, np.ndarray)
    out = _POOL.take(x.shape[0])
    np.divide(a, b, out=out)
    return out


def add3(a: V3, b: V3) -> V3:
    return add(a[0], b[0]), add(a[1], b[1]), add(a[2], b[2])


def sub3(a: V3, b: V3) -> V3:
    return sub(a[0], b[0]), sub(a[1], b[1]), sub(a[2], b[2])


def scale3(a: V3, s: Entry) -> V3:
    return mul(a[0], s), mul(a[1], s), mul(a[2], s)


def cross3(a: V3, b: V3) -> V3:
    """a x b."""
    return (
        lc((1.0, a[1], b[2]), (-1.0, a[2], b[1])),
        lc((1.0, a[2], b[0]), (-1.0, a[0], b[2])),
        lc((1.0, a[0], b[1]), (-1.0, a[1], b[0])),
    )


def dot3(a: V3, b: V3) -> Entry:
    return lc((1.0, a[0], b[0]), (1.0, a[1], b[1]), (1.0, a[2], b[2]))


def matvec3(M: tuple[V3, V3, V3], v: V3) -> V3:
    """M v for a matrix given by its rows."""
    return (
        lc((1.0, M[0][0], v[0]), (1.0, M[0][1], v[1]), (1.0, M[0][2], v[2])),
        lc((1.0, M[1][0], v[0]), (1.0, M[1][1], v[1]), (1.0, M[1][2], v[2])),
        lc((1.0, M[2][0], v[0]), (1.0, M[2][1], v[1]), (1.0, M[2][2], v[2])),
    )


def sym_inverse3(M: tuple[V3, V3, V3]) -> tuple[V3, V3, V3]:
    """Inverse of a symmetric 3x3 matrix of entries (upper triangle read), by the adjugate."""
    a, b, c = M[0]
    d, e = M[1][1], M[1][2]
    f = M[2][2]
    A = lc((1.0, d, f), (-1.0, e, e))
    B = lc((1.0, c, e), (-1.0, b, f))
    C = lc((1.0, b, e), (-1.0, c, d))
    D = lc((1.0, a, f), (-1.0, c, c))
    E = lc((1.0, b, c), (-1.0, a, e))
    F = lc((1.0, a, d), (-1.0, b, b))
    det = lc((1.0, a, A), (1.0, b, B), (1.0, c, C))
    A, B, C, D, E, F = (div(x, det) for x in (A, B, C, D, E, F))
    return (A, B, C), (B, D, E), (C, E, F)


def dense(x: Entry, B: int) -> Array:
    """The entry as a (B,) array."""
    if isinstance(x, np.ndarray):
        return x
    return np.full(B, 0.0 if x is None else x)
