"""``jerkplan sweep --merge``: join the folders of a sweep's shards into one sweep folder.

The merged folder holds every run folder and a manifest with every row, the same as the
sweep run unsharded would have written, timing and host fields aside
(`jerkplan.batch.manifest.TIMING_AND_HOST_FIELDS`).

A shard folder is input like any other: its sweep.json, runs.csv and run folders are read
through the bounded readers, every run name is checked against the sweep's own list (and
the rule of `jerkplan.batch.naming.is_run_name`) before it is joined to a folder, every
row's claims are checked against the files it names, and only the files a run writes
(regular files, not links) are copied.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from jerkplan.batch.artifacts import MAX_RESULT_JSON_BYTES, MAX_RUNS, optional_json_object
from jerkplan.batch.folder import FolderLock, claimed_folder
from jerkplan.batch.manifest import (
    MANIFEST_VERSION,
    RESULT_CSV,
    RESULT_FRONT_CSV,
    RESULT_JSON,
    RUN_JSON,
    RUNS_CSV,
    SWEEP_JSON,
    RunRecord,
    front_of_row,
    json_bytes,
    read_manifest,
    read_sweep_json,
    runs_csv_bytes,
)
from jerkplan.batch.naming import is_run_name
from jerkplan.batch.sweep import exit_code_of
from jerkplan.batch.worker import COMPLETE
from jerkplan.errors import InputError

UNFINISHED = ("pending", "interrupted")


@dataclass(frozen=True)
class _Entry:
    """A run as the sweep's sweep.json lists it."""

    index: int
    name: str
    problem_hash: str


def _int(value: Any) -> int | None:
    return value if isinstance(value, int) and not isinstance(value, bool) else None


def _entries(document: dict[str, Any], shard: Path) -> dict[int, _Entry]:
    """sweep.json's ``runs``, checked: indices 0..count-1, distinct safe names."""
    path = shard / SWEEP_JSON
    runs, count = document.get("runs"), _int(document.get("count"))
    if not isinstance(runs, list) or count is None or count != len(runs) or count > MAX_RUNS:
        raise InputError(
            f"expected 'count' and as many 'runs' (at most {MAX_RUNS}) as jerkplan writes",
            file=path,
        )
    entries: dict[int, _Entry] = {}
    names: set[str] = set()
    for position, entry in enumerate(runs):
        if not isinstance(entry, dict):
            raise InputError("expected an object per run", file=path, field=f"runs[{position}]")
        index, name, digest = _int(entry.get("index")), entry.get("run"), entry.get("problem_hash")
        if index != position or not isinstance(name, str) or not isinstance(digest, str):
            raise InputError(
                f"expected index {position}, a run name and a problem hash",
                file=path,
                field=f"runs[{position}]",
            )
        if not is_run_name(name) or name in names:
            raise InputError(
                f"not a run folder name jerkplan writes, or given twice: {name[:60]!r}",
                file=path,
                field=f"runs[{position}].run",
            )
        names.add(name)
        entries[index] = _Entry(index, name, digest)
    return entries


def _shard_block(document: dict[str, Any], shard: Path, runs: int) -> tuple[int, int]:
    info = document.get("shard")
    if not isinstance(info, dict):
        raise InputError("not a shard: sweep.json has no shard", file=shard)
    index, total = _int(info.get("index")), _int(info.get("count"))
    if index is None or total is None or not 1 <= index <= total <= max(runs, 1):
        raise InputError(
            f"expected a shard {{index: I, count: N}} with 1 <= I <= N <= {max(runs, 1)} "
            f"(the runs of the sweep), found {str(info)[:60]}",
            file=shard / SWEEP_JSON,
            field="shard",
        )
    return index, total


def _check_shards(shards: list[Path], documents: list[dict[str, Any]]) -> dict[int, _Entry]:
    """Every folder a shard of the first one's sweep, each of 1..N once; the sweep's runs."""
    first = documents[0]
    entries = _entries(first, shards[0])
    seen: dict[int, Path] = {}
    count = None
    for shard, document in zip(shards, documents, strict=True):
        digest = document.get("sweep_hash")
        if not isinstance(digest, str) or digest != first.get("sweep_hash"):
            raise InputError(
                f"a shard of another sweep than {shards[0]} (or of another jerkplan version)",
                file=shard,
            )
        if document is not first and _entries(document, shard) != entries:
            raise InputError(f"its sweep.json lists other runs than {shards[0]}'s", file=shard)
        index, total = _shard_block(document, shard, len(entries))
        if count is not None and total != count:
            raise InputError(f"shard {index}/{total} of a {count}-way split", file=shard)
        count = total
        if index in seen:
            raise InputError(f"shard {index}/{total} is also {seen[index]}", file=shard)
        seen[index] = shard
    assert count is not None
    if len(seen) < count:
        missing = []
        for i in range(1, count + 1):
            if i not in seen:
                missing.append(str(i))
            if len(missing) > 5:
                missing[-1] = "..."
                break
        raise InputError(f"shards {', '.join(missing)} of {count} are missing", field="--merge")
    return entries


