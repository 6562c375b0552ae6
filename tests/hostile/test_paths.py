"""Output paths that would destroy data: refused before any work; symlinks written through."""

from __future__ import annotations

import json
import os
from collections.abc import Callable
from pathlib import Path

import pytest
from typer.testing import CliRunner

from jerkplan.cli.app import app
from jerkplan.errors import InputError
from jerkplan.output.paths import check_output_paths
from tests.support.hostile_helpers import invoke
from tests.support.problem_files import KNOTS, paper_task

PROBLEM = paper_task("  v: 1.2\n")


def _snapshot(folder: Path) -> dict[str, tuple[bool, bytes | None]]:
    """Every entry below ``folder``: is it a link, and its bytes (None for folders)."""
    entries: dict[str, tuple[bool, bytes | None]] = {}
    for path in sorted(folder.rglob("*")):
        content = path.read_bytes() if path.is_file() else None
        entries[str(path.relative_to(folder))] = (path.is_symlink(), content)
    return entries


def _evaluate(problem: Path, out: str, knots: Path = KNOTS) -> tuple[int, str]:
    result = CliRunner().invoke(
        app, ["evaluate", str(problem), "--knots", str(knots), "-o", out, "--quiet"]
    )
    return result.exit_code, result.output


def _problem(tmp_path: Path, name: str = "p.yaml") -> Path:
    path = tmp_path / name
    path.write_text(PROBLEM)
    return path


def _folder_as_output(tmp_path: Path) -> str:
    (tmp_path / "d.csv").mkdir()
    return str(tmp_path / "d.csv")


def _json_beside_is_a_folder(tmp_path: Path) -> str:
    (tmp_path / "r.json").mkdir()
    return str(tmp_path / "r.csv")


def _parent_is_a_file(tmp_path: Path) -> str:
    (tmp_path / "f").write_text("keep me")
    return str(tmp_path / "f" / "r.csv")


def _link_to_the_problem(tmp_path: Path) -> str:
    (tmp_path / "x.csv").symlink_to(tmp_path / "p.yaml")
    return str(tmp_path / "x.csv")


def _hard_link_to_the_problem(tmp_path: Path) -> str:
    os.link(tmp_path / "p.yaml", tmp_path / "h.csv")
    return str(tmp_path / "h.csv")


def _link_to_a_device(tmp_path: Path) -> str:
    (tmp_path / "null.csv").symlink_to("/dev/null")
    return str(tmp_path / "null.csv")


def _link_loop(tmp_path: Path) -> str:
    (tmp_path / "a.csv").symlink_to(tmp_path / "b.csv")
    (tmp_path / "b.csv").symlink_to(tmp_path / "a.csv")
    return str(tmp_path / "a.csv")


# (name, make the output path, a phrase the message must contain)
REFUSED: list[tuple[str, Callable[[Path], str], str]] = [
    ("a .json output", lambda d: str(d / "out" / "r.json"), "must end in .csv"),
    ("the problem file itself", lambda d: str(d / "p.yaml"), "must end in .csv"),
    ("no suffix", lambda d: str(d / "result"), "must end in .csv"),
    ("empty", lambda d: "", "must end in .csv"),  # typer reads "" as "."
    ("only a suffix", lambda d: str(d / ".csv"), "must end in .csv"),
    ("a folder", _folder_as_output, "is a folder"),
    ("the JSON beside is a folder", _json_beside_is_a_folder, "is a folder"),
    ("a parent that is a file", _parent_is_a_file, "is a file"),
    ("a symlink to the problem", _link_to_the_problem, "would overwrite the input"),
    ("a hard link to the problem", _hard_link_to_the_problem, "would overwrite the input"),
    ("a symlink to a device", _link_to_a_device, "device"),
    (
        "a device",
        lambda d: "/dev/null.csv" if os.path.exists("/dev/null.csv") else "/dev/zero",
        "must end in .csv",
    ),
    ("a symlink loop", _link_loop, "cannot use this output"),
]


