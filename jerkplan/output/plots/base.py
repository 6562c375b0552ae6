"""Spacecraft-base figures: the reaction the arm puts on the base, and the base's motion.

A free-floating base is pushed by the arm: the force and moment norms (with their limits)
show the disturbance, the attitude change and the base position show where it went.
"""

from __future__ import annotations

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from jerkplan.output.plots._common import (
    INK,
    LINE_WIDTH,
    SIZE_DOUBLE,
    FloatArray,
    broken,
    key_handles,
    mark_binding,
    mark_knots,
    new_figure,
    no_columns,
    scalar_limit,
    set_title,
    side_legend,
)
from jerkplan.output.result_data import ResultData

#: Base position components: colour-free (black, line style) so as not to look like joints.
COMPONENT_STYLES = (("x", "-", INK), ("y", "-.", "0.35"), ("z", ":", "0.5"))
#: Below this |x|, |y| of the relative quaternion the rotation is about z only [-].
PLANAR_TOL = 1e-9


def missing_reaction(result: ResultData) -> str | None:
    """Why the base reaction figure cannot be drawn, or None."""
    if result.base_force is None and result.base_moment is None:
        return no_columns(result, "base_force", "base_moment")
    return None


def reaction_panels(result: ResultData) -> list[tuple[str, FloatArray, float | None, str]]:
    """(axis label, samples shape (N,), limit, limit kind) of the force and moment norms."""
    limits = result.document.config.limits if result.document is not None else None
    panels: list[tuple[str, FloatArray, float | None, str]] = []
    if result.base_force is not None:
        limit = limits.base_force if limits is not None else None
        panels.append(("base force |F| [N]", result.base_force, limit, "base_force"))
    if result.base_moment is not None:
        limit = limits.base_moment if limits is not None else None
        panels.append(("base moment |M| [N m]", result.base_moment, limit, "base_moment"))
    return panels


def series_panel(
    ax: Axes, result: ResultData, ylabel: str, values: FloatArray, limit: float | None
) -> bool:
    """One non-joint series over time with its (upper) limit; True if a limit was drawn."""
    t, v = broken(result.time, values, result.segment)
    ax.plot(t, v, color=INK, lw=LINE_WIDTH)
    drawn = scalar_limit(ax, limit)
    mark_knots(ax, result)
    ax.set_ylabel(ylabel)
    ax.set_xlabel("time [s]")
    ax.set_ylim(bottom=0)  # norms and manipulability: keep zero in view
    return drawn


def reaction_figure(result: ResultData) -> Figure:
    """Force and moment norm on the base, two panels with their limits (1200 x 900 px)."""
    fig = new_figure(SIZE_DOUBLE)
    panels = reaction_panels(result)
    axes = fig.subplots(len(panels), 1, sharex=True, squeeze=False)[:, 0]
    limited = binds = False
    for ax, (label, values, limit, kind) in zip(axes, panels, strict=True):
        limited |= series_panel(ax, result, label, values, limit)
        binds |= mark_binding(ax, result, kind)
    for ax in axes[:-1]:
        ax.set_xlabel("")
    keys = key_handles(
        limit=limited, knots=bool(result.knot_times.size), limit_color=INK, binds=binds
    )
    if keys:
        side_legend(axes[0], keys, own=False)
    set_title(fig, "Reaction on the base", result)
    return fig


def missing_motion(result: ResultData) -> str | None:
    """Why the base motion figure cannot be drawn, or None."""
    if (
        result.base_attitude is None
        and result.base_quaternion is None
        and result.base_position is None
    ):
        return no_columns(result, "base_attitude", "base_q*", "base_p*")
    return None


def attitude_change(result: ResultData) -> tuple[str, FloatArray] | None:
    """(axis label, shape (N,) attitude change from the start in rad), or None.

    A base that turns about z only (a planar motion) shows its signed yaw change, from the
    quaternions; otherwise the ``base_attitude`` column (rad, the rotation angle from the
    start), else that angle computed from the quaternions.
    """
    relative = _relative_rotation(result)
    if relative is not None:
        rx, ry, rz, rw = relative
        if np.nanmax(np.abs(rx)) < PLANAR_TOL and np.nanmax(np.abs(ry)) < PLANAR_TOL:
            yaw = np.unwrap(2.0 * np.arctan2(rz, rw))
            return "base yaw change [rad]", yaw
    if result.base_attitude is not None:
        return "base attitude change [rad]", result.base_attitude
    if relative is None:
        return None
    rx, ry, rz, rw = relative
    angle = 2.0 * np.arctan2(np.sqrt(rx**2 + ry**2 + rz**2), np.abs(rw))
    return "base rotation from start [rad]", angle


def _relative_rotation(result: ResultData) -> FloatArray | None:
    """Shape (4, N): (x, y, z, w) of conj(q(0)) * q(t), the base rotation since the start."""
    if result.base_quaternion is None:
        return None
    quat = result.base_quaternion / np.linalg.norm(result.base_quaternion, axis=1, keepdims=True)
    x0, y0, z0, w0 = quat[0]
    x, y, z, w = quat.T
    return np.stack(
        [
            w0 * x - x0 * w - y0 * z + z0 * y,
            w0 * y + x0 * z - y0 * w - z0 * x,
            w0 * z - x0 * y + y0 * x - z0 * w,
            w0 * w + x0 * x + y0 * y + z0 * z,
        ]
    )


def motion_figure(result: ResultData) -> Figure:
    """Base attitude change and base position over time, two panels (1200 x 900 px)."""
    fig = new_figure(SIZE_DOUBLE)
    attitude = attitude_change(result)
    n_panels = int(attitude is not None) + int(result.base_position is not None)
    axes = list(fig.subplots(n_panels, 1, sharex=True, squeeze=False)[:, 0])
    document = result.document
    if attitude is not None:
        ax = axes.pop(0)
        label, angle = attitude
        t, v = broken(result.time, angle, result.segment)
        ax.plot(t, v, color=INK, lw=LINE_WIDTH)
        limit = document.config.limits.base_attitude if document is not None else None
        signed = label.startswith("base yaw")
        limited = scalar_limit(ax, None if limit is None else float(limit), symmetric=signed)
        binds = not signed and mark_binding(ax, result, "base_attitude")
        mark_knots(ax, result)
        ax.set_ylabel(label)
        keys = key_handles(
            limit=limited, knots=bool(result.knot_times.size), limit_color=INK, binds=binds
        )
        side_legend(
            ax, [Line2D([], [], color=INK, lw=LINE_WIDTH, label="attitude"), *keys], own=False
        )
        if axes:
            ax.tick_params(labelbottom=False)
        else:
            ax.set_xlabel("time [s]")
    if result.base_position is not None:
        ax = axes.pop(0)
        t, p = broken(result.time, result.base_position, result.segment)
        for i, (name, style, color) in enumerate(COMPONENT_STYLES):
            ax.plot(t, p[:, i], color=color, ls=style, lw=LINE_WIDTH, label=name)
        mark_knots(ax, result)
        ax.ticklabel_format(axis="y", useOffset=False)
        ax.set_ylabel("base position [m]")
        ax.set_xlabel("time [s]")
        side_legend(ax, title="inertial frame")
    set_title(fig, "Base motion", result)
    return fig
