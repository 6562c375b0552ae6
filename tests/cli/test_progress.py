"""Progress off a terminal: a line on stderr at least every LOG_EVERY_S, to the rules' end."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from typer.testing import CliRunner

from jerkplan.cli import console
from jerkplan.cli.app import app
from tests.support.problem_files import ROOT


@pytest.mark.slow
@pytest.mark.parametrize(
    ("config", "total"),
    [
        # the demo with --max-evaluations 2500: 100 + 24 generations of 100
        ("configs/planar2dof.yaml", 25),
        # a front (population 100, 100 offspring), the same cap
        ("configs/planar2dof-tradeoff.yaml", 25),
    ],
)
def test_a_run_in_a_log_prints_its_progress_against_the_rules_total(
    config: str, total: int, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(console, "LOG_EVERY_S", 0.0)  # every generation, for the test
    args = ["solve", str(ROOT / config), "-o", str(tmp_path / "r.csv"), "--force-search"]
    result = CliRunner().invoke(app, [*args, "--max-evaluations", "2500", "--seed", "2"])
    assert result.exit_code in (0, 3), result.output
    lines = [line for line in result.stderr.splitlines() if line.startswith("generation ")]
    assert lines, result.stderr
    counts = [re.match(r"generation (\d+)/(\d+) ", line) for line in lines]
    assert all(m is not None and int(m[2]) == total for m in counts), lines[:3]
    assert max(int(m[1]) for m in counts if m is not None) <= total
    quiet = CliRunner().invoke(app, [*args, "--quiet", "--max-evaluations", "300"])
    assert "generation " not in quiet.stderr
