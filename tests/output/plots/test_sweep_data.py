"""The sweep figure's data: a line per value of the other axes through its feasible runs,
other runs marked apart, log scales where values span decades; checked against hand-built
grids, a brute-force second computation over seeded random sweeps, and the drawn artists."""

from __future__ import annotations

import itertools
import statistics
from collections.abc import Collection
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import jerkplan.output.plots.sweep as sweep_figure
from jerkplan.output.plots.sweep import MAX_LINES, sweep_panels
from jerkplan.output.plots.sweep_data import value_scale

AXES = ("limits.tau", "ga.population", "ga.seed")
GRID = {"limits.tau": (0.1, 1.0, 10.0, 100.0), "ga.population": (20, 50), "ga.seed": (1, 2, 3)}


def _objective(tau: float, population: int, seed: int) -> float:
    return 2.0 + 1.0 / tau + population / 1000 + seed / 100


def _rows(infeasible: Collection[tuple[float, int, int]] = ()) -> list[dict[str, str]]:
    rows = []
    for index, (tau, population, seed) in enumerate(itertools.product(*GRID.values())):
        bad = (tau, population, seed) in infeasible
        rows.append({
            "index": str(index), "limits.tau": repr(tau), "ga.population": str(population),
            "ga.seed": str(seed), "status": "infeasible" if bad else "feasible",
            "objective": repr(_objective(tau, population, seed) + (1000.0 if bad else 0.0)),
            "gap": repr(0.0 if tau >= 10 else 0.5 / tau**2), "wall_time_s": repr(population / 10),
        })  # fmt: skip
    return rows


def test_a_line_per_value_of_the_other_axes_through_that_combination_s_runs() -> None:
    objective = sweep_panels(AXES, _rows())[0]
    panel, texts = objective[0]  # against limits.tau
    assert texts is None and len(panel.lines) == 2 * 3  # populations x seeds
    labels = [f"ga.population={p}, ga.seed={s}" for p, s in itertools.product((20, 50), (1, 2, 3))]
    assert [line.label for line in panel.lines] == labels
    for line, (population, seed) in zip(
        panel.lines, itertools.product((20, 50), (1, 2, 3)), strict=True
    ):
        np.testing.assert_array_equal(line.x, GRID["limits.tau"])
        expected = [_objective(tau, population, seed) for tau in GRID["limits.tau"]]
        np.testing.assert_allclose(line.y, expected, rtol=1e-15)
    against_seed, _ = objective[2]
    assert len(against_seed.lines) == 4 * 2 and all(
        line.x.tolist() == [1, 2, 3] for line in against_seed.lines
    )


def test_infeasible_runs_are_marked_and_never_joined() -> None:
    broken = {(1.0, 20, 1), (100.0, 20, 1), (10.0, 50, 3)}
    panel, _ = sweep_panels(AXES, _rows(broken))[0][0]
    by_label = {line.label: line for line in panel.lines}
    np.testing.assert_array_equal(by_label["ga.population=20, ga.seed=1"].x, [0.1, 10.0])
    np.testing.assert_array_equal(by_label["ga.population=50, ga.seed=3"].x, [0.1, 1.0, 100.0])
    assert len(panel.lines) == 6
    joined = np.concatenate([line.y for line in panel.lines])
    assert joined.max() < 100  # no infeasible objective (+1000) on a line
    marked = [k for k, status in enumerate(panel.statuses) if status == "infeasible"]
    assert len(marked) == 3 and np.all(panel.y[marked] > 100)  # but every run is drawn


def test_replicates_of_one_combination_and_value_are_joined_at_their_median() -> None:
    rows = _rows()
    twins = [dict(row, index=str(100 + k), objective=repr(float(row["objective"]) + 1.0 + k))
             for k, row in enumerate(rows[:2])]  # fmt: skip
    panel, _ = sweep_panels(AXES, rows + twins)[0][0]
    first = rows[0]
    line = next(line for line in panel.lines if line.label == "ga.population=20, ga.seed=1")
    assert first["limits.tau"] == "0.1" and line.x[0] == 0.1
    assert line.y[0] == pytest.approx(float(first["objective"]) + 0.5, rel=1e-15)


def test_scales_are_log_where_values_span_two_decades() -> None:
    objective, gap, wall = sweep_panels(AXES, _rows())
    assert [panel.x_scale for panel, _ in objective] == ["log", "linear", "linear"]
    assert objective[0][0].y_scale == "linear"  # 2.0 .. 12.1: one decade
    gap_panel = gap[0][0]  # 0 (tau >= 10) and 0.5 / tau^2 in %: 50 .. 5000
    assert gap_panel.y_scale == "symlog" and gap_panel.y_linthresh == pytest.approx(50.0)
    assert wall[0][0].y_scale == "linear"  # 2 .. 5 s
    with_infeasible = sweep_panels(AXES, _rows({(0.1, 20, 1)}))[0][0][0]
    assert with_infeasible.y_scale == "log"  # 2 .. 1012: the infeasible run stretches it
    assert value_scale(np.array([1.0, 1e3]))[0] == "log"
    assert value_scale(np.array([1.0, 99.0]))[0] == "linear"
    assert value_scale(np.array([-1.0, 1e3, 1e-3]))[0] == "linear"
    assert value_scale(np.array([]))[0] == "linear"


