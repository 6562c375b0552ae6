"""PNG figures of a jerkplan result: :func:`write_plots` draws every figure the result allows.

Figures (file ``<stem>-<name>.png`` in the output folder, after the result's CSV stem, so
that two results never mix their figures in one folder; pixel size at 150 dpi):

======================  ============  ====================================================
name                    pixels        needs
======================  ============  ====================================================
joint_position          1200 x 675    q_<j> (always)
joint_velocity          1200 x 675    qd_<j> (always)
joint_acceleration      1200 x 675    qdd_<j> (always)
joint_jerk              1200 x 675    jerk_<j> (always)
joint_torque            1200 x 675    tau_<j>
base_reaction           1200 x 900    base_force and/or base_moment
base_motion             1200 x 900    base_attitude, base_q* and/or base_p*
end_effector_path       1200 x 900    ee_px, ee_py, ee_pz
manipulability          1200 x 675    manipulability
ga_convergence          1200 x 675    the JSON's ga.history
jerk_vs_baseline        1200 x 675    baseline_jerk_<j>
overview                1800 x 1650   q_<j> (always); adds panels as the result allows
motion                  1800 x 1125   result.json (its robot), base_p* and base_q*
======================  ============  ====================================================

Limits (dashed, in the joint's colour) and the title's robot, objective and status come from
the JSON summary when there is one; so do the end-effector targets (the goal's and the
Cartesian vias', inertial frame) that end_effector_path marks with a red cross and a dashed
circle of their position tolerance. A figure the result cannot feed is skipped with a reason.
matplotlib is imported only in this package, and used without pyplot.
"""

from __future__ import annotations

from collections.abc import Callable, Collection
from dataclasses import dataclass, field
from pathlib import Path

from matplotlib.figure import Figure

from jerkplan.errors import InputError
from jerkplan.output.plots import base, joints, motion, motion_data, overview, search, task
from jerkplan.output.plots._common import (
    DPI,
    SIZE_DOUBLE,
    SIZE_OVERVIEW,
    SIZE_SINGLE,
    plot_folder,
    save_png,
)
from jerkplan.output.result_data import ResultData

__all__ = ["FIGURES", "FigureSpec", "PlotReport", "figure_path", "pixel_size", "write_plots"]


@dataclass(frozen=True)
class FigureSpec:
    """One figure: its file stem, its size [in], why a result cannot feed it, how to draw it.

    Attributes:
        name: the figure's name, stable (``joint_velocity`` -> ``<stem>-joint_velocity.png``).
        size: figure size in inches; pixels = size * DPI.
        missing: the reason the result cannot feed the figure, or None when it can.
        draw: builds the figure (only called when ``missing`` returned None).
    """

    name: str
    size: tuple[float, float]
    missing: Callable[[ResultData], str | None]
    draw: Callable[[ResultData], Figure]


def _quantity(quantity: joints.JointQuantity, name: str) -> FigureSpec:
    return FigureSpec(
        name,
        SIZE_SINGLE,
        lambda r: joints.missing_columns(quantity, r),
        lambda r: joints.quantity_figure(r, quantity),
    )


def _always(result: ResultData) -> str | None:
    return None


#: Every figure, in the order they are written.
FIGURES: tuple[FigureSpec, ...] = (
    _quantity(joints.POSITION, "joint_position"),
    _quantity(joints.VELOCITY, "joint_velocity"),
    _quantity(joints.ACCELERATION, "joint_acceleration"),
    _quantity(joints.JERK, "joint_jerk"),
    _quantity(joints.TORQUE, "joint_torque"),
    FigureSpec("base_reaction", SIZE_DOUBLE, base.missing_reaction, base.reaction_figure),
    FigureSpec("base_motion", SIZE_DOUBLE, base.missing_motion, base.motion_figure),
    FigureSpec("end_effector_path", SIZE_DOUBLE, task.missing_path, task.path_figure),
    FigureSpec(
        "manipulability", SIZE_SINGLE, task.missing_manipulability, task.manipulability_figure
    ),
    FigureSpec("ga_convergence", SIZE_SINGLE, search.missing_history, search.convergence_figure),
    FigureSpec("jerk_vs_baseline", SIZE_SINGLE, joints.missing_baseline, joints.baseline_figure),
    FigureSpec("overview", SIZE_OVERVIEW, _always, overview.overview_figure),
    FigureSpec("motion", motion.SIZE_MOTION, motion_data.missing_motion, motion.motion_figure),
)


def figure_path(result: ResultData, out_dir: Path, name: str, suffix: str = ".png") -> Path:
    """``out_dir / <stem>-<name><suffix>``, the stem the result's CSV's."""
    return Path(out_dir) / f"{result.csv_path.stem}-{name}{suffix}"


def pixel_size(spec: FigureSpec) -> tuple[int, int]:
    """(width, height) in pixels of the PNG ``spec`` is written as."""
    return round(spec.size[0] * DPI), round(spec.size[1] * DPI)


@dataclass(frozen=True)
class PlotReport:
    """What :func:`write_plots` did.

    Attributes:
        written: the PNG files written, in :data:`FIGURES` order.
        skipped: (figure name, reason) for each figure the result could not feed.
    """

    written: list[Path] = field(default_factory=list)
    skipped: list[tuple[str, str]] = field(default_factory=list)


def write_plots(
    result: ResultData, out_dir: Path, *, only: Collection[str] | None = None
) -> PlotReport:
    """Draw every figure the result allows into ``out_dir`` (created if needed) as PNG.

    Each PNG is written atomically (temporary file in ``out_dir``, then renamed), so a reader
    never sees half a file. PNGs of skipped figures left by an earlier run are not touched.

    Args:
        result: from :func:`jerkplan.output.result_reader.read_result`, or a command's
            in-memory result (:attr:`jerkplan.output.writer.WrittenResult.result`).
        out_dir: the folder to write into.
        only: names of the figures to consider (default: all of :data:`FIGURES`); the others
            are neither drawn nor reported.

    Returns:
        The files written and the figures skipped, with the reason.

    Raises:
        InputError: ``out_dir`` cannot be created or written, or ``only`` names an unknown
            figure.
    """
    names = [spec.name for spec in FIGURES]
    unknown = sorted(set(only or ()) - set(names))
    if unknown:
        raise InputError(
            f"unknown figure {unknown[0]!r}; the figures are {', '.join(names)}", field="only"
        )
    out_dir = plot_folder(out_dir)
    report = PlotReport()
    for spec in FIGURES:
        if only is not None and spec.name not in only:
            continue
        reason = spec.missing(result)
        if reason is not None:
            report.skipped.append((spec.name, reason))
            continue
        fig = spec.draw(result)
        path = figure_path(result, out_dir, spec.name)
        try:
            save_png(fig, path)
        except PermissionError as exc:
            raise InputError(f"cannot write: {exc.strerror}", file=path) from None
        report.written.append(path)
    return report
