"""Problem files for CLI tests: the paper's task on the bundled planar robot, as YAML text."""

from __future__ import annotations

from pathlib import Path

from jerkplan.problem.loader import load_problem
from jerkplan.problem.model import Problem

ROOT = Path(__file__).resolve().parents[2]
URDF = ROOT / "robots" / "planar2dof.urdf"
KNOTS = ROOT / "configs" / "paper-knots.yaml"

# The paper's limits (configs/planar2dof.yaml without q), as a ``limits:`` body.
PAPER_LIMITS = "  v: 1.2\n  a: 1.0\n  tau: 3.0\n  base_force: 5.0\n  base_moment: 3.0\n"


def paper_task(limits: str, ga: str = "  population: 10\n  generations: 3\n") -> str:
    """The paper's task with the given ``limits:`` body and ``ga:`` body (indented YAML)."""
    return (
        f"robot:\n  urdf: {URDF}\n"
        "task:\n"
        '  start: {q: ["pi/18", "pi/25"]}\n'
        '  goal:  {q: ["4*pi/3", "6*pi/5"]}\n'
        "  knots: 2\n"
        "  durations: [2, 2, 2]\n"
        f"limits:\n{limits}"
        f"ga:\n{ga}"
    )


def paper_problem(folder: Path, limits: str, name: str = "task.yaml") -> Problem:
    """The paper's task with the given ``limits:`` body, written to ``folder/name`` and loaded."""
    path = folder / name
    path.write_text(paper_task(limits))
    return load_problem(path)
