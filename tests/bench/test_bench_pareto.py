"""bench_pareto's stored runs and its bootstrap interval (no GA run: synthetic fronts)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from bench import bench_pareto
from bench.bench_pareto import Run, _load, _median_ratio_interval, _save

TASK = "planar2dof-tradeoff.yaml"


def _runs() -> list[Run]:
    """Three seeds of the three main methods; seed 3's pymoo front has a far nadir point."""
    runs = []
    for seed in (1, 2, 3):
        for method, scale in (("nsga2", 1.0), ("pymoo", 1.0), ("front", 1.0)):
            front = np.array([[1.0, 3.0], [2.0, 2.0], [3.0, 1.0]]) * scale
            if method == "pymoo" and seed == 3:
                front = np.array([[1.0, 30.0], [30.0, 1.0]])
            runs.append(Run(method, seed, front, 100 * seed, 0.5))
    runs.append(Run("nsga2-pymoo", 1, np.zeros((0, 2)), 100, 0.5))  # nothing feasible
    return runs


def _stored_report(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> tuple[Path, str]:
    """`_runs` saved at 10,000 evaluations, and the report of seeds 1-2 loaded from them."""
    path = tmp_path / "runs.npz"
    _save(path, _runs(), TASK, 10_000)
    bench_pareto.main(["--load", str(path), "--seeds", "2"])
    return path, capsys.readouterr().out


def test_saved_runs_load_as_they_were_and_later_files_win(tmp_path: Path) -> None:
    runs = _runs()
    first, second = tmp_path / "a.npz", tmp_path / "b.npz"
    _save(first, runs, TASK, 1000)
    changed = Run("nsga2", 2, np.array([[0.5, 0.5]]), 7, 1.0)
    _save(second, [changed], TASK, 1000)
    loaded = _load([first], TASK, 1000)
    assert len(loaded) == len(runs)
    for run in runs:
        got = loaded[(run.method, run.seed)]
        assert np.array_equal(got.front, run.front) and got.front.shape == run.front.shape
        assert (got.evaluations, got.seconds) == (run.evaluations, run.seconds)
    assert loaded[("nsga2", 2)].evaluations == 200
    both = _load([first, second], TASK, 1000)
    assert np.array_equal(both[("nsga2", 2)].front, changed.front)
    assert both[("nsga2", 2)].evaluations == 7
    with pytest.raises(SystemExit, match="expected"):
        _load([first], TASK, 2000)
    with pytest.raises(SystemExit, match="expected"):
        _load([first], "other.yaml", 1000)


def test_a_report_from_stored_runs_takes_the_reference_of_its_own_seeds(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path, two = _stored_report(tmp_path, capsys)
    # seeds 1-2: every front is (1,3) (2,2) (3,1): nadir (3, 3), reference (3.3, 3.3)
    assert "[3.3 3.3]" in two
    # equal fronts: ratio 1; the staircase's three rectangles, by hand
    hv = (2.0 - 1.0) * (3.3 - 3.0) + (3.0 - 2.0) * (3.3 - 2.0) + (3.3 - 3.0) * (3.3 - 1.0)
    assert f"{hv:.5g}" in two
    assert "ratio 1.0000 (met)" in two
    bench_pareto.main(["--load", str(path), "--seeds", "3"])
    three = capsys.readouterr().out
    assert "[33. 33.]" in three  # seed 3's pymoo front moves the nadir to (30, 30)


def test_bootstrap_interval_of_the_median_ratio() -> None:
    rng = np.random.default_rng(5)
    mine = list(rng.uniform(2.0, 3.0, 15))
    theirs = list(rng.uniform(2.0, 3.0, 21))
    low, high = _median_ratio_interval(mine, theirs, np.random.default_rng(0))
    assert low < np.median(mine) / np.median(theirs) < high
    # the ratio of medians scales with either method's hypervolumes: so does the interval
    scaled = _median_ratio_interval([2.5 * v for v in mine], theirs, np.random.default_rng(0))
    assert scaled == pytest.approx((2.5 * low, 2.5 * high), rel=1e-12)
    # a resample's median lies between the smallest and largest value of its list
    assert low >= min(mine) / max(theirs) and high <= max(mine) / min(theirs)
    # one seed each: no spread to resample
    assert _median_ratio_interval([2.0], [4.0], np.random.default_rng(0)) == (0.5, 0.5)


def test_resume_with_every_run_saved_runs_nothing_and_reports_as_load(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path, loaded = _stored_report(tmp_path, capsys)
    bench_pareto.main(["--save", str(path), "--resume", "--seeds", "2", "--workers", "1"])
    resumed = capsys.readouterr().out
    assert "saved 6 runs" in resumed and "(0 run now), and 4 other runs kept" in resumed
    # the same reference, rows of the main methods and targets as from --load
    lines = [ln for ln in loaded.splitlines() if ln.startswith(("reference", "jerkplan", "pymoo"))]
    lines += [ln for ln in loaded.splitlines() if ln.startswith("target")]
    lines = [ln for ln in lines if "pymoo's parameters" not in ln]
    words = {" ".join(ln.split()) for ln in resumed.splitlines()}  # column widths may differ
    assert len(lines) == 6 and all(" ".join(ln.split()) in words for ln in lines)
    assert len(_load([path], TASK, 10_000)) == len(_runs())  # seed 3 and nsga2-pymoo kept


def test_mating_rows_are_the_nsga2_preset_with_one_selection_changed() -> None:
    from jerkplan.ga import GASettings

    preset = GASettings.model_validate({"preset": "nsga2"}).selection.name
    for method, selection in bench_pareto.MATING.items():
        assert method in bench_pareto.EXTRA
        assert selection != preset
        settings = GASettings.model_validate(
            {"preset": "nsga2", **bench_pareto._overrides(method, 8)}
        )
        assert settings.selection.name == selection
    pymoo_parameters = bench_pareto._overrides("nsga2-pymoo", 8)
    assert bench_pareto._overrides("nsga2-pymoo-mating", 8) == {
        **pymoo_parameters,
        "selection": "dominance-tournament",
    }
    assert bench_pareto._overrides("nsga2-reference", 8) == {"selection": "dominance-tournament"}


def test_another_baseline_reports_runs_without_pymoo(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # seeds 1-3 of nsga2 (the staircase) and nsga2-shuffled (one point (1, 1)); no pymoo run.
    # Reference 1.1 x the nadir of nsga2's fronts alone (the extra row does not move it):
    # (3.3, 3.3). nsga2's hypervolume is the staircase's; nsga2-shuffled's 2.3 x 2.3.
    stairs = np.array([[1.0, 3.0], [2.0, 2.0], [3.0, 1.0]])
    runs = [Run("nsga2", s, stairs, 100, 0.5) for s in (1, 2, 3)]
    runs += [Run("nsga2-shuffled", s, np.array([[1.0, 1.0]]), 100, 0.5) for s in (1, 2, 3)]
    path = tmp_path / "runs.npz"
    _save(path, runs, TASK, 10_000)
    bench_pareto.main(["--load", str(path), "--seeds", "3"])
    assert "no report" in capsys.readouterr().out  # the default baseline, pymoo, is missing
    bench_pareto.main(["--load", str(path), "--seeds", "3", "--baseline", "nsga2"])
    out = capsys.readouterr().out
    assert "[3.3 3.3]" in out
    staircase = 1.0 * 0.3 + 1.0 * 1.3 + 0.3 * 2.3
    ratio = (2.3 * 2.3) / staircase  # every seed equal, so every resample too
    assert f"{ratio:.4f} [{ratio:.4f}, {ratio:.4f}]" in out
    assert "target 1" not in out and "target 2" not in out


def test_runs_of_a_removed_row_are_left_out_with_a_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # 'nsga2-crowded' was a row until the nsga2 preset took its selection
    path = tmp_path / "old.npz"
    _save(path, [*_runs(), Run("nsga2-crowded", 1, np.array([[1.0, 1.0]]), 100, 0.5)], TASK, 10_000)
    loaded = _load([path], TASK, 10_000)
    assert len(loaded) == len(_runs()) and ("nsga2-crowded", 1) not in loaded
    assert "no longer has left out: ['nsga2-crowded']" in capsys.readouterr().out
