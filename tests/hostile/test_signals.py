"""Stop signals: SIGTERM like Ctrl-C; more signals during the write never lose the best so far."""

from __future__ import annotations

import json
import os
import signal
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
from typer.testing import CliRunner

from jerkplan.cli.app import app
from jerkplan.cli.signals import handle_interrupts
from jerkplan.output import results
from jerkplan.planning import solve as solve_module
from tests.support.hostile_helpers import invoke
from tests.support.problem_files import KNOTS
from tests.support.solve_runs import KINEMATIC, start_solve, wait_for_cpu

# no stall rule: the run must still be going when the signals come
LONG = KINEMATIC.replace("generations: 40", "generations: 1000000\n  stall_generations: null")


def test_only_the_first_signal_inside_raising_interrupts() -> None:
    with handle_interrupts() as interrupts:
        os.kill(os.getpid(), signal.SIGTERM)  # outside raising(): recorded only
        assert interrupts.first == "SIGTERM"
    with handle_interrupts() as interrupts:
        with pytest.raises(KeyboardInterrupt), interrupts.raising():
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(1.0)  # the handler runs here at the latest
        with interrupts.raising():
            os.kill(os.getpid(), signal.SIGINT)  # the second: recorded, not raised
            os.kill(os.getpid(), signal.SIGTERM)
        assert interrupts.received == ["SIGINT", "SIGINT", "SIGTERM"]
    assert signal.getsignal(signal.SIGTERM) == signal.SIG_DFL  # restored


def _signalling_write(monkeypatch: pytest.MonkeyPatch, *signals: signal.Signals) -> list[int]:
    """Make the result write send ``signals`` to this process half way, before the rename."""
    real = results.write_files_atomically
    calls: list[int] = []

    def write(contents: Any) -> None:
        calls.append(len(contents))
        for number in signals:
            os.kill(os.getpid(), number)
        real(contents)

    monkeypatch.setattr(results, "write_files_atomically", write)
    return calls


def test_signals_during_the_write_of_the_best_so_far_do_not_lose_it(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """First Ctrl-C in the GA (generation 3), then Ctrl-C and SIGTERM while writing."""
    real_run_ga: Callable[..., Any] = solve_module.run_ga

    def run_ga(*args: Any, on_generation: Any = None, **kwargs: Any) -> Any:
        def stop_at_3(stats: Any) -> None:
            if stats.generation == 3:
                os.kill(os.getpid(), signal.SIGINT)

        return real_run_ga(*args, on_generation=stop_at_3, **kwargs)

    monkeypatch.setattr(solve_module, "run_ga", run_ga)
    calls = _signalling_write(monkeypatch, signal.SIGINT, signal.SIGTERM)
    problem = tmp_path / "long.yaml"
    problem.write_text(LONG)
    out = tmp_path / "long.csv"
    result = CliRunner().invoke(
        app, ["solve", str(problem), "-o", str(out), "--quiet", "--force-search"]
    )
    assert result.exit_code == 130, result.output
    assert calls == [2]
    summary = json.loads(out.with_suffix(".json").read_text())
    assert summary["status"] == "interrupted"
    assert summary["ga"]["stop_reason"] == "interrupted"
    assert summary["ga"]["generations_run"] == 3
    assert len(out.read_text().splitlines()) > 10
    assert "best trajectory so far is kept in" in result.output
    assert sorted(p.name for p in tmp_path.iterdir()) == ["long.csv", "long.json", "long.yaml"]


def test_a_signal_during_a_finished_write_keeps_the_complete_result(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    _signalling_write(monkeypatch, signal.SIGTERM)
    problem = tmp_path / "p.yaml"
    problem.write_text(KINEMATIC)
    out = tmp_path / "e.csv"
    result = CliRunner().invoke(
        app, ["evaluate", str(problem), "--knots", str(KNOTS), "-o", str(out), "--quiet"]
    )
    assert result.exit_code == 130, result.output
    assert "stopped by SIGTERM after the work was done" in result.output
    assert json.loads(out.with_suffix(".json").read_text())["status"] in ("feasible", "infeasible")


def _stop(tmp_path: Path, *signals: signal.Signals, gap: float = 0.0) -> tuple[int, str, Path]:
    problem = tmp_path / "long.yaml"
    problem.write_text(LONG)
    out = tmp_path / "long.csv"
    process = start_solve(problem, out, "--force-search")
    wait_for_cpu(process, 4.0)  # imports and bound take about 1.5 s of CPU, then the GA
    for number in signals:
        process.send_signal(number)
        time.sleep(gap)
    _, stderr = process.communicate(timeout=120)
    return process.returncode, stderr, out


def _assert_best_so_far_kept(returncode: int, stderr: str, out: Path) -> None:
    assert returncode == 130, stderr
    assert "Traceback" not in stderr
    assert "kept in" in stderr and str(out) in stderr.replace("\n", "")
    summary = json.loads(out.with_suffix(".json").read_text())
    assert summary["status"] == "interrupted"
    assert summary["ga"]["stop_reason"] == "interrupted"
    assert summary["ga"]["generations_run"] >= 1
    assert [p.name for p in out.parent.iterdir() if p.name.startswith(".")] == []


@pytest.mark.slow
def test_sigterm_writes_the_best_so_far_marked_interrupted(tmp_path: Path) -> None:
    _assert_best_so_far_kept(*_stop(tmp_path, signal.SIGTERM))


@pytest.mark.slow
def test_a_burst_of_ctrl_c_writes_the_best_so_far_marked_interrupted(tmp_path: Path) -> None:
    """Ten Ctrl-C 30 ms apart: the later ones land while the best so far is judged and written."""
    _assert_best_so_far_kept(*_stop(tmp_path, *([signal.SIGINT] * 10), gap=0.03))


def test_a_command_without_a_best_so_far_stops_on_sigterm(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Through the entry point every command is armed: a stuck validate stops with 130."""
    from jerkplan import api

    def stuck(*_: Any) -> None:
        os.kill(os.getpid(), signal.SIGTERM)
        time.sleep(30.0)  # the handler raises here

    monkeypatch.setattr(api, "load_problem", stuck)
    problem = tmp_path / "p.yaml"
    problem.write_text(KINEMATIC)
    started = time.perf_counter()
    outcome = invoke(["validate", problem])
    assert outcome.code == 130, outcome
    assert "nothing written" in outcome.stderr
    assert time.perf_counter() - started < 20.0
