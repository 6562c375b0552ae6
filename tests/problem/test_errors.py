"""A corpus of the mistakes people make in problem files: exit 2, one line, the field named."""

from __future__ import annotations

from pathlib import Path

import pytest
from typer.testing import CliRunner

from jerkplan.cli.app import app
from tests.support.problem_files import KNOTS, PAPER_LIMITS, URDF, paper_task

GOOD = paper_task('  q: {lower: "-2*pi", upper: "2*pi"}\n' + PAPER_LIMITS)

# (name, text replaced, replacement, the field the message must name, a word it must contain)
CASES: list[tuple[str, str, str, str, str]] = [
    ("misspelt top-level key", "limits:", "limts:", "limts", "did you mean 'limits'"),
    (
        "misspelt nested key",
        "  base_force: 5.0",
        "  base_forse: 5.0",
        "limits.base_forse",
        "unknown",
    ),
    (
        "wrong joint count",
        'start: {q: ["pi/18", "pi/25"]}',
        "start: {q: [0.1, 0.2, 0.3]}",
        "task.start.q",
        "expected 2 values",
    ),
    (
        "lower above upper",
        'q: {lower: "-2*pi", upper: "2*pi"}',
        "q: {lower: 3, upper: -3}",
        "limits.q.lower[0]",
        "not below",
    ),
    (
        "negative duration",
        "durations: [2, 2, 2]",
        "durations: [2, -1, 2]",
        "task.durations[1]",
        "> 0",
    ),
    (
        "durations do not match knots",
        "durations: [2, 2, 2]",
        "durations: [3, 3]",
        "task.durations",
        "expected 3 durations",
    ),
    (
        "start outside position limits",
        'start: {q: ["pi/18", "pi/25"]}',
        "start: {q: [7.0, 0.1]}",
        "task.start.q[0]",
        "outside limits.q",
    ),
    ("missing URDF", f"urdf: {URDF}", "urdf: /nonexistent/robot.urdf", "robot.urdf", "not"),
    ("expression that is not a number", "v: 1.2", 'v: "fast"', "limits.v", "expected a number"),
    (
        "unsafe expression",
        "a: 1.0",
        "a: \"__import__('os').getcwd()\"",
        "limits.a",
        "expected a number",
    ),
    ("knots not an integer", "knots: 2", "knots: two", "task.knots", "integer"),
    ("zero knots", "knots: 2", "knots: 0", "task.knots", "greater than or equal to 1"),
    ("negative symmetric limit", "v: 1.2", "v: -1.2", "limits.v", "> 0"),
    ("per-joint limit of wrong length", "tau: 3.0", "tau: [3, 3, 3]", "limits.tau", "expected 2"),
    ("missing task", "task:", "tasks:", "task", "required"),
    ("unknown objective", "ga:", "objective: smooth\nga:", "objective", "segment-peak-sum"),
    (
        "unknown base kind",
        f"urdf: {URDF}",
        f"urdf: {URDF}\n  base: floating",
        "robot.base",
        "free-flyer",
    ),
    (
        "both urdf and example",
        f"urdf: {URDF}",
        f"urdf: {URDF}\n  example: ur5",
        "robot",
        "exactly one",
    ),
    ("unknown example robot", f"urdf: {URDF}", "example: r2d2", "robot.example", "r2d2"),
    (
        "missing end-effector frame",
        f"urdf: {URDF}",
        f"urdf: {URDF}\n  end_effector: gripper",
        "robot.end_effector",
        "gripper",
    ),
    ("bad GA population", "population: 10", "population: 1", "ga.population", "greater than"),
    (
        "bad search box",
        "ga:",
        "search: {v: {lower: 2, upper: 1}}\nga:",
        "search.v.lower[0]",
        "not below",
    ),
    ("sampling too coarse", "ga:", "sampling: {per_segment: 1}\nga:", "sampling.per_segment", "2"),
    (
        "spacecraft with negative mass",
        f"urdf: {URDF}",
        f"urdf: {URDF}\n  spacecraft: {{mass: -5, inertia: [1, 1, 1]}}",
        "robot.spacecraft.mass",
        "greater",
    ),
    ("duplicate key", "  a: 1.0", "  a: 1.0\n  a: 2.0", "", "duplicate key"),
    ("YAML that does not parse", "  v: 1.2", "  v: [1.2", "", "not valid YAML"),
]


