"""What a controller does with sampled points, and the sample rate at which it keeps the limits.

ROS 2's joint trajectory controller (and MoveIt's) re-interpolates between consecutive points
with the quintic that matches position, velocity and acceleration at both ends. Between two
points of a uniform grid that no knot separates the trajectory is one polynomial of degree
at most 5, so that quintic is the trajectory itself; only the intervals holding an inter-knot
time (where the spline's jerk jumps) differ from it. `check` finds the interpolant's exact
extremes of position, velocity and acceleration on those intervals (endpoints and the real
roots of the next derivative) and compares them with the joint limits; `safe_rate` is the
least rate from which every rate up to `HIGHEST_RATE_HZ` passes.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from jerkplan.output.export.polynomials import Polynomials, horner
from jerkplan.output.result_schema import ConfigLimits, JointBounds

FloatArray = NDArray[np.float64]

HIGHEST_RATE_HZ = 1000
"""The highest rate `safe_rate` tries: a typical joint trajectory controller's update rate."""

TOLERANCE = 1e-6
"""Largest excess over a joint limit counted as kept, relative to the limit's magnitude: the
report's exact extremes meet the limits to 1e-9, and the quintic's error on an interval with
a jerk jump of J is of order J h^3 in position, so exactly zero needs h = 0 where the solved
motion touches a limit beside a knot."""

_KINDS = ("q", "v", "a")
_SAFETY_POINTS = 33  # evenly spaced points checked besides the endpoints and critical points


def grid_times(duration: float, rate: float) -> FloatArray:
    """A uniform grid of ``rate`` Hz from 0, with the end appended when it is off the grid.

    Returns (N,) s. The end is the goal a controller must reach, so it is always a point.
    """
    steps = int(np.floor(duration * rate + 1e-9))
    times = np.arange(steps + 1, dtype=np.float64) / rate
    if duration - times[-1] > 1e-9:
        times = np.append(times, duration)
    else:
        times[-1] = duration
    return times


def quintic_hermite(start: FloatArray, end: FloatArray, h: FloatArray) -> FloatArray:
    """The quintic through (q, v, a) at both ends of intervals of length ``h``.

    start, end: (B, n, 3) positions, velocities, accelerations; h: (B,) s. Returns the
    coefficients (B, n, 6) in ascending powers of the time since the interval's start.
    """
    h = h[:, None]
    q0, v0, a0 = start[..., 0], start[..., 1], start[..., 2]
    q1, v1, a1 = end[..., 0], end[..., 1], end[..., 2]
    dq = q1 - q0
    c3 = (20.0 * dq - (8.0 * v1 + 12.0 * v0) * h - (3.0 * a0 - a1) * h**2) / (2.0 * h**3)
    c4 = (-30.0 * dq + (14.0 * v1 + 16.0 * v0) * h + (3.0 * a0 - 2.0 * a1) * h**2) / (2.0 * h**4)
    c5 = (12.0 * dq - 6.0 * (v1 + v0) * h - (a0 - a1) * h**2) / (2.0 * h**5)
    return np.stack([q0, v0, a0 / 2.0, c3, c4, c5], axis=-1)


@dataclass(frozen=True)
class RateCheck:
    """The re-interpolation of one rate against the joint limits.

    worst: the largest excess over a position, velocity or acceleration limit, relative to
    the limit's magnitude (0 when every limit is kept); kind, joint, time: where (None when
    nothing exceeds).
    """

    rate: float
    worst: float
    kind: str | None
    joint: str | None
    time: float | None

    @property
    def kept(self) -> bool:
        return self.worst <= TOLERANCE


