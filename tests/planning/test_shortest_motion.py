"""``objective: time``: the shortest motion, its two-sided certificate, time scaling, free
splits against a brute-force grid, and the jerk-time front."""

from __future__ import annotations

import csv
import dataclasses
import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from scipy.optimize import linprog
from typer.testing import CliRunner

from jerkplan.bound.diagnosis import diagnose as kinematic_diagnosis
from jerkplan.bound.program import ConvexProgram
from jerkplan.bound.shortest import RELATIVE_TOLERANCE, shortest_duration
from jerkplan.cli.app import app
from jerkplan.output.diagnosis_parts import diagnosis_info
from jerkplan.output.time_parts import time_info
from jerkplan.planning.durations import at_durations, scale_knots
from jerkplan.planning.report import build_report
from jerkplan.planning.shortest_motion import OuterBudget
from jerkplan.planning.solve import SolveOptions
from jerkplan.planning.split_search import free_split as search_free_split
from jerkplan.planning.time_objective import shortest as shortest_search
from jerkplan.planning.timed import ShortestMotion, TimeSearch
from jerkplan.problem.free_durations import FreeDurations
from jerkplan.problem.loader import load_problem
from jerkplan.problem.model import FloatArray, Problem
from tests.support.problem_files import PAPER_LIMITS, paper_task

KINEMATIC = "  v: 1.2\n  a: 1.0\n  tau: none\n"
GA = "  population: 10\n  generations: 3\n"


def _problem(
    tmp_path: Path,
    limits: str = KINEMATIC,
    durations: str = "{total: {min: 2, max: 8}, split: even}",
    objective: str = "time",
    knots: int = 2,
) -> Problem:
    text = paper_task(limits, GA).replace("durations: [2, 2, 2]", f"durations: {durations}")
    text = text.replace("knots: 2", f"knots: {knots}")
    path = tmp_path / "time.yaml"
    path.write_text(text + f"objective: {objective}\n")
    return load_problem(path)


def shortest(problem: Problem, options: SolveOptions) -> tuple[ShortestMotion, dict[str, Any]]:
    """The shortest motion and its ``time`` block as result.json writes it."""
    found, _, search = shortest_search(problem, options)
    assert problem.free_durations is not None
    block = time_info(TimeSearch(found.problem, found, problem.free_durations.split, search))
    return found, block.model_dump(mode="json", exclude_unset=True)


def free_split(
    problem: Problem, free: FreeDurations, options: SolveOptions | OuterBudget
) -> tuple[ShortestMotion, dict[str, Any]]:
    """The shortest motion over free splits and its ``time.split_search`` record."""
    found, _, record = search_free_split(problem, free, options)
    return found, dataclasses.asdict(record)


def diagnose(problem: Problem) -> dict[str, Any]:
    """The kinematic ``diagnosis`` of ``problem`` as result.json writes it."""
    return diagnosis_info(kinematic_diagnosis(problem)).model_dump(mode="json", exclude_unset=True)


def _farkas(A: FloatArray, b: FloatArray, lower: FloatArray, upper: FloatArray) -> FloatArray:
    """A ray y >= 0, sum 1, maximising min over the box of (A^T y) x - b^T y: positive iff
    {A x <= b, lower <= x <= upper} is empty (Farkas' lemma, box form)."""
    R, D = A.shape
    # variables (y (R), p (D), q (D)); A^T y = p - q; maximise l p - u q - b y
    c = np.concatenate([b, -lower, upper])
    A_eq = np.vstack(
        [np.hstack([A.T, -np.eye(D), np.eye(D)]), np.concatenate([np.ones(R), np.zeros(2 * D)])]
    )
    b_eq = np.concatenate([np.zeros(D), [1.0]])
    result = linprog(c, A_eq=A_eq, b_eq=b_eq, bounds=(0, None), method="highs")
    assert result.status == 0, result.message
    return np.asarray(result.x[:R])


