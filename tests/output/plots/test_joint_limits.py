"""Limit lines: drawn where they help, named instead where they would flatten the data."""

from __future__ import annotations

import numpy as np
import pytest
from matplotlib.figure import Figure

from jerkplan.output.plots._common import OFF_SCALE, draw_joint_limits
from jerkplan.output.result_reader import JointLimits

pytestmark = pytest.mark.slow  # a plot test: draws on figures


def _lines_and_notes(limits: JointLimits, values: np.ndarray) -> tuple[list[float], list[str]]:
    ax = Figure().add_subplot()
    draw_joint_limits(ax, limits, values.shape[1], values)
    return [float(line.get_ydata()[0]) for line in ax.get_lines()], [t.get_text() for t in ax.texts]


def test_limits_near_the_data_are_drawn_and_far_ones_are_named() -> None:
    values = np.array([[0.0, 0.1], [0.2, -0.2]])  # largest |value| 0.2
    near = 0.2 * OFF_SCALE * 0.9
    far = 0.2 * OFF_SCALE * 1.1
    limits = JointLimits(lower=np.array([-near, -far]), upper=np.array([near, far]))
    lines, notes = _lines_and_notes(limits, values)
    assert sorted(lines) == [-near, near]
    assert notes == [f"limits up to ±{far:.4g} off scale"]


def test_no_note_when_every_limit_is_drawn_and_none_for_missing_bounds() -> None:
    values = np.array([[1.0, -1.0]])
    limits = JointLimits(lower=np.array([-2.0, np.nan]), upper=np.array([2.0, np.nan]))
    lines, notes = _lines_and_notes(limits, values)
    assert sorted(lines) == [-2.0, 2.0] and notes == []
