"""`bound --branch` and `solve --prove`: what they print and write, on a D = 4 task.

The task (one inter-knot, torque limit binding) is the one of tests/bound/test_branch.py;
the numbers checked are the proof's own invariants (bound below the incumbent, gap within
the tolerance) and the result file read back through its schema.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from jerkplan.bound.branch import relaxed_limits
from jerkplan.bound.proof import branchable, prove
from jerkplan.cli.app import app
from jerkplan.output.result_schema import ResultFile
from jerkplan.problem.loader import load_problem
from tests.bound.test_branch import TASK
from tests.support.problem_files import ROOT


@pytest.fixture
def task(tmp_path: Path) -> Path:
    path = tmp_path / "d4.yaml"
    path.write_text(TASK)
    return path


@pytest.mark.slow
def test_solve_prove_writes_the_proof_into_result_json(
    task: Path, tmp_path: Path, runner: CliRunner
) -> None:
    out = runner.invoke(
        app, ["solve", str(task), "-o", str(tmp_path / "r.csv"), "--no-plots", "--no-prove"]
    )
    assert out.exit_code == 0, out.output
    plain = json.loads((tmp_path / "r.json").read_text())
    assert "proof" not in plain and "proof_skipped" not in plain  # --no-prove: no tree
    out = runner.invoke(
        app, ["solve", str(task), "-o", str(tmp_path / "p.csv"), "--no-plots", "--prove"]
    )
    assert out.exit_code == 0, out.output
    assert "proven bound" in out.stdout and "(proven to 0.1 %)" in out.stdout
    result = ResultFile.model_validate_json((tmp_path / "p.json").read_text())
    assert result.proof is not None
    proof = result.proof
    assert proof.proven and proof.gap <= proof.tolerance == 1e-3
    assert proof.incumbent == result.objective.value
    assert proof.bound <= result.objective.value
    assert result.lower_bound is not None and proof.bound > result.lower_bound
    assert proof.relaxed == []
    # the tree stops the search early, at the same answer (to the polish's round-off)
    again = json.loads((tmp_path / "p.json").read_text())
    assert again["stop_reason"] == "proven-gap" and plain["stop_reason"] == "stall"
    assert again["certified"] is plain["certified"] is False
    assert again["objective"]["value"] == pytest.approx(plain["objective"]["value"], rel=1e-9)


def test_bound_branch_against_given_knots(task: Path, tmp_path: Path, runner: CliRunner) -> None:
    """With --knots of a feasible point (2.638, 2.3 % above the optimum), a three-node tree:
    not proven, honest about it."""
    knots = tmp_path / "k.yaml"
    knots.write_text("q: [[1.9708, 1.7829]]\nv: [[1.19, 1.04]]\n")
    out = runner.invoke(
        app, ["bound", str(task), "--branch", "--knots", str(knots), "--nodes", "3", "--json"]
    )
    assert out.exit_code == 0, out.output
    document = json.loads(out.stdout)
    proof = document["proof"]
    assert proof["nodes"] == 3 and proof["proven"] is False
    assert document["lower_bound"] - 1e-9 <= proof["bound"] <= proof["incumbent"]
    assert abs(proof["incumbent"] - 2.638093323792714) <= 1e-9


def test_bound_branch_refuses_an_infeasible_incumbent(
    task: Path, tmp_path: Path, runner: CliRunner
) -> None:
    """Knots that break the torque limit (2.550, below the optimum) are no incumbent."""
    knots = tmp_path / "k.yaml"
    knots.write_text("q: [[1.9708, 1.7829]]\nv: [[1.2, 1.06]]\n")
    out = runner.invoke(app, ["bound", str(task), "--branch", "--knots", str(knots)])
    assert out.exit_code == 3, out.output
    assert "the incumbent breaks a limit" in out.output


def test_prove_on_a_front_is_refused(tmp_path: Path, runner: CliRunner) -> None:
    front = ROOT / "configs" / "planar2dof-tradeoff.yaml"
    out = runner.invoke(app, ["solve", str(front), "-o", str(tmp_path / "r.csv"), "--prove"])
    assert out.exit_code == 2, out.output
    assert "--prove" in out.stderr and "Traceback" not in out.output
    assert not (tmp_path / "r.csv").exists()


def test_prove_on_the_time_objective_is_refused(tmp_path: Path, runner: CliRunner) -> None:
    shortest = ROOT / "configs" / "planar2dof-shortest.yaml"
    out = runner.invoke(app, ["solve", str(shortest), "-o", str(tmp_path / "r.csv"), "--prove"])
    assert out.exit_code == 2, out.output
    assert "--prove" in out.stderr and "time" in out.stderr and "Traceback" not in out.output
    assert not (tmp_path / "r.csv").exists()


def test_an_end_effector_goal_is_not_branched_and_its_relaxation_is_named() -> None:
    # the relaxed programme lets the final positions go anywhere in the box (a bound of 0 on
    # this task): splitting inter-knots cannot tighten that, so the proof is the LP's, with
    # the goal's limits named as relaxed
    problem = load_problem(ROOT / "configs" / "planar2dof-reach.yaml")
    assert not branchable(problem)
    proof = prove(problem, incumbent=8.0)
    assert proof.nodes == 0 and proof.bound <= 8.0
    assert {"end_effector_position", "end_effector_orientation"} <= set(proof.relaxed)
    joint_goal = load_problem(ROOT / "configs" / "planar2dof.yaml")
    assert branchable(joint_goal)
    assert not {"end_effector_position", "clearance"} & set(relaxed_limits(joint_goal))
