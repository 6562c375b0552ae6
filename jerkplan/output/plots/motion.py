"""The motion picture: the arm and its spacecraft at a few instants, stroboscopic.

Each snapshot draws the links as segments between the joint frames of the robot's Pinocchio
model (base frame origin -> joint frames -> end-effector frame) and the base body (root link
plus spacecraft) as the box of uniform density with its mass and principal inertias
(:func:`~jerkplan.output.plots.motion_data.inertia_box`), in one colour per instant (early =
dark blue, late = yellow-green). Over them: the end-effector path, the path of the base frame
origin, and the system's centre of mass (fixed: the base moves so that it stays put). A planar
motion is drawn in its x-y plane; a 3-D one in two projections, side (x-z) and top (x-y), at
equal scale. A strip below plots the base's turn over time with the snapshot instants marked,
so the turn reads even when it is a few degrees.

:func:`draw_motion` draws onto given axes (for other figures, e.g. two points of a Pareto
front: :func:`motion_side_by_side`); :func:`motion_figure` is the ``motion`` figure of
``jerkplan plot``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from matplotlib import colormaps
from matplotlib.axes import Axes
from matplotlib.colors import to_hex, to_rgba
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Polygon

from jerkplan.output.plots._common import (
    DPI,
    INK,
    KNOT_COLOR,
    LINE_WIDTH,
    FloatArray,
    hull,
    set_title,
    side_legend,
)
from jerkplan.output.plots.clearance_drawing import (
    ClearanceScene,
    clearance_scene,
    draw_clearance,
    zone_window,
)
from jerkplan.output.plots.motion_data import BREAK, RobotMotion, motion_from_result
from jerkplan.output.result_data import ResultData

__all__ = [
    "SIZE_MOTION",
    "View",
    "default_instants",
    "draw_motion",
    "draw_turn",
    "motion_figure",
    "motion_side_by_side",
    "views_of",
]

#: Size [in] of the motion figure (1800 x 1125 px at 150 dpi).
SIZE_MOTION = (12.0, 7.5)
#: At most this many snapshots by default.
MAX_INSTANTS = 9
BASE_PATH_COLOR = "0.55"
COM_COLOR = "#b00000"
ARM_WIDTH = 2.4
BOX_ALPHA = 0.08  # the start's box only: later ones are outlines
MARGIN = 0.08  # fraction of the window's larger side added on each side
BOX_ZOOM = 1.5  # see extent()
TURN_STYLES = ("-", "--", ":", "-.")
COM_STILL = 1e-3  # m: a centre of mass that moves more is drawn as a path


@dataclass(frozen=True)
class View:
    """A projection: inertial axes ``i`` (horizontal) and ``j`` (vertical), and its name."""

    i: int
    j: int
    name: str


VIEWS_PLANAR = (View(0, 1, "x-y plane"),)
VIEWS_SPATIAL = (View(0, 2, "side view (x-z)"), View(0, 1, "top view (x-y)"))
AXIS_NAMES = ("x", "y", "z")


def views_of(motion: RobotMotion) -> tuple[View, ...]:
    """One view of the plane for a planar motion, side and top views otherwise."""
    return VIEWS_PLANAR if motion.planar else VIEWS_SPATIAL


def default_instants(motion: RobotMotion) -> FloatArray:
    """Snapshot times [s]: start, every knot and each segment's middle, end (2 S + 1 for S
    segments), or ``MAX_INSTANTS`` evenly spaced times when that is more; 5 for one segment."""
    t0, t1 = float(motion.times[0]), float(motion.times[-1])
    bounds = np.concatenate([[t0], motion.knot_times, [t1]])
    if bounds.size == 2:
        return np.linspace(t0, t1, 5)
    with_middles = np.sort(np.concatenate([bounds, 0.5 * (bounds[1:] + bounds[:-1])]))
    if with_middles.size <= MAX_INSTANTS:
        return with_middles
    return np.linspace(t0, t1, MAX_INSTANTS)


def instant_colors(count: int) -> list[str]:
    """One colour per snapshot, dark blue (first) to yellow-green (last): viridis 0..0.85."""
    cmap = colormaps["viridis"]
    return [to_hex(cmap(v)) for v in np.linspace(0.0, 0.85, count)]


def chain_xy(motion: RobotMotion, sample: int, view: View) -> tuple[FloatArray, FloatArray]:
    """The links at ``sample`` projected on ``view``: x, y polylines with NaN pen lifts."""
    p = motion.points[sample]
    xs = [np.nan if k == BREAK else float(p[k, view.i]) for k in motion.chain]
    ys = [np.nan if k == BREAK else float(p[k, view.j]) for k in motion.chain]
    return np.array(xs), np.array(ys)


def box_xy(motion: RobotMotion, corners: FloatArray | None, sample: int, view: View) -> FloatArray:
    """The base box's silhouette at ``sample`` on ``view``, shape (h, 2) (empty: no box)."""
    if corners is None:
        return np.empty((0, 2))
    return hull(corners[sample][:, [view.i, view.j]])


