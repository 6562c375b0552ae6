"""The 4-4-...-4-5 knot spline of docs/method.md sections 2-3, as an affine map of the knots.

Decision vector layout: ``x`` has ``D = 2 * m * n`` entries, ``x.reshape(2, m, n)``, where
``x[0, k, j]`` is the position (rad) and ``x[1, k, j]`` the velocity (rad/s) of joint ``j`` at
inter-knot ``k + 1``. A spline with a free goal (an end-effector goal, whose final joint
positions are searched for) has ``n`` more entries at the end, the final positions (rad);
its goal's ``q`` is then only a default for them. Every polynomial coefficient is affine in
``x``; the map is built once per problem by propagating affine forms (arrays whose last axis
holds the ``D`` weights and then the constant), so that a whole population is one matrix
product.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]

N_COEFFICIENTS = 6
"""Coefficients per segment polynomial in normalised time (quartics have ``c5 = 0``)."""

DERIVATIVE_ORDERS = 4
"""Sampled orders: position, velocity, acceleration, jerk."""


@dataclass(frozen=True)
class BoundaryState:
    """Joint state at the start or the goal. Each array has shape (n,): rad, rad/s, rad/s^2."""

    q: FloatArray
    v: FloatArray
    a: FloatArray


def _affine_coefficients(
    start: BoundaryState,
    goal: BoundaryState,
    durations: FloatArray,
    n_knots: int,
    free_goal: bool = False,
) -> FloatArray:
    """Affine forms of the normalised-time coefficients, shape (m+1, n, 6, D+1)."""
    n = start.q.shape[0]
    m = n_knots
    dim = 2 * m * n + (n if free_goal else 0)
    n_segments = m + 1

    def constant(values: FloatArray) -> FloatArray:
        form = np.zeros((n, dim + 1))
        form[:, dim] = values
        return form

    def unknown(kind: int, knot: int) -> FloatArray:
        form = np.zeros((n, dim + 1))
        offset = (kind * m + knot) * n
        form[np.arange(n), offset + np.arange(n)] = 1.0
        return form

    q_knots = [constant(start.q)] + [unknown(0, k) for k in range(m)]
    v_knots = [constant(start.v)] + [unknown(1, k) for k in range(m)]
    coefficients = np.zeros((n_segments, n, N_COEFFICIENTS, dim + 1))
    acceleration = constant(start.a)
    for i in range(m):
        T = durations[i]
        c0 = q_knots[i]
        c1 = v_knots[i] * T
        c2 = acceleration * (T**2 / 2.0)
        dq = q_knots[i + 1] - c0 - c1 - c2
        dv = v_knots[i + 1] * T - c1 - 2.0 * c2
        c3 = 4.0 * dq - dv
        c4 = dv - 3.0 * dq
        coefficients[i, :, :5] = np.stack([c0, c1, c2, c3, c4], axis=1)
        acceleration = (2.0 * c2 + 6.0 * c3 + 12.0 * c4) / T**2
    T = durations[m]
    b0 = q_knots[m]
    b1 = v_knots[m] * T
    b2 = acceleration * (T**2 / 2.0)
    if free_goal:
        goal_q = np.zeros((n, dim + 1))
        goal_q[np.arange(n), 2 * m * n + np.arange(n)] = 1.0
    else:
        goal_q = constant(goal.q)
    e1 = goal_q - b0 - b1 - b2
    e2 = constant(goal.v) * T - b1 - 2.0 * b2
    e3 = constant(goal.a) * T**2 - 2.0 * b2
    b3 = 10.0 * e1 - 4.0 * e2 + e3 / 2.0
    b4 = -15.0 * e1 + 7.0 * e2 - e3
    b5 = 6.0 * e1 - 3.0 * e2 + e3 / 2.0
    coefficients[m] = np.stack([b0, b1, b2, b3, b4, b5], axis=1)
    return coefficients


def derivative_basis(t: FloatArray, order: int) -> FloatArray:
    """d^order/dt^order of ``t**k`` for k = 0..5 at normalised times ``t``; shape (len(t), 6)."""
    powers = np.arange(N_COEFFICIENTS)
    factor = np.ones(N_COEFFICIENTS)
    for step in range(order):
        factor = factor * (powers - step)
    exponent = np.maximum(powers - order, 0)
    return factor[None, :] * np.asarray(t, dtype=np.float64)[:, None] ** exponent[None, :]


@dataclass(frozen=True)
class KnotSpline:
    """The spline of one problem: boundary states, m inter-knots, m+1 segment durations.

    Attributes:
        start, goal: boundary states, arrays of shape (n,).
        durations: shape (m+1,), seconds, all > 0.
        samples_per_segment: grid points per segment, both ends included (>= 2).
        free_goal: the final positions are decision variables (the last ``n`` entries of a
            decision vector), ``goal.q`` only their default; ``goal.v`` and ``goal.a`` hold.
    """

    start: BoundaryState
    goal: BoundaryState
    durations: FloatArray
    samples_per_segment: int
    free_goal: bool = False

    @property
    def n_joints(self) -> int:
        return int(self.start.q.shape[0])

    @property
    def n_knots(self) -> int:
        return int(self.durations.shape[0]) - 1

    @property
    def n_segments(self) -> int:
        return int(self.durations.shape[0])

    @property
    def dimension(self) -> int:
        """Length D of a decision vector."""
        return self.knot_dimension + (self.n_joints if self.free_goal else 0)

    @property
    def knot_dimension(self) -> int:
        """Entries of a decision vector that are inter-knot positions and velocities, 2 m n."""
        return 2 * self.n_knots * self.n_joints

    def knots(self, x: FloatArray) -> FloatArray:
        """The inter-knots of decision vector ``x`` (D,): shape (2, m, n), positions then
        velocities."""
        return np.asarray(x)[: self.knot_dimension].reshape(2, self.n_knots, self.n_joints)

    def goal_positions(self, X: FloatArray) -> FloatArray:
        """Final joint positions of decision vectors ``X`` (P, D), shape (P, n), rad."""
        X = np.atleast_2d(np.asarray(X, dtype=np.float64))
        if self.free_goal:
            return X[:, self.knot_dimension :].copy()
        return np.broadcast_to(self.goal.q, (X.shape[0], self.n_joints)).copy()

    @cached_property
    def knot_times(self) -> FloatArray:
        """Times of the segment boundaries, shape (m+2,), seconds, from 0 to the total."""
        return np.concatenate([[0.0], np.cumsum(self.durations)])

    @cached_property
    def normalised_grid(self) -> FloatArray:
        """Normalised sample times within a segment, shape (Ns,), 0 and 1 included."""
        return np.linspace(0.0, 1.0, self.samples_per_segment)

    @cached_property
    def sample_times(self) -> FloatArray:
        """Real sample times, shape (m+1, Ns), seconds; knot times appear in two segments."""
        return self.knot_times[:-1, None] + self.durations[:, None] * self.normalised_grid

    @cached_property
    def _coefficient_forms(self) -> FloatArray:
        return _affine_coefficients(
            self.start, self.goal, self.durations, self.n_knots, self.free_goal
        )

    @cached_property
    def _coefficient_map(self) -> tuple[FloatArray, FloatArray]:
        forms = self._coefficient_forms.reshape(-1, self.dimension + 1)
        return np.ascontiguousarray(forms[:, :-1].T), forms[:, -1].copy()

    @cached_property
    def _sample_map(self) -> tuple[FloatArray, FloatArray]:
        """Matrix (D, 4*S*Ns*n) and offset mapping x to every sample of every order."""
        forms = self._coefficient_forms  # (S, n, 6, D+1)
        blocks = []
        for order in range(DERIVATIVE_ORDERS):
            basis = derivative_basis(self.normalised_grid, order)  # (Ns, 6)
            scale = self.durations[:, None, None, None] ** (-order)
            blocks.append(np.einsum("sjkd,tk->stjd", forms, basis) * scale)
        stacked = np.stack(blocks).reshape(-1, self.dimension + 1)  # (4*S*Ns*n, D+1)
        return np.ascontiguousarray(stacked[:, :-1].T), stacked[:, -1].copy()

    def sample_map(self) -> tuple[FloatArray, FloatArray]:
        """The affine map behind `samples`: ``samples(X) == (X @ matrix + offset).reshape(...)``.

        Returns:
            matrix of shape (D, 4 * (m+1) * Ns * n) and offset of shape (4 * (m+1) * Ns * n,),
            flattened in the (order, segment, sample, joint) layout of `samples`.
        """
        return self._sample_map

    def jerk_polynomial_map(self) -> tuple[FloatArray, FloatArray]:
        """The affine map behind `jerk_polynomials`.

        Returns:
            matrix of shape (D, (m+1) * n * 3) and offset of shape ((m+1) * n * 3,), so that
            ``(x @ matrix + offset).reshape(m+1, n, 3)`` is ``jerk_polynomials(x)[0]``.
        """
        forms = self._coefficient_forms  # (S, n, 6, D+1)
        scale = self.durations[:, None, None] ** -3.0
        jerk = (
            np.stack([6.0 * forms[:, :, 3], 24.0 * forms[:, :, 4], 60.0 * forms[:, :, 5]], axis=2)
            * scale[..., None]
        )  # (S, n, 3, D+1)
        flat = jerk.reshape(-1, self.dimension + 1)
        return np.ascontiguousarray(flat[:, :-1].T), flat[:, -1].copy()

    def point_map(
        self, segments: NDArray[np.int64], t: FloatArray, order: int
    ) -> tuple[FloatArray, FloatArray]:
        """The affine map of derivative ``order`` at arbitrary points of the spline.

        Args:
            segments: shape (B,), segment index of each point.
            t: shape (B,), normalised time of each point in its segment, in [0, 1].
            order: 0..5.

        Returns:
            matrix of shape (B, n, D) and offset of shape (B, n): the derivative of joint
            ``j`` at point ``b`` is ``matrix[b, j] @ x + offset[b, j]``, in rad/s^order.
        """
        forms = self._coefficient_forms[segments]  # (B, n, 6, D+1)
        basis = derivative_basis(np.asarray(t, dtype=np.float64), order)  # (B, 6)
        scale = self.durations[segments] ** (-order)
        rows = np.einsum("bjkd,bk->bjd", forms, basis) * scale[:, None, None]
        return np.ascontiguousarray(rows[..., :-1]), rows[..., -1].copy()

    def coefficients(self, X: FloatArray) -> FloatArray:
        """Normalised-time polynomial coefficients.

        Args:
            X: decision vectors, shape (P, D).

        Returns:
            shape (P, m+1, n, 6); segment ``i`` of joint ``j`` is
            ``Q(t) = sum_k c[k] t**k`` for ``t = (tau - tau_i) / T_i`` in [0, 1].
        """
        matrix, offset = self._coefficient_map
        flat = np.asarray(X, dtype=np.float64) @ matrix + offset
        return flat.reshape(-1, self.n_segments, self.n_joints, N_COEFFICIENTS)

    def samples(self, X: FloatArray) -> FloatArray:
        """Position, velocity, acceleration and jerk on the sample grid, in real time.

        Args:
            X: decision vectors, shape (P, D).

        Returns:
            shape (P, 4, m+1, Ns, n): orders 0..3 (rad, rad/s, rad/s^2, rad/s^3).
        """
        matrix, offset = self._sample_map
        flat = np.asarray(X, dtype=np.float64) @ matrix + offset
        return flat.reshape(
            -1, DERIVATIVE_ORDERS, self.n_segments, self.samples_per_segment, self.n_joints
        )

    def jerk_polynomials(self, X: FloatArray) -> FloatArray:
        """Real-time jerk of each segment as a quadratic in normalised time.

        Returns:
            shape (P, m+1, n, 3): ``jerk(t) = p0 + p1 t + p2 t^2`` in rad/s^3.
        """
        c = self.coefficients(X)
        scale = self.durations[None, :, None] ** -3.0
        return np.stack(
            [6.0 * c[..., 3] * scale, 24.0 * c[..., 4] * scale, 60.0 * c[..., 5] * scale],
            axis=-1,
        )

    def evaluate(self, x: FloatArray, times: FloatArray, order: int) -> FloatArray:
        """Derivative ``order`` of one trajectory at arbitrary real times.

        Args:
            x: one decision vector, shape (D,).
            times: shape (N,), seconds in [0, total]; a knot time belongs to the later segment.
            order: 0..5.

        Returns:
            shape (N, n), in rad/s^order.
        """
        times = np.asarray(times, dtype=np.float64)
        segment = np.clip(
            np.searchsorted(self.knot_times, times, side="right") - 1, 0, self.n_segments - 1
        )
        t = (times - self.knot_times[segment]) / self.durations[segment]
        c = self.coefficients(np.asarray(x)[None, :])[0]  # (S, n, 6)
        basis = derivative_basis(t, order)  # (N, 6)
        values: FloatArray = np.einsum("nk,njk->nj", basis, c[segment])
        return values / self.durations[segment, None] ** order
