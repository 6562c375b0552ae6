"""The final local phase's shortcuts: repeated hops, SLSQP at round-off, restarts at its reach."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from scipy.optimize import minimize

from jerkplan.limits import FEASIBILITY_TOLERANCE, Grid, LimitSet
from jerkplan.local import PolishSettings, polish
from jerkplan.local.sqp import (
    _AT_REACH,
    _FLAT,
    _SAME_RELAXED,
    _at_reach,
    _seen,
    _StallWatch,
    watched_slsqp,
)
from jerkplan.problem.loader import load_problem
from tests.support.planar_tasks import CONFIG, CONTINUOUS_OPTIMUM, INSIDE_START


def test_a_relaxed_point_is_seen_only_when_it_is_the_earlier_one_to_the_tolerance() -> None:
    width = np.array([1.0, 10.0])
    earlier = np.array([0.3, -2.0])
    assert not _seen(None, earlier, width)  # no earlier hop over that row
    assert _seen(earlier, earlier.copy(), width)
    close = earlier + 0.5 * _SAME_RELAXED * width
    assert _seen(earlier, close, width)
    apart = earlier + np.array([0.0, 2.0 * _SAME_RELAXED * width[1]])
    assert not _seen(earlier, apart, width)  # one variable beyond it is another point


def test_the_watch_stops_after_iterations_at_round_off_with_the_rows_met() -> None:
    objective = {"f": 1.0}
    watch = _StallWatch(lambda z: objective["f"], 1e-12)
    # (objective, smallest nonlinear row) after each iteration
    steps = [
        (1.0, 0.0),  # the first iterate: nothing to compare with
        (0.9, 0.0),  # progress
        (0.9, -1e-6),  # flat, but a row broken by 1e-6: not at round-off
        (0.9, -1e-10),  # flat, rows met within the tolerance: stops
        (0.8, 0.0),
    ]
    stopped_at = None
    for iteration, (f, row) in enumerate(steps):
        objective["f"] = f
        watch.trial(np.array([row, 1.0]))
        try:
            watch.iterated(np.zeros(1))
        except StopIteration:
            stopped_at = iteration
            break
    assert _FLAT == 1
    assert stopped_at == 3
    assert FEASIBILITY_TOLERANCE >= 1e-10


def test_slsqp_stopped_by_the_watch_returns_its_own_iterate() -> None:
    # a smooth problem SLSQP solves by its own test, at the iterate it ends on; a stop (forced)
    # leaves the iterate the watch stopped it at, on every scipy (1.17 returns it, 1.16 and
    # older let the StopIteration through: watched_slsqp takes the watch's)
    def constraint_of(watch: _StallWatch | None) -> dict[str, object]:
        def rows(z: np.ndarray) -> np.ndarray:
            values = np.array([1.0 - z @ z])
            if watch is not None:
                watch.trial(values)
            return values

        return {"type": "ineq", "fun": rows, "jac": lambda z: -2.0 * z[None, :]}

    def objective(z: np.ndarray) -> tuple[float, np.ndarray]:
        return float(z.sum()), np.ones(2)

    def plain(maxiter: int) -> np.ndarray:
        options = {"ftol": 1e-12, "maxiter": maxiter}
        result = minimize(objective, START, jac=True, method="SLSQP", bounds=FREE,
                          constraints=[constraint_of(None)], options=options)  # fmt: skip
        return np.asarray(result.x)

    class Counted(_StallWatch):
        seen: list[np.ndarray]

        def iterated(self, z: np.ndarray) -> None:
            self.seen = [*getattr(self, "seen", []), np.array(z)]
            super().iterated(z)

    class Forced(Counted):
        def iterated(self, z: np.ndarray) -> None:
            self.previous, self.violation = self.objective(z), 0.0  # every iteration flat
            super().iterated(z)

    def watched(watch: Counted) -> np.ndarray:
        options = {"ftol": 1e-12, "maxiter": 100}
        return watched_slsqp(objective, START, FREE, [constraint_of(watch)], watch, options)

    x = watched(Counted(lambda z: float(z.sum()), 1e-12))
    np.testing.assert_array_equal(x, plain(100))
    np.testing.assert_allclose(x, [-np.sqrt(0.5)] * 2, atol=1e-6)

    forced = Forced(lambda z: float(z.sum()), 1e-12)
    stopped = watched(forced)
    assert len(forced.seen) == _FLAT  # stopped at its first chance
    np.testing.assert_array_equal(stopped, forced.seen[-1])  # the iterate it was told
    assert not np.array_equal(stopped, START) and not np.array_equal(stopped, x)


START = np.array([0.5, 0.5])
FREE: list[tuple[float | None, float | None]] = [(None, None), (None, None)]


def test_a_solve_is_at_its_reach_when_one_variable_moved_by_all_of_it() -> None:
    start = np.array([0.0, 1.0, -2.0])
    assert _at_reach(start, start + np.array([0.0, -0.1, 0.03]), 0.1)
    assert _at_reach(start, start + np.array([0.0, _AT_REACH * 0.1, 0.0]), 0.1)
    assert not _at_reach(start, start + np.array([0.05, -0.099, 0.0999]), 0.1)
    assert not _at_reach(start, start, 0.1)


def test_restarts_carry_slsqp_past_its_reach_to_the_continuous_optimum() -> None:
    # no SLP step and a reach of 0.005: one SLSQP solve from INSIDE_START (2.5106) is stopped
    # by its box well short of the continuous-time optimum; the restarts (limits at every
    # instant: no vertex hops) take it there, and without them (max_hops 0) it stays short
    problem = load_problem(CONFIG)
    settings = PolishSettings(max_iterations=0, hop_reach=0.005)
    result = polish(problem, INSIDE_START, settings)
    assert result.restarts >= 1
    assert result.hops == 0
    assert "restart(s) beyond its reach" in result.message
    assert result.objective_after == pytest.approx(CONTINUOUS_OPTIMUM, rel=1e-8)
    # every limit met at 2,000 samples per segment (no peak search: the samples alone)
    fine = dataclasses.replace(
        problem, spline=dataclasses.replace(problem.spline, samples_per_segment=2000)
    )
    grid = LimitSet(fine, Grid())
    assert grid.violations(grid.motion(result.x[None, :])).max() <= FEASIBILITY_TOLERANCE
    short = polish(problem, INSIDE_START, dataclasses.replace(settings, max_hops=0))
    assert short.restarts == 0
    assert short.objective_after > CONTINUOUS_OPTIMUM * (1.0 + 1e-5)