def extent(motions: Sequence[RobotMotion], view: View) -> tuple[float, float, float, float]:
    """(x0, x1, y0, y1) [m] of the window of ``view``, with margin: every point of the arm
    (base frame origin, joint frames, end effector) over every sample; then the base box and
    the centre of mass, each only if it leaves the window at most ``BOX_ZOOM`` times larger
    (a big spacecraft under a folded arm is clipped, so the arm stays legible)."""
    arm = np.concatenate([m.points.reshape(-1, 3) for m in motions])[:, [view.i, view.j]]
    window = _bounds(arm)
    limit = BOX_ZOOM * _span(window)
    boxes = [c.reshape(-1, 3) for m in motions if (c := m.box_corners()) is not None]
    coms = np.concatenate([m.com for m in motions])
    for extra in ([*boxes, coms], [coms]):
        grown = _bounds(np.concatenate([arm, *(e[:, [view.i, view.j]] for e in extra)]))
        if _span(grown) <= limit:
            window = grown
            break
    x0, x1, y0, y1 = window
    pad = MARGIN * _span(window)
    return x0 - pad, x1 + pad, y0 - pad, y1 + pad


def _with(
    window: tuple[float, float, float, float], other: tuple[float, float, float, float] | None
) -> tuple[float, float, float, float]:
    """The smallest window holding ``window`` and ``other`` (None: ``window``)."""
    if other is None:
        return window
    return (min(window[0], other[0]), max(window[1], other[1]),
            min(window[2], other[2]), max(window[3], other[3]))  # fmt: skip


def _bounds(xy: FloatArray) -> tuple[float, float, float, float]:
    return (
        float(xy[:, 0].min()),
        float(xy[:, 0].max()),
        float(xy[:, 1].min()),
        float(xy[:, 1].max()),
    )


def _span(window: tuple[float, float, float, float]) -> float:
    """The larger side of a window [m], at least 1 mm."""
    x0, x1, y0, y1 = window
    return max(x1 - x0, y1 - y0, 1e-3)


def _outside(xy: FloatArray, window: tuple[float, float, float, float]) -> bool:
    x0, x1, y0, y1 = window
    return bool(
        xy[:, 0].min() < x0 or xy[:, 0].max() > x1 or xy[:, 1].min() < y0 or xy[:, 1].max() > y1
    )


def clip_note(motion: RobotMotion, window: tuple[float, float, float, float], view: View) -> str:
    """What of the base lies outside ``window``, one line each: "base box 1.49 × 1.49 × 1.52 m
    (clipped)", "centre of mass at x, z = 0.00, -0.75 m (out of view)"; "" when nothing."""
    notes: list[str] = []
    corners = motion.box_corners()
    box = motion.box
    if (
        corners is not None
        and box is not None
        and _outside(corners.reshape(-1, 3)[:, [view.i, view.j]], window)
    ):
        a, b, c = (float(v) for v in box.size)
        notes.append(f"base box {a:.3g} × {b:.3g} × {c:.3g} m (clipped)")
    com = motion.com[:, [view.i, view.j]]
    if _outside(com, window):
        x, y = (float(v) + 0.0 for v in np.round(com[0], 2))
        names = f"{AXIS_NAMES[view.i]}, {AXIS_NAMES[view.j]}"
        notes.append(f"centre of mass at {names} = {x:.2f}, {y:.2f} m (out of view)")
    return "\n".join(notes)


