"""User text is printed as it is: robot, link and joint names and paths with rich markup in them."""

from __future__ import annotations

from pathlib import Path

import pytest

from jerkplan.cli.console import stdout
from tests.support.hostile_helpers import invoke
from tests.support.problem_files import KNOTS, URDF, paper_task

TRICKS = ("[/x]", "[bold]", "[link=file:///etc]", "\\")
"""A closing tag with no opening one (rich raises), a style (rich eats it), a link, a backslash."""


@pytest.fixture()
def marked(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> tuple[Path, Path]:
    """A folder, a URDF and a problem file whose names are all markup (wide tables)."""
    monkeypatch.setattr(stdout, "width", 400)  # wide tables: no cell is cut
    folder = tmp_path / "d[/x][bold]b"
    folder.mkdir(parents=True)  # "d[" / "x][bold]b": the slash makes two folders
    urdf = folder / "arm[bold].urdf"
    text = URDF.read_text()
    for old, new in (
        ('robot name="planar2dof"', 'robot name="arm[/x]"'),
        ('"joint1"', '"j[/x]1"'),
        ('"joint2"', '"j[bold]2"'),
        ('link name="end_effector"', 'link name="tip[link=file:///etc]\\"'),
        ('link="end_effector"', 'link="tip[link=file:///etc]\\"'),
    ):
        assert old in text, old
        text = text.replace(old, new)
    urdf.write_text(text)
    problem = folder / "p[bold]x.yaml"
    problem.write_text(
        paper_task("  v: 1.2\n  tau: 1000.0\n").replace(f"urdf: {URDF}", f"urdf: '{urdf}'")
    )
    return folder, problem


def _flat(text: str) -> str:
    return text.replace("\n", "")


def test_validate_prints_names_and_paths_as_they_are(marked: tuple[Path, Path]) -> None:
    _, problem = marked
    outcome = invoke(["validate", problem])
    assert outcome.code == 0, outcome
    flat = _flat(outcome.stdout)
    for name in ("arm[/x]", "j[/x]1", "j[bold]2", "tip[link=file:///etc]\\", f"{problem} is valid"):
        assert name in flat, (name, outcome.stdout)


@pytest.mark.slow
def test_solve_evaluate_bound_and_plot_print_paths_as_they_are(
    marked: tuple[Path, Path],
) -> None:
    folder, problem = marked
    (folder / "r[").mkdir()
    out = folder / "r[" / "b].csv"
    outcome = invoke(["evaluate", problem, "--knots", KNOTS, "-o", out])
    assert outcome.code in (0, 3), outcome
    flat = _flat(outcome.stdout)
    assert str(out) in flat, outcome.stdout
    outcome = invoke(["bound", problem])
    flat = _flat(outcome.stdout)
    assert outcome.code == 0 and "j[bold]2" in flat and "j[/x]1" in flat, outcome
    outcome = invoke(["plot", out, "-o", folder / "fig[bold]"])
    assert outcome.code == 0 and "fig[bold]" in _flat(outcome.stdout), outcome


def test_an_error_naming_a_marked_path_is_one_line_as_it_is(tmp_path: Path) -> None:
    for trick in TRICKS:
        missing = tmp_path / f"no{trick}pe.yaml"
        outcome = invoke(["validate", missing])
        assert outcome.code == 2, outcome
        assert outcome.stderr.strip() == f"error: {missing}: problem file not found: no such file"
