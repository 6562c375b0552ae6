"""The final local phase's two shortcuts: repeated hops and stalled SLSQP line searches."""

from __future__ import annotations

import numpy as np
from scipy.optimize import minimize

from jerkplan.local.sqp import _LINE_SEARCH, _SAME_RELAXED, _STALLED, _LineSearchWatch, _seen


def test_a_relaxed_point_is_seen_only_when_it_is_the_earlier_one_to_the_tolerance() -> None:
    width = np.array([1.0, 10.0])
    earlier = np.array([0.3, -2.0])
    assert not _seen(None, earlier, width)  # no earlier hop over that row
    assert _seen(earlier, earlier.copy(), width)
    close = earlier + 0.5 * _SAME_RELAXED * width
    assert _seen(earlier, close, width)
    apart = earlier + np.array([0.0, 2.0 * _SAME_RELAXED * width[1]])
    assert not _seen(earlier, apart, width)  # one variable beyond it is another point


def test_the_watch_stops_after_the_stalled_count_of_long_line_searches() -> None:
    watch = _LineSearchWatch()
    pattern = [1, _LINE_SEARCH, _LINE_SEARCH + 1, 2, 1] + [_LINE_SEARCH + 6] * _STALLED
    stopped_at = None
    for iteration, trials in enumerate(pattern):
        for _ in range(trials):
            watch.trial()
        try:
            watch.iterated(np.zeros(1))
        except StopIteration:
            stopped_at = iteration
            break
    # the long ones are iterations 2, 5, 6: the second of them stops it
    assert stopped_at == 5
    assert _STALLED == 2


def test_slsqp_stopped_by_the_watch_returns_its_own_iterate() -> None:
    # a smooth problem SLSQP solves with one trial point per iteration: never stopped; a stop
    # (forced here) leaves the iterate SLSQP has after that many iterations
    def run(watch: _LineSearchWatch | None, maxiter: int = 100) -> tuple[np.ndarray, int]:
        def constraint(z: np.ndarray) -> np.ndarray:
            if watch is not None:
                watch.trial()
            return np.array([1.0 - z @ z])

        result = minimize(
            lambda z: (float(z.sum()), np.ones(2)),
            np.array([0.5, 0.5]),
            jac=True,
            method="SLSQP",
            constraints=[{"type": "ineq", "fun": constraint, "jac": lambda z: -2.0 * z[None, :]}],
            callback=None if watch is None else watch.iterated,
            options={"ftol": 1e-12, "maxiter": maxiter},
        )
        return np.asarray(result.x), int(result.nit)

    x, iterations = run(_LineSearchWatch())
    np.testing.assert_allclose(x, [-np.sqrt(0.5)] * 2, atol=1e-6)
    assert iterations > _STALLED

    class Forced(_LineSearchWatch):
        def iterated(self, z: np.ndarray) -> None:
            self.trials = _LINE_SEARCH + 1  # every iteration counts as a long line search
            super().iterated(z)

    stopped, iterations = run(Forced())
    assert iterations == _STALLED
    np.testing.assert_array_equal(stopped, run(None, maxiter=_STALLED)[0])
