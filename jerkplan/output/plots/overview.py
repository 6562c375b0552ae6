"""The overview sheet: the most telling panels of a result on one page, for a README.

Panels, in reading order, those the result allows: joint position, velocity, acceleration,
jerk (against the baseline when the CSV has it), torque, base force, base moment, GA
convergence; two columns, one legend of joints and line keys on top. 1800 x 1650 px.
"""

from __future__ import annotations

import math
from collections.abc import Callable

from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from jerkplan.output.plots._common import (
    LINE_WIDTH,
    SIZE_OVERVIEW,
    joint_colors,
    key_handles,
    mark_binding,
    new_figure,
    set_title,
)
from jerkplan.output.plots.base import reaction_panels, series_panel
from jerkplan.output.plots.joints import (
    ACCELERATION,
    JERK,
    POSITION,
    TORQUE,
    VELOCITY,
    JointQuantity,
    baseline_panel,
    missing_baseline,
    missing_columns,
    quantity_panel,
)
from jerkplan.output.plots.search import convergence_panel, missing_history
from jerkplan.output.result_data import FloatArray, ResultData

#: A panel: its title and a function that draws it and says whether it drew a limit.
Panel = tuple[str, Callable[[Axes], bool]]


def _joint_panel(result: ResultData, quantity: JointQuantity) -> Panel:
    def draw(ax: Axes) -> bool:
        keys = quantity_panel(ax, result, quantity)
        return any(k.get_label() == "limit" for k in keys)

    return quantity.title.capitalize(), draw


def _reaction_panel(
    result: ResultData, label: str, values: FloatArray, limit: float | None, kind: str
) -> Panel:
    def draw(ax: Axes) -> bool:
        drawn = series_panel(ax, result, label, values, limit)
        mark_binding(ax, result, kind)
        return drawn

    name = "Force on the base" if "force" in label else "Moment on the base"
    return name, draw


def _baseline_panel(result: ResultData) -> Panel:
    def draw(ax: Axes) -> bool:
        baseline_panel(ax, result)
        return False

    return "Joint jerk, optimised (solid) and baseline (dotted)", draw


def _convergence_panel(result: ResultData) -> Panel:
    def draw(ax: Axes) -> bool:
        convergence_panel(ax, result)
        ax.legend(loc="upper right", fontsize=8, frameon=False)
        return False

    return "GA convergence", draw


def panels(result: ResultData) -> list[Panel]:
    """The panels this result allows, in reading order."""
    out = [_joint_panel(result, q) for q in (POSITION, VELOCITY, ACCELERATION)]
    has_baseline = missing_baseline(result) is None
    out.append(_baseline_panel(result) if has_baseline else _joint_panel(result, JERK))
    if missing_columns(TORQUE, result) is None:
        out.append(_joint_panel(result, TORQUE))
    out.extend(_reaction_panel(result, *p) for p in reaction_panels(result))
    if missing_history(result) is None:
        out.append(_convergence_panel(result))
    return out


def overview_figure(result: ResultData) -> Figure:
    """The overview sheet (1800 x 1650 px whatever the number of panels)."""
    fig = new_figure(SIZE_OVERVIEW)
    chosen = panels(result)
    rows = math.ceil(len(chosen) / 2)
    axes = fig.subplots(rows, 2, squeeze=False).ravel()
    limited = False
    for ax, (title, draw) in zip(axes, chosen, strict=False):
        limited |= draw(ax)
        ax.set_title(title, loc="left", fontsize=10)
    for ax in axes[len(chosen) :]:
        ax.remove()
    colors = joint_colors(result.n_joints)
    handles = [
        Line2D([], [], color=c, lw=LINE_WIDTH, label=name)
        for c, name in zip(colors, result.joint_names, strict=True)
    ]
    if missing_baseline(result) is None:
        handles.append(Line2D([], [], color="0.3", lw=1.4, ls=":", label="baseline"))
    handles += key_handles(limit=limited, knots=bool(result.knot_times.size))
    fig.legend(
        handles=handles,
        loc="outside lower center",
        ncols=min(len(handles), 8),
        fontsize=9,
        frameon=False,
    )
    set_title(fig, "Minimum-jerk trajectory", result)
    return fig
