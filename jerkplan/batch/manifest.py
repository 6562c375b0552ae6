"""A sweep's records: ``runs.csv`` (one row per run), ``sweep.json`` (the sweep as
understood) and each run folder's ``run.json`` (what `--resume` trusts).

Every row of runs.csv can be rebuilt from its run folder (run.json and result.json), so a
resumed or merged sweep writes the same manifest as one that ran straight through. The
fields that depend on when, where and by what a run ran are `TIMING_AND_HOST_FIELDS`.
"""

from __future__ import annotations

import csv
import io
import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

from jerkplan.batch.artifacts import (
    MAX_RUN_JSON_BYTES,
    MAX_RUNS,
    MAX_RUNS_CSV_BYTES,
    MAX_SWEEP_JSON_BYTES,
    optional_json_object,
    read_json_object,
)
from jerkplan.errors import InputError
from jerkplan.output.atomic import write_files_atomically
from jerkplan.problem.yaml_source import read_input_text

RUNS_CSV = "runs.csv"
SWEEP_JSON = "sweep.json"
RUN_JSON = "run.json"
RESULT_CSV = "result.csv"
RESULT_JSON = "result.json"
RESULT_FRONT_CSV = "result-front.csv"
MANIFEST_VERSION = 1

HEAD_COLUMNS = ("index", "run")
"""runs.csv starts with these, then one column per axis (its canonical PATH), then
`TAIL_COLUMNS`."""
TAIL_COLUMNS = (
    "seed",
    "status",
    "exit_code",
    "objective",
    "lower_bound",
    "gap",
    "certified",
    "evaluations",
    "wall_time_s",
    "host",
    "result_csv",
    "result_json",
    "problem_hash",
    "error",
)
FRONT_COLUMNS = (
    "front_objectives",
    "front_size",
    "front_knee",
    "front_ends",
    "front_hypervolume",
    "front_reference",
    "result_front_csv",
)
"""runs.csv ends with these: a front run's summary (see `front_summary`; cells are JSON),
empty for a single-objective run. A runs.csv written before they existed is still read."""
TIMING_AND_HOST_FIELDS = {
    "runs.csv": ("wall_time_s", "host"),
    "run.json": ("wall_time_s", "host"),
    "result.json": ("wall_time_s",),
    "sweep.json": ("run",),
}
"""What differs between two sweeps of the same file whichever executor ran them."""

MAX_COLUMNS = len(HEAD_COLUMNS) + 64 + len(TAIL_COLUMNS) + len(FRONT_COLUMNS)
"""Most columns of a runs.csv: the fixed ones and up to 64 axes."""

STATUSES = ("feasible", "infeasible", "failed", "interrupted", "pending")
"""A run's status in the manifest: ``pending`` has not started, ``interrupted`` was running
when the sweep was stopped, ``failed`` ended with an unexpected error."""


@dataclass(frozen=True)
class RunRecord:
    """run.json: how one run ended (written with its result files, atomically)."""

    run: str
    index: int
    status: str
    exit_code: int
    problem_hash: str
    overrides: dict[str, Any]
    seed: int
    host: str
    wall_time_s: float
    error: str | None = None
    schema_version: int = MANIFEST_VERSION
    front: dict[str, Any] | None = None

    def to_bytes(self) -> bytes:
        return (json.dumps(asdict(self), indent=2, allow_nan=False) + "\n").encode("utf-8")

    @classmethod
    def read(cls, path: Path) -> RunRecord | None:
        """The record at ``path``; None if it is missing or not one jerkplan wrote."""
        data = optional_json_object(path, "run.json", MAX_RUN_JSON_BYTES)
        return None if data is None else record_of(data)


_RECORD_TYPES: dict[str, type | tuple[type, ...]] = {
    "run": str,
    "index": int,
    "status": str,
    "exit_code": int,
    "problem_hash": str,
    "overrides": dict,
    "seed": int,
    "host": str,
    "wall_time_s": (int, float),
    "error": (str, type(None)),
    "schema_version": int,
    "front": (dict, type(None)),
}


def record_of(data: Mapping[str, Any]) -> RunRecord | None:
    """A run.json's data as a record; None unless it has exactly the fields, of their types,
    and a known status."""
    required = set(_RECORD_TYPES) - {"error", "schema_version", "front"}
    if not required <= set(data) or not set(data) <= set(_RECORD_TYPES):
        return None
    for name, value in data.items():
        if isinstance(value, bool) or not isinstance(value, _RECORD_TYPES[name]):
            return None
    if data["status"] not in STATUSES or data.get("schema_version", MANIFEST_VERSION) != (
        MANIFEST_VERSION
    ):
        return None
    return RunRecord(**data)