def _bounds(bounds: JointBounds) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Lower and upper bounds (n,) with +-inf for none, and the magnitude each excess is
    measured against (n,)."""
    lower = np.array([-np.inf if b is None else b for b in bounds.lower], dtype=np.float64)
    upper = np.array([np.inf if b is None else b for b in bounds.upper], dtype=np.float64)
    finite = np.where(np.isfinite(np.stack([lower, upper])), np.abs(np.stack([lower, upper])), 0)
    scale = finite.max(axis=0)
    return lower, upper, np.where(scale > 0.0, scale, 1.0)


def check(polynomials: Polynomials, limits: ConfigLimits, rate: float) -> RateCheck:
    """Re-interpolate the uniform grid of ``rate`` Hz and compare it with the limits."""
    return checks(polynomials, limits, np.array([rate], dtype=np.float64))[0]


def checks(polynomials: Polynomials, limits: ConfigLimits, rates: FloatArray) -> list[RateCheck]:
    """`check` of every rate of ``rates`` (R,) Hz, in one batch over rates and knots."""
    rates = np.asarray(rates, dtype=np.float64)
    duration = polynomials.duration
    inner = polynomials.knot_times[1:-1]
    # for each (rate, knot): the grid interval [t0, t1) that holds the knot strictly inside
    position = rates[:, None] * inner[None, :]  # (R, m), the knot in grid steps
    step = np.floor(position + 1e-9)
    off_grid = position - step > 1e-9
    rate_of, knot_of = np.nonzero(off_grid)
    r = rates[rate_of]
    t0 = step[rate_of, knot_of] / r
    t1 = np.minimum((step[rate_of, knot_of] + 1.0) / r, duration)
    results = [RateCheck(float(rate), 0.0, None, None, None) for rate in rates]
    if rate_of.size == 0:
        return results
    ends = [
        np.stack([polynomials.evaluate(t, order) for order in range(3)], axis=-1) for t in (t0, t1)
    ]
    h = t1 - t0
    coefficients = quintic_hermite(ends[0], ends[1], h)  # (B, n, 6)
    u = _candidates(coefficients, h)  # (B, n, 3, C) in [0, 1]
    worst = np.zeros(rate_of.shape[0])  # per row, the largest relative excess
    where: list[tuple[str, int, float]] = [("", 0, 0.0)] * rate_of.shape[0]
    for order, kind in enumerate(_KINDS):
        lower, upper, scale = _bounds(getattr(limits, kind))
        tau = (u[:, :, order, :] * h[:, None, None]).transpose(0, 2, 1)  # (B, C, n)
        values = horner(coefficients[:, None, :, :], tau, order)  # (B, C, n)
        excess = np.maximum(values - upper, lower - values) / scale
        excess = np.where(np.isfinite(excess), excess, 0.0).reshape(excess.shape[0], -1)
        at = np.argmax(excess, axis=1)
        row_worst = excess[np.arange(excess.shape[0]), at]
        for row in np.flatnonzero(row_worst > worst):  # rows that exceed: few
            c, j = np.unravel_index(int(at[row]), tau.shape[1:])
            worst[row] = row_worst[row]
            where[row] = (kind, int(j), float(t0[row] + tau[row, c, j]))
    for row in np.flatnonzero(worst > 0.0):
        index = int(rate_of[row])
        if worst[row] > results[index].worst:
            kind, joint, time = where[row]
            name = polynomials.joint_names[joint]
            results[index] = RateCheck(float(rates[index]), float(worst[row]), kind, name, time)
    return results


def _candidates(coefficients: FloatArray, h: FloatArray) -> FloatArray:
    """Where each order's extremes can be, as fractions of each interval, (B, n, 3, C):
    both ends, the real roots in [0, 1] of the next derivative (NaN-free: other roots are
    replaced by an end) and `_SAFETY_POINTS` even points."""
    B, n, _ = coefficients.shape
    # in u = tau / h the coefficients are c_k h^k
    scaled = coefficients * h[:, None, None] ** np.arange(6)
    even = np.linspace(0.0, 1.0, _SAFETY_POINTS)
    out = []
    for order in range(3):
        # derivative order + 1 in u, ascending powers, degree 4 - order
        poly = scaled
        for _ in range(order + 1):
            poly = poly[..., 1:] * np.arange(1, poly.shape[-1])
        roots = _real_roots_in_unit(poly.reshape(B * n, -1)).reshape(B, n, -1)
        roots = np.pad(roots, ((0, 0), (0, 0), (0, 4 - roots.shape[-1])))  # 0: an end
        grid = np.broadcast_to(even, (B, n, even.size))
        out.append(np.concatenate([roots, grid], axis=-1))
    return np.stack(out, axis=2)


def _real_roots_in_unit(poly: FloatArray) -> FloatArray:
    """Real roots in [0, 1] of polynomials (R, K) in ascending powers, as (R, K - 1) with 0
    in place of a complex or outside root (0 is an end, always a candidate)."""
    R, K = poly.shape
    degree = K - 1
    lead = poly[:, -1]
    size = np.abs(poly).max(axis=1)
    usable = np.abs(lead) > 1e-12 * np.where(size > 0.0, size, 1.0)
    safe = np.where(usable, lead, 1.0)
    companion = np.zeros((R, degree, degree))
    companion[:, 1:, :-1] = np.eye(degree - 1)
    companion[:, :, -1] = -poly[:, :-1] / safe[:, None]
    roots = np.linalg.eigvals(companion)
    real = np.abs(roots.imag) <= 1e-9 * (1.0 + np.abs(roots.real))
    inside = real & (roots.real >= 0.0) & (roots.real <= 1.0) & usable[:, None]
    return np.where(inside, roots.real, 0.0)


def safe_rate(polynomials: Polynomials, limits: ConfigLimits) -> int | None:
    """The least integer rate, Hz, from which every integer rate up to `HIGHEST_RATE_HZ`
    keeps every joint limit (`check`); None when `HIGHEST_RATE_HZ` itself does not."""
    rates = np.arange(1, HIGHEST_RATE_HZ + 1, dtype=np.float64)
    kept = np.array([c.kept for c in checks(polynomials, limits, rates)])
    if not kept[-1]:
        return None
    failing = np.flatnonzero(~kept)
    return 1 if failing.size == 0 else int(failing[-1]) + 2
