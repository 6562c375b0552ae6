"""Closed-form distances between the clearance stand-ins, vectorised over any leading shape.

Two primitives cover every pair jerkplan checks: a *capsule* (the points within ``radius`` of a
segment; a sphere is a capsule of zero length) and a *box* (an oriented cuboid). Every function
takes arrays with the same leading shape ``...`` and returns one value per entry, in metres:

- `segment_distance`: the distance between two segments and the parameters of its witness
  points (Ericson's clamped minimisation of the convex quadratic ``|p(s) - q(t)|^2`` on the unit
  square; exact, parallel segments included);
- `segment_box_signed_distance`: the smallest signed distance from a segment to a box
  (negative inside: minus the depth below the nearest face), exact: the signed distance to a
  convex set is convex along the segment and piecewise simple (a quadratic under the square
  root outside, the largest of six linear functions inside), so its minimum is at one of a
  few closed-form candidates, all evaluated at once.

A capsule pair's signed distance is the segment distance less both radii (the penetration depth
when they overlap, while their segments do not meet); a capsule and a box, the segment's signed
distance to the box less the radius.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]

_TINY = 1e-30
"""Squared lengths below this (m^2) are a point."""


def _dot(a: FloatArray, b: FloatArray) -> FloatArray:
    return np.asarray(a[..., 0] * b[..., 0] + a[..., 1] * b[..., 1] + a[..., 2] * b[..., 2])


def segment_distance(
    p0: FloatArray, p1: FloatArray, q0: FloatArray, q1: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Distance between segments ``p0 p1`` and ``q0 q1``, each (..., 3), m.

    Returns:
        the distance (...), and the parameters ``s``, ``t`` in [0, 1] of the witness points
        ``p0 + s (p1 - p0)`` and ``q0 + t (q1 - q0)``.
    """
    d1, d2, r = p1 - p0, q1 - q0, p0 - q0
    a, e, f = _dot(d1, d1), _dot(d2, d2), _dot(d2, r)
    c, b = _dot(d1, r), _dot(d1, d2)
    point_p, point_q = a <= _TINY, e <= _TINY
    safe_a = np.where(point_p, 1.0, a)
    safe_e = np.where(point_q, 1.0, e)
    denom = a * e - b * b
    general = np.where(
        denom > _TINY * np.maximum(a * e, _TINY), (b * f - c * e) / np.where(denom > 0, denom, 1.0), 0.0
    )
    s = np.clip(general, 0.0, 1.0)
    t = (b * s + f) / safe_e
    # t outside [0, 1]: clamp it and recompute s for that end
    s = np.where(t < 0.0, np.clip(-c / safe_a, 0.0, 1.0), np.where(t > 1.0, np.clip((b - c) / safe_a, 0.0, 1.0), s))
    t = np.clip(t, 0.0, 1.0)
    # degenerate segments: a point against a segment, or two points
    s = np.where(point_p, 0.0, np.where(point_q, np.clip(-c / safe_a, 0.0, 1.0), s))
    t = np.where(point_p, np.where(point_q, 0.0, np.clip(f / safe_e, 0.0, 1.0)), np.where(point_q, 0.0, t))
    gap = r + s[..., None] * d1 - t[..., None] * d2
    return np.sqrt(_dot(gap, gap)), s, t


def point_box_signed_distance(points: FloatArray, half: FloatArray) -> FloatArray:
    """Signed distance of points (..., 3) to the box ``|x_i| <= half_i`` (half (..., 3)), m."""
    ox = np.abs(points[..., 0]) - half[..., 0]
    oy = np.abs(points[..., 1]) - half[..., 1]
    oz = np.abs(points[..., 2]) - half[..., 2]
    px, py, pz = np.maximum(ox, 0.0), np.maximum(oy, 0.0), np.maximum(oz, 0.0)
    inside = np.minimum(np.maximum(np.maximum(ox, oy), oz), 0.0)
    return np.asarray(np.sqrt(px * px + py * py + pz * pz) + inside)


def segment_box_signed_distance(
    p0: FloatArray, p1: FloatArray, half: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """Smallest signed distance from segment ``p0 p1`` (..., 3) to the box centred at the
    origin with half-sizes ``half`` (..., 3), along its axes (box coordinates), m.

    Returns:
        the signed distance (...) and the parameter ``s`` in [0, 1] of a witness point.

    Candidates (module docstring): the ends; per piece between consecutive crossings of the
    six face planes, the vertex of the squared distance (the clamped coordinates fixed by the
    piece's midpoint); inside, where two depths ``|x_i| - half_i`` are equal, where a
    coordinate is zero. The minimum over [0, 1] of a convex function that is smooth or linear
    on each piece is at one of them.
    """
    d = p1 - p0
    with np.errstate(divide="ignore", invalid="ignore"):
        inv = np.where(np.abs(d) > 0.0, 1.0 / np.where(d != 0.0, d, 1.0), np.inf)
        planes = np.concatenate([(half - p0) * inv, (-half - p0) * inv], axis=-1)  # (..., 6)
    planes = np.where(np.isfinite(planes), np.clip(planes, 0.0, 1.0), 0.0)
    breaks = np.sort(np.concatenate([np.zeros_like(planes[..., :1]), planes, np.ones_like(planes[..., :1])], axis=-1), axis=-1)  # (..., 8)
    lo, hi = breaks[..., :-1], breaks[..., 1:]  # 7 pieces
    mid = 0.5 * (lo + hi)
    x_mid = p0[..., None, :] + mid[..., None] * d[..., None, :]  # (..., 7, 3)
    h = half[..., None, :]
    clamp = np.where(x_mid > h, h, np.where(x_mid < -h, -h, np.nan))  # the clamped coordinates
    active = ~np.isnan(clamp)
    target = np.where(active, clamp, 0.0)
    dd = np.where(active, d[..., None, :], 0.0)
    num = _dot(target - p0[..., None, :], dd)
    den = _dot(dd, dd)
    vertex = np.where(den > _TINY, num / np.where(den > _TINY, den, 1.0), mid)
    vertex = np.clip(vertex, lo, hi)
    # inside: equal depths |x_i| - h_i = |x_j| - h_j (four sign choices per pair), zeros
    cands = [breaks, vertex]
    pairs = ((0, 1), (0, 2), (1, 2))
    with np.errstate(divide="ignore", invalid="ignore"):
        for i, j in pairs:
            for si in (1.0, -1.0):
                for sj in (1.0, -1.0):
                    # si x_i - h_i = sj x_j - h_j, x = p0 + s d
                    slope = si * d[..., i] - sj * d[..., j]
                    rhs = half[..., i] - half[..., j] - si * p0[..., i] + sj * p0[..., j]
                    s = np.where(np.abs(slope) > 0.0, rhs / np.where(slope != 0.0, slope, 1.0), 0.0)
                    cands.append(np.clip(np.where(np.isfinite(s), s, 0.0), 0.0, 1.0)[..., None])
        zero = np.where(np.abs(d) > 0.0, -p0 / np.where(d != 0.0, d, 1.0), 0.0)
        cands.append(np.clip(np.where(np.isfinite(zero), zero, 0.0), 0.0, 1.0))
    s_all = np.concatenate(cands, axis=-1)  # (..., C)
    x = p0[..., None, :] + s_all[..., None] * d[..., None, :]
    values = point_box_signed_distance(x, half[..., None, :])
    best = np.argmin(values, axis=-1)
    value = np.take_along_axis(values, best[..., None], axis=-1)[..., 0]
    return np.asarray(value), np.asarray(np.take_along_axis(s_all, best[..., None], axis=-1)[..., 0])