def test_the_shortest_kinematic_motion_is_certified_both_ways(tmp_path: Path) -> None:
    problem = _problem(tmp_path)
    found, block = shortest(problem, SolveOptions())
    assert found.upper is not None and found.lower_certified and block["bracketed"]
    # the bracket is the bisection's: within 1e-3 of the upper end
    assert 0 < found.upper - found.lower <= RELATIVE_TOLERANCE * found.upper
    # upper: the written motion meets every limit, judged by the report's own rule
    np.testing.assert_allclose(found.problem.spline.durations.sum(), found.upper, rtol=1e-14)
    assert build_report(found.problem, found.x).feasible
    # lower: no knots meet the grid's limit rows there; a Farkas ray, checked with numpy
    program = ConvexProgram(at_durations(problem, found.lower * found.fractions))
    A, b = program.limit_A, program.limit_b
    y = _farkas(A, b, program.lower, program.upper)
    g = A.T @ y
    certificate = np.minimum(g * program.lower, g * program.upper).sum() - y @ b
    # round-off of these sums is below 1e-12 of their terms' size
    noise = 1e-12 * (np.abs(g) @ np.maximum(np.abs(program.lower), np.abs(program.upper)))
    assert np.all(y >= 0.0) and certificate > noise + 1e-12 * (np.abs(y) @ np.abs(b))
    # and the same ray says nothing at the upper end, where the system has a point
    at_upper = ConvexProgram(at_durations(problem, found.upper * found.fractions))
    assert np.all(at_upper.limit_A @ found.x <= at_upper.limit_b + 1e-9)


def test_uniform_time_scaling_divides_torque_by_s_squared(tmp_path: Path) -> None:
    """Zero gravity: M(q) qdd + C(q, qd) qd scales as 1/s^2 along the same path (Pinocchio's
    dynamics against the scaling law the outer search relies on)."""
    problem = _problem(tmp_path, "  tau: 100.0\n", "[2, 2, 2]", "segment-peak-sum")
    rng = np.random.default_rng(4)
    x = rng.uniform(problem.search_lower, problem.search_upper) * 0.3
    peaks = []
    for s in (1.0, 1.7, 0.6):
        scaled = at_durations(problem, s * problem.spline.durations)
        report = build_report(scaled, scale_knots(problem, x, s))
        (tau,) = [limit for limit in report.limits if limit.kind == "tau"]
        peaks.append((100.0 - tau.worst_margin) * s**2)
    # the peak is located on the exact dynamics to about 1e-9 of its value
    np.testing.assert_allclose(peaks, peaks[0], rtol=1e-7)


def test_with_dynamic_limits_the_upper_bound_is_judged_and_the_lower_is_kinematic(
    tmp_path: Path, runner: CliRunner
) -> None:
    problem = _problem(tmp_path, PAPER_LIMITS)
    found, block = shortest(problem, SolveOptions())
    kinematic = shortest_duration(at_durations(problem, 8.0 * found.fractions))
    assert found.upper is not None and found.lower == kinematic.lower
    assert found.upper >= kinematic.upper  # the dynamic limits only add to the kinematic
    assert build_report(found.problem, found.x).feasible
    assert block["lower_bound"]["certified"] and block["upper_bound"]["value"] == found.upper
    # every total a step found feasible is at least the answer; none below the LP's lower
    assert all(s["total"] >= found.upper for s in block["steps"] if s["feasible"])
    assert all(s["total"] >= found.lower for s in block["steps"])
    # the command writes the same, objective time, and exits 0 (feasible)
    out = tmp_path / "out.csv"
    result = runner.invoke(app, ["solve", str(problem.path), "-o", str(out), "--no-plots"])
    assert result.exit_code == 0, result.output
    written = json.loads(out.with_suffix(".json").read_text())
    assert written["objective"] == {"kind": "time", "value": found.upper}
    assert written["lower_bound"] == found.lower and written["time"]["total"] == found.upper
    assert written["config"]["task"]["durations"] == (found.upper * found.fractions).tolist()


