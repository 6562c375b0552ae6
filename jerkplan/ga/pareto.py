"""Pareto machinery, vectorised: domination, non-dominated sorting, crowding, hypervolume, knee.

Every objective is minimised. ``F`` is an array of shape (n, M): n points, M objectives.
``cv`` (when given) is the total normalised constraint violation of each point, shape (n,),
0 = feasible. Deb's constrained domination (Deb 2000; Deb et al. 2002, section VI): i
dominates j when i is feasible and j is not; or both are infeasible and i violates less;
or both are feasible and i is no worse in every objective and better in one.

Fronts are numbered from 0 (the non-dominated points). The sort peels one front at a time
(a loop over fronts, not over points); each peel is one array operation on the n x n
domination matrix, so n up to a few thousand is cheap.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

Floats = NDArray[np.float64]
Bools = NDArray[np.bool_]
Indices = NDArray[np.intp]


def _points(F: Any) -> Floats:
    arr = np.asarray(F, dtype=np.float64)
    if arr.ndim == 1:
        arr = arr[:, None]
    if arr.ndim != 2:
        raise ValueError(f"objectives of shape {arr.shape}, expected (n, M)")
    return np.where(np.isnan(arr), np.inf, arr)


def domination_matrix(F: Any, cv: Any | None = None) -> Bools:
    """``D[i, j]``: point i dominates point j (constrained when ``cv`` is given). (n, n)."""
    F = _points(F)
    le = np.all(F[:, None, :] <= F[None, :, :], axis=2)
    lt = np.any(F[:, None, :] < F[None, :, :], axis=2)
    dom: Bools = le & lt
    if cv is None:
        return dom
    c = np.where(np.isnan(np.asarray(cv, dtype=np.float64)), np.inf, cv)
    feasible = c <= 0.0
    both_feasible = feasible[:, None] & feasible[None, :]
    out: Bools = (feasible[:, None] & ~feasible[None, :]) | (
        ~feasible[:, None] & ~feasible[None, :] & (c[:, None] < c[None, :])
    )
    return out | (both_feasible & dom)


def front_ranks(F: Any, cv: Any | None = None) -> Indices:
    """Front number of each point (0 = non-dominated), shape (n,): fast non-dominated sort."""
    dom = domination_matrix(F, cv)
    n = dom.shape[0]
    dominated_by = dom.sum(axis=0).astype(np.intp)  # how many points dominate each
    rank = np.full(n, -1, dtype=np.intp)
    current = dominated_by == 0
    front = 0
    while current.any():
        rank[current] = front
        dominated_by -= dom[current].sum(axis=0).astype(np.intp)
        dominated_by[rank >= 0] = -1
        current = dominated_by == 0
        front += 1
    return rank


def non_dominated(F: Any, cv: Any | None = None) -> Bools:
    """Whether each point is dominated by none (constrained when ``cv`` is given). (n,)."""
    return np.asarray(~domination_matrix(F, cv).any(axis=0))


def crowding_distance(F: Any, ranks: Any | None = None) -> Floats:
    """Deb's crowding distance of each point within its own front, shape (n,).

    Per objective, the points of a front sorted by it; each interior point gets the gap
    between its two neighbours divided by the front's range in that objective (0 when the
    range is 0); the two extremes get inf. Summed over objectives. ``ranks`` (n,) gives the
    fronts (default: all points in one front). Ties are sorted by index (deterministic).
    """
    F = _points(F)
    n, M = F.shape
    rank = np.zeros(n, dtype=np.intp) if ranks is None else np.asarray(ranks, dtype=np.intp)
    distance = np.zeros(n)
    if n == 0:
        return distance
    for m in range(M):
        order = np.lexsort((np.arange(n), F[:, m], rank))  # by front, then objective, then index
        f = F[order, m]
        r = rank[order]
        first = np.r_[True, r[1:] != r[:-1]]
        last = np.r_[r[1:] != r[:-1], True]
        # range of each point's front in this objective
        start = np.maximum.accumulate(np.where(first, np.arange(n), 0))
        end = np.minimum.accumulate(np.where(last, np.arange(n), n)[::-1])[::-1]
        span = f[end] - f[start]
        with np.errstate(invalid="ignore"):
            gap = np.r_[f[1:], 0.0] - np.r_[0.0, f[:-1]]
            part = np.where(span > 0.0, gap / np.where(span > 0.0, span, 1.0), 0.0)
        part = np.where(first | last, np.inf, part)
        part = np.where(np.isfinite(span) | first | last, part, 0.0)
        distance[order] += part
    return distance


def crowded_order(F: Any, cv: Any | None = None) -> Indices:
    """Indices best first by front, then crowding (larger first), then index. Shape (n,)."""
    rank = front_ranks(F, cv)
    return order_by_front_and_crowding(rank, crowding_distance(F, rank))


def order_by_front_and_crowding(rank: Indices, crowd: Any) -> Indices:
    """`crowded_order` from the fronts (n,) and crowding distances (n,) already computed."""
    n = rank.shape[0]
    return np.lexsort((np.arange(n), -np.asarray(crowd), rank)).astype(np.intp)


def nsga2_select(F: Any, cv: Any | None, size: int) -> Indices:
    """NSGA-II survival: the ``size`` best by `crowded_order`, shape (size,).

    Whole fronts are taken in turn; the front that does not fit is cut by crowding distance
    computed within it (Deb et al. 2002, section III-C).
    """
    return crowded_order(F, cv)[:size]


def hypervolume(F: Any, reference: Any) -> float:
    """Exact hypervolume dominated by the points and bounded by ``reference`` (M,).

    Points not strictly better than the reference in every objective add nothing. M = 1 is
    a length, M = 2 a sum of rectangles along the sorted front, M = 3 a sum of slabs between
    consecutive third-objective values, each the 2-D hypervolume of the points below it.
    """
    F = _points(F)
    ref = np.asarray(reference, dtype=np.float64).reshape(-1)
    if F.shape[1] != ref.shape[0]:
        raise ValueError(f"points with {F.shape[1]} objectives, reference with {ref.shape[0]}")
    inside = np.all(ref > F, axis=1)
    F = F[inside]
    if F.shape[0] == 0:
        return 0.0
    M = F.shape[1]
    if M == 1:
        return float(ref[0] - F[:, 0].min())
    F = F[non_dominated(F)]
    if M == 2:
        return _hv2(F, ref)
    if M == 3:
        order = np.argsort(F[:, 2], kind="stable")
        F = F[order]
        z = np.r_[F[:, 2], ref[2]]
        heights = np.diff(z)
        areas = np.array([_hv2(F[: k + 1, :2], ref[:2]) for k in range(F.shape[0])])
        return float(np.sum(areas * heights))
    raise ValueError(f"hypervolume is implemented for 1 to 3 objectives, found {M}")


def _hv2(F: Floats, ref: Floats) -> float:
    """2-D hypervolume of points all inside the reference box."""
    order = np.lexsort((F[:, 1], F[:, 0]))
    f1, f2 = F[order, 0], F[order, 1]
    best2 = np.minimum.accumulate(f2)  # the staircase: lowest f2 so far, by increasing f1
    widths = np.diff(np.r_[f1, ref[0]])
    return float(np.sum(widths * (ref[1] - best2)))


def knee_index(F: Any) -> int:
    """The knee of a front: the point farthest from the line (plane) through its ends.

    The front is first normalised to [0, 1] per objective by its own ideal and nadir. For
    two objectives the ends are the points best in each objective and the knee is the
    point farthest from the line through them, on the side of the ideal; for three, the
    plane through the three single-objective ends. Ties go to the lower index; a front of
    one or two points gives its first point (by index) when no point is off the line.
    """
    F = _points(F)
    n, M = F.shape
    if n <= 2 or M == 1:
        return int(np.argmin(F[:, 0])) if M == 1 else 0
    low, high = F.min(axis=0), F.max(axis=0)
    span = np.where(high > low, high - low, 1.0)
    G = (F - low) / span
    ends = G[[_best_in(G, m) for m in range(M)]]
    # the hyperplane through the ends: normal w with w . (e_k - e_0) = 0
    diffs = ends[1:] - ends[0]
    normal = np.array([-diffs[0, 1], diffs[0, 0]]) if M == 2 else np.cross(diffs[0], diffs[1])
    norm = np.linalg.norm(normal)
    if norm == 0.0:
        return 0
    normal = normal / norm
    if np.dot(normal, -ends[0]) > 0.0:  # orient towards the far side from the ideal (origin)
        normal = -normal
    distance = (ends[0] - G) @ normal  # positive on the ideal's side
    return int(np.argmax(distance))


def _best_in(G: Floats, m: int) -> int:
    """The point best in objective m, ties broken by the other objectives in order."""
    keys = [*[G[:, k] for k in range(G.shape[1]) if k != m][::-1], G[:, m]]
    return int(np.lexsort(keys)[0])
