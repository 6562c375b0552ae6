"""Honest outcomes: a run that fails is ``failed`` with its reason, whatever the error; the
sweep exits 1 if any run failed, else 3 if any was infeasible, else 0; what validation can
catch is exit 2 before any run; a full disk fails the run it hit, not the sweep."""

from __future__ import annotations

from pathlib import Path

import pytest

from jerkplan.batch.sweep import exit_code_of
from jerkplan.errors import InputError
from tests.support.batch_files import runs_table, write_sweep
from tests.support.hostile_helpers import invoke, snapshot

THREE_RUNS = "grid:\n  ga.seed: 1..3\n"


def _rows(*statuses: str) -> list[dict[str, str]]:
    codes = {"feasible": "0", "infeasible": "3", "failed": "2", "pending": ""}
    return [{"status": s, "exit_code": codes[s]} for s in statuses]


@pytest.mark.parametrize(
    ("statuses", "code"),
    [
        (("feasible", "feasible"), 0),
        (("feasible", "infeasible"), 3),
        (("feasible", "failed"), 1),  # a failure with exit code 2 (a missing file) is still 1
        (("infeasible", "failed"), 1),
        (("feasible", "pending"), 3),
    ],
)
def test_the_exit_code_puts_failed_before_infeasible(statuses: tuple[str, ...], code: int) -> None:
    assert exit_code_of(_rows(*statuses), interrupted=False) == code
    assert exit_code_of(_rows(*statuses), interrupted=True) == 130


def test_a_run_that_fails_with_an_error_of_input_is_failed_and_exit_1(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Before, a run failing with a JerkplanError of exit code 2 was counted as infeasible
    (exit 3, "met no trajectory within every limit")."""
    import jerkplan.api

    real = jerkplan.api.solve

    def failing(problem, **options):  # type: ignore[no-untyped-def]
        if problem.ga.seed == 2:
            raise InputError("cannot read this file: no such file", file="gone.yaml")
        return real(problem, **options)

    monkeypatch.setattr(jerkplan.api, "solve", failing)
    sweep = write_sweep(tmp_path, THREE_RUNS)
    outcome = invoke(["sweep", sweep, "-o", tmp_path / "out", "--workers", "1"])
    assert outcome.code == 1, outcome
    assert "seed=2" in outcome.stderr and "gone.yaml" in outcome.stderr
    assert len(outcome.stderr.strip().splitlines()) == 1
    rows = runs_table(tmp_path / "out")
    assert [r["status"] for r in rows] == ["feasible", "failed", "feasible"]
    assert "gone.yaml" in rows[1]["error"] and not rows[1]["result_csv"]


def test_a_missing_knots_file_is_exit_2_before_any_run(tmp_path: Path) -> None:
    sweep = write_sweep(tmp_path, THREE_RUNS + "solve: {knots: missing-knots.yaml}\n")
    before = snapshot(tmp_path)
    outcome = invoke(["sweep", sweep, "-o", tmp_path / "out", "--workers", "1"])
    assert outcome.code == 2, outcome
    assert "missing-knots.yaml" in outcome.stderr and "run seed=1" in outcome.stderr
    assert snapshot(tmp_path) == before


def test_a_full_disk_fails_the_run_it_hit_and_the_others_complete(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import jerkplan.batch.sweep as sweep_module

    real = sweep_module.write_files_atomically

    def full_for_seed_2(contents):  # type: ignore[no-untyped-def]
        if any(path.parent.name == "seed=2" and path.name == "result.csv" for path, _ in contents):
            raise InputError("cannot write this file: No space left on device", file="result.csv")
        return real(contents)

    monkeypatch.setattr(sweep_module, "write_files_atomically", full_for_seed_2)
    sweep = write_sweep(tmp_path, THREE_RUNS)
    outcome = invoke(["sweep", sweep, "-o", tmp_path / "out", "--workers", "1"])
    assert outcome.code == 1, outcome
    rows = runs_table(tmp_path / "out")
    assert [r["status"] for r in rows] == ["feasible", "failed", "feasible"]
    assert "No space left on device" in rows[1]["error"]
    assert not (tmp_path / "out" / "seed=2" / "result.csv").exists()
    assert (tmp_path / "out" / "seed=2" / "run.json").exists()  # the failure is recorded
    resumed = invoke(["sweep", sweep, "-o", tmp_path / "out", "--workers", "1", "--resume"])
    monkeypatch.undo()
    assert resumed.code == 1  # still full for seed=2
    again = invoke(["sweep", sweep, "-o", tmp_path / "out", "--workers", "1", "--resume"])
    assert again.code == 0 and "2 already done" in again.stdout, again
    assert [r["status"] for r in runs_table(tmp_path / "out")] == ["feasible"] * 3


def test_a_manifest_that_cannot_be_written_is_exit_1_in_one_line(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import jerkplan.batch.sweep as sweep_module

    calls = []

    def full_after_the_first(folder, *args):  # type: ignore[no-untyped-def]
        calls.append(folder)
        if len(calls) > 1:
            raise InputError("cannot write this file: No space left on device", file="runs.csv")

    monkeypatch.setattr(sweep_module, "write_manifest", full_after_the_first)
    sweep = write_sweep(tmp_path, THREE_RUNS)
    outcome = invoke(["sweep", sweep, "-o", tmp_path / "out", "--workers", "1"])
    assert outcome.code == 1, outcome
    lines = outcome.stderr.strip().splitlines()
    assert len(lines) == 1 and "No space left" in lines[0] and "--resume" in lines[0]
    assert "Traceback" not in outcome.stderr
