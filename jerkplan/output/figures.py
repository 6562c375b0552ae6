"""Every figure of a result, one path whether it is held in memory or read from its files.

A figure source is a :class:`~jerkplan.output.result_data.ResultData` (one trajectory: its
CSV's columns and its :class:`~jerkplan.output.result_schema.ResultFile`) or a
:class:`~jerkplan.output.front_data.FrontData` (a Pareto front: its CSV's arrays and the
picked point's ResultData). ``solve``/``evaluate``/``bound --plots`` hand
:func:`write_figures` the source they have just written (:func:`front_source` builds a
front's); ``jerkplan plot`` reads it back with :func:`read_source` (:func:`plot_files` does
both). The figures see nothing else, so the PNGs are the same bytes either way.
"""

from __future__ import annotations

from pathlib import Path

from jerkplan.errors import InputError
from jerkplan.output.front import roles
from jerkplan.output.front_data import FrontData, front_data
from jerkplan.output.front_figures import write_front_figures
from jerkplan.output.front_reader import is_front_csv, read_front_result
from jerkplan.output.plots import PlotReport, write_plots
from jerkplan.output.plots.motion_data import missing_motion
from jerkplan.output.result_data import ResultData
from jerkplan.output.result_reader import read_result
from jerkplan.output.writer import WrittenResult
from jerkplan.planning.outcome import Front

__all__ = ["FigureSource", "front_source", "plot_files", "read_source", "write_figures"]

FigureSource = ResultData | FrontData


def front_source(written: WrittenResult, front: Front) -> FrontData:
    """The front a solve has just written (``written.front_csv`` set), as :func:`read_source`
    reads it from the files (the front CSV holds every number to its last bit)."""
    assert written.front_csv is not None
    return front_data(
        written.front_csv,
        front.kinds,
        front.objectives,
        front.violation,
        front.x,
        roles(front),
        written.result,
    )


def read_source(path: Path) -> FigureSource:
    """A result CSV (and the result.json beside it), or a front CSV ``<stem>-front.csv`` (and
    its picked point's ``<stem>.csv`` and ``<stem>.json``), read and validated.

    Raises:
        InputError: see :func:`~jerkplan.output.result_reader.read_result` and
            :func:`~jerkplan.output.front_reader.read_front_result`.
    """
    path = Path(path)
    return read_front_result(path) if is_front_csv(path) else read_result(path)


def write_figures(
    source: FigureSource,
    out_dir: Path | None = None,
    *,
    figures: bool = True,
    animate: bool = False,
    frames: int | None = None,
    speed: float = 1.0,
) -> PlotReport:
    """Write the figures of ``source`` into ``out_dir`` (default: its CSV's folder).

    A front gets ``<stem>-front.png`` and ``<stem>-front-motion.png`` first; then, with
    ``figures``, the trajectory's figures (a front's: its picked point's,
    :func:`~jerkplan.output.plots.write_plots`); with ``animate``, its ``motion.gif`` last.

    Raises:
        InputError: ``animate`` and the trajectory cannot feed the GIF (checked before any file
            is written), or ``out_dir`` cannot be created or written.
    """
    result = source.pick if isinstance(source, FrontData) else source
    folder = Path(out_dir) if out_dir is not None else source.csv_path.parent
    if animate and (reason := missing_motion(result)) is not None:
        raise InputError(f"--animate: cannot draw the motion: {reason}", file=result.csv_path)
    report = PlotReport()
    parts = []
    if isinstance(source, FrontData):
        parts.append(write_front_figures(source, folder))
    if figures:
        parts.append(write_plots(result, folder))
    for part in parts:
        report.written.extend(part.written)
        report.skipped.extend(part.skipped)
    if animate:
        from jerkplan.output.plots.animation import write_result_gif

        report.written.append(write_result_gif(result, folder, frames=frames, speed=speed))
    return report


def plot_files(
    path: Path,
    out_dir: Path | None = None,
    *,
    animate: bool = False,
    frames: int | None = None,
    speed: float = 1.0,
) -> PlotReport:
    """``jerkplan plot``: read a result or front CSV (:func:`read_source`) and write its
    figures (:func:`write_figures`) into ``out_dir`` (default: the CSV's folder)."""
    return write_figures(read_source(path), out_dir, animate=animate, frames=frames, speed=speed)