def front_summary(result: Mapping[str, Any] | None) -> dict[str, Any] | None:
    """A front run's summary from its result.json (the knee's, with its ``front`` block).

    ``objectives`` and ``units`` (M,); ``size``: points on the front; ``knee``: its point
    (row of result-front.csv) and objective values; ``ends``: per objective kind, the point
    best in it and its values; ``hypervolume`` against ``reference`` (M,), the front's nadir
    plus 10 % of its range. None for a single-objective result.
    """
    block = (result or {}).get("front")
    if not isinstance(block, Mapping):
        return None
    knee = int(block["knee"])
    values = block["values"] if int(block["pick"]) == knee else None
    return {
        "objectives": list(block["objectives"]),
        "units": list(block["units"]),
        "size": int(block["size"]),
        "knee": {"point": knee, "values": values},
        "ends": {kind: dict(end) for kind, end in block["ends"].items()},
        "hypervolume": block["hypervolume"],
        "reference": list(block["reference"]),
    }


def _cell(value: Any) -> str:
    return json.dumps(value, separators=(", ", ": "), allow_nan=False)


def _front_cells(name: str, summary: dict[str, Any] | None) -> dict[str, str]:
    if summary is None:
        return dict.fromkeys(FRONT_COLUMNS, "")
    return {
        "front_objectives": _cell(summary["objectives"]),
        "front_size": str(summary["size"]),
        "front_knee": _cell(summary["knee"]["values"]),
        "front_ends": _cell({kind: end["values"] for kind, end in summary["ends"].items()}),
        "front_hypervolume": _number(summary["hypervolume"]),
        "front_reference": _cell(summary["reference"]),
        "result_front_csv": f"{name}/{RESULT_FRONT_CSV}",
    }


def front_of_row(row: Mapping[str, str]) -> dict[str, Any] | None:
    """The front summary a runs.csv row holds (as sweep.json records it), or None."""
    if not row.get("front_size"):
        return None
    return {
        "objectives": json.loads(row["front_objectives"]),
        "size": int(row["front_size"]),
        "knee": json.loads(row["front_knee"]),
        "ends": json.loads(row["front_ends"]),
        "hypervolume": float(row["front_hypervolume"]),
        "reference": json.loads(row["front_reference"]),
    }


def _number(value: Any) -> str:
    if value is None or isinstance(value, bool):
        return "" if value is None else str(value).lower()
    if isinstance(value, float) and not math.isfinite(value):
        return ""
    return repr(value) if isinstance(value, float) else str(value)


def axis_cell(value: Any) -> str:
    """An axis value in runs.csv: its one-line YAML text (``3``, ``pi/4``, ``[2, 2.5]``)."""
    from jerkplan.problem.overrides import value_text

    return value_text(value)


def run_row(
    index: int,
    name: str,
    axis_values: Mapping[str, Any],
    *,
    seed: int,
    status: str,
    problem_hash: str,
    record: RunRecord | None = None,
    result: Mapping[str, Any] | None = None,
) -> dict[str, str]:
    """One row of runs.csv, from the run's record and result.json (either may be absent)."""
    row = {"index": str(index), "run": name}
    row.update({key: axis_cell(value) for key, value in axis_values.items()})
    ga = (result or {}).get("ga") or {}
    evaluations = (result or {}).get("evaluations", ga.get("evaluations"))
    has_files = result is not None
    row.update(
        {
            "seed": str(seed),
            "status": status,
            "exit_code": "" if record is None else str(record.exit_code),
            "objective": _number((result or {}).get("objective", {}).get("value")),
            "lower_bound": _number((result or {}).get("lower_bound")),
            "gap": _number((result or {}).get("gap")),
            "certified": _number((result or {}).get("certified")),
            "evaluations": _number(evaluations),
            "wall_time_s": "" if record is None else _number(record.wall_time_s),
            "host": "" if record is None else record.host,
            "result_csv": f"{name}/{RESULT_CSV}" if has_files else "",
            "result_json": f"{name}/{RESULT_JSON}" if has_files else "",
            "problem_hash": problem_hash,
            "error": "" if record is None or record.error is None else record.error,
        }
    )
    row.update(_front_cells(name, front_summary(result)))
    return row


def runs_csv_bytes(axis_keys: Sequence[str], rows: Sequence[Mapping[str, str]]) -> bytes:
    """runs.csv: header and one row per run, sorted by index, ``\\n`` line ends."""
    columns = [*HEAD_COLUMNS, *axis_keys, *TAIL_COLUMNS, *FRONT_COLUMNS]
    stream = io.StringIO()
    writer = csv.DictWriter(stream, fieldnames=columns, lineterminator="\n")
    writer.writeheader()
    for row in sorted(rows, key=lambda r: int(r["index"])):
        writer.writerow({column: row.get(column, "") for column in columns})
    return stream.getvalue().encode("utf-8")


@dataclass(frozen=True)
class Manifest:
    """A runs.csv read back: its axis columns and rows (cells as text)."""

    path: Path
    axis_keys: tuple[str, ...]
    rows: tuple[dict[str, str], ...]


