"""Torque and base limits between the samples, against the hand-derived planar model.

The reference is the Lagrangian model of `tests.support.robot_helpers` (numpy only, mass matrix from
the kinetic energy), vectorised here over points and checked against the original at a few
states; it is sampled at 5,000 points per segment, far finer than any grid.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from jerkplan.limits import (
    FEASIBILITY_TOLERANCE,
    LIMIT_KINDS,
    Certify,
    Grid,
    LimitSet,
    Peaks,
    Screen,
)
from jerkplan.limits.attitude_check import attitude_maximum
from jerkplan.planning.report import build_report
from jerkplan.problem.loader import load_problem
from jerkplan.problem.model import FloatArray, JointBounds, Problem
from jerkplan.robot.attitude import attitude_angles
from jerkplan.robot.batch import free_floating_dynamics
from jerkplan.trajectory.baseline import baseline_knots
from tests.support.hand_peaks import dense_peaks, hand_dynamics
from tests.support.problem_files import paper_problem
from tests.support.robot_helpers import lagrangian_dynamics


def test_the_vectorised_hand_model_is_the_hand_model() -> None:
    rng = np.random.default_rng(3)
    q, qd, qdd = rng.normal(size=(3, 6, 2))
    batch = hand_dynamics(q, qd, qdd)
    for b in range(6):
        ref = lagrangian_dynamics(np.concatenate([[0.0, 0.0, 0.0], q[b]]), qd[b], qdd[b])
        np.testing.assert_allclose(batch["tau"][b], ref["tau"], rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(
            batch["base_force"][b], np.linalg.norm(ref["force"]), rtol=1e-9, atol=1e-12
        )
        np.testing.assert_allclose(batch["base_moment"][b], abs(ref["moment_z"]), rtol=1e-9)


LIMITS = "  v: 3.0\n  a: 3.0\n  tau: 3.0\n  base_force: 5.0\n  base_moment: 3.0\n"


@pytest.fixture(scope="module")
def planar(tmp_path_factory: pytest.TempPathFactory) -> Problem:
    return paper_problem(tmp_path_factory.mktemp("peaks"), LIMITS, "planar.yaml")


def _on_the_grid_maximum(problem: Problem, x: FloatArray) -> Problem:
    """The problem with every dynamic limit equal to the sampled maximum of ``x``."""
    grid = LimitSet(problem, Grid())
    motion = grid.motion(x[None, :])
    assert motion.tau is not None and motion.base_force is not None
    assert motion.base_moment is not None
    limits = replace(
        problem.limits,
        tau=JointBounds(motion.tau[0].min(axis=(0, 1)), motion.tau[0].max(axis=(0, 1))),
        base_force=float(motion.base_force.max()),
        base_moment=float(motion.base_moment.max()),
    )
    return replace(problem, limits=limits)


@pytest.mark.slow
def test_located_peaks_match_the_hand_model_sampled_at_5000_points(planar: Problem) -> None:
    # Knots whose sampled maxima are exactly on the limits: the grid calls them feasible,
    # the located peaks find the true maxima between samples.
    rng = np.random.default_rng(12)
    base = baseline_knots(planar.spline)
    broken = 0
    for _ in range(5):
        x = base + 0.3 * rng.normal(size=base.size)
        problem = _on_the_grid_maximum(planar, x)
        grid = LimitSet(problem, Grid())
        dynamic = [LIMIT_KINDS.index(kind) for kind in ("tau", "base_force", "base_moment")]
        assert grid.violations(grid.motion(x[None, :]))[0, dynamic].max() <= 1e-15
        exact = LimitSet(problem, Peaks())
        screen = LimitSet(problem, Screen())
        motion, screened = exact.motion(x[None, :]), screen.motion(x[None, :])
        reference = dense_peaks(problem, x)
        for limit in exact.dynamic:
            located = limit.peak(motion)[0]
            dense = reference[limit.kind]
            # the dense samples are 4e-4 s apart: they miss a peak by at most
            # |f''| (2e-4)^2 / 2 ~ 1e-6 of these quantities (|f''| < 50 here); the located
            # peak is never below them by more than round-off
            assert (located >= dense - 1e-9).all(), limit.kind
            assert (located - dense <= 2e-6).all(), limit.kind
            # the GA's screening bound is never below the located peak
            assert (limit.peak(screened)[0] >= located - 1e-12).all(), limit.kind
            # every side sits on its sampled maximum: the violation is what the dense
            # reference says (0 when the peak is at a sample, such as a knot)
            channel, _, rhs = limit.sides
            expected = np.maximum((dense - rhs) / limit.scale[channel], 0.0).max()
            assert limit.violation(motion)[0] == pytest.approx(expected, abs=1e-6)
        broken += exact.violations(motion)[0, LIMIT_KINDS.index("tau")] > FEASIBILITY_TOLERANCE
    assert broken >= 3  # most random peaks fall between samples


def test_the_attitude_between_samples_agrees_with_an_error_controlled_integration() -> None:
    # UR5 on a spacecraft, whose attitude limit is set: the located maximum (the grid's
    # fourth-order step from the interval's start) against step halving to 1e-10 rad, and
    # both against the fourth-order scheme on a grid 32 times finer (error ~1e-15 rad: it
    # agrees with 128 times finer to 1e-15).
    problem = load_problem(Path(__file__).resolve().parents[2] / "configs" / "ur5-spacecraft.yaml")
    rng = np.random.default_rng(4)
    base = baseline_knots(problem.spline)
    x = base + 0.2 * rng.normal(size=base.size)
    exact = LimitSet(problem, Peaks())
    limit = next(lm for lm in exact.dynamic if lm.kind == "base_attitude")
    located = float(limit.peak(exact.motion(x[None, :]))[0, 0])
    integrated = attitude_maximum(problem, x)
    assert integrated.error_estimate < 1e-8
    times, angles = _fine_attitude(problem, x, 32 * (problem.spline.samples_per_segment - 1) + 1)
    reference = float(angles.max())
    assert abs(integrated.value - reference) <= integrated.error_estimate + 1e-12
    # the located value carries the 50-sample grid's own integration error: 1e-9 rad here
    # (3e-8 of the 0.0349 rad limit), which is why the report also integrates
    assert located == pytest.approx(reference, abs=3e-9)
    # the polish's and the GA's verdicts add twice the Richardson estimate of that error
    # (against every other sample): an upper estimate, never below the reference
    for judging in (LimitSet(problem, Certify()), LimitSet(problem, Screen())):
        motion = judging.motion(x[None, :])
        assert motion.base_attitude_error is not None
        assert 0.0 < float(motion.base_attitude_error.max()) <= 1e-8
        upper = next(lm for lm in judging.dynamic if lm.kind == "base_attitude")
        judged = float(upper.peak(motion)[0, 0])
        assert judged >= reference - 1e-12
        # located: above by the estimate only (the screen's bound adds its curvature term)
        assert isinstance(judging.rule, Screen) or judged <= reference + 1e-8
    assert integrated.time == pytest.approx(float(times[np.argmax(angles)]), abs=1e-3)


@pytest.mark.slow
@pytest.mark.parametrize("seed", [0, 5])
def test_a_binding_attitude_the_polish_calls_met_is_met_in_the_report(seed: int) -> None:
    # Two UR5 motions whose attitude peak lies between samples (a grid coverage term of
    # 2.6e-7 and 8e-7 rad): the report's error-controlled maximum must be an upper estimate of
    # the true one (a fourth-order integration 256 times finer than the grid, error < 1e-12
    # rad) within its error estimate, and that estimate must be below the margin the polish's
    # rule keeps (twice Richardson's estimate of the grid's error: 8e-9 and 3e-8 rad here), so
    # that with the limit at the polish's verdict both agree that it is met.
    problem = load_problem(Path(__file__).resolve().parents[2] / "configs" / "ur5-spacecraft.yaml")
    base = baseline_knots(problem.spline)
    x = base + 0.2 * np.random.default_rng(seed).normal(size=base.size)
    integrated = attitude_maximum(problem, x)
    _, angles = _fine_attitude(problem, x, 256 * (problem.spline.samples_per_segment - 1) + 1)
    reference = float(angles.max())
    assert integrated.error_estimate <= 5e-10
    assert -1e-12 <= integrated.value - reference <= integrated.error_estimate
    exact = LimitSet(problem, Peaks())
    attitude = LIMIT_KINDS.index("base_attitude")
    located = float(exact.limits[attitude].peak(exact.motion(x[None, :]))[0, 0])
    near = replace(problem, limits=replace(problem.limits, base_attitude=located))
    polish_rule = LimitSet(near, Certify())  # located peak plus twice Richardson's
    judged = float(polish_rule.limits[attitude].peak(polish_rule.motion(x[None, :]))[0, 0])
    assert judged >= reference - 1e-12
    binding = replace(problem, limits=replace(problem.limits, base_attitude=judged + 1e-12))
    judging = LimitSet(binding, Certify())
    assert judging.violations(judging.motion(x[None, :]))[0, attitude] <= FEASIBILITY_TOLERANCE
    report = next(lm for lm in build_report(binding, x).limits if lm.kind == "base_attitude")
    assert not report.violated  # x breaks other limits of the file: they do not matter here


def _fine_attitude(
    problem: Problem, x: FloatArray, per_segment: int
) -> tuple[FloatArray, FloatArray]:
    spline = replace(problem.spline, samples_per_segment=per_segment)
    samples = spline.samples(x[None, :])[0]
    dynamics = free_floating_dynamics(problem.robot, samples[0], samples[1], samples[2])
    times = spline.sample_times.ravel()
    w = dynamics.base_twist.reshape(-1, 6)[:, 3:]
    wd = dynamics.base_accel.reshape(-1, 6)[:, 3:]
    return times, attitude_angles(times, w, wd)
