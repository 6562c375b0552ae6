"""The branch and bound run beside the search: the ``proven-gap`` stop, the rule that skips
it, and ``prove=False``.

Independent references: the paper task's optimum 2.509037387575974 (tests/planning/
test_optima.py: the polish's, every limit met at every instant), the kinematic LP bound (the
tree only adds cuts to it), and the run with the tree off (the tree never draws from the
GA's random stream, so the run with it is the run without it, cut short).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from jerkplan.bound.branch import BranchAndBound, Tree
from jerkplan.cli.app import app
from jerkplan.planning.proving import skip_reason
from jerkplan.planning.solve import SolveOptions, solve_problem
from jerkplan.problem.loader import load_problem
from jerkplan.problem.model import Problem
from jerkplan.problem.overrides import parse_overrides
from tests.support.planar_tasks import CONFIG

PAPER_OPTIMUM = 2.509037387575974
"""configs/planar2dof.yaml's optimum (tests/planning/test_optima.py)."""

WIDE = (
    "task.knots=4",
    "task.durations=[1.2, 1.2, 1.2, 1.2, 1.2]",
    "ga.population=10",
    "ga.generations=12",
)
"""The paper's robot with four inter-knots: D = 16 knot parameters, above the tree's 12."""


@pytest.fixture(scope="module")
def paper() -> Problem:
    return load_problem(CONFIG)


@pytest.mark.slow
def test_the_paper_task_stops_at_a_proven_gap(paper: Problem) -> None:
    outcome = solve_problem(paper, SolveOptions())
    assert outcome.stop_reason == "proven-gap" and not outcome.certified
    proof = outcome.proof
    assert proof is not None and outcome.proof_skipped is None
    objective = outcome.trace[-1].objective
    # the answer is the known optimum (to the polish's round-off)
    assert objective == pytest.approx(PAPER_OPTIMUM, rel=1e-9)
    assert proof.proven and proof.gap <= proof.tolerance == 1e-3
    assert proof.incumbent == objective
    # a lower bound: below the answer and the known optimum, above the kinematic bound (the
    # torque limit binds: the LP's 2.448652 is 2.4 % below)
    assert proof.bound <= objective and proof.bound <= PAPER_OPTIMUM
    assert outcome.bound.value is not None and proof.bound > outcome.bound.value * 1.02
    assert proof.relaxed == ("base_force", "base_moment")
    # the GA stopped at a resumption of the tree, far before the stall window (60)
    assert outcome.ga is not None and outcome.ga.generations_run < 60


@pytest.mark.slow
def test_without_the_tree_the_same_search_runs_to_its_stall(paper: Problem) -> None:
    proven = solve_problem(paper, SolveOptions())
    plain = solve_problem(paper, SolveOptions(prove=False))
    assert plain.stop_reason == "stall" and plain.proof is None and plain.proof_skipped is None
    assert proven.ga is not None and plain.ga is not None
    cut = proven.ga.generations_run
    assert cut < plain.ga.generations_run
    # the tree draws nothing from the GA's stream: the proven run is the plain one, cut short
    first = [h.best_objective for h in proven.ga.history]
    second = [h.best_objective for h in plain.ga.history][:cut]
    assert first == second
    assert proven.trace[-1].objective <= plain.trace[-1].objective * (1 + 1e-12)


def test_a_problem_above_the_rule_runs_no_tree_and_says_why() -> None:
    wide = load_problem(CONFIG, parse_overrides(WIDE))
    assert wide.spline.dimension == 16
    reason = skip_reason(wide)
    assert reason is not None and "D = 16" in reason
    with_rule = solve_problem(wide, SolveOptions())
    without = solve_problem(wide, SolveOptions(prove=False))
    assert with_rule.proof is None and with_rule.proof_skipped == reason
    # the same search, to the byte
    assert with_rule.stop_reason == without.stop_reason
    assert with_rule.evaluations == without.evaluations
    assert np.array_equal(with_rule.x, without.x)


def test_the_rule(paper: Problem) -> None:
    assert skip_reason(paper) is None
    reach = load_problem(CONFIG.parent / "planar2dof-reach.yaml")
    assert "Cartesian" in str(skip_reason(reach))
    front = load_problem(CONFIG.parent / "planar2dof-tradeoff.yaml")
    assert "front" in str(skip_reason(front))
    effort = load_problem(CONFIG, parse_overrides(("objective=effort",)))
    assert "effort" in str(skip_reason(effort))


def test_a_resumed_tree_is_the_tree_run_at_once(paper: Problem) -> None:
    """Three resumptions of 4 nodes give the bytes of one run of 12; a lower incumbent given
    later keeps the bound below it."""
    once = BranchAndBound(paper).run(PAPER_OPTIMUM * 1.001, max_nodes=12)
    tree = Tree(BranchAndBound(paper))
    for until in (4, 8, 12):
        tree.expand(PAPER_OPTIMUM * 1.001, until)
    assert tree.proof() == once
    tree.expand(PAPER_OPTIMUM, 16)
    proof = tree.proof()
    assert proof.incumbent == PAPER_OPTIMUM and proof.bound <= PAPER_OPTIMUM
    assert proof.bound >= once.bound  # parked nodes reopened, never a weaker bound
    assert proof.nodes > once.nodes


def test_solve_writes_why_it_ran_no_tree(tmp_path: Path, runner: CliRunner) -> None:
    sets = [part for item in WIDE for part in ("--set", item)]
    out = runner.invoke(
        app, ["solve", str(CONFIG), *sets, "-o", str(tmp_path / "r.csv"), "--no-plots", "-q"]
    )
    assert out.exit_code == 0, out.output
    result = json.loads((tmp_path / "r.json").read_text())
    assert "proof" not in result and "D = 16" in result["proof_skipped"]
    plain_args = ["solve", str(CONFIG), *sets, "-o", str(tmp_path / "n.csv"), "--no-plots"]
    out = runner.invoke(app, [*plain_args, "-q", "--no-prove"])
    assert out.exit_code == 0, out.output
    plain = json.loads((tmp_path / "n.json").read_text())
    assert "proof_skipped" not in plain
    for key in ("objective", "knots", "stop_reason", "evaluations"):
        assert plain[key] == result[key], key
