"""Write a result's CSV and JSON together, atomically."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from jerkplan.output.atomic import write_files_atomically
from jerkplan.output.summary import summary_json
from jerkplan.output.trajectory_csv import trajectory_csv
from jerkplan.planning.report import TrajectoryReport


def summary_path(csv_path: Path) -> Path:
    """The JSON beside a CSV: same folder, same stem."""
    return csv_path.with_suffix(".json")


def write_result(
    csv_path: Path, report: TrajectoryReport, joint_names: tuple[str, ...], summary: dict[str, Any]
) -> tuple[Path, Path]:
    """Write ``csv_path`` and its JSON; both appear or neither does. Returns both paths."""
    json_path = summary_path(csv_path)
    write_files_atomically(
        [(csv_path, trajectory_csv(report, joint_names)), (json_path, summary_json(summary))]
    )
    return csv_path, json_path
