"""``solve --plots`` and ``evaluate --plots`` draw from the result they hold in memory, and
those figures are the figures ``jerkplan plot`` draws from the files."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest
from matplotlib.artist import Artist
from matplotlib.collections import Collection
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.text import Text
from typer.testing import CliRunner

from jerkplan.cli.app import app
from jerkplan.output import figures, result_reader
from jerkplan.output.plots import FIGURES, FigureSpec
from jerkplan.output.result_reader import read_result
from jerkplan.output.writer import WrittenResult
from tests.support.plot_data import CONFIG

pytestmark = pytest.mark.slow  # draws every figure twice


def _figure_data(fig: Figure) -> list[tuple[str, Any]]:
    """Everything a figure shows, in drawing order: line and point data, and every text."""
    out: list[tuple[str, Any]] = []
    for artist in fig.findobj(Artist):
        if isinstance(artist, Line2D):
            x = np.asarray(artist.get_xdata(), dtype=np.float64)
            y = np.asarray(artist.get_ydata(), dtype=np.float64)
            out.append(("line", (x, y, artist.get_color(), artist.get_label())))
        elif isinstance(artist, Collection):
            out.append(("points", np.asarray(artist.get_offsets(), dtype=np.float64)))
        elif isinstance(artist, Text) and artist.get_text():
            out.append(("text", artist.get_text()))
    return out


@pytest.mark.parametrize("spec", FIGURES, ids=[spec.name for spec in FIGURES])
def test_figures_from_memory_and_from_the_files_are_the_same(
    solved_result: WrittenResult, spec: FigureSpec
) -> None:
    from_files = read_result(solved_result.csv_path)
    assert spec.missing(solved_result.result) is None

    memory = _figure_data(spec.draw(solved_result.result))
    files = _figure_data(spec.draw(from_files))

    assert [kind for kind, _ in memory] == [kind for kind, _ in files]
    for (kind, a), (_, b) in zip(memory, files, strict=True):
        if kind == "text":
            assert a == b
        elif kind == "points":
            np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-12)
        else:
            assert a[2:] == b[2:]
            for got, expected in zip(a[:2], b[:2], strict=True):
                scale = float(np.nanmax(np.abs(expected), initial=1.0))
                np.testing.assert_allclose(got, expected, rtol=1e-12, atol=1e-12 * scale)


def test_solve_plots_do_not_read_the_files_back(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    def no_reading(path: Path) -> None:
        raise AssertionError(f"solve --plots read {path} back")

    for module, name in [
        (result_reader, "read_result"),
        (figures, "read_result"),
        (figures, "read_front_result"),
    ]:
        monkeypatch.setattr(module, name, no_reading)
    out = tmp_path / "run" / "result.csv"
    command = ["solve", str(CONFIG), "-o", str(out), "-q", "--plots", "--no-polish"]
    command += ["--generations", "3", "--population", "8"]

    run = CliRunner().invoke(app, command)

    assert run.exit_code in (0, 3), run.output
    pngs = sorted(p.stem for p in out.parent.glob("*.png"))
    assert pngs == sorted(f"{out.stem}-{spec.name}" for spec in FIGURES)


def test_png_files_from_memory_and_from_the_files_are_byte_identical(
    solved_result: WrittenResult, tmp_path: Path
) -> None:
    from jerkplan.output.plots import write_plots

    only = {"overview", "joint_torque"}
    memory = write_plots(solved_result.result, tmp_path / "memory", only=only)
    files = write_plots(read_result(solved_result.csv_path), tmp_path / "files", only=only)

    assert [p.name for p in memory.written] == [p.name for p in files.written]
    for a, b in zip(memory.written, files.written, strict=True):
        assert a.read_bytes() == b.read_bytes(), a.name
