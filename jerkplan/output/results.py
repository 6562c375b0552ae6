"""Write a result's CSV and JSON together, atomically."""

from __future__ import annotations

from pathlib import Path

from jerkplan.output.atomic import write_files_atomically
from jerkplan.output.paths import summary_path
from jerkplan.output.result_data import ResultData
from jerkplan.output.result_schema import ResultFile, result_json_bytes
from jerkplan.output.trajectory_csv import trajectory_csv

__all__ = ["summary_path", "write_result"]


def write_result(result: ResultData, document: ResultFile) -> tuple[Path, Path]:
    """Write ``result.csv_path`` and the JSON beside it; both appear or neither does."""
    csv_path = result.csv_path
    json_path = summary_path(csv_path)
    write_files_atomically(
        [(csv_path, trajectory_csv(result)), (json_path, result_json_bytes(document))]
    )
    return csv_path, json_path
