"""The GA's fitness: screened, with the exact rule for would-be incumbents the screen rejects.

References: `LimitSet` by the `Peaks` rule (itself checked against the hand-derived planar
model in tests/support/hand_peaks.py) and by the `Grid` rule, on the planar task with its
dynamic limits placed exactly on a trajectory's located peaks (the exact rule calls it
feasible, the screen does not) or on its sampled maxima (the grid calls it feasible, the
exact rule does not when the peak is between samples).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from jerkplan.limits import FEASIBILITY_TOLERANCE, Grid, LimitSet, Peaks, Screen
from jerkplan.planning.fitness import ProblemFitness
from jerkplan.problem.model import FloatArray, JointBounds, Problem
from jerkplan.trajectory.baseline import baseline_knots
from tests.support.problem_files import paper_problem

LIMITS = "  tau: 3.0\n  base_force: 5.0\n  base_moment: 3.0\n"


@pytest.fixture(scope="module")
def planar(tmp_path_factory: pytest.TempPathFactory) -> Problem:
    return paper_problem(tmp_path_factory.mktemp("fitness"), LIMITS, "planar.yaml")


def _limits_on(problem: Problem, x: FloatArray, rule: str) -> Problem:
    """The problem with every dynamic limit equal to the peak of ``x`` by ``rule``."""
    limit_set = LimitSet(problem, Grid() if rule == "grid" else Peaks())
    motion = limit_set.motion(x[None, :])
    peaks = {limit.kind: limit.peak(motion)[0] for limit in limit_set.dynamic}
    tau = peaks["tau"]  # sides: upper joint 1, 2, then lower joint 1, 2 (as -minimum)
    limits = replace(
        problem.limits,
        tau=JointBounds(-tau[2:], tau[:2]),
        base_force=float(peaks["base_force"][0]),
        base_moment=float(peaks["base_moment"][0]),
    )
    return replace(problem, limits=limits)


def _random_knots(problem: Problem, seed: int, count: int) -> FloatArray:
    rng = np.random.default_rng(seed)
    base = baseline_knots(problem.spline)
    return np.asarray(base + 0.3 * rng.normal(size=(count, base.size)))


def test_a_point_on_its_located_peaks_is_feasible_to_the_fitness(planar: Problem) -> None:
    # the screen's bound is above the located peak, so the screen alone rejects the point
    # although it meets every limit at every instant: the fitness asks the exact rule
    for x in _random_knots(planar, 5, 4):
        problem = _limits_on(planar, x, "exact")
        exact = LimitSet(problem, Peaks())
        assert exact.feasible(exact.motion(x[None, :]))[0]
        screen = LimitSet(problem, Screen())
        assert screen.violations(screen.motion(x[None, :])).max() > FEASIBILITY_TOLERANCE
        fitness = ProblemFitness(problem)
        evaluation = fitness(x[None, :])
        assert np.asarray(evaluation.violation).max() == 0.0
        assert fitness.exact_evaluations == 1
        assert fitness.best == pytest.approx(float(np.asarray(evaluation.objective)[0]))


def test_a_point_on_its_sampled_maxima_keeps_its_exact_violation(planar: Problem) -> None:
    # the grid calls it feasible; between samples the true peaks are over: the fitness
    # reports the exact rule's violation, never zero where the exact rule says broken
    broken = 0
    for x in _random_knots(planar, 6, 5):
        problem = _limits_on(planar, x, "grid")
        exact = LimitSet(problem, Peaks())
        reference = exact.violations(exact.motion(x[None, :]))[0]
        reference[reference <= FEASIBILITY_TOLERANCE] = 0.0
        violation = np.asarray(ProblemFitness(problem)(x[None, :]).violation)[0]
        np.testing.assert_allclose(violation, reference, rtol=1e-9, atol=1e-15)
        broken += reference.max() > 0.0
    assert broken >= 3  # most random peaks fall between samples


def test_only_would_be_incumbents_are_judged_exactly(planar: Problem) -> None:
    X = _random_knots(planar, 7, 2)
    problem = _limits_on(planar, X[0], "exact")
    fitness = ProblemFitness(problem)
    objective = np.asarray(fitness(X[:1]).objective)
    assert fitness.exact_evaluations == 1
    # X[0] again with a worse objective bound: the incumbent is X[0] itself, so nothing
    # improves on it and the screen's verdict stands
    again = fitness(X[:1])
    assert fitness.exact_evaluations == 1
    assert np.asarray(again.violation).max() > 0.0
    assert fitness.best == pytest.approx(float(objective[0]))


def test_what_the_fitness_calls_feasible_is_feasible(planar: Problem) -> None:
    # torque limits at the median of a population's located peaks (the base's far above):
    # many individuals are over somewhere; every one the fitness clears meets the exact rule
    X = _random_knots(planar, 8, 40)
    exact_all = LimitSet(planar, Peaks())
    motion = exact_all.motion(X)
    peaks = {limit.kind: limit.peak(motion) for limit in exact_all.dynamic}
    tau = np.median(peaks["tau"], axis=0)
    limits = replace(
        planar.limits,
        tau=JointBounds(-tau[2:], tau[:2]),
        base_force=float(peaks["base_force"].max()) + 1.0,
        base_moment=float(peaks["base_moment"].max()) + 1.0,
    )
    problem = replace(planar, limits=limits)
    fitness = ProblemFitness(problem)
    cleared = np.asarray(fitness(X).violation).max(axis=1) == 0.0
    exact = LimitSet(problem, Peaks())
    truth = exact.feasible(exact.motion(X))
    assert cleared.any()
    assert not (cleared & ~truth).any()
