"""What the report says of a clearance limit: per category, the pair that comes closest, when,
and how close, by the stand-ins and by coal on the meshes there."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from jerkplan.limits.clearance import EXACT_TOLERANCE, ClearanceJudge
from jerkplan.problem.model import FloatArray, Problem
from jerkplan.robot.clearance import CATEGORIES
from jerkplan.robot.clearance_setup import mesh_distances


@dataclass(frozen=True)
class ClearancePair:
    """The closest pair of one category over the motion.

    Attributes:
        category: one of `CATEGORIES`.
        first, second: the two bodies (stand-in or zone names, ``spacecraft``).
        time: s, where the smallest distance evaluated is.
        distance: m, that distance (stand-ins): at least the true minimum.
        lower_bound: m, a lower bound of the category's distance over the motion.
        required: m, the clearance required.
        mesh_distance: m, coal's distance between the pair's collision meshes at ``time``,
            or None (no mesh, or in contact).
    """

    category: str
    first: str
    second: str
    time: float
    distance: float
    lower_bound: float
    required: float
    mesh_distance: float | None


def clearance_pairs(problem: Problem, x: FloatArray) -> tuple[ClearancePair, ...]:
    """The closest pair of each checked category of trajectory ``x`` (D,)."""
    geometry, required = problem.clearance, problem.limits.clearance
    if geometry is None or required is None:
        return ()
    judge = ClearanceJudge(problem, geometry, required)
    X = np.asarray(x, dtype=np.float64)[None, :]
    spline = problem.spline
    found = judge.minima(X, spline.samples(X), EXACT_TOLERANCE, True)
    Ns = spline.samples_per_segment
    out = []
    for category in judge.channels:
        mine = np.flatnonzero(geometry.category == category)
        values = found.value[0][:, mine]  # (I, c)
        interval, local = np.unravel_index(int(np.argmin(values)), values.shape)
        pair = int(mine[local])
        segment = interval // (Ns - 1)
        t = float(found.t[0, interval, pair])
        time = float(spline.knot_times[segment] + spline.durations[segment] * t)
        q = spline.evaluate(X[0], np.array([time]), 0)[0]
        first, second = geometry.names[pair]
        mesh = mesh_distances(problem.robot, [(first, second)], q)[0]
        out.append(
            ClearancePair(
                category=CATEGORIES[int(category)],
                first=first,
                second=second,
                time=time,
                distance=float(values[interval, local]),
                lower_bound=float(found.lower[0][:, mine].min()),
                required=float(required[int(category)]),
                mesh_distance=mesh,
            )
        )
    return tuple(out)
