"""Joint-space figures: position, velocity, acceleration, jerk, torque, jerk against baseline.

The paper's figures 5 to 9: every joint on one set of axes over time, in its own colour, the
limits of the problem as dashed lines in the joint's colour, knots as thin vertical lines.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from jerkplan.output.plots._common import (
    LINE_WIDTH,
    SIZE_SINGLE,
    FloatArray,
    draw_joint_limits,
    key_handles,
    mark_binding,
    mark_knots,
    new_figure,
    no_columns,
    plot_joints,
    set_title,
    side_legend,
)
from jerkplan.output.result_data import JointLimits, ResultData, joint_limits


@dataclass(frozen=True)
class JointQuantity:
    """One per-joint quantity of the CSV.

    Attributes:
        title: the figure's name in words.
        ylabel: axis label with unit.
        column: the CSV column prefix (``qd_``), for skip reasons.
        limit_kind: key of ``config.limits`` that bounds it, or None.
    """

    title: str
    ylabel: str
    column: str
    limit_kind: str | None

    def values(self, result: ResultData) -> FloatArray | None:
        """Shape (N, n), or None when the CSV lacks the columns."""
        attribute = {"q_": "q", "qd_": "qd", "qdd_": "qdd", "jerk_": "jerk", "tau_": "tau"}
        value: FloatArray | None = getattr(result, attribute[self.column])
        return value

    def limits(self, result: ResultData) -> JointLimits | None:
        """The JSON's limits of this quantity, if any."""
        if self.limit_kind is None:
            return None
        return joint_limits(result.document, self.limit_kind)


POSITION = JointQuantity("Joint position", "joint position [rad]", "q_", "q")
VELOCITY = JointQuantity("Joint velocity", "joint velocity [rad/s]", "qd_", "v")
ACCELERATION = JointQuantity("Joint acceleration", "joint acceleration [rad/s²]", "qdd_", "a")
JERK = JointQuantity("Joint jerk", "joint jerk [rad/s³]", "jerk_", "jerk")
TORQUE = JointQuantity("Joint torque", "joint torque [N m]", "tau_", "tau")


def missing_columns(quantity: JointQuantity, result: ResultData) -> str | None:
    """Why ``quantity`` cannot be drawn, or None."""
    if quantity.values(result) is None:
        return no_columns(result, f"{quantity.column}<j>")
    return None


def quantity_panel(ax: Axes, result: ResultData, quantity: JointQuantity) -> list[Line2D]:
    """Draw ``quantity`` on ``ax``; returns legend keys for the limit and knot lines."""
    values = quantity.values(result)
    assert values is not None, "caller checks missing_columns first"
    plot_joints(ax, result, values)
    limited = draw_joint_limits(ax, quantity.limits(result), result.n_joints, values)
    binds = mark_binding(ax, result, quantity.limit_kind)
    mark_knots(ax, result)
    ax.set_ylabel(quantity.ylabel)
    ax.set_xlabel("time [s]")
    return key_handles(limit=limited, knots=bool(result.knot_times.size), binds=binds)


def quantity_figure(result: ResultData, quantity: JointQuantity) -> Figure:
    """One quantity of every joint over time (1200 x 675 px)."""
    fig = new_figure(SIZE_SINGLE)
    ax = fig.add_subplot()
    keys = quantity_panel(ax, result, quantity)
    side_legend(ax, keys, title="joint")
    set_title(fig, quantity.title, result)
    return fig


def missing_baseline(result: ResultData) -> str | None:
    """Why the jerk-against-baseline figure cannot be drawn, or None."""
    if result.baseline_jerk is None:
        return no_columns(result, "baseline_jerk_<j>")
    return None


def baseline_panel(ax: Axes, result: ResultData) -> list[Line2D]:
    """Optimised jerk (solid) and the baseline's (thin, dotted, same colour) on one axes."""
    assert result.baseline_jerk is not None, "caller checks missing_baseline first"
    plot_joints(ax, result, result.baseline_jerk, lw=1.4, alpha=0.9, linestyle=":")
    plot_joints(ax, result, result.jerk)
    mark_knots(ax, result)
    ax.set_ylabel("joint jerk [rad/s³]")
    ax.set_xlabel("time [s]")
    keys = [
        Line2D([], [], color="0.3", lw=LINE_WIDTH, label="optimised"),
        Line2D([], [], color="0.3", lw=1.4, ls=":", label="baseline"),
    ]
    return keys + key_handles(limit=False, knots=bool(result.knot_times.size))


def baseline_figure(result: ResultData) -> Figure:
    """Optimised against baseline jerk of every joint, peaks in the title (1200 x 675 px)."""
    assert result.baseline_jerk is not None
    fig = new_figure(SIZE_SINGLE)
    ax = fig.add_subplot()
    keys = baseline_panel(ax, result)
    # Joint colours only in the legend; the line style key says which curve is which.
    handles = [
        Line2D([], [], color=h.get_color(), lw=LINE_WIDTH, label=h.get_label())
        for h in ax.get_lines()[result.n_joints : 2 * result.n_joints]
    ]
    side_legend(ax, [*handles, *keys], title="joint", own=False)
    peak = float(np.nanmax(np.abs(result.jerk)))
    peak_base = float(np.nanmax(np.abs(result.baseline_jerk)))
    extra = f"peak |jerk| {peak:.3g} rad/s³, baseline {peak_base:.3g} rad/s³"
    document = result.document
    if document is not None:
        extra += f"; baseline objective {document.baseline.objective:.4g}"
    set_title(fig, "Joint jerk against baseline", result, extra)
    return fig
