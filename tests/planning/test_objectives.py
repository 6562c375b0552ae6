"""The objectives beyond jerk, against an independent model, a finer quadrature and the limits."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from jerkplan.errors import InputError
from jerkplan.limits import Grid, LimitSet, Peaks, Screen
from jerkplan.limits.limit_set import LIMIT_KINDS
from jerkplan.planning.objectives import ObjectiveSet, ObjectivesFitness
from jerkplan.problem.loader import load_problem
from jerkplan.trajectory.baseline import baseline_knots
from jerkplan.trajectory.objectives import objective_values
from tests.support.problem_files import paper_task
from tests.support.robot_helpers import mass_matrix

LIMITS = '  q: {lower: "-2*pi", upper: "2*pi"}\n  v: 1.2\n  a: 1.0\n'


def _problem(tmp_path: Path, objective: str, per_segment: int = 50, limits: str = LIMITS):
    text = paper_task(limits) + f"objective: {objective}\nsampling:\n  per_segment: {per_segment}\n"
    path = tmp_path / f"p{per_segment}.yaml"
    path.write_text(text)
    return load_problem(path)


def _knots(problem, count: int, seed: int) -> np.ndarray:
    """The baseline and random knot sets inside the search box, shape (count, D)."""
    rng = np.random.default_rng(seed)
    lo, hi = problem.search_lower, problem.search_upper
    mid = np.clip(baseline_knots(problem.spline), lo, hi)
    X = mid + 0.3 * (rng.random((count, lo.size)) - 0.5) * (hi - lo)
    X[0] = mid
    return np.clip(X, lo, hi)


def _base_rate(q: np.ndarray, qd: np.ndarray) -> float:
    """theta_dot of the hand model's zero-momentum solution (its lagrangian_dynamics' w)."""
    M = mass_matrix(np.r_[0.0, 0.0, 0.0, q])
    return float(-np.linalg.solve(M[:3, :3], M[:3, 3:] @ qd)[2])


@pytest.mark.slow
def test_attitude_against_the_hand_derived_planar_model(tmp_path: Path) -> None:
    # The hand model's zero-momentum base rate theta_dot(q, qd) (tests/robot_helpers, numpy
    # only), integrated by composite Simpson on a 20x finer grid, against jerkplan's
    # fourth-order Magnus scheme on the problem's 51-sample grid. The rate does not depend
    # on the base pose, so theta(t) is a plain integral. Tolerance 1e-6 rad: the Magnus
    # error at dt = 0.04 s is ~1e-8 here, Simpson's at dt = 0.002 s below 1e-10.
    coarse = _problem(tmp_path, "[base-attitude, base-attitude-final]", per_segment=51)
    fine = _problem(tmp_path, "[base-attitude]", per_segment=1001)
    X = _knots(coarse, 4, seed=1)
    # at the samples (the Grid rule): the quantity itself, where the hand model has it
    got = ObjectivesFitness(coarse, coarse.objectives, Grid())(X).objectives
    samples = fine.spline.samples(X)  # (P, 4, S, Ns, n)
    times = fine.spline.sample_times  # (S, Ns)
    for p in range(X.shape[0]):
        theta_all = []
        offset = 0.0
        for s in range(times.shape[0]):
            q, qd = samples[p, 0, s], samples[p, 1, s]
            rate = np.array([_base_rate(qk, qdk) for qk, qdk in zip(q, qd, strict=True)])
            # cumulative Simpson on pairs of intervals, sampled every 40th point (the coarse grid)
            h = times[s, 1] - times[s, 0]
            pairs = (rate[0:-2:2] + 4 * rate[1:-1:2] + rate[2::2]) * h / 3.0
            theta = offset + np.r_[0.0, np.cumsum(pairs)]
            theta_all.append(theta[::10])
            offset = theta[-1]
        angles = np.abs(np.concatenate(theta_all))
        assert got[p, 0] == pytest.approx(angles.max(), abs=1e-6)
        assert got[p, 1] == pytest.approx(angles[-1], abs=1e-6)


def test_effort_quadrature_against_a_finer_grid(tmp_path: Path) -> None:
    # The stated tolerance: 1e-4 relative at the default 50 samples per segment (measured
    # 3.6e-5 on these knots), falling over 10-fold per halving of the step (Simpson, O(h^4)).
    X = None
    values = {}
    for n in (50, 99, 1600):  # 49, 98 intervals: h halves exactly
        problem = _problem(tmp_path, "effort", per_segment=n)
        X = _knots(problem, 5, seed=2) if X is None else X
        values[n] = ObjectivesFitness(problem, ("effort",))(X).objectives[:, 0]
    reference = values[1600]
    np.testing.assert_allclose(values[50], reference, rtol=1e-4)
    ratio = np.abs(values[99] - reference) / np.abs(values[50] - reference)
    assert np.all(ratio < 1 / 10), ratio  # at least 10-fold per halving (measured 22 to 48)
    # and against the trapezoidal rule on the fine grid (an independent, cruder quadrature,
    # error ~ h^2 / 12 times the second derivative: 1e-5 here)
    fine = _problem(tmp_path, "effort", per_segment=1600)
    motion = ObjectivesFitness(fine, ("effort",)).motion(X)
    assert motion.tau is not None
    sq = np.sum(motion.tau**2, axis=-1)
    t = fine.spline.sample_times
    trap = (0.5 * (sq[..., 1:] + sq[..., :-1]) * np.diff(t)[None]).sum(axis=(1, 2))
    np.testing.assert_allclose(reference, trap, rtol=1e-5)


@pytest.mark.parametrize("limited", [True, False], ids=["limits-set", "no-limits"])
def test_peak_objectives_are_the_limits_peaks_between_samples(
    tmp_path: Path, limited: bool
) -> None:
    # base-moment and base-attitude are the peaks of the limits of the same names, taken as
    # the limits take them (Limit.peak): located between the samples when judged exactly,
    # the GA's screening bound in the GA; whether or not the problem limits them
    bounds = "  base_moment: 100.0\n  base_attitude: 100.0\n" if limited else ""
    problem = _problem(
        tmp_path, "[base-moment, base-attitude]", per_segment=8, limits=LIMITS + bounds
    )
    reference = _problem(
        tmp_path,
        "[base-moment, base-attitude]",
        per_segment=8,
        limits=LIMITS + "  base_moment: 3.0\n  base_attitude: 0.5\n",
    )
    X = _knots(problem, 6, seed=3)
    rules = {"grid": Grid(), "screen": Screen(), "exact": Peaks()}
    values = {
        name: ObjectivesFitness(problem, problem.objectives, rule)(X).objectives
        for name, rule in rules.items()
    }
    # the independent path: the limit set of a problem that limits both, judged exactly
    limits = LimitSet(reference, Peaks())
    motion = limits.motion(X)
    by_kind = {limit.kind: limit for limit in limits.limits}
    for m, kind in enumerate(("base_moment", "base_attitude")):
        peak = by_kind[kind].peak(motion)[:, 0]
        # the located peak does not depend on the bound; round-off only (rel 1e-12)
        np.testing.assert_allclose(values["exact"][:, m], peak, rtol=1e-12)
        # never below the samples; the screen never below the located peak
        assert np.all(values["exact"][:, m] >= values["grid"][:, m])
        assert np.all(values["screen"][:, m] >= values["exact"][:, m] * (1 - 1e-12))
    # with 8 samples per segment the samples miss some of the peak (strictly above somewhere)
    assert np.any(values["exact"] > values["grid"] * (1 + 1e-6))
    # a nominal limit added for an objective (bound 1, under these peaks) is never a violation
    ev = ObjectivesFitness(problem, problem.objectives, Peaks())(X)
    columns = [LIMIT_KINDS.index("base_moment"), LIMIT_KINDS.index("base_attitude")]
    assert np.all(ev.violation[:, columns] == 0.0) and np.all(values["exact"] > 1.0)


def test_jerk_objectives_in_a_set_equal_the_exact_ones(tmp_path: Path) -> None:
    problem = _problem(tmp_path, "[segment-peak-sum, squared-integral, effort]")
    X = _knots(problem, 3, seed=4)
    F = ObjectivesFitness(problem, problem.objectives)(X).objectives
    for m, kind in enumerate(("segment-peak-sum", "squared-integral")):
        np.testing.assert_array_equal(F[:, m], objective_values(problem.spline, X, kind))
    assert problem.objective == "segment-peak-sum"
    assert ObjectiveSet(problem, ("effort",)).units == ("N^2 m^2 s",)


def test_objective_lists_in_problem_files(tmp_path: Path) -> None:
    single = _problem(tmp_path, "segment-peak-sum")
    assert single.objectives == () and not single.has_front and single.ga.preset == "default"
    alone = _problem(tmp_path, "base-attitude")
    assert alone.objectives == ("base-attitude",) and alone.ga.preset == "default"
    assert not alone.has_front and alone.minimised == "base-attitude"
    two = _problem(tmp_path, "[peak, base-attitude]")
    assert two.objective == "peak" and two.objectives == ("peak", "base-attitude")
    assert two.config["objective"] == ["peak", "base-attitude"]
    for bad in ("[peak, peak]", "[]", "[peak, effort, base-moment, base-attitude]", "[torque]"):
        with pytest.raises(InputError) as err:
            _problem(tmp_path, bad)
        assert "objective" in str(err.value)
