"""The trajectory CSV: one row per sample, SI units, radians; columns from `columns`."""

from __future__ import annotations

import io

import numpy as np

from jerkplan.output.columns import COLUMN_GROUPS, NUMBER_FORMAT, SEGMENT, csv_columns
from jerkplan.output.result_data import ResultData

__all__ = ["NUMBER_FORMAT", "csv_columns", "trajectory_csv"]


def trajectory_csv(result: ResultData) -> bytes:
    """The CSV text of ``result``, UTF-8, ``\\n`` line ends; an absent group is written NaN."""
    n_samples = result.time.shape[0]
    blocks = []
    for group in COLUMN_GROUPS:
        width = len(group.columns(result.joint_names))
        values = getattr(result, group.key)
        if values is None:
            values = np.full((n_samples, width), np.nan)
        blocks.append(np.asarray(values, dtype=np.float64).reshape(n_samples, width))
    table = np.hstack(blocks)
    header = csv_columns(result.joint_names)
    if table.shape[1] != len(header):
        raise AssertionError(f"{table.shape[1]} columns for a header of {len(header)}")
    segment_column = header.index(SEGMENT.patterns[0])
    out = io.StringIO()
    out.write(",".join(header) + "\n")
    for row in table:
        cells = [NUMBER_FORMAT.format(value) for value in row]
        cells[segment_column] = str(int(row[segment_column]))
        out.write(",".join(cells) + "\n")
    return out.getvalue().encode("utf-8")