@pytest.mark.parametrize(("name", "make", "phrase"), REFUSED, ids=[c[0] for c in REFUSED])
def test_a_destructive_output_is_refused_before_any_work_and_nothing_changes(
    tmp_path: Path, name: str, make: Callable[[Path], str], phrase: str
) -> None:
    problem = _problem(tmp_path)
    out = make(tmp_path)
    before = _snapshot(tmp_path)
    code, output = _evaluate(problem, out)
    assert code == 2, output
    assert phrase in output.replace("\n", " "), output
    assert len(output.strip().splitlines()) == 1, output
    assert _snapshot(tmp_path) == before


def test_a_problem_written_as_json_is_not_overwritten_by_the_json_beside(tmp_path: Path) -> None:
    problem = _problem(tmp_path, "p.json")
    code, output = _evaluate(problem, str(tmp_path / "p.csv"))
    assert code == 2 and "would overwrite the input file" in output
    assert problem.read_text() == PROBLEM


def test_a_knots_file_is_not_overwritten(tmp_path: Path) -> None:
    problem = _problem(tmp_path)
    knots = tmp_path / "k.json"
    knots.write_text(json.dumps({"q": [[1.0, 1.0], [2.0, 2.0]], "v": [[0.5, 0.5], [0.5, 0.5]]}))
    before = knots.read_bytes()
    code, output = _evaluate(problem, str(tmp_path / "k.csv"), knots=knots)
    assert code == 2 and "would overwrite the input file" in output, output
    assert knots.read_bytes() == before


def test_a_missing_parent_is_created(tmp_path: Path) -> None:
    problem = _problem(tmp_path)
    out = tmp_path / "new" / "deeper" / "r.csv"
    code, output = _evaluate(problem, str(out))
    assert code in (0, 3), output
    assert out.is_file() and out.with_suffix(".json").is_file()


def test_a_symlink_is_written_through_and_stays_a_symlink(tmp_path: Path) -> None:
    problem = _problem(tmp_path)
    (tmp_path / "real").mkdir()
    target = tmp_path / "real" / "target.csv"
    target.write_text("old\n")
    link = tmp_path / "link.csv"
    link.symlink_to(target)
    dangling = tmp_path / "link.json"
    dangling.symlink_to(tmp_path / "real" / "summary.json")  # not there yet: created
    code, output = _evaluate(problem, str(link))
    assert code in (0, 3), output
    assert link.is_symlink() and dangling.is_symlink()
    assert target.read_text().startswith("t")  # the CSV header, not "old"
    assert json.loads((tmp_path / "real" / "summary.json").read_text())["command"] == "evaluate"


def test_the_rules_directly() -> None:
    paths = check_output_paths("some/where/r.CSV")
    assert paths.json == Path("some/where/r.json")
    with pytest.raises(InputError, match="--output"):
        check_output_paths("r.csv.json")


@pytest.mark.parametrize("command", ["validate", "plot", "evaluate-knots"])
@pytest.mark.parametrize("kind", ["device", "fifo", "folder"])
def test_an_input_that_is_not_a_regular_file_is_refused_without_reading(
    tmp_path: Path, command: str, kind: str
) -> None:
    """/dev/zero never ends and a FIFO blocks on open: neither may be read."""
    if kind == "device":
        odd = Path("/dev/zero")
    elif kind == "fifo":
        odd = tmp_path / "pipe.csv"
        os.mkfifo(odd)
    else:
        odd = tmp_path / "folder.csv"
        odd.mkdir()
    args = {
        "validate": ["validate", str(odd)],
        "plot": ["plot", str(odd)],
        "evaluate-knots": [
            "evaluate",
            str(_problem(tmp_path)),
            "--knots",
            str(odd),
            "-o",
            str(tmp_path / "e.csv"),
        ],
    }[command]
    outcome = invoke(args)
    assert outcome.code == 2, outcome
    assert len(outcome.stderr.strip().splitlines()) == 1, outcome
