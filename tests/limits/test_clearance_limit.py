"""The clearance limit between samples, against a dense scan, and its problem-file keys.

The limit's per-interval minimum is a lower bound by construction (a speed bound and branch
and bound, `jerkplan.limits.clearance`); a 10 ms scan of the same stand-in distances on
seeded random motions checks it: no scanned instant is below its interval's bound, and a
motion judged met is clear at every scanned instant (within 1e-6 m, the issue's check).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from jerkplan.errors import InputError
from jerkplan.limits import Certify, LimitSet, Report, Screen
from jerkplan.limits.clearance import ClearanceJudge
from jerkplan.problem.loader import load_problem
from jerkplan.problem.model import Problem
from jerkplan.problem.overrides import parse_override
from jerkplan.robot.clearance import CATEGORIES
from jerkplan.trajectory.baseline import baseline_knots

CONFIGS = Path(__file__).resolve().parents[2] / "configs"
SCAN_STEP = 0.01
"""s: the dense scan's spacing."""


def _problem(*sets: str) -> Problem:
    return load_problem(CONFIGS / "ur5-spacecraft.yaml", [parse_override(s) for s in sets])


@pytest.fixture(scope="module")
def problem() -> Problem:
    return _problem("limits.clearance.spacecraft=0.01", "limits.clearance.self=0.01")


def _scan(problem: Problem, x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Times (M,), interval index (M,) and each category's smallest distance (M, 3)."""
    spline = problem.spline
    geometry = problem.clearance
    assert geometry is not None
    times = np.unique(
        np.concatenate([np.arange(0.0, spline.knot_times[-1], SCAN_STEP), spline.knot_times])
    )
    q = spline.evaluate(x, times, 0)
    d, _, _ = geometry.distances(q)
    per_category = np.full((times.size, 3), np.inf)
    for k in range(3):
        mine = geometry.category == k
        if mine.any():
            per_category[:, k] = d[:, mine].min(axis=1)
    segment = np.clip(
        np.searchsorted(spline.knot_times, times, side="right") - 1, 0, spline.n_segments - 1
    )
    Ns = spline.samples_per_segment
    u = (times - spline.knot_times[segment]) / spline.durations[segment]
    sample = np.clip(np.floor(u * (Ns - 1)).astype(int), 0, Ns - 2)
    return times, segment * (Ns - 1) + sample, per_category


def _motions(problem: Problem, count: int, spread: float, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    centre = baseline_knots(problem.spline)
    width = problem.search_upper - problem.search_lower
    X = centre + spread * width * rng.uniform(-0.5, 0.5, (count, centre.size))
    return np.clip(X, problem.search_lower, problem.search_upper)


@pytest.mark.parametrize("rule", [Screen(), Certify(), Report()], ids=lambda r: r.name)
def test_interval_bounds_hold_on_a_dense_scan(problem: Problem, rule: object) -> None:
    limit_set = LimitSet(problem, rule)  # type: ignore[arg-type]
    X = _motions(problem, 6, 0.3, seed=11)
    motion = limit_set.motion(X)
    assert motion.peaks is not None
    peaks = motion.peaks["clearance"]
    limit = limit_set.limits[-1]
    channel, _, rhs = limit.sides
    lower = -rhs[None, None, :] - peaks.excess  # the located minimum's lower bound (P, I, K)
    met_any = False
    for row in range(X.shape[0]):
        _, interval, scanned = _scan(problem, X[row])
        bound = lower[row][interval]  # (M, K)
        assert np.all(scanned[:, channel] >= bound - 1e-12)
        if limit.margin(motion)[row] >= 0.0:
            met_any = True
            assert np.all(scanned[:, channel] >= -rhs[None, :] - 1e-6)
    assert met_any


def test_exact_bound_is_tight_where_it_binds(problem: Problem) -> None:
    """Where an interval's bound comes within the requirement, the search brings it within
    its tolerance of the smallest distance it evaluated (an upper bound of the minimum)."""
    X = _motions(problem, 6, 0.3, seed=12)
    assert problem.clearance is not None and problem.limits.clearance is not None
    judge = ClearanceJudge(problem, problem.clearance, problem.limits.clearance)
    found = judge.minima(X, problem.spline.samples(X), 1e-4, False)
    searched = found.refined
    assert searched.any()
    gap = found.value[searched] - found.lower[searched]
    near = found.lower[searched] < 0.01
    assert np.all(gap[near] <= 1e-4 + 1e-12)


def test_unset_clearance_changes_nothing() -> None:
    plain = _problem()
    assert plain.clearance is None
    limit_set = LimitSet(plain, Certify())
    assert all(limit.kind != "clearance" for limit in limit_set.active)
    assert "clearance" not in plain.config["limits"]


def test_categories_and_scalar(problem: Problem) -> None:
    scalar = _problem("limits.clearance=0.01")
    assert scalar.limits.clearance == (0.01, 0.01, 0.01)
    assert problem.limits.clearance == (0.01, 0.01, float("inf"))
    assert problem.config["limits"]["clearance"] == {
        "spacecraft": 0.01,
        "self": 0.01,
        "zones": None,
    }
    assert CATEGORIES == ("spacecraft", "self", "zones")


def test_start_inside_the_clearance_is_bad_input() -> None:
    with pytest.raises(InputError) as caught:
        _problem("limits.clearance=0.05")
    message = str(caught.value)
    assert "task.start.q" in message and "spacecraft" in message and "0.05" in message


def test_negative_clearance_is_bad_input() -> None:
    with pytest.raises(InputError) as caught:
        _problem("limits.clearance=-0.01")
    assert "limits.clearance" in str(caught.value)


def test_planar_robot_needs_a_link_radius(tmp_path: Path) -> None:
    text = (CONFIGS / "planar2dof.yaml").read_text()
    text = text.replace("../robots/", str(CONFIGS.parent / "robots") + "/")
    path = tmp_path / "planar.yaml"
    path.write_text(text)
    with pytest.raises(InputError) as caught:
        load_problem(path, [parse_override("limits.clearance.self=0.01")])
    assert "link_radius" in str(caught.value) and "<collision>" in str(caught.value)
    problem = load_problem(
        path,
        [parse_override("limits.clearance.self=0.01"), parse_override("robot.link_radius=0.02")],
    )
    assert problem.clearance is not None
    assert problem.clearance.arm.count >= 2
