"""The 3-D viewer: one self-contained HTML page that plays a result's motion in the browser.

`write_viewer` reads a result (the trajectory CSV and its result.json), computes the robot's
frame placements along the motion (:mod:`jerkplan.output.viewer.scene`), and writes the page
(:mod:`jerkplan.output.viewer.page`: three.js, vendored from npm in ``vendor/``, and the data
inlined) atomically to ``<stem>-motion.html`` beside the CSV or a given path.
"""

from __future__ import annotations

from pathlib import Path

from jerkplan.errors import InputError
from jerkplan.output.atomic import write_files_atomically
from jerkplan.output.result_reader import read_result
from jerkplan.output.viewer.page import render_page
from jerkplan.output.viewer.scene import scene_from_result

__all__ = ["VIEWER_SUFFIX", "default_path", "write_viewer"]

VIEWER_SUFFIX = "motion.html"
"""The page's name after the result's stem and a dash."""


def default_path(csv_path: Path) -> Path:
    """``<stem>-motion.html`` beside the result's CSV."""
    return csv_path.with_name(f"{csv_path.stem}-{VIEWER_SUFFIX}")


def write_viewer(csv_path: Path, output: Path | None = None) -> Path:
    """Write the viewer page of the result at ``csv_path`` to ``output`` (default:
    :func:`default_path`); returns the page's path.

    Raises:
        InputError: the result is not readable, has no result.json, its robot no longer
            loads or it lacks the base pose; ``output`` is the result itself; the write fails.
    """
    csv_path = Path(csv_path)
    path = Path(output) if output is not None else default_path(csv_path)
    inputs = {csv_path.resolve(), csv_path.with_suffix(".json").resolve()}
    if path.resolve() in inputs:
        raise InputError("is the result being viewed: give another file", file=path, field="-o")
    result = read_result(csv_path)
    if result.document is None:
        raise InputError(
            "no result.json beside the CSV: the viewer rebuilds the robot it records",
            file=result.json_path,
        )
    page = render_page(scene_from_result(result))
    write_files_atomically([(path, page.encode("utf-8"))])
    return path