def draw_background(ax: Axes, motion: RobotMotion, view: View, *, labels: bool = True) -> None:
    """The paths (end effector, base origin), start and goal, the centre of mass, the axes."""
    i, j = view.i, view.j
    base, ee = motion.base_position, motion.end_effector
    tag = "" if labels else "_"
    ax.plot(base[:, i], base[:, j], color=BASE_PATH_COLOR, lw=1.2, zorder=2.0,
            label=f"{tag}base frame origin")  # fmt: skip
    ax.plot(ee[:, i], ee[:, j], color=INK, lw=1.3, ls=(0, (4.0, 2.0)), zorder=3.0,
            label=f"{tag}end-effector path")  # fmt: skip
    ax.plot(ee[0, i], ee[0, j], "o", ms=7, mfc="white", mec=INK, mew=1.4, zorder=5.0,
            label=f"{tag}start")  # fmt: skip
    ax.plot(ee[-1, i], ee[-1, j], "*", ms=12, color=INK, zorder=5.0, label=f"{tag}goal")
    com = motion.com
    if float(np.ptp(com, axis=0).max()) > COM_STILL:  # a fixed base: the centre of mass moves
        ax.plot(com[:, i], com[:, j], color=COM_COLOR, lw=1.0, ls=":", zorder=2.5,
                label=f"{tag}centre of mass path")  # fmt: skip
        ax.plot(com[0, i], com[0, j], "+", ms=11, mew=1.8, color=COM_COLOR, zorder=6.0)
    else:
        ax.plot(com[0, i], com[0, j], "+", ms=11, mew=1.8, color=COM_COLOR, zorder=6.0,
                label=f"{tag}system centre of mass")  # fmt: skip
    ax.set_xlabel(f"{AXIS_NAMES[i]} [m]")
    ax.set_ylabel(f"{AXIS_NAMES[j]} [m]")
    ax.set_title(view.name, fontsize=10)
    ax.grid(True, color="0.92", lw=0.6)
    ax.set_axisbelow(True)


def draw_pose(
    ax: Axes,
    motion: RobotMotion,
    corners: FloatArray | None,
    sample: int,
    view: View,
    color: str,
    *,
    label: str | None = None,
    zorder: float = 4.0,
    fill: bool = True,
) -> tuple[Line2D, Polygon | None]:
    """The base box (filled faintly, or outlined only) and the links at ``sample``; returns
    the artists (for animation)."""
    outline = box_xy(motion, corners, sample, view)
    patch: Polygon | None = None
    if outline.shape[0] >= 2:
        patch = Polygon(outline, closed=True, facecolor=color, edgecolor=color, lw=1.0,
                        alpha=None, zorder=1.0)  # fmt: skip
        patch.set_facecolor(to_rgba(color, BOX_ALPHA if fill else 0.0))
        ax.add_patch(patch)
    x, y = chain_xy(motion, sample, view)
    (arm,) = ax.plot(x, y, "-o", color=color, lw=ARM_WIDTH, ms=3.5, mfc="white", mec=color,
                     mew=1.1, solid_capstyle="round", zorder=zorder,
                     label=label if label is not None else "_arm")  # fmt: skip
    return arm, patch


def _time_label(t: float) -> str:
    return f"t = {t:.3g} s"