def _write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "problem.yaml"
    path.write_text(text)
    return path


def test_the_template_is_valid(tmp_path: Path, runner: CliRunner) -> None:
    result = runner.invoke(app, ["validate", str(_write(tmp_path, GOOD))])
    assert result.exit_code == 0, result.output


@pytest.mark.parametrize(("name", "old", "new", "field", "word"), CASES, ids=[c[0] for c in CASES])
def test_malformed_problem_is_one_clear_line_and_exit_2(
    tmp_path: Path, runner: CliRunner, name: str, old: str, new: str, field: str, word: str
) -> None:
    assert old in GOOD, f"case {name!r} does not apply to the template"
    problem = _write(tmp_path, GOOD.replace(old, new, 1))
    output = tmp_path / "out.csv"
    result = runner.invoke(
        app, ["evaluate", str(problem), "--knots", str(KNOTS), "-o", str(output)]
    )
    assert result.exit_code == 2, result.output
    message = result.stderr.strip()
    assert "Traceback" not in result.output
    assert len(message.splitlines()) == 1, message
    assert str(problem) in message
    if field:
        assert f": {field}: " in message, message
    assert word in message, message
    assert not any(tmp_path.glob("out*")), "nothing may be written for bad input"


def test_error_names_the_line(tmp_path: Path, runner: CliRunner) -> None:
    problem = _write(tmp_path, GOOD.replace("  v: 1.2", '  v: "fast"'))
    result = runner.invoke(app, ["validate", str(problem)])
    line = GOOD.splitlines().index("  v: 1.2") + 1
    assert f"{problem}:{line}: limits.v:" in result.stderr


KNOT_CASES: list[tuple[str, str, str, str]] = [
    ("wrong number of knots", "q: [[0.1, 0.2]]\nv: [[0, 0], [0, 0]]\n", "q", "expected 2 rows"),
    ("wrong number of joints", "q: [[0.1], [0.2]]\nv: [[0, 0], [0, 0]]\n", "q[0]", "expected 2"),
    ("not a number", 'q: [[0.1, 0.2], [0.3, "x"]]\nv: [[0, 0], [0, 0]]\n', "q[1][1]", "number"),
    ("missing velocities", "q: [[0.1, 0.2], [0.3, 0.4]]\n", "v", "missing"),
    ("unknown key", "q: [[0.1, 0.2], [0.3, 0.4]]\nv: [[0, 0], [0, 0]]\nw: 1\n", "w", "unknown"),
]


@pytest.mark.parametrize(
    ("name", "text", "field", "word"), KNOT_CASES, ids=[c[0] for c in KNOT_CASES]
)
def test_malformed_knots_file_is_exit_2(
    tmp_path: Path, runner: CliRunner, name: str, text: str, field: str, word: str
) -> None:
    problem = _write(tmp_path, GOOD)
    knots = tmp_path / "knots.yaml"
    knots.write_text(text)
    result = runner.invoke(
        app, ["evaluate", str(problem), "--knots", str(knots), "-o", str(tmp_path / "o.csv")]
    )
    assert result.exit_code == 2, result.output
    message = result.stderr.strip()
    assert len(message.splitlines()) == 1 and str(knots) in message
    assert f": {field}: " in message and word in message, message
    assert not any(tmp_path.glob("o.*"))


def test_missing_knots_file_and_bad_option_are_exit_2(tmp_path: Path, runner: CliRunner) -> None:
    problem = _write(tmp_path, GOOD)
    missing = runner.invoke(app, ["evaluate", str(problem), "--knots", str(tmp_path / "no.yaml")])
    assert missing.exit_code == 2 and "knots file not found" in missing.stderr
    bad_option = runner.invoke(app, ["solve", str(problem), "--generations", "zero"])
    assert bad_option.exit_code == 2 and "Traceback" not in bad_option.output