@pytest.mark.slow
def test_a_free_split_is_at_least_as_short_as_a_brute_force_grid(tmp_path: Path) -> None:
    """One knot, two segments: the split is one number; a grid of 41 splits is the reference."""
    durations = "{total: {min: 2, max: 8}, split: free, min_segment: 0.2}"
    problem = _problem(tmp_path, durations=durations, knots=1)
    free = problem.free_durations
    assert free is not None
    found, record = free_split(problem, free, SolveOptions())
    assert record["floor"] == pytest.approx(0.1)  # min_segment / the smallest total
    grid = np.linspace(0.1, 0.9, 41)  # every split allowed, steps of 0.02
    uppers = [
        shortest_duration(at_durations(problem, 8.0 * np.array([f, 1 - f]))).upper for f in grid
    ]
    best = min(u for u in uppers if u is not None)
    assert found.upper is not None
    # both are bisected to 1e-3 (relative): the search may not be longer than the grid's best
    assert found.upper <= best * (1 + 2 * RELATIVE_TOLERANCE), (found.upper, best, record)
    assert record["best_score"] <= record["even_score"]
    assert np.all(found.fractions * found.upper >= free.min_segment - 1e-12)


def test_the_jerk_time_front_runs_from_the_shortest_motion_to_the_largest_total(
    tmp_path: Path, runner: CliRunner
) -> None:
    durations = "{total: {min: 2, max: 8}, split: even, points: 6}"
    problem = _problem(tmp_path, durations=durations, objective="[segment-peak-sum, time]")
    out = tmp_path / "front.csv"
    result = runner.invoke(app, ["solve", str(problem.path), "-o", str(out), "--no-plots"])
    assert result.exit_code == 0, result.output
    rows = list(csv.DictReader((tmp_path / "front-front.csv").open()))
    written = json.loads(out.with_suffix(".json").read_text())
    shortest_total = written["time"]["total"]
    totals = np.array([float(r["time"]) for r in rows])
    jerks = np.array([float(r["segment-peak-sum"]) for r in rows])
    assert len(rows) == 6 and written["front"]["objectives"] == ["segment-peak-sum", "time"]
    np.testing.assert_allclose(totals.min(), shortest_total, rtol=1e-15)
    np.testing.assert_allclose(totals.max(), 8.0, rtol=1e-15)
    order = np.argsort(totals)
    # non-dominated: the longer, the smoother; and never rougher than the shorter point's
    # motion time-scaled (jerk x (T_short / T)^3), which warm-starts each solve
    assert np.all(np.diff(jerks[order]) < 0)
    scaled = jerks[order][:-1] * (totals[order][:-1] / totals[order][1:]) ** 3
    assert np.all(jerks[order][1:] <= scaled * (1 + 1e-9))
    # every point meets every limit at its own durations
    names = [k for k in rows[0] if k[0] in "qv" and k[1].isdigit()]
    for row, total in zip(rows, totals, strict=True):
        x = np.array([float(row[k]) for k in names])
        assert build_report(at_durations(problem, total * np.full(3, 1 / 3)), x).feasible


def _kinematic(tmp_path: Path, v: float, a: float) -> Problem:
    """The paper's task at 6 s, v and a limits only, knot velocities free in +-5 rad/s."""
    limits = f"  v: {v}\n  a: {a}\n  tau: none\n"
    text = paper_task(limits, GA) + "search:\n  v: {lower: -5, upper: 5}\n"
    path = tmp_path / "diagnose.yaml"
    path.write_text(text)
    return load_problem(path)


