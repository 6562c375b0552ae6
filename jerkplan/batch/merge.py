"""``jerkplan sweep --merge``: join the folders of a sweep's shards into one sweep folder.

The merged folder holds every run folder and a manifest with every row, the same as the
sweep run unsharded would have written, timing and host fields aside
(`jerkplan.batch.manifest.TIMING_AND_HOST_FIELDS`).
"""

from __future__ import annotations

import contextlib
import os
import shutil
import tempfile
from pathlib import Path
from typing import Any

from jerkplan.batch.manifest import (
    MANIFEST_VERSION,
    RUNS_CSV,
    SWEEP_JSON,
    front_of_row,
    json_bytes,
    read_manifest,
    read_sweep_json,
    runs_csv_bytes,
)
from jerkplan.batch.sweep import exit_code_of
from jerkplan.errors import InputError

UNFINISHED = ("pending", "interrupted")


def merge_shards(shards: list[Path], output: Path) -> tuple[list[dict[str, str]], int]:
    """Merge the shard folders into ``output`` (which must not exist, or be empty).

    Returns:
        The merged rows and the exit code the sweep would have had (0, 1 or 3).

    Raises:
        InputError: a folder that is not a shard of the same sweep (another sweep hash), a
            shard given twice or missing, a shard with runs not finished (resume it first),
            or an output folder that exists and is not empty. Nothing is written then.
    """
    if not shards:
        raise InputError("give the shard folders to merge", field="--merge")
    if output.exists() and (not output.is_dir() or any(output.iterdir())):
        raise InputError("the merged folder exists and is not empty", file=output)
    documents = [read_sweep_json(shard) for shard in shards]
    first = documents[0]
    seen: dict[int, Path] = {}
    count = None
    for shard, document in zip(shards, documents, strict=True):
        if document.get("sweep_hash") != first.get("sweep_hash"):
            raise InputError(
                f"a shard of another sweep than {shards[0]} (or of another jerkplan version)",
                file=shard,
            )
        info = document.get("shard")
        if not isinstance(info, dict):
            raise InputError("not a shard: sweep.json has no shard", file=shard)
        index, total = int(info["index"]), int(info["count"])
        if count is not None and total != count:
            raise InputError(f"shard {index}/{total} of a {count}-way split", file=shard)
        count = total
        if index in seen:
            raise InputError(f"shard {index}/{total} is also {seen[index]}", file=shard)
        seen[index] = shard
    assert count is not None
    missing = [str(i) for i in range(1, count + 1) if i not in seen]
    if missing:
        raise InputError(f"shards {', '.join(missing)} of {count} are missing", field="--merge")
    rows: list[dict[str, str]] = []
    owners: dict[str, Path] = {}
    axis_keys: tuple[str, ...] = ()
    for shard in shards:
        manifest = read_manifest(shard / RUNS_CSV)
        axis_keys = manifest.axis_keys
        for row in manifest.rows:
            if row["status"] in UNFINISHED:
                raise InputError(
                    f"run {row['run']} is {row['status']}: finish the shard with --resume first",
                    file=shard,
                )
            owners[row["run"]] = shard
        rows.extend(manifest.rows)
    if len(rows) != int(first["count"]):
        raise InputError(f"the shards hold {len(rows)} runs, the sweep {first['count']}")
    merged = _merged_document(first, documents, shards, rows)
    _write(output, owners, rows, axis_keys, merged)
    ordered = sorted(rows, key=lambda row: int(row["index"]))
    return ordered, exit_code_of(ordered, interrupted=False)


def _merged_document(
    first: dict[str, Any],
    documents: list[dict[str, Any]],
    shards: list[Path],
    rows: list[dict[str, str]],
) -> dict[str, Any]:
    document = {**first, "shard": None}
    by_index = {int(row["index"]): row for row in rows}
    document["runs"] = [  # a front run's summary, from whichever shard ran it
        {**entry, "front": front_of_row(by_index[int(entry["index"])])}
        if "front" in entry
        else entry
        for entry in first["runs"]
    ]
    document["run"] = {
        "merged_from": [
            {"folder": str(shard.resolve()), "shard": doc["shard"], "run": doc.get("run")}
            for shard, doc in sorted(
                zip(shards, documents, strict=True), key=lambda pair: pair[1]["shard"]["index"]
            )
        ],
    }
    document["schema_version"] = MANIFEST_VERSION
    return document


def _write(
    output: Path,
    owners: dict[str, Path],
    rows: list[dict[str, str]],
    axis_keys: tuple[str, ...],
    document: dict[str, Any],
) -> None:
    """Build the merged folder beside ``output`` and rename it into place: all or nothing."""
    parent = output.resolve().parent
    parent.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(prefix=f".{output.name}.", dir=parent))
    try:
        for name, shard in owners.items():
            if (shard / name).is_dir():
                shutil.copytree(shard / name, staging / name)
        (staging / RUNS_CSV).write_bytes(runs_csv_bytes(axis_keys, rows))
        (staging / SWEEP_JSON).write_bytes(json_bytes(document))
        if output.exists():
            output.rmdir()  # empty, checked above
        os.replace(staging, output)
    finally:
        with contextlib.suppress(FileNotFoundError):
            shutil.rmtree(staging)
