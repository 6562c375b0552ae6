"""The judging rules and the caller-owned work state (`jerkplan.limits.rules`, `.cache`).

References: a set that has judged nothing (what a judgement must equal when the set keeps no
state of its own), and the rules against one another on the same motions: every rule that
holds the limits between the samples finds at least what the grid finds, `Report` and
`Peaks` locate the same worst instant of each limit, and `Certify` gives `Report`'s verdict.
"""

from __future__ import annotations

import numpy as np
import pytest

from jerkplan.limits import LIMIT_KINDS, Certify, Grid, Limit, LimitSet, Peaks, Report, Screen
from jerkplan.problem.model import FloatArray, Problem
from jerkplan.trajectory.baseline import baseline_knots
from tests.support.problem_files import paper_problem

# limits near the baseline's own peaks, so that many intervals are searched
LIMITS = (
    "  v: 3.0\n  a: 3.0\n  tau: 1.2\n  base_force: 2.0\n  base_moment: 0.8\n  base_attitude: 1.2\n"
)


@pytest.fixture(scope="module")
def planar(tmp_path_factory: pytest.TempPathFactory) -> Problem:
    return paper_problem(tmp_path_factory.mktemp("rules"), LIMITS, "planar.yaml")


def _knots(problem: Problem, seed: int, count: int) -> FloatArray:
    rng = np.random.default_rng(seed)
    base = baseline_knots(problem.spline)
    return np.asarray(base + 0.1 * rng.standard_normal((count, base.size)))


def _bytes(limit_set: LimitSet, X: FloatArray) -> bytes:
    motion = limit_set.motion(X, limit_set.create_data())
    parts = [limit_set.violations(motion), limit_set.margins(motion)]
    for found in (motion.peaks or {}).values():
        parts += [found.excess, found.time, found.bound]
    return b"".join(np.ascontiguousarray(part).tobytes() for part in parts)


@pytest.mark.parametrize("rule", [Certify(), Report(), Peaks(), Screen(), Grid()])
def test_a_set_keeps_nothing_between_judgements(planar: Problem, rule: object) -> None:
    # the polish's use: a point, its linearisation, nearby candidates, all warm-started from
    # what the data kept; a judgement from fresh data afterwards is a new set's, to the bit
    assert isinstance(rule, Certify | Report | Peaks | Screen | Grid)
    X = _knots(planar, 1, 4)
    used = LimitSet(planar, rule)
    data = used.create_data()
    used.motion(X[:1], data)
    used.linearise(X[0], 1e-6, data=data)
    used.motion(X[1:3], data)
    assert _bytes(used, X[3:]) == _bytes(LimitSet(planar, rule), X[3:])
    assert data.recent or not rule.exact  # the state went to the caller's data


def test_the_rules_agree_where_they_must(planar: Problem) -> None:
    X = _knots(planar, 2, 6)
    judged = {}
    for rule in (Grid(), Screen(), Certify(), Report(), Peaks()):
        limit_set = LimitSet(planar, rule)
        motion = limit_set.motion(X)
        judged[rule.name] = (limit_set.violations(motion), limit_set.margins(motion), motion)
    grid_violation = judged["grid"][0]
    for name in ("screen", "certify", "report", "peaks"):
        # between the samples: never less than at them (round-off of the exact extremes)
        assert np.all(judged[name][0] >= grid_violation - 1e-12), name
    # the report and the peak objectives locate the same worst instant of every limit: the
    # same margins to the located value's round-off (1e-12 in the limits' units)
    np.testing.assert_allclose(judged["report"][1], judged["peaks"][1], rtol=0.0, atol=1e-12)
    # the certificate's verdict is the report's, but for its attitude, which carries the grid
    # integration's error estimate: above the report's by at most that estimate (normalised
    # by the 1.2 rad bound)
    certify, report = judged["certify"][0], judged["report"][0]
    attitude = LIMIT_KINDS.index("base_attitude")
    others = np.arange(len(LIMIT_KINDS)) != attitude
    np.testing.assert_allclose(certify[:, others], report[:, others], rtol=0.0, atol=1e-12)
    error = judged["certify"][2].base_attitude_error
    assert error is not None
    rise = certify[:, attitude] - report[:, attitude]
    assert np.all(rise >= -1e-12) and np.all(rise <= error.max() / 1.2 + 1e-12)
    # what each rule computes: the grid no extremes or peaks, the screen a bound per segment
    assert judged["grid"][2].peaks is None and judged["grid"][2].extremes is None
    screen = judged["screen"][2].peaks
    assert screen is not None and screen["tau"].excess.shape[1] == planar.spline.n_segments
    # how each reads a limit: the certificate the sample bounds first, the report the exact
    # extremes, both the located peaks of a dynamic limit; the grid and the screen no extremes
    certified, reported = judged["certify"][2], judged["report"][2]
    readers = {
        name: {kind: getattr(read, "__func__", None) for kind, read in motion.readers.items()}
        for name, (_, _, motion) in judged.items()
    }
    assert readers["certify"]["v"] is Limit.covered_excess
    assert readers["report"]["v"] is readers["peaks"]["v"] is Limit.extreme_excess
    assert readers["certify"]["tau"] is readers["report"]["tau"] is Limit.interval_excess
    assert readers["grid"] == {} and set(readers["screen"].values()) == {Limit.interval_excess}
    assert certified.base_attitude_error is not None
    assert reported.base_attitude_error is None
