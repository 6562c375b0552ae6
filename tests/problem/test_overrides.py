"""``--set PATH=VALUE``: an override gives the same problem as the file edited by hand, and a
bad one is exit 2 with a message that names it, not a line of the file."""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import pinocchio as pin
import pytest
from typer.testing import CliRunner

from jerkplan.api import evaluate, load_problem
from jerkplan.cli.app import app
from jerkplan.errors import InputError
from jerkplan.problem.overrides import parse_field_path, parse_override, parse_overrides
from tests.support.problem_files import KNOTS, PAPER_LIMITS, paper_task

GOOD = paper_task('  q: {lower: "-2*pi", upper: "2*pi"}\n' + PAPER_LIMITS)


@pytest.fixture()
def problem_file(tmp_path: Path) -> Path:
    path = tmp_path / "problem.yaml"
    path.write_text(GOOD)
    return path


def _edited(tmp_path: Path, old: str, new: str) -> Path:
    """The same problem with its text edited by hand: the independent reference."""
    assert old in GOOD
    path = tmp_path / "edited.yaml"
    path.write_text(GOOD.replace(old, new, 1))
    return path


def test_paths_and_values_parse_as_documented() -> None:
    assert parse_field_path("limits.v.upper[1]") == ("limits", "v", "upper", 1)
    assert parse_field_path("task.start.q[0]") == ("task", "start", "q", 0)
    assert parse_field_path("ga.crossover.eta") == ("ga", "crossover", "eta")
    for bad in ("", "task.", ".task", "task..knots", "task[x]", "task[-1]", "1task", "a b"):
        assert parse_field_path(bad) is None, bad
    assert parse_override("task.knots=3").value == 3
    assert parse_override("limits.tau=2.5").value == 2.5
    assert parse_override("limits.tau=[2, 2.5]").value == [2, 2.5]
    assert parse_override("task.start.q[0]=pi/4").value == "pi/4"
    assert parse_override("limits.v={lower: -1, upper: 2}").value == {"lower": -1, "upper": 2}
    assert parse_override("objective = peak").path == ("objective",)
    assert parse_override("robot.urdf=null").value is None
    assert parse_override("a.b=x=y").value == "x=y"  # the first '=' splits


@pytest.mark.parametrize(
    ("text", "word"),
    [
        ("task.knots", "expected PATH=VALUE"),
        ("task..knots=3", "dotted field path"),
        ("task.knots=", "expected a value"),
        ("task.knots=[1, 2", "not valid YAML"),
        ("ga.seed=2020-01-01", "quote it"),
        ("limits.tau=.inf", "finite"),
    ],
)
def test_malformed_override_is_named(text: str, word: str) -> None:
    with pytest.raises(InputError) as caught:
        parse_override(text)
    assert caught.value.field == f"--set {text}"
    assert word in caught.value.message


def test_a_field_given_twice_or_inside_another_is_refused() -> None:
    with pytest.raises(InputError, match=re.escape("already set by --set task.knots=2")):
        parse_overrides(["task.knots=2", "task.knots=3"])
    with pytest.raises(InputError, match=re.escape("already set by --set limits.v=1")):
        parse_overrides(["limits.v=1", "limits.v.upper=2"])
    assert len(parse_overrides(["limits.v.lower=-1", "limits.v.upper=2"])) == 2


@pytest.mark.parametrize(
    ("overrides", "old", "new"),
    [
        (
            ["task.knots=3", "task.durations=6"],
            "  knots: 2\n  durations: [2, 2, 2]\n",
            "  knots: 3\n  durations: 6\n",
        ),
        (["task.goal.q[1]=pi/2"], '6*pi/5"]}', 'pi/2"]}'),
        (["limits.tau=[2.5, 3.5]"], "  tau: 3.0\n", "  tau: [2.5, 3.5]\n"),
        (["limits.v={lower: -1, upper: 1.5}"], "  v: 1.2\n", "  v: {lower: -1, upper: 1.5}\n"),
        (["objective=peak"], "ga:\n", "objective: peak\nga:\n"),
        (["limits.base_attitude=0.3"], "limits:\n", "limits:\n  base_attitude: 0.3\n"),
        (["sampling.per_segment=20"], "ga:\n", "sampling: {per_segment: 20}\nga:\n"),
    ],
)
def test_override_gives_the_problem_of_the_edited_file(
    problem_file: Path, tmp_path: Path, overrides: list[str], old: str, new: str
) -> None:
    overridden = load_problem(problem_file, overrides)
    edited = load_problem(_edited(tmp_path, old, new))
    config = dict(overridden.config)
    assert config == edited.config
    assert list(overridden.overrides) == [parse_override(o).key for o in overrides]
    assert edited.overrides == {}