def draw_motion(
    axes: Sequence[Axes],
    motion: RobotMotion,
    instants: FloatArray | None = None,
    *,
    limits: Sequence[tuple[float, float, float, float]] | None = None,
    labels: bool = True,
    clearance: ClearanceScene | None = None,
) -> FloatArray:
    """Draw the snapshots of ``motion`` on ``axes``, one axes per view of :func:`views_of`.

    Args:
        axes: 1 axes for a planar motion, 2 (side, top) for a 3-D one.
        motion: from ``motion_from_result`` or ``motion_from_knots``.
        instants: snapshot times [s] (default :func:`default_instants`).
        limits: per view (x0, x1, y0, y1) [m], e.g. shared by two motions drawn side by side
            (default: this motion's :func:`extent`).
        labels: give the artists legend labels (one per snapshot, then the paths).
        clearance: the clearance limit's stand-ins, zones and closest pairs to draw over
            the snapshots (`jerkplan.output.plots.clearance_drawing`), or None.

    Returns:
        The snapshot times drawn, shape (K,), s: the samples nearest after ``instants``.
    """
    views = views_of(motion)
    if len(axes) != len(views):
        raise ValueError(f"a {'planar' if motion.planar else '3-D'} motion needs "
                         f"{len(views)} axes, got {len(axes)}")  # fmt: skip
    times = default_instants(motion) if instants is None else np.asarray(instants, float)
    samples = motion.sample_at(times)
    colors = instant_colors(len(samples))
    corners = motion.box_corners()
    for v, (ax, view) in enumerate(zip(axes, views, strict=True)):
        for k, (sample, color) in enumerate(zip(samples, colors, strict=True)):
            label = _time_label(float(motion.times[sample])) if labels and v == 0 else None
            draw_pose(ax, motion, corners, int(sample), view, color, label=label,
                      zorder=4.0 + 0.01 * k, fill=k == 0)  # fmt: skip
        draw_background(ax, motion, view, labels=labels and v == 0)
        if clearance is not None:
            draw_clearance([ax], ((view.i, view.j),), clearance, motion, list(samples),
                           colors, labels=labels and v == 0)  # fmt: skip
        window = limits[v] if limits is not None else extent([motion], view)
        if clearance is not None and limits is None:  # the zones in view too
            window = _with(window, zone_window(clearance, int(samples[0]), view.i, view.j,
                                               MARGIN * _span(window)))  # fmt: skip
        ax.set_xlim(window[0], window[1])
        ax.set_ylim(window[2], window[3])
        note = clip_note(motion, window, view)
        if note:
            ax.text(0.015, 0.015, note, transform=ax.transAxes, ha="left", va="bottom",
                    fontsize=7, color="0.3", zorder=7.0,
                    bbox={"facecolor": "white", "alpha": 0.85, "edgecolor": "none",
                          "pad": 1.5})  # fmt: skip
        ax.set_aspect("equal", adjustable="box")
    return np.asarray(motion.times[samples])


def turn_label(motion: RobotMotion) -> str:
    """The strip's axis label."""
    return "base yaw change [rad]" if motion.planar else "base rotation from start [rad]"


def draw_turn(
    ax: Axes,
    motion: RobotMotion,
    instants: FloatArray,
    *,
    style: str = "-",
    label: str | None = None,
) -> None:
    """The base's turn over time, the snapshot instants as dots in their colours."""
    turn = motion.base_turn()
    ax.plot(motion.times, turn, color=INK, lw=LINE_WIDTH, ls=style,
            label=label if label is not None else "_turn")  # fmt: skip
    samples = motion.sample_at(instants)
    colors = instant_colors(len(samples))
    ax.scatter(motion.times[samples], turn[samples], s=36, c=colors, edgecolors=INK,
               linewidths=0.6, zorder=3, clip_on=False)  # fmt: skip
    for t in motion.knot_times:
        ax.axvline(float(t), color=KNOT_COLOR, lw=0.8, zorder=0.5)
    ax.set_xlim(float(motion.times[0]), float(motion.times[-1]))
    ax.set_xlabel("time [s]")
    ax.set_ylabel(turn_label(motion), fontsize=9)
    ax.grid(True, color="0.92", lw=0.6, zorder=0)
    ax.set_axisbelow(True)


