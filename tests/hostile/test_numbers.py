"""Numbers checked where they enter (file, knots file, override, option) and the memory budget."""

from __future__ import annotations

from pathlib import Path

import pytest

from tests.support.hostile_helpers import assert_contract, invoke, snapshot
from tests.support.problem_files import KNOTS, paper_task

GOOD = paper_task("  v: 1.2\n  tau: 1000.0\n")

# (name, text replaced, replacement, the field the message must name, a phrase it contains)
FILE_CASES: list[tuple[str, str, str, str, str]] = [
    (
        "denormal base force",  # found by a random property run: every violation was inf
        "  tau: 1000.0",
        "  tau: 1000.0\n  base_force: 5e-324",
        "limits.base_force",
        "greater than or equal to 0.000000001",
    ),
    ("denormal velocity limit", "  v: 1.2", "  v: 5e-324", "limits.v", "at least 1e-09"),
    (
        "negative seed",
        "  population: 10",
        "  seed: -1\n  population: 10",
        "ga.seed",
        "greater than or equal to 0",
    ),
    (
        "huge seed",
        "  population: 10",
        "  seed: 9223372036854775808\n  population: 10",
        "ga.seed",
        "2^63",
    ),
    ("NaN target", "  population: 10", "  target: .nan\n  population: 10", "ga.target", "finite"),
    (
        "infinite penalty",
        "  population: 10",
        "  penalty_weight: .inf\n  population: 10",
        "ga.penalty_weight",
        "finite",
    ),
    ("400-digit limit", "  v: 1.2", "  v: " + "9" * 400, "", "400 digits"),
    ("1e300 limit", "  v: 1.2", "  v: 1e300", "limits.v", "magnitude"),
    ("1e300 as an expression", "  v: 1.2", '  v: "10**300"', "limits.v", "magnitude"),
    (
        "tiny duration",
        "durations: [2, 2, 2]",
        "durations: [1e-300, 2, 2]",
        "task.durations[0]",
        "outside the range",
    ),
    ("huge duration", "durations: [2, 2, 2]", "durations: 1e300", "task.durations", "magnitude"),
    (
        "long duration",
        "durations: [2, 2, 2]",
        "durations: 1e9",
        "task.durations",
        "outside the range",
    ),
    ("NaN start", '["pi/18", "pi/25"]', "[.nan, 0.1]", "task.start.q[0]", "finite"),
    (
        "population over the maximum",
        "population: 10",
        "population: 2000000",
        "ga.population",
        "1000000",
    ),
    ("fractional knots", "knots: 2", "knots: 2.5", "task.knots", "integer"),
]


def _write(folder: Path, text: str) -> Path:
    path = folder / "p.yaml"
    path.write_text(text)
    return path


@pytest.mark.parametrize(
    ("name", "old", "new", "field", "phrase"), FILE_CASES, ids=[c[0] for c in FILE_CASES]
)
def test_a_bad_number_in_the_file_is_exit_2_naming_its_field(
    tmp_path: Path, name: str, old: str, new: str, field: str, phrase: str
) -> None:
    assert old in GOOD
    problem = _write(tmp_path, GOOD.replace(old, new, 1))
    before = snapshot(tmp_path)
    outcome = invoke(["solve", problem, "-o", tmp_path / "r.csv", "--quiet"])
    assert outcome.code == 2, outcome
    assert_contract(outcome, before, tmp_path)
    assert field in outcome.stderr and phrase in outcome.stderr, outcome.stderr


# (name, extra arguments, a phrase the message must contain)
OPTION_CASES: list[tuple[str, list[str], str]] = [
    ("--seed -1", ["--seed", "-1"], "--seed"),
    ("--seed 2^64", ["--seed", str(2**64)], "--seed"),
    ("--seed 1e400", ["--seed", "1e400"], "--seed"),
    ("--population 2000000", ["--population", "2000000"], "--population"),
    ("--population 1", ["--population", "1"], "--population"),
    ("--generations 0", ["--generations", "0"], "--generations"),
    ("--population 100000 (memory)", ["--population", "100000"], "lower ga.population"),
    ("--max-memory 1MB", ["--max-memory", "1MB"], "over the budget of 1 MB"),
    ("--max-memory lots", ["--max-memory", "lots"], "--max-memory"),
    ("--set ga.seed=-1", ["--set", "ga.seed=-1"], "ga.seed"),
    ("--set task.durations=.inf", ["--set", "task.durations=.inf"], "task.durations"),
]


@pytest.mark.parametrize(
    ("name", "extra", "phrase"), OPTION_CASES, ids=[c[0] for c in OPTION_CASES]
)
def test_a_bad_option_is_exit_2_in_one_line(
    tmp_path: Path, name: str, extra: list[str], phrase: str
) -> None:
    problem = _write(tmp_path, GOOD)
    before = snapshot(tmp_path)
    outcome = invoke(["solve", problem, "-o", tmp_path / "r.csv", "--quiet", *extra])
    assert outcome.code == 2, outcome
    assert_contract(outcome, before, tmp_path)
    assert phrase in outcome.stderr, outcome.stderr


def test_the_memory_budget_refuses_50_knots_of_2000_samples(tmp_path: Path) -> None:
    text = GOOD.replace("knots: 2", "knots: 50").replace("durations: [2, 2, 2]", "durations: 60")
    problem = _write(tmp_path, text + "sampling:\n  per_segment: 2000\n")
    outcome = invoke(["solve", problem, "-o", tmp_path / "r.csv", "--quiet"])
    assert outcome.code == 2, outcome
    assert "would need about" in outcome.stderr and "lower" in outcome.stderr, outcome.stderr


def test_the_budget_comes_from_the_environment(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    problem = _write(tmp_path, GOOD)
    monkeypatch.setenv("JERKPLAN_MAX_MEMORY", "2MB")
    outcome = invoke(["bound", problem])
    assert outcome.code == 2 and "JERKPLAN_MAX_MEMORY" in outcome.stderr, outcome
    monkeypatch.setenv("JERKPLAN_MAX_MEMORY", "a lot")
    outcome = invoke(["bound", problem])
    assert outcome.code == 2 and "JERKPLAN_MAX_MEMORY" in outcome.stderr, outcome


@pytest.mark.parametrize("value", ["1e300", ".nan", '"1e300"', "-.inf", "1" + "0" * 40])
def test_a_bad_knot_value_is_exit_2(tmp_path: Path, value: str) -> None:
    problem = _write(tmp_path, GOOD)
    knots = tmp_path / "k.yaml"
    knots.write_text(KNOTS.read_text().replace("[-0.8779, 0.0302]", f"[{value}, 0.0302]"))
    before = snapshot(tmp_path)
    outcome = invoke(["evaluate", problem, "--knots", knots, "-o", tmp_path / "e.csv", "-q"])
    assert outcome.code == 2, (outcome, knots.read_text())
    assert_contract(outcome, before, tmp_path)
