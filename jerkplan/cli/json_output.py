"""``--json``: the summary a command prints as one JSON document on stdout, for scripts.

Messages (errors, "infeasible: ...") still go to stderr as one line, and the exit code is the
command's; stdout then holds nothing but the document.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import TYPE_CHECKING, Any

import typer

if TYPE_CHECKING:
    from jerkplan.api import FloatArray, KinematicBound, Problem, RobotEntry, WrittenResult


def emit(document: Any) -> None:
    """Print ``document`` as indented JSON (no NaN or infinity: they are null upstream)."""
    typer.echo(json.dumps(document, indent=2, allow_nan=False))


def result_document(written: WrittenResult, exit_code: int, figures: list[str]) -> dict[str, Any]:
    """What ``solve`` and ``evaluate`` print with ``--json``: result.json's headline keys;
    for a front, also ``front`` (result.json's front block without its history) and
    ``files.front``."""
    summary = written.summary
    ga = summary.ga
    document: dict[str, Any] = {
        "command": summary.command,
        "status": summary.status,
        "exit_code": exit_code,
        "objective": summary.objective.model_dump(mode="json"),
        "baseline_objective": summary.baseline.objective,
        "lower_bound": summary.lower_bound,
        "gap": summary.gap,
        "certified": summary.certified,
        "limits": {
            kind: {"worst_margin": e.worst_margin, "violated": e.violated, "unit": e.unit}
            for kind, e in summary.limits.items()
        },
        "seed": None if ga is None else ga.seed,
        "evaluations": summary.evaluations
        if summary.evaluations is not None
        else (None if ga is None else ga.evaluations),
        "overrides": summary.overrides or {},
        "wall_time_s": summary.wall_time_s,
        "files": {"csv": str(written.csv_path), "json": str(written.json_path)},
        "figures": figures,
    }
    if written.front_csv is not None:
        if summary.front is not None:
            front = summary.front.model_dump(mode="json", exclude_unset=True)
            front.pop("history", None)
            document["front"] = front
        document["files"]["front"] = str(written.front_csv)
    return document


def _knots(problem: Problem, x: FloatArray) -> dict[str, Any]:
    spline = problem.spline
    knots = spline.knots(x)
    return {
        "time": spline.knot_times[1:-1].tolist(),
        "q": knots[0].tolist(),
        "v": knots[1].tolist(),
    }


def bound_document(
    problem: Problem,
    result: KinematicBound,
    unit: str,
    *,
    certified: bool | None,
    files: tuple[Path, Path] | None,
) -> dict[str, Any]:
    """What ``bound --json`` prints: the bound, its knots, and its files when written."""
    assert result.x is not None
    return {
        "objective": problem.objective,
        "unit": unit,
        "lower_bound": result.value,
        "knots": _knots(problem, result.x),
        "certified": certified,
        "overrides": problem.overrides,
        "files": None if files is None else {"csv": str(files[0]), "json": str(files[1])},
    }


def robots_document(entries: list[RobotEntry], reference: Any) -> list[dict[str, Any]]:
    """What ``robots --json`` prints: one object per robot."""
    return [
        {
            "name": entry.name,
            "problem_file_entry": reference(entry),
            "joints": entry.n_joints,
            "source": entry.source,
            "path": str(entry.path),
            "problem": entry.problem,
        }
        for entry in entries
    ]
