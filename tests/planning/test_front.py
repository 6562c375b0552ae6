"""Fronts of the paper's task: the jerk end against the certified optimum, files, --pick."""

from __future__ import annotations

import csv
import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from typer.testing import CliRunner

from jerkplan.api import Front, Problem, SolveOutcome, solve
from jerkplan.bound.lp import certified, kinematic_bound
from jerkplan.cli.app import app
from jerkplan.ga import pareto
from jerkplan.limits import Peaks
from jerkplan.output.figures import front_source, write_figures
from jerkplan.planning.objectives import ObjectivesFitness
from jerkplan.problem.loader import load_problem
from tests.support.problem_files import paper_task

pytestmark = pytest.mark.slow  # front solves and figures

KINEMATIC = '  q: {lower: "-2*pi", upper: "2*pi"}\n  v: 1.2\n  a: 1.0\n'


def _solved(problem: Problem, **options: Any) -> tuple[SolveOutcome, Front]:
    """The outcome of ``jerkplan.solve`` and its front (its solution is the knee)."""
    solution = solve(problem, **options)
    outcome, front = solution.outcome, solution.front
    assert outcome is not None and front is not None and solution.knee == front.knee
    assert np.array_equal(solution.x, front.x[front.knee]) and outcome.source == "front"
    return outcome, front


def _front(problem: Problem, **options: Any) -> Front:
    return _solved(problem, **options)[1]


def _write(tmp_path: Path, objective: str, ga: str, limits: str = KINEMATIC) -> Path:
    path = tmp_path / "tradeoff.yaml"
    path.write_text(paper_task(limits, ga) + f"objective: {objective}\n")
    return path


def test_jerk_end_is_the_certified_optimum_on_a_kinematic_task(tmp_path: Path) -> None:
    # kinematic limits only: the LP optimum meets every limit, so it is the single-objective
    # optimum, certified; the front's jerk end must be within 1 % of it (the check)
    path = _write(
        tmp_path, "[segment-peak-sum, base-attitude]", "  population: 30\n  generations: 15\n"
    )
    problem = load_problem(path)
    bound = kinematic_bound(problem)
    assert bound.value is not None and certified(problem, bound)
    outcome = _front(problem)
    assert outcome.feasible and outcome.jerk_optimum == pytest.approx(bound.value)
    jerk_end = outcome.objectives[:, 0].min()
    assert bound.value - 1e-9 <= jerk_end <= 1.01 * bound.value
    # a front: sorted by jerk, attitude strictly falling, no point dominating another
    assert np.all(np.diff(outcome.objectives[:, 0]) > 0)
    assert np.all(np.diff(outcome.objectives[:, 1]) < 0)
    assert pareto.non_dominated(outcome.objectives).all()
    # its objectives are those of its knots, judged again exactly (peaks between samples);
    # the GA's screening values are never below them
    again = ObjectivesFitness(problem, problem.objectives, Peaks())(outcome.x)
    np.testing.assert_allclose(again.objectives, outcome.objectives, rtol=1e-12)
    assert np.all(again.violation == 0.0)
    screened = ObjectivesFitness(problem, problem.objectives)(outcome.x).objectives
    assert np.all(screened >= outcome.objectives * (1 - 1e-12))
    assert outcome.hypervolume == pytest.approx(
        pareto.hypervolume(outcome.objectives, outcome.reference)
    )


def test_nsga2_preset_is_unseeded_and_reproducible(tmp_path: Path) -> None:
    ga = "  preset: nsga2\n  population: 20\n  generations: 5\n  seed: 4\n"
    problem = load_problem(_write(tmp_path, "[peak, base-attitude-final]", ga))
    (run, a), b = _solved(problem), _front(problem)
    assert a.seeded == () and not a.polished
    assert run.evaluations == 20 * 5
    assert a.x.tobytes() == b.x.tobytes()


