"""The re-interpolation check against scipy's quintic Hermite interpolation, sampled densely."""

from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np
import pytest
from numpy.polynomial import polynomial as npp
from scipy.interpolate import BPoly

from jerkplan.api import export_result
from jerkplan.output.export.polynomials import Polynomials
from jerkplan.output.export.reinterpolation import (
    HIGHEST_RATE_HZ,
    TOLERANCE,
    check,
    grid_times,
    safe_rate,
)
from jerkplan.output.result_reader import read_document
from jerkplan.output.result_schema import ConfigLimits, JointBounds

DENSE = 4001  # points per grid interval that holds a knot


def _scipy_worst(polynomials: Polynomials, limits: object, rate: float) -> float:
    """The largest relative excess of scipy's quintic re-interpolation over the q, v, a limits,
    sampled at `DENSE` points in every grid interval (an independent implementation)."""
    times = grid_times(polynomials.duration, rate)
    values = np.stack([polynomials.evaluate(times, k) for k in range(3)], axis=-1)  # (N, n, 3)
    worst = 0.0
    for j in range(values.shape[1]):
        spline = BPoly.from_derivatives(times, values[:, j, :])
        for order, kind in enumerate("qva"):
            bounds = getattr(limits, kind)
            lower, upper = bounds.lower[j], bounds.upper[j]
            scale = max(abs(b) for b in (lower, upper) if b is not None)
            inner = polynomials.knot_times[1:-1]
            i = np.searchsorted(times, inner, side="right") - 1
            for start in np.unique(i):
                t = np.linspace(times[start], times[start + 1], DENSE)
                v = spline(t, nu=order)
                if upper is not None:
                    worst = max(worst, float((v - upper).max()) / scale)
                if lower is not None:
                    worst = max(worst, float((lower - v).max()) / scale)
    return worst


def _peaks(polynomials: Polynomials, order: int) -> np.ndarray:
    """Each joint's exact peak magnitude of derivative ``order``, (n,): numpy's roots of the next
    derivative on every segment, and the segment ends."""
    peaks = np.zeros(len(polynomials.joint_names))
    for s, (t0, t1) in enumerate(itertools.pairwise(polynomials.knot_times)):
        for j in range(peaks.shape[0]):
            d = npp.polyder(polynomials.coefficients[s, j], order)
            roots = npp.polyroots(npp.polyder(d)) if d.size > 1 else np.array([])
            real = roots[np.abs(roots.imag) < 1e-9].real
            tau = np.concatenate([[0.0, t1 - t0], real[(real > 0) & (real < t1 - t0)]])
            peaks[j] = max(peaks[j], float(np.abs(npp.polyval(tau, d)).max()))
    return peaks


def _limits(bound_result: Path, touching: bool) -> tuple[Polynomials, ConfigLimits]:
    """The result's polynomials and either its file's limits or limits that the motion touches:
    each joint's q, v and a bounded by its own exact peak magnitude, so that any
    re-interpolation error at a peak beside a knot shows."""
    document = read_document(bound_result.with_suffix(".json"))
    polynomials = Polynomials.of(document)
    limits = document.config.limits
    if not touching:
        return polynomials, limits
    tight = {}
    for order, kind in enumerate("qva"):
        peak = _peaks(polynomials, order) * (1.0 + 1e-12)  # the round-off of the roots
        tight[kind] = JointBounds(lower=list(-peak), upper=list(peak))
    return polynomials, limits.model_copy(update=tight)


@pytest.mark.parametrize("touching", [False, True], ids=["file-limits", "touching-limits"])
@pytest.mark.parametrize("rate", [0.7, 1.0, 3.0, 7.0, 50.0])
def test_the_check_agrees_with_scipys_quintic_interpolation(
    bound_result: Path, rate: float, touching: bool
) -> None:
    polynomials, limits = _limits(bound_result, touching)
    got = check(polynomials, limits, rate)
    independent = _scipy_worst(polynomials, limits, rate)
    # the exact extremes are never below a dense sample of them; a sample of 4001 points comes
    # within (h / 4000)^2 * |second derivative| of a smooth maximum: 1e-6 relative here
    assert got.worst >= independent - 1e-9
    assert got.worst <= max(independent, 0.0) + 1e-6


@pytest.mark.parametrize("touching", [False, True], ids=["file-limits", "touching-limits"])
def test_the_safe_rate_keeps_the_limits_and_a_slower_one_does_not(
    bound_result: Path, touching: bool
) -> None:
    polynomials, limits = _limits(bound_result, touching)
    safe = safe_rate(polynomials, limits)
    if safe is None:  # even the highest rate checked exceeds a limit, as scipy's does
        assert _scipy_worst(polynomials, limits, float(HIGHEST_RATE_HZ)) > TOLERANCE / 2
        return
    assert _scipy_worst(polynomials, limits, float(safe)) <= TOLERANCE
    if safe > 1:  # the rate just below it exceeds a limit
        assert not check(polynomials, limits, safe - 1.0).kept
        assert _scipy_worst(polynomials, limits, safe - 1.0) > TOLERANCE / 2


def test_export_reports_the_safe_rate_of_the_files_limits(bound_result: Path) -> None:
    polynomials, limits = _limits(bound_result, touching=False)
    written = export_result(bound_result, "ros2", rate=100.0)
    assert written.safe_rate == safe_rate(polynomials, limits)
    assert written.rate_check == check(polynomials, limits, 100.0)