def test_the_diagnosis_names_what_cannot_be_met_alone_as_hand_bounds_say(tmp_path: Path) -> None:
    travel = 4 * np.pi / 3 - np.pi / 18  # joint 1, rad, in 6 s from rest to rest
    # a mean speed of travel / 6 = 0.669 rad/s needs |v| >= 0.669 somewhere
    assert "v" in diagnose(_kinematic(tmp_path, 0.6, 5.0))["cannot_be_met_alone"]
    # rest to rest over `travel` in T needs |a| >= 4 travel / T^2 = 0.446 rad/s^2 (bang-bang)
    assert 4 * travel / 36 > 0.4
    assert diagnose(_kinematic(tmp_path, 5.0, 0.4))["cannot_be_met_alone"] == ["a"]


def test_a_combination_that_cannot_be_met_comes_with_the_total_that_meets_it(
    tmp_path: Path, runner: CliRunner
) -> None:
    from jerkplan.bound.lp import kinematic_bound

    problem = _kinematic(tmp_path, 1.0, 0.7)
    found = diagnose(problem)
    assert found["cannot_be_met_alone"] == [] and found["cannot_be_met_together"] == [["v", "a"]]
    shortest = found["shortest_kinematic_duration"]
    assert shortest["infeasible_total"] >= 6.0 and shortest["certified"]
    # at the reported total the kinematic programme has an optimum: a second method agrees
    longer = at_durations(problem, shortest["feasible_total"] * np.full(3, 1 / 3))
    assert kinematic_bound(longer).status == "optimal"
    out = tmp_path / "out.csv"
    result = runner.invoke(app, ["solve", str(problem.path), "-o", str(out), "--no-plots"])
    assert result.exit_code == 3, result.output
    assert "cannot be met together (LP), each alone can: v + a" in result.output
    assert json.loads(out.with_suffix(".json").read_text())["diagnosis"] == found


def test_the_budget_is_the_whole_outer_search_s_and_scaling_answers_without_it(
    tmp_path: Path,
) -> None:
    problem = _problem(tmp_path, PAPER_LIMITS)
    found, block = shortest(problem, SolveOptions(max_evaluations=150))
    # each inner solve gets what is left; one that starts with nothing left still judges
    # its warm start and the LP optimum (a few evaluations each)
    assert block["evaluations"] <= 150 + 5 * block["solves"], block
    # the LP path time-scaled is a judged-feasible motion found without any solve
    assert found.upper is not None and build_report(found.problem, found.x).feasible
    assert any(step["how"] == "scaled" for step in block["steps"])


def test_an_answer_broken_by_a_dynamic_limit_is_slowed_until_it_meets_every_limit(
    tmp_path: Path, runner: CliRunner
) -> None:
    """The issue's case: torque limited to 0.05 N m. The limits are "not met within budget",
    and the written motion slowed by the reported factor meets them (the report's rule)."""
    limits = PAPER_LIMITS.replace("tau: 3.0", "tau: 0.05")
    problem = _problem(tmp_path, limits, "[2, 2, 2]", "segment-peak-sum")
    out = tmp_path / "slow.csv"
    result = runner.invoke(app, ["solve", str(problem.path), "-o", str(out), "--no-plots"])
    assert result.exit_code == 3, result.output
    assert "no proof that they cannot be" in result.output
    written = json.loads(out.with_suffix(".json").read_text())
    diagnosis = written["diagnosis"]
    assert "tau" in diagnosis["not_met_within_budget"]
    assert {e["kind"] for e in written["infeasible_limits"]} == set(
        diagnosis["not_met_within_budget"]
    )
    scaling = diagnosis["time_scaling"]
    x = np.concatenate([np.ravel(written["knots"]["q"]), np.ravel(written["knots"]["v"])])
    for s, feasible in ((scaling["scale"], True), (scaling["infeasible_scale"], False)):
        slowed = at_durations(problem, s * problem.spline.durations)
        assert build_report(slowed, scale_knots(problem, x, s)).feasible is feasible
    np.testing.assert_allclose(scaling["total"], 6.0 * scaling["scale"], rtol=1e-15)