def test_pi_expression_in_an_override_is_exact(problem_file: Path) -> None:
    problem = load_problem(problem_file, ["task.start.q[0]=pi/4", "task.goal.q=[1, '3*pi/4']"])
    assert problem.spline.start.q[0] == math.pi / 4
    assert problem.spline.goal.q.tolist() == [1.0, 3 * math.pi / 4]
    assert problem.overrides == {"task.start.q[0]": "pi/4", "task.goal.q": [1, "3*pi/4"]}


def test_a_new_block_needs_its_required_keys(problem_file: Path) -> None:
    with pytest.raises(InputError) as caught:
        load_problem(problem_file, ["robot.spacecraft.mass=120"])
    error = caught.value
    assert error.field == "--set robot.spacecraft.mass=120" and error.line is None
    assert "no robot.spacecraft block" in error.message
    assert "--set robot.spacecraft.inertia=..." in error.message
    base = load_problem(problem_file)
    problem = load_problem(
        problem_file, ["robot.spacecraft.mass=120", "robot.spacecraft.inertia=[10, 10, 8]"]
    )
    # the spacecraft body is added to the root link: its mass grows by exactly 120 kg
    root = 1  # free-flyer root joint
    added = problem.robot.model.inertias[root].mass - base.robot.model.inertias[root].mass
    assert added == pytest.approx(120.0, rel=1e-12)
    assert isinstance(problem.robot.model, pin.Model)
    # a block with no required key (limits) may be created by one override
    assert load_problem(problem_file, ["search.q.upper=3"]).search_q.upper.tolist() == [3.0, 3.0]


@pytest.mark.parametrize(
    ("override", "field", "word"),
    [
        ("task.knotz=3", "", "did you mean 'knots'"),
        ("limits.tau=[1, -2]", "limits.tau[1]: ", "must be > 0"),
        ("limits.tau=[1, 2, 3]", "", "expected 2 values"),
        ("task.knots=x", "", "expected"),
        ("limits.v.upper=2", "", "limits.v is 1.2, not a mapping"),
        ("task.start.q[2]=1", "", "index 2 is past the end of task.start.q (2 items"),
        ("task.knots[0]=1", "", "task.knots is 2, not a list"),
        ("objective=fastest", "", "segment-peak-sum"),
        ("robot.urdf=missing.urdf", "", "not found"),
        ("task.start.q=[9, 0]", "task.start.q[0]: ", "outside limits.q"),
    ],
)
def test_bad_override_is_exit_2_naming_it_and_nothing_written(
    problem_file: Path, tmp_path: Path, override: str, field: str, word: str
) -> None:
    out = tmp_path / "out" / "result.csv"
    result = CliRunner().invoke(
        app,
        ["evaluate", str(problem_file), "--knots", str(KNOTS), "-o", str(out), "--set", override],
    )
    assert result.exit_code == 2, result.output
    message = result.stderr.strip()
    assert len(message.splitlines()) == 1 and "Traceback" not in result.output
    assert f"{problem_file}: --set {override}: {field}" in message, message
    assert re.search(rf"{re.escape(str(problem_file))}:\d", message) is None  # no file line
    assert word in message, message
    assert not (tmp_path / "out").exists()


def test_an_error_the_override_causes_elsewhere_names_it(problem_file: Path) -> None:
    with pytest.raises(InputError) as caught:
        load_problem(problem_file, ["task.knots=3"])
    error = caught.value
    assert error.field == "task.durations"
    assert error.line == GOOD.splitlines().index("  durations: [2, 2, 2]") + 1
    assert error.message.endswith("(with --set task.knots=3)")


def test_null_lifts_a_file_value_so_another_source_can_be_named(problem_file: Path) -> None:
    with pytest.raises(InputError, match="give exactly one of"):
        load_problem(problem_file, ["robot.example=ur5"])
    problem = load_problem(
        problem_file,
        ["robot.urdf=null", "robot.example=ur5", "task.start.q=0.1", "task.goal.q=0.5"],
    )
    assert problem.robot.n_joints == 6


def test_overrides_are_recorded_in_result_json(problem_file: Path, tmp_path: Path) -> None:
    overridden = load_problem(problem_file, ["limits.tau=2.5", "task.start.q[0]=pi/20"])
    edited_file = tmp_path / "edited.yaml"
    edited_file.write_text(
        GOOD.replace("  tau: 3.0\n", "  tau: 2.5\n").replace('"pi/18"', '"pi/20"')
    )
    edited = load_problem(edited_file)
    a = evaluate(overridden, KNOTS).write(tmp_path / "a" / "result.csv")
    b = evaluate(edited, KNOTS).write(tmp_path / "b" / "result.csv")
    assert a.csv_path.read_bytes() == b.csv_path.read_bytes()
    doc_a, doc_b = json.loads(a.json_path.read_text()), json.loads(b.json_path.read_text())
    assert doc_a["overrides"] == {"limits.tau": 2.5, "task.start.q[0]": "pi/20"}
    assert doc_b["overrides"] == {}
    for doc in (doc_a, doc_b):
        del doc["overrides"], doc["wall_time_s"]
    assert doc_a == doc_b