def turn_summary(motion: RobotMotion) -> str:
    """One line: how far the base turned by the end, and at most."""
    if motion.fixed_base:
        return "fixed base"
    turn = motion.base_turn()
    peak = float(np.max(np.abs(turn)))
    if motion.planar:
        return f"base yaw {float(turn[-1]):+.3g} rad at the end, largest |yaw| {peak:.3g} rad"
    return f"base rotated {float(turn[-1]):.3g} rad at the end, at most {peak:.3g} rad"


def _grid(fig: Figure, rows: int, columns: int) -> tuple[list[list[Axes]], Axes]:
    """``rows`` x ``columns`` picture axes above one turn strip spanning them."""
    grid = fig.add_gridspec(rows + 1, columns, height_ratios=[*([4.0] * rows), 1.3])
    pictures = [[fig.add_subplot(grid[r, c]) for c in range(columns)] for r in range(rows)]
    strip = fig.add_subplot(grid[rows, :])
    return pictures, strip


def motion_figure(result: ResultData) -> Figure:
    """The ``motion`` figure of a result (1800 x 1125 px): snapshots and the base's turn."""
    motion = motion_from_result(result)
    fig = Figure(figsize=SIZE_MOTION, dpi=DPI, layout="constrained")
    views = views_of(motion)
    pictures, strip = _grid(fig, 1, len(views))
    scene = clearance_scene(result)
    times = draw_motion(pictures[0], motion, clearance=scene)
    side_legend(pictures[0][-1], _legend_handles(pictures[0][0]), own=False)
    draw_turn(strip, motion, times)
    set_title(fig, "Motion", result, turn_summary(motion))
    return fig


def _legend_handles(ax: Axes) -> list[Line2D]:
    """The labelled lines of ``ax`` (snapshots first), then its labelled patches (keep-out
    zones), as legend keys."""
    artists: list[Any] = [*ax.get_lines(), *ax.patches]
    return [a for a in artists if str(a.get_label()) and not str(a.get_label()).startswith("_")]


def motion_side_by_side(
    motions: Sequence[RobotMotion],
    titles: Sequence[str],
    instants: FloatArray | None = None,
    *,
    title: str = "",
) -> Figure:
    """Two (or more) motions of the same robot side by side, at the same scale.

    One column per motion (its ``titles`` entry above it; the first line names its curve in
    the strip), one row per view, the snapshots at
    the same ``instants`` (default: the first motion's :func:`default_instants`); the strip
    below overlays the base turns (solid, dashed, ...), so the trade-off reads at a glance.
    Size 6 in wide per motion (plus the legend), 7.5 in tall (3-D: 10 in).
    """
    if not motions or len(titles) != len(motions):
        raise ValueError("give one title per motion, and at least one motion")
    planar = all(m.planar for m in motions)
    views = VIEWS_PLANAR if planar else VIEWS_SPATIAL
    moved = [m if m.planar == planar else _as_spatial(m) for m in motions]
    times = default_instants(moved[0]) if instants is None else np.asarray(instants, float)
    width = 6.0 * len(moved) + 1.8
    fig = Figure(figsize=(width, 7.5 if planar else 10.0), dpi=DPI, layout="constrained")
    pictures, strip = _grid(fig, len(views), len(moved))
    limits = [extent(moved, view) for view in views]
    for c, (motion, name) in enumerate(zip(moved, titles, strict=True)):
        column = [pictures[r][c] for r in range(len(views))]
        draw_motion(column, motion, times, limits=limits, labels=c == 0)
        column[0].set_title(f"{name}\n{column[0].get_title()}", fontsize=10)
        for ax, view in zip(column[1:], views[1:], strict=True):
            ax.set_title(view.name, fontsize=10)
        style = TURN_STYLES[c % len(TURN_STYLES)]
        draw_turn(strip, motion, times, style=style, label=name.splitlines()[0])
    side_legend(pictures[0][-1], _legend_handles(pictures[0][0]), own=False)
    strip.legend(fontsize=8, frameon=False, loc="best")
    if title:
        fig.suptitle(title, fontsize=11)
    return fig


def _as_spatial(motion: RobotMotion) -> RobotMotion:
    """``motion`` marked 3-D (drawn in side and top views, like the others)."""
    from dataclasses import replace

    return replace(motion, planar=False)
