"""What a valid problem file resolves to: defaults, broadcasting, expressions, ``none``."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from jerkplan.problem.loader import load_problem
from jerkplan.problem.model import Problem
from tests.support.problem_files import paper_task


def _load(tmp_path: Path, text: str) -> Problem:
    path = tmp_path / "problem.yaml"
    path.write_text(text)
    return load_problem(path)


def test_scalars_broadcast_expressions_parse_and_a_total_duration_splits(tmp_path: Path) -> None:
    text = paper_task('  v: 1.2\n  a: [1.0, "pi/4"]\n').replace(
        "durations: [2, 2, 2]", "durations: 7.5"
    )
    problem = _load(tmp_path, text)
    np.testing.assert_array_equal(problem.spline.durations, [2.5, 2.5, 2.5])
    np.testing.assert_array_equal(problem.limits.v.upper, [1.2, 1.2])
    np.testing.assert_array_equal(problem.limits.v.lower, [-1.2, -1.2])
    np.testing.assert_allclose(problem.limits.a.upper, [1.0, math.pi / 4], rtol=0, atol=0)
    np.testing.assert_allclose(problem.spline.start.q, [math.pi / 18, math.pi / 25], rtol=1e-15)
    # the bundled URDF's position limits are the default; it has no torque limit
    np.testing.assert_allclose(problem.limits.q.upper, [2 * math.pi] * 2)
    assert not problem.limits.needs_dynamics
    # the search box defaults to the limits
    np.testing.assert_array_equal(problem.search_v.upper, [1.2, 1.2])


def test_urdf_effort_is_the_default_torque_limit_and_none_lifts_it(tmp_path: Path) -> None:
    ur5 = (
        "robot: {example: ur5}\n"
        "task:\n  start: {q: [0, -1, 1, 0, 0, 0]}\n  goal: {q: [1, -0.5, 0.5, 0.5, 0, 1]}\n"
        "  knots: 1\n  durations: [2, 2]\n"
    )
    with_urdf = _load(tmp_path, ur5)
    assert np.isfinite(with_urdf.limits.tau.upper).all()
    assert with_urdf.limits.needs_dynamics
    lifted = _load(tmp_path, ur5 + "limits:\n  tau: none\n")
    assert np.isinf(lifted.limits.tau.upper).all() and not lifted.limits.needs_dynamics
    assert lifted.config["limits"]["tau"]["upper"] == [None] * 6
