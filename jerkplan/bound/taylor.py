"""First-order Taylor models: a function of the knots over a box as affine part plus remainder.

Over a box ``|x - x0| <= rho`` (shape (K,) each) a `Taylor` encloses a set of real arrays
``f(x)`` entrywise: ``f(x) = value + grad . (x - x0) + r`` with ``|r| <= rem`` for every ``x``
in the box. The affine part is exact; only the remainder is bounded, and it shrinks with
the square of the box (products of two affine parts, Taylor's theorem for the exponential
of `jerkplan.bound.dynamics_enclosure`). Every operation returns a model of the exact
result; `Taylor.padded` widens the remainder for the floating-point round-off of the
evaluation (`ROUND_OFF`).

Conventions: the axes of an entry array are a leading one of length B (B boxes, one per
sample point, each with its own radii), then any shape (matrices on the last two); the
gradient has one more axis, the last, of length K (the box's variables).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from jerkplan.problem.model import FloatArray

ROUND_OFF = 1e-12
"""Relative pad, against the magnitude of an entry's value, deviation and remainder, added
to an enclosure for the round-off of its evaluation (double precision, unit round-off
1.1e-16, a torque takes well under 10^3 dependent operations)."""


@dataclass(frozen=True)
class Taylor:
    """``value + grad . (x - x0) + [-rem, rem]`` over the box of radii ``rho``.

    Attributes:
        value: shape E = (B, ...), the affine part at ``x0``.
        grad: shape E + (K,), its gradient in the box's variables.
        rem: shape E, the remainder's radius, >= 0.
        rho: shape (B, K), the half-widths of the B boxes.
    """

    value: FloatArray
    grad: FloatArray
    rem: FloatArray
    rho: FloatArray

    @classmethod
    def affine(cls, value: FloatArray, grad: FloatArray, rho: FloatArray) -> Taylor:
        """The exact model of an affine function (remainder zero)."""
        return cls(value, grad, np.zeros_like(value), rho)

    @property
    def spread(self) -> FloatArray:
        """Largest deviation of the affine part from ``value`` over the box, shape E."""
        return np.asarray(np.einsum("b...k,bk->b...", np.abs(self.grad), self.rho))

    @property
    def deviation(self) -> FloatArray:
        """Largest ``|f(x) - value|`` over the box: spread plus remainder, shape E."""
        return self.spread + self.rem

    @property
    def lower(self) -> FloatArray:
        return np.asarray(self.value - self.deviation)

    @property
    def upper(self) -> FloatArray:
        return np.asarray(self.value + self.deviation)

    def _with(self, value: FloatArray, grad: FloatArray, rem: FloatArray) -> Taylor:
        return Taylor(value, grad, rem, self.rho)

    def __add__(self, other: Taylor) -> Taylor:
        return self._with(self.value + other.value, self.grad + other.grad, self.rem + other.rem)

    def __sub__(self, other: Taylor) -> Taylor:
        return self._with(self.value - other.value, self.grad - other.grad, self.rem + other.rem)

    def scaled(self, factor: float) -> Taylor:
        return self._with(self.value * factor, self.grad * factor, self.rem * abs(factor))

    def __mul__(self, other: Taylor) -> Taylor:
        """Entrywise product (numpy broadcasting of the entries)."""
        value = self.value * other.value
        grad = self.value[..., None] * other.grad + other.value[..., None] * self.grad
        rem = (
            np.abs(self.value) * other.rem
            + self.rem * np.abs(other.value)
            + self.deviation * other.deviation
        )
        return self._with(value, grad, rem)

    def __matmul__(self, other: Taylor) -> Taylor:
        """Matrix product over the last two entry axes: (..., r, k) @ (..., k, c)."""
        value = self.value @ other.value
        grad = np.einsum("...ik,...kjd->...ijd", self.value, other.grad) + np.einsum(
            "...ikd,...kj->...ijd", self.grad, other.value
        )
        rem = (
            np.abs(self.value) @ other.rem
            + self.rem @ np.abs(other.value)
            + self.deviation @ other.deviation
        )
        return self._with(value, grad, rem)

    def transposed(self) -> Taylor:
        """The last two entry axes swapped."""
        return self._with(
            np.swapaxes(self.value, -1, -2),
            np.swapaxes(self.grad, -2, -3),
            np.swapaxes(self.rem, -1, -2),
        )

    def column(self) -> Taylor:
        """A vector (..., k) as a one-column matrix (..., k, 1)."""
        return self._with(self.value[..., None], self.grad[..., None, :], self.rem[..., None])

    def entries(self, index: tuple[Any, ...]) -> Taylor:
        """The entries ``index`` (an index of the entry axes only)."""
        return self._with(self.value[index], self.grad[(*index, slice(None))], self.rem[index])

    def sum(self, axis: int) -> Taylor:
        """Sum over one entry axis (``axis`` counted in the entry axes, >= 0)."""
        return self._with(
            self.value.sum(axis=axis), self.grad.sum(axis=axis), self.rem.sum(axis=axis)
        )

    def expanded(self, axis: int) -> Taylor:
        """A new entry axis of length 1 at ``axis`` (counted in the entry axes, >= 0)."""
        return self._with(
            np.expand_dims(self.value, axis),
            np.expand_dims(self.grad, axis),
            np.expand_dims(self.rem, axis),
        )

    def padded(self) -> Taylor:
        """Remainder widened by `ROUND_OFF` of the entry's magnitude (evaluation round-off)."""
        scale = np.abs(self.value) + self.deviation
        return self._with(self.value, self.grad, self.rem + ROUND_OFF * scale + 1e-300)


def inverse(matrix: Taylor) -> Taylor:
    """A model of the inverses of every matrix of ``matrix`` (..., r, r) over the box.

    With ``C`` the inverse of the value and ``E`` the deviation (``|E| <= Delta``),
    ``(B + E)^-1 = C - C E C + C E C E (B + E)^-1``. The first two terms are the affine part
    (less ``C r C`` of the remainder ``r``); ``|(B + E)^-1| <= |C| + e / (1 - e) colmax|C|``
    with ``e`` the largest row sum of ``|C| Delta`` (Neumann series) bounds the last.

    Raises:
        ValueError: some member may be singular (``e >= 1/2``): the box is too wide.
    """
    C = np.linalg.inv(matrix.value)
    absC = np.abs(C)
    delta = matrix.deviation
    N = absC @ delta
    e = N.sum(axis=-1).max(axis=-1) * (1.0 + 1e-10) + 1e-15
    if np.any(e >= 0.5):
        raise ValueError("an inertia enclosure is too wide to invert")
    growth = (e / (1.0 - e))[..., None, None]
    inverse_bound = absC + growth * absC.max(axis=-2, keepdims=True)
    grad = -np.einsum("...ik,...kld,...lj->...ijd", C, matrix.grad, C)
    rem = absC @ matrix.rem @ absC + N @ N @ inverse_bound
    return Taylor(np.asarray(C, dtype=np.float64), grad, rem, matrix.rho).padded()