def is_manifest(path: Path) -> bool:
    """Whether ``path`` starts like a runs.csv (``index,run,`` header)."""
    try:
        if not Path(path).is_file():  # a device or a pipe: never read (it may not end)
            return False
        with open(path, encoding="utf-8", newline="") as stream:
            first = stream.readline(4096)
    except (OSError, UnicodeDecodeError):
        return False
    return first.startswith(",".join(HEAD_COLUMNS) + ",")


def read_manifest(path: Path) -> Manifest:
    """Read a runs.csv: at most `MAX_RUNS_CSV_BYTES`, `MAX_RUNS` rows and `MAX_COLUMNS`
    columns, one cell per column, a whole ``index``, a run name jerkplan writes and a known
    ``status`` in every row.

    Raises:
        InputError: missing, unreadable, too large, or not as jerkplan writes it; with the
            line and column.
    """
    text = read_input_text(path, "manifest", MAX_RUNS_CSV_BYTES)
    try:
        return _parse_manifest(path, text)
    except csv.Error as exc:
        raise InputError(f"not a jerkplan runs.csv: {exc}", file=path) from None


def _parse_manifest(path: Path, text: str) -> Manifest:
    reader = csv.reader(io.StringIO(text))
    first = next(reader, [])
    if len(first) > MAX_COLUMNS:
        raise InputError(f"more than {MAX_COLUMNS} columns", file=path, line=1)
    header = tuple(first)
    columns = header
    if header[len(header) - len(FRONT_COLUMNS) :] == FRONT_COLUMNS:
        header = header[: len(header) - len(FRONT_COLUMNS)]  # and older runs.csv without them
    head, tail = len(HEAD_COLUMNS), len(TAIL_COLUMNS)
    if (
        header[:head] != HEAD_COLUMNS
        or header[len(header) - tail :] != TAIL_COLUMNS
        or len(header) < head + tail
        or len(set(columns)) != len(columns)
    ):
        raise InputError(
            f"not a jerkplan runs.csv: expected the columns {', '.join(HEAD_COLUMNS)}, the "
            f"axes, then {', '.join(TAIL_COLUMNS)}",
            file=path,
            line=1,
        )
    rows: list[dict[str, str]] = []
    for number, cells in enumerate(reader, start=2):
        if len(rows) >= MAX_RUNS:
            raise InputError(f"more than {MAX_RUNS} runs", file=path, line=number)
        if len(cells) != len(columns):
            raise InputError(
                f"expected {len(columns)} cells, found {len(cells)}", file=path, line=number
            )
        row = dict(zip(columns, cells, strict=True))
        _check_row(path, number, row)
        rows.append(row)
    return Manifest(path=path, axis_keys=header[head : len(header) - tail], rows=tuple(rows))


def _check_row(path: Path, number: int, row: Mapping[str, str]) -> None:
    from jerkplan.batch.naming import is_run_name

    def bad(column: str, expected: str) -> InputError:
        value = row[column] if len(row[column]) <= 40 else f"{row[column][:35]} ..."
        return InputError(
            f"expected {expected}, found {value!r}", file=path, line=number, field=column
        )

    if not (row["index"].isascii() and row["index"].isdigit() and len(row["index"]) <= 9):
        raise bad("index", "a run index (0, 1, 2, ...)")
    if not is_run_name(row["run"]):
        raise bad("run", "a run folder name as jerkplan writes it")
    if row["status"] not in STATUSES:
        raise bad("status", f"one of {', '.join(STATUSES)}")


def json_bytes(document: Mapping[str, Any]) -> bytes:
    return (json.dumps(document, indent=2, allow_nan=False) + "\n").encode("utf-8")


def write_manifest(
    folder: Path,
    axis_keys: Sequence[str],
    rows: Sequence[Mapping[str, str]],
    sweep: Mapping[str, Any] | None = None,
) -> None:
    """Write runs.csv (and sweep.json when given) into ``folder``, atomically."""
    files = [(folder / RUNS_CSV, runs_csv_bytes(axis_keys, rows))]
    if sweep is not None:
        files.append((folder / SWEEP_JSON, json_bytes(sweep)))
    write_files_atomically(files)


def read_sweep_json(folder: Path) -> dict[str, Any]:
    """A sweep folder's sweep.json (at most `MAX_SWEEP_JSON_BYTES`), of this version.

    Raises:
        InputError: missing, too large, or not a sweep.json jerkplan wrote.
    """
    path = folder / SWEEP_JSON
    if not path.exists() and not path.is_symlink():
        raise InputError("not a sweep folder: no sweep.json", file=folder)
    data = read_json_object(path, "sweep.json", MAX_SWEEP_JSON_BYTES)
    if data.get("schema_version") != MANIFEST_VERSION:
        raise InputError(
            f"expected a sweep.json of version {MANIFEST_VERSION} written by jerkplan", file=path
        )
    return data