def _run_files(shard: Path, row: dict[str, str], entry: _Entry) -> list[Path]:
    """The files of a finished run to copy, after checking the row's claims against them.

    Raises:
        InputError: a run folder that is a link or misses a file its status needs, or
            whose run.json or result.json disagrees with the manifest.
    """
    folder = shard / entry.name
    manifest = shard / RUNS_CSV

    def bad(message: str) -> InputError:
        return InputError(f"run {entry.name}: {message}", file=manifest)

    if not folder.exists():
        if row["status"] in COMPLETE:
            raise bad("its folder is missing")
        return []
    if folder.is_symlink() or not folder.is_dir():
        raise bad("its folder is a link or not a folder")
    record = RunRecord.read(folder / RUN_JSON)
    if record is not None and (
        record.status != row["status"]
        or record.problem_hash != entry.problem_hash
        or record.run != entry.name
        or record.index != entry.index
    ):
        raise bad(f"its {RUN_JSON} says another status, run or problem than the manifest")
    names = [RUN_JSON] if record is not None else []
    if row["status"] in COMPLETE:
        result = optional_json_object(folder / RESULT_JSON, "result.json", MAX_RESULT_JSON_BYTES)
        if record is None or result is None or result.get("status") != row["status"]:
            raise bad(f"{row['status']} in the manifest, but its run.json or result.json is not")
        names += [RESULT_CSV, RESULT_JSON]
        if row.get("front_size") or "front" in result:
            names.append(RESULT_FRONT_CSV)
    files = [folder / name for name in names]
    for path in files:
        if path.is_symlink() or not path.is_file():
            raise bad(f"{path.name} is missing, a link or not a file")
    return files


def _check_row(
    row: dict[str, str], entries: dict[int, _Entry], shard: Path, split: tuple[int, int]
) -> _Entry:
    manifest = shard / RUNS_CSV
    index = int(row["index"])
    entry = entries.get(index)
    if entry is None or entry.name != row["run"] or entry.problem_hash != row["problem_hash"]:
        raise InputError(
            f"run {row['run']} (index {index}) is not the sweep's run of that index",
            file=manifest,
        )
    if index % split[1] != split[0] - 1:
        raise InputError(f"run {row['run']} is not of shard {split[0]}/{split[1]}", file=manifest)
    if row["status"] in UNFINISHED:
        raise InputError(
            f"run {row['run']} is {row['status']}: finish the shard with --resume first",
            file=shard,
        )
    try:
        front_of_row(row)
    except (ValueError, TypeError, KeyError):
        raise InputError(f"run {row['run']}: its front cells are not JSON", file=manifest) from None
    return entry


def merge_shards(shards: list[Path], output: Path) -> tuple[list[dict[str, str]], int]:
    """Merge the shard folders into ``output`` (which must not exist, or be empty).

    Returns:
        The merged rows and the exit code the sweep would have had (0, 1 or 3).

    Raises:
        InputError: a folder that is not a shard of the same sweep (another sweep hash), a
            shard given twice or missing, a shard with runs not finished (resume it first),
            a manifest whose rows or files disagree with the sweep, or an output folder that
            exists and is not empty or is being written. Nothing is written then.
    """
    if not shards:
        raise InputError("give the shard folders to merge", field="--merge")
    if len(shards) > MAX_RUNS:
        raise InputError(f"more than {MAX_RUNS} shard folders", field="--merge")
    documents = [read_sweep_json(shard) for shard in shards]
    entries = _check_shards(shards, documents)
    rows: list[dict[str, str]] = []
    files: dict[int, list[Path]] = {}
    axis_keys: tuple[str, ...] | None = None
    for shard, document in zip(shards, documents, strict=True):
        manifest = read_manifest(shard / RUNS_CSV)
        if axis_keys is not None and manifest.axis_keys != axis_keys:
            raise InputError(
                "its runs.csv has other axes than the other shards'", file=manifest.path
            )
        axis_keys = manifest.axis_keys
        split = (document["shard"]["index"], document["shard"]["count"])
        for row in manifest.rows:
            entry = _check_row(row, entries, shard, split)
            if entry.index in files:
                raise InputError(f"run {entry.name} is listed twice", file=manifest.path)
            files[entry.index] = _run_files(shard, row, entry)
        rows.extend(manifest.rows)
    if len(rows) != len(entries):
        raise InputError(
            f"the shards hold {len(rows)} runs, the sweep {len(entries)}", field="--merge"
        )
    assert axis_keys is not None
    merged = _merged_document(documents[0], documents, shards, rows)
    with claimed_folder(output, resume=False) as lock:
        _write(output, lock, entries, files, rows, axis_keys, merged)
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
    lock: FolderLock,
    entries: dict[int, _Entry],
    files: dict[int, list[Path]],
    rows: list[dict[str, str]],
    axis_keys: tuple[str, ...],
    document: dict[str, Any],
) -> None:
    """Build the merged folder beside ``output`` and rename it into place: all or nothing."""
    parent = output.resolve().parent
    staging = Path(tempfile.mkdtemp(prefix=f".{output.name}.", dir=parent))
    try:
        for index, paths in files.items():
            if not paths:
                continue
            target = staging / entries[index].name
            target.mkdir()
            for path in paths:
                shutil.copyfile(path, target / path.name, follow_symlinks=False)
        (staging / RUNS_CSV).write_bytes(runs_csv_bytes(axis_keys, rows))
        (staging / SWEEP_JSON).write_bytes(json_bytes(document))
        lock.move_into(staging)  # the lock goes with the folder: held until we are done
        try:
            os.replace(staging, output)  # output holds nothing now: replaced whole
        except OSError as exc:
            lock.move_into(output)
            raise InputError(
                f"cannot put the merged folder in place: {exc.strerror or exc}", file=output
            ) from None
        lock.path = output / lock.path.name
    except OSError as exc:
        raise InputError(
            f"cannot write the merged folder: {exc.strerror or exc}", file=output
        ) from None
    finally:
        with contextlib.suppress(FileNotFoundError):
            shutil.rmtree(staging)
