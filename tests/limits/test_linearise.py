"""The polish's linearisation of located peaks (`LimitSet.linearise` by an exact rule).

The reference is independent of the frozen reading: central differences of the exact
constraints themselves (a fresh search at every perturbed point), whose peaks move with the
knots. By the envelope theorem the two agree to the differences' own error.
"""

from __future__ import annotations

import numpy as np
import pytest

from jerkplan.limits import Certify, LimitSet
from jerkplan.limits.peaks import frozen_points
from jerkplan.problem.model import Problem
from jerkplan.trajectory.baseline import baseline_knots
from tests.support.problem_files import paper_problem

# limits near the baseline's own peaks, so that many intervals are searched
LIMITS = (
    "  v: 3.0\n  a: 3.0\n  tau: 1.2\n  base_force: 2.0\n  base_moment: 0.8\n  base_attitude: 1.2\n"
)


@pytest.fixture(scope="module")
def planar(tmp_path_factory: pytest.TempPathFactory) -> Problem:
    return paper_problem(tmp_path_factory.mktemp("linearise"), LIMITS, "planar.yaml")


@pytest.mark.slow
def test_frozen_peaks_differentiate_like_a_fresh_search_at_every_point(planar: Problem) -> None:
    rng = np.random.default_rng(4)
    base = baseline_knots(planar.spline)
    step = 1e-4
    times = planar.spline.sample_times.ravel()
    checked = {"sample": 0, "between": 0}
    for _ in range(3):
        x = base + 0.2 * rng.normal(size=base.size)
        limit_set = LimitSet(planar, Certify())
        motion = limit_set.motion(x[None, :])
        exact = limit_set.constraints(motion)[0]
        assert motion.peaks is not None
        located = np.concatenate(
            [motion.peaks[limit.kind].located[0].ravel() for limit in limit_set.dynamic]
        )
        when = np.concatenate(
            [motion.peaks[limit.kind].time[0].ravel() for limit in limit_set.dynamic]
        )
        at_sample = located & (np.abs(when[:, None] - times[None, :]).min(axis=1) <= 1e-12)
        # peaks at a grid sample read the grid, the others points of their own
        read = frozen_points(limit_set.dynamic, motion.peaks, 1, planar.spline)[0].size
        assert read == int((located & ~at_sample).sum())
        lin = limit_set.linearise(x, 1e-5)
        # the centre is the exact judgement (what the polish's models start from), but for
        # the located maxima's interpolation (the value at the located time, not the
        # quartic's or parabola's maximum through the points around it: <= 1e-9 here)
        np.testing.assert_allclose(lin.values, exact, rtol=0, atol=1e-9)
        # at a sample, the grid's value itself (a batch of 2 D + 1 changes round-off only)
        np.testing.assert_allclose(lin.values[at_sample], exact[at_sample], rtol=0, atol=1e-12)
        fresh = LimitSet(planar, Certify())
        for d in range(x.size):
            e = np.zeros_like(x)
            e[d] = step
            plus = fresh.constraints(fresh.motion((x + e)[None, :]))[0]
            minus = fresh.constraints(fresh.motion((x - e)[None, :]))[0]
            central = (plus - minus) / (2 * step)
            # where the peak stays in its interval on both sides (a row whose maximum changes
            # interval has a kink). At a sample the value is the grid's, smooth: the
            # differences agree to their step^2 terms (~1e-6 here); between samples the
            # located value's interpolation error (~1e-9, not smooth in the knots) over the
            # step allows 1e-3
            smooth = np.abs(plus - minus) < 1e-3
            sample, between = smooth & at_sample, smooth & located & ~at_sample
            np.testing.assert_allclose(lin.jacobian[sample, d], central[sample], rtol=0, atol=1e-5)
            np.testing.assert_allclose(
                lin.jacobian[between, d], central[between], rtol=0, atol=1e-3
            )
            checked["sample"] += int(sample.sum())
            checked["between"] += int(between.sum())
    assert checked["sample"] > 0 and checked["between"] > 0  # both readings were exercised
