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
        denom > _TINY * np.maximum(a * e, _TINY),
        (b * f - c * e) / np.where(denom > 0, denom, 1.0),
        0.0,
    )
    s = np.clip(general, 0.0, 1.0)
    t = (b * s + f) / safe_e
    # t outside [0, 1]: clamp it and recompute s for that end
    s = np.where(
        t < 0.0,
        np.clip(-c / safe_a, 0.0, 1.0),
        np.where(t > 1.0, np.clip((b - c) / safe_a, 0.0, 1.0), s),
    )
    t = np.clip(t, 0.0, 1.0)
    # degenerate segments: a point against a segment, or two points
    s = np.where(point_p, 0.0, np.where(point_q, np.clip(-c / safe_a, 0.0, 1.0), s))
    t = np.where(
        point_p, np.where(point_q, 0.0, np.clip(f / safe_e, 0.0, 1.0)), np.where(point_q, 0.0, t)
    )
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

    The signed distance ``f(s)`` along the segment is convex. Its breaks are the ends and the
    crossings of the six face planes; the smallest break value brackets the minimum between
    its two neighbouring breaks, where the clamped coordinates are fixed, so the vertex of
    the squared outside distance on each of those two pieces is a candidate. Where a break
    is inside or on the box (f <= 0), the segment may reach deepest inside, where two depths
    ``|x_i| - half_i`` are equal or a coordinate is zero: those are candidates too. The
    minimum is at one of the candidates.
    """
    d = p1 - p0
    with np.errstate(divide="ignore", invalid="ignore"):
        safe = np.where(d != 0.0, d, 1.0)
        planes = np.concatenate([(half - p0) / safe, (-half - p0) / safe], axis=-1)  # (..., 6)
    moving = np.concatenate([d != 0.0, d != 0.0], axis=-1)
    planes = np.where(moving & np.isfinite(planes), np.clip(planes, 0.0, 1.0), 0.0)
    zero = np.zeros_like(planes[..., :1])
    breaks = np.sort(np.concatenate([zero, planes, zero + 1.0], axis=-1), axis=-1)  # (..., 8)
    xb = p0[..., None, :] + breaks[..., None] * d[..., None, :]
    fb = point_box_signed_distance(xb, half[..., None, :])  # (..., 8)
    k = np.argmin(fb, axis=-1)[..., None]
    at = np.take_along_axis(breaks, k, axis=-1)
    # the neighbouring breaks (breaks repeat where planes are clipped to an end)
    lo = np.where(breaks < at, breaks, -np.inf).max(axis=-1, keepdims=True)
    hi = np.where(breaks > at, breaks, np.inf).min(axis=-1, keepdims=True)
    lo, hi = np.where(np.isfinite(lo), lo, at), np.where(np.isfinite(hi), hi, at)
    piece_lo = np.concatenate([lo, at], axis=-1)  # (..., 2)
    piece_hi = np.concatenate([at, hi], axis=-1)
    mid = 0.5 * (piece_lo + piece_hi)
    x_mid = p0[..., None, :] + mid[..., None] * d[..., None, :]  # (..., 2, 3)
    h = half[..., None, :]
    active = (x_mid > h) | (x_mid < -h)
    target = np.where(x_mid > h, h, -h)
    dd = np.where(active, d[..., None, :], 0.0)
    num = _dot(np.where(active, target - p0[..., None, :], 0.0), dd)
    den = _dot(dd, dd)
    vertex = np.clip(
        np.where(den > _TINY, num / np.where(den > _TINY, den, 1.0), mid), piece_lo, piece_hi
    )
    xv = p0[..., None, :] + vertex[..., None] * d[..., None, :]
    fv = point_box_signed_distance(xv, h)
    s_all = np.concatenate([breaks, vertex], axis=-1)
    f_all = np.concatenate([fb, fv], axis=-1)
    best = np.argmin(f_all, axis=-1)[..., None]
    value = np.take_along_axis(f_all, best, axis=-1)[..., 0]
    where = np.take_along_axis(s_all, best, axis=-1)[..., 0]
    inside = fb.min(axis=-1) <= 1e-9  # a face crossing (f = 0) may round to above 0
    if inside.any():
        deep_value, deep_where = _deepest(p0[inside], d[inside], half[inside])
        better = deep_value < value[inside]
        value[inside] = np.where(better, deep_value, value[inside])
        where[inside] = np.where(better, deep_where, where[inside])
    return np.asarray(value), np.asarray(where)


def _deepest(p0: FloatArray, d: FloatArray, half: FloatArray) -> tuple[FloatArray, FloatArray]:
    """The inside candidates of `segment_box_signed_distance` for rows (B, 3): where two
    depths are equal (four sign choices per pair of axes) or a coordinate is zero; the
    smallest signed distance among them (B,) and its parameter."""
    cands = []
    with np.errstate(divide="ignore", invalid="ignore"):
        for i, j in ((0, 1), (0, 2), (1, 2)):
            for si in (1.0, -1.0):
                for sj in (1.0, -1.0):
                    # si x_i - h_i = sj x_j - h_j, x = p0 + s d
                    slope = si * d[:, i] - sj * d[:, j]
                    rhs = half[:, i] - half[:, j] - si * p0[:, i] + sj * p0[:, j]
                    s = np.where(slope != 0.0, rhs / np.where(slope != 0.0, slope, 1.0), 0.0)
                    cands.append(s)
        for i in range(3):
            cands.append(
                np.where(d[:, i] != 0.0, -p0[:, i] / np.where(d[:, i] != 0.0, d[:, i], 1.0), 0.0)
            )
    s_all = np.clip(np.stack(cands, axis=-1), 0.0, 1.0)  # (B, 15)
    x = p0[:, None, :] + s_all[..., None] * d[:, None, :]
    values = point_box_signed_distance(x, half[:, None, :])
    best = np.argmin(values, axis=-1)[:, None]
    return (
        np.take_along_axis(values, best, axis=-1)[:, 0],
        np.take_along_axis(s_all, best, axis=-1)[:, 0],
    )
