"""``jerkplan solve`` end to end: files, determinism, exit codes, Ctrl-C."""

from __future__ import annotations

import json
import signal
from pathlib import Path

import pytest

from tests.support.solve_runs import KINEMATIC, run_solve, start_solve, wait_for_cpu

pytestmark = pytest.mark.slow  # each test runs jerkplan solve as a subprocess


@pytest.fixture()
def kinematic(tmp_path: Path) -> Path:
    path = tmp_path / "kinematic.yaml"
    path.write_text(KINEMATIC)
    return path


def test_solve_writes_a_feasible_result_no_worse_than_its_bound(
    kinematic: Path, tmp_path: Path
) -> None:
    out = tmp_path / "result.csv"
    process = run_solve(kinematic, out)
    assert process.returncode == 0, process.stderr
    summary = json.loads(out.with_suffix(".json").read_text())
    assert summary["status"] == "feasible"
    assert summary["ga"]["seed"] == 1
    assert summary["ga"]["population"] == 20
    assert len(summary["ga"]["history"]["best"]) == summary["ga"]["generations_run"]
    bound = summary["lower_bound"]
    value = summary["objective"]["value"]
    assert bound is not None and value >= bound * (1 - 1e-9)
    assert summary["gap"] == pytest.approx((value - bound) / bound)
    assert value <= summary["baseline"]["objective"]
    # no dynamic limit binds: the LP optimum is feasible, so the result is certified optimal.
    assert summary["certified"] is True
    assert value == pytest.approx(bound, rel=1e-9)


def test_same_seed_same_bytes_other_seed_other_search(kinematic: Path, tmp_path: Path) -> None:
    first, second, other = (tmp_path / f"{name}.csv" for name in ("a", "b", "c"))
    for out, seed in ((first, "5"), (second, "5"), (other, "6")):
        process = run_solve(kinematic, out, "--seed", seed, "--no-polish", "--force-search")
        assert process.returncode in (0, 3), process.stderr
    assert first.read_bytes() == second.read_bytes()
    history = [json.loads(p.with_suffix(".json").read_text())["ga"] for p in (first, other)]
    assert history[0]["seed"] == 5 and history[1]["seed"] == 6
    assert history[0]["history"]["mean"] != history[1]["history"]["mean"]


def test_overrides_reach_the_result(kinematic: Path, tmp_path: Path) -> None:
    out = tmp_path / "r.csv"
    process = run_solve(
        kinematic, out, "--population", "12", "--generations", "7", "--no-polish", "--force-search"
    )
    assert process.returncode in (0, 3), process.stderr
    ga = json.loads(out.with_suffix(".json").read_text())["ga"]
    assert (ga["population"], ga["generations"], ga["generations_run"]) == (12, 7, 7)
    assert ga["evaluations"] == 12 * 7


def test_kinematically_infeasible_problem_exits_3_naming_the_limit(tmp_path: Path) -> None:
    problem = tmp_path / "slow.yaml"
    problem.write_text(KINEMATIC.replace("  v: 1.2", "  v: 0.1"))
    out = tmp_path / "slow.csv"
    process = run_solve(problem, out)
    assert process.returncode == 3, process.stderr
    assert "v" in process.stderr and "infeasible" in process.stderr
    assert "velocity limits" in process.stderr  # the family that makes it so, by name
    assert json.loads(out.with_suffix(".json").read_text())["bound"]["binding_family"] == "v"
    summary = json.loads(out.with_suffix(".json").read_text())
    assert summary["status"] == "infeasible"
    # the GA was not run for nothing, and the block still says why and with which seed
    assert summary["ga"]["generations_run"] == 0 and summary["ga"]["evaluations"] == 0
    assert summary["ga"]["stop_reason"] == "kinematically-infeasible"
    assert summary["ga"]["seed"] == 1


def test_ctrl_c_writes_the_best_so_far_marked_interrupted(kinematic: Path, tmp_path: Path) -> None:
    problem = tmp_path / "long.yaml"
    # no stall rule: the run must still be going when Ctrl-C comes
    long_run = "generations: 1000000\n  stall_generations: null"
    problem.write_text(KINEMATIC.replace("generations: 40", long_run))
    out = tmp_path / "long.csv"
    # its LP optimum is certified: without --force-search there is no GA to interrupt
    process = start_solve(problem, out, "--force-search")
    wait_for_cpu(process, 4.0)  # imports and bound take about 1.5 s of CPU, then the GA
    process.send_signal(signal.SIGINT)
    _, stderr = process.communicate(timeout=120)
    assert process.returncode == 130, stderr
    assert "Traceback" not in stderr
    summary = json.loads(out.with_suffix(".json").read_text())
    assert summary["status"] == "interrupted"
    assert summary["ga"]["stop_reason"] == "interrupted"
    assert 1 <= summary["ga"]["generations_run"] < 1000000