def _brute_force_lines(
    rows: list[dict[str, str]], axis: str, axes: tuple[str, ...]
) -> dict[str, list[tuple[float, float]]]:
    """Per combination of the other axes: (x, median y) of its feasible runs, by dicts."""
    cells: dict[str, dict[float, list[float]]] = {}
    for row in rows:
        if row["status"] != "feasible" or not row["objective"]:
            continue
        label = ", ".join(f"{a}={row[a]}" for a in axes if a != axis)
        cells.setdefault(label, {}).setdefault(float(row[axis]), []).append(float(row["objective"]))
    return {
        label: sorted((x, statistics.median(ys)) for x, ys in by_x.items())
        for label, by_x in cells.items()
        if len(by_x) >= 2
    }


@pytest.mark.parametrize("seed", range(20))
def test_lines_match_a_brute_force_grouping_on_random_sweeps(seed: int) -> None:
    rng = np.random.default_rng(seed)
    axes = ("a", "b", "c")[: int(rng.integers(1, 4))]
    values = {axis: rng.choice([0.5, 1, 2, 5, 10, 300], size=int(rng.integers(1, 5)), replace=False)
              for axis in axes}  # fmt: skip
    rows = []
    for index in range(int(rng.integers(1, 60))):
        row = {axis: f"{rng.choice(values[axis]):g}" for axis in axes}
        status = str(rng.choice(["feasible", "feasible", "infeasible", "failed"]))
        objective = "" if status == "failed" else repr(float(rng.uniform(1, 5)))
        rows.append({**row, "index": str(index), "status": status, "objective": objective,
                     "gap": "", "wall_time_s": "1.0"})  # fmt: skip
    for col, axis in enumerate(axes):
        panel, _ = sweep_panels(axes, rows)[0][col]
        expected = _brute_force_lines(rows, axis, axes)
        got = {line.label: list(zip(line.x.tolist(), line.y.tolist(), strict=True))
               for line in panel.lines}  # fmt: skip
        assert got.keys() == expected.keys()
        for label, points in expected.items():
            np.testing.assert_allclose(got[label], points, rtol=1e-15)


def _drawn(
    monkeypatch: pytest.MonkeyPatch, rows: list[dict[str, str]], axes: tuple[str, ...]
) -> Any:
    figures = []
    monkeypatch.setattr(sweep_figure, "save_png", lambda fig, path: figures.append(fig))
    sweep_figure.write_sweep_figure(axes, rows, Path("unused"))
    return figures[0]


def test_the_figure_draws_the_panels_lines_and_scales(monkeypatch: pytest.MonkeyPatch) -> None:
    rows = _rows({(1.0, 20, 1)})
    panels = sweep_panels(AXES, rows)
    figure = _drawn(monkeypatch, rows, AXES)
    for k, ax in enumerate(figure.axes):
        panel, _ = panels[k // len(AXES)][k % len(AXES)]
        assert ax.get_xscale() == panel.x_scale and ax.get_yscale() == panel.y_scale
        if len(panel.lines) > MAX_LINES:  # one grey artist: the next test
            assert len(ax.lines) == 1
            continue
        assert len(ax.lines) == len(panel.lines)
        for drawn, line in zip(ax.lines, panel.lines, strict=True):
            np.testing.assert_array_equal(drawn.get_xdata(), line.x)
            np.testing.assert_array_equal(drawn.get_ydata(), line.y)
        dots = sum(len(c.get_offsets()) for c in ax.collections)
        assert dots >= len(rows)  # every run is a dot (the first panel also holds the legend's)


def test_a_combination_has_one_colour_down_its_column(monkeypatch: pytest.MonkeyPatch) -> None:
    rows = _rows()
    for row in rows:  # no gap for population 20 at seed 1: that combination's gap line is gone
        if row["ga.population"] == "20" and row["ga.seed"] == "1":
            row["gap"] = ""
    figure = _drawn(monkeypatch, rows, AXES)
    objective, gap = figure.axes[0], figure.axes[len(AXES)]
    colours = {line.get_label(): line.get_color() for line in objective.lines}
    assert len(gap.lines) == len(objective.lines) - 1
    for line in gap.lines:
        label = next(k for k, v in colours.items() if v == line.get_color())
        assert label == line.get_label()


def test_more_lines_than_the_legend_holds_are_one_grey_artist(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    rows = [
        {"index": str(i), "x": str(i % 2 + 1), "y": str(i // 2), "status": "feasible",
         "objective": repr(1.0 + i), "gap": "", "wall_time_s": "1"}
        for i in range(40)
    ]  # fmt: skip
    panel, _ = sweep_panels(("x", "y"), rows)[0][0]
    assert len(panel.lines) == 20 > MAX_LINES
    ax = _drawn(monkeypatch, rows, ("x", "y")).axes[0]
    assert len(ax.lines) == 1
    ys = ax.lines[0].get_ydata()
    assert np.count_nonzero(np.isnan(ys)) == 20 and np.count_nonzero(np.isfinite(ys)) == 40
