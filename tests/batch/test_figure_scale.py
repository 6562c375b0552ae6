"""The sweep figure scales: one artist per status and panel, whatever the number of runs;
values that are not finite are left out and counted; 100,000 runs in 20 s and 1 GB."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

from jerkplan.batch.manifest import read_manifest
from tests.support.batch_files import synthetic_manifest


def _drawn(
    monkeypatch: pytest.MonkeyPatch, rows: list[dict[str, str]], axes: tuple[str, ...]
) -> Any:
    """The figure write_sweep_figure draws (saving skipped)."""
    import jerkplan.output.plots.sweep as sweep_figure

    figures = []
    monkeypatch.setattr(sweep_figure, "save_png", lambda fig, path: figures.append(fig))
    sweep_figure.write_sweep_figure(axes, rows, Path("unused"))
    return figures[0]


def test_a_panel_has_one_artist_per_status_not_per_run(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    manifest = read_manifest(synthetic_manifest(tmp_path / "runs.csv", 2_000))
    rows = [dict(row) for row in manifest.rows]
    statuses = {row["status"] for row in rows}
    figure = _drawn(monkeypatch, rows, manifest.axis_keys)
    panels = figure.axes
    assert len(panels) == 3 * len(manifest.axis_keys)
    legend_handles = len(statuses)  # the first panel also holds the legend's empty handles
    for k, ax in enumerate(panels):
        dots = sum(len(c.get_offsets()) for c in ax.collections)
        assert len(ax.collections) <= len(statuses) + (legend_handles if k == 0 else 0)
        assert dots == sum(1 for row in rows if row[_QUANTITY[k // len(manifest.axis_keys)]])


_QUANTITY = ("objective", "gap", "wall_time_s")


def test_values_not_finite_are_left_out_and_counted(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    manifest = read_manifest(synthetic_manifest(tmp_path / "runs.csv", 50))
    rows = [dict(row) for row in manifest.rows]
    rows[0].update(objective="nan", status="feasible")
    rows[1].update(objective="1e308", status="feasible")
    rows[2].update(gap="1e307", status="feasible")  # 1e309 % once scaled: infinite
    figure = _drawn(monkeypatch, rows, manifest.axis_keys[:1])
    objective, gap, _ = figure.axes
    notes = [text.get_text() for text in objective.texts]
    assert notes == ["2 not finite or over 1e+100, left out"]
    assert [text.get_text() for text in gap.texts] == ["1 not finite or over 1e+100, left out"]
    drawn = sum(len(c.get_offsets()) for c in objective.collections)
    assert drawn == sum(1 for row in rows if row["objective"]) - 2


def test_a_dollar_in_an_axis_value_is_drawn_as_text(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    manifest = read_manifest(synthetic_manifest(tmp_path / "runs.csv", 10))
    rows = [dict(row, **{"robot.example": "arm$^$.urdf"}) for row in manifest.rows]
    figure = _drawn(monkeypatch, rows, manifest.axis_keys)
    figure.canvas.draw()  # mathtext would raise here on "$^$"
    labels = [t.get_text() for t in figure.axes[-1].get_xticklabels()]
    assert r"arm\$^\$.urdf" in labels


MEASURE = (
    "import resource, subprocess, sys\n"
    "code = subprocess.run(sys.argv[1:], stdout=subprocess.DEVNULL).returncode\n"
    "used = resource.getrusage(resource.RUSAGE_CHILDREN)\n"
    "print(code, used.ru_utime + used.ru_stime, used.ru_maxrss)\n"
)
"""Runs a command; prints its exit code, its CPU seconds (user + system) and its peak
resident set in kB. CPU time, not wall time: on a shared machine another process's load
stretches the wall clock but barely the command's own CPU time."""


@pytest.mark.slow
def test_plot_of_100000_runs_takes_at_most_20_s_and_1_gb(tmp_path: Path) -> None:
    """1,000 runs took 29.5 s and 5,000 over 300 s with one scatter call per point: the
    guard is against that growth, so the limit is on the command's CPU time (5.1 s here,
    with other work running beside it: a fourfold margin)."""
    manifest = synthetic_manifest(tmp_path / "runs.csv", 100_000)
    command = [sys.executable, "-m", "jerkplan", "plot", str(manifest)]
    done = subprocess.run(
        [sys.executable, "-c", MEASURE, *command], capture_output=True, text=True, check=True
    )
    code, seconds, kilobytes = done.stdout.split()
    assert int(code) == 0, done.stderr
    assert float(seconds) <= 20.0, seconds
    assert int(kilobytes) * 1024 <= 1_000_000_000, kilobytes
    assert (tmp_path / "sweep.png").stat().st_size > 10_000