def test_cli_front_files_and_evaluate_pick(tmp_path: Path) -> None:
    path = _write(
        tmp_path, "[segment-peak-sum, base-attitude]", "  population: 16\n  generations: 6\n"
    )
    out = tmp_path / "out" / "knee.csv"
    runner = CliRunner()
    run = runner.invoke(app, ["solve", str(path), "-o", str(out), "--quiet"])
    assert run.exit_code == 0, run.output
    front_csv = out.with_name("knee-front.csv")
    assert front_csv.exists() and not out.with_name("knee-front.png").exists()
    rows = list(csv.DictReader(front_csv.open()))
    summary = json.loads(out.with_suffix(".json").read_text())
    block = summary["front"]
    assert block["objectives"] == ["segment-peak-sum", "base-attitude"]
    assert block["size"] == len(rows) and rows[block["knee"]]["role"].startswith("knee")
    assert summary["objective"]["value"] == pytest.approx(
        float(rows[block["knee"]]["segment-peak-sum"])
    )
    # --json: one document on stdout, the knee's summary with the front block
    again = runner.invoke(app, ["solve", str(path), "-o", str(tmp_path / "j.csv"), "--json"])
    assert again.exit_code == 0, again.output
    document = json.loads(again.stdout)
    assert document["front"]["knee"] == block["knee"] and "history" not in document["front"]
    assert document["files"]["front"] == str(tmp_path / "j-front.csv")
    # any other point, written by evaluate: its jerk is the front's value for it
    k = len(rows) - 1
    picked = tmp_path / "picked.csv"
    run = runner.invoke(
        app,
        [
            "evaluate",
            str(path),
            "--front",
            str(front_csv),
            "--pick",
            str(k),
            "-o",
            str(picked),
            "-q",
        ],
    )
    assert run.exit_code == 0, run.output
    value = json.loads(picked.with_suffix(".json").read_text())["objective"]["value"]
    assert value == pytest.approx(float(rows[k]["segment-peak-sum"]), rel=1e-12)


def test_front_figure_is_drawn(tmp_path: Path) -> None:
    path = _write(
        tmp_path,
        "[segment-peak-sum, base-attitude, effort]",
        "  population: 12\n  generations: 3\n",
    )
    problem = load_problem(path)
    written = solve(problem).write(tmp_path / "r.csv")
    assert written.front_csv is not None
    report = write_figures(front_source(written, _front(problem)), figures=False)
    png, motion = report.written
    assert png == tmp_path / "r-front.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert motion == tmp_path / "r-front-motion.png"
    assert motion.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_bad_front_input_is_one_line_and_exit_2(tmp_path: Path) -> None:
    path = _write(tmp_path, "segment-peak-sum", "  population: 10\n  generations: 2\n")
    bad = tmp_path / "bad-front.csv"
    bad.write_text("point,role,peak,violation\n0,knee,1.0,0.0\n")
    runner = CliRunner()
    cases = [
        ["--front", str(bad), "--pick", "0"],  # no knot columns
        ["--front", str(bad)],  # no --pick
        [],  # neither --knots nor --front
    ]
    for extra in cases:
        run = runner.invoke(app, ["evaluate", str(path), *extra, "-o", str(tmp_path / "x.csv")])
        assert run.exit_code == 2, (extra, run.output)
        assert "Traceback" not in run.output and len(run.output.strip().splitlines()) == 1
    assert not (tmp_path / "x.csv").exists()


@pytest.mark.parametrize("stop_at", [3, 12])
def test_ctrl_c_stops_seeding_and_front_run(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, stop_at: int
) -> None:
    # a KeyboardInterrupt at fitness call 3 (inside the attitude seeding run) or 12 (inside
    # the front run) ends the solve at once, marked interrupted, with a front of what it has
    ga = "  population: 10\n  generations: 200\n"
    problem = load_problem(_write(tmp_path, "[segment-peak-sum, base-attitude]", ga))
    calls = {"n": 0}
    original = ObjectivesFitness.__call__

    def counting(self: ObjectivesFitness, X: np.ndarray):  # type: ignore[no-untyped-def]
        calls["n"] += 1
        if calls["n"] == stop_at:
            raise KeyboardInterrupt
        return original(self, X)

    monkeypatch.setattr(ObjectivesFitness, "__call__", counting)
    outcome, front = _solved(problem)
    assert outcome.interrupted and outcome.stop_reason == "interrupted"
    assert calls["n"] < stop_at + 5  # nothing ran on after the interrupt (polish skipped)
    assert front.x.shape[0] >= 1 and not front.polished
