"""Drive a sweep: validate every run, skip what ``--resume`` finds done, run the rest on an
executor, write each result as it comes back and keep the manifest current.

A `KeyboardInterrupt` (Ctrl-C; the command line raises one for SIGTERM too, see
`jerkplan.cli.signals`) stops the sweep: finished runs are kept, the runs in flight are marked
``interrupted`` and those not started ``pending`` (``--resume`` runs both), the manifest is
written and the sweep ends with exit code 130.
"""

from __future__ import annotations

import contextlib
import datetime
import re
import signal
import threading
import time
from collections import deque
from collections.abc import Callable, Iterator, Mapping
from concurrent.futures import FIRST_COMPLETED, Executor, Future, wait
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from jerkplan.batch.artifacts import MAX_RESULT_JSON_BYTES, optional_json_object
from jerkplan.batch.executors import check_scheduler, open_executor
from jerkplan.batch.folder import claimed_folder
from jerkplan.batch.manifest import (
    MANIFEST_VERSION,
    RESULT_CSV,
    RESULT_FRONT_CSV,
    RESULT_JSON,
    RUN_JSON,
    RunRecord,
    front_of_row,
    front_summary,
    run_row,
    write_manifest,
)
from jerkplan.batch.plan import PlannedRun, plan_sweep, shard_of, sweep_hash
from jerkplan.batch.spec import SweepSpec
from jerkplan.batch.worker import COMPLETE, RunOutput, host_label, run_task
from jerkplan.errors import ExitCode, InputError, JerkplanError
from jerkplan.output.atomic import write_files_atomically
from jerkplan.problem.overrides import recorded
from jerkplan.version import __version__

MAX_SHARDS = 100_000
"""Most shards a sweep may be split into (one run each, at most)."""
_SHARD = re.compile(r"\s*([0-9]{1,6})\s*/\s*([0-9]{1,6})\s*", re.ASCII)


@dataclass(frozen=True)
class SweepOptions:
    """How to run a sweep (the ``jerkplan sweep`` options).

    Attributes:
        output: the sweep's folder.
        resume: reuse a folder, skipping runs whose result is complete and unchanged.
        shard: ``(i, n)``: run only shard i of n (1-based).
        workers: local worker processes (None: the number of cores; 1: this process).
        scheduler: ``local`` or a Dask scheduler address; None for the local workers.
    """

    output: Path
    resume: bool = False
    shard: tuple[int, int] | None = None
    workers: int | None = None
    scheduler: str | None = None


@dataclass
class SweepOutcome:
    """How a sweep ended."""

    folder: Path
    rows: list[dict[str, str]]
    exit_code: int
    interrupted: bool
    skipped: int
    executor: str
    counts: dict[str, int] = field(default_factory=dict)


ProgressCallback = Callable[[dict[str, str], int, int], None]
"""Called with each finished run's row, the runs done so far and the total."""


def parse_shard(text: str) -> tuple[int, int]:
    """``"2/4"`` -> ``(2, 4)``.

    Raises:
        InputError: not ``I/N`` with 1 <= I <= N.
    """
    match = _SHARD.fullmatch(text)
    if match is not None:
        i, n = int(match.group(1)), int(match.group(2))
        if 1 <= i <= n <= MAX_SHARDS:
            return i, n
    found = text if len(text) <= 40 else f"{text[:35]} ..."
    raise InputError(
        f"expected I/N with 1 <= I <= N <= {MAX_SHARDS}, such as 1/4, found {found!r}",
        field="--shard",
    )


def exit_code_of(rows: list[dict[str, str]], interrupted: bool) -> int:
    """130 if interrupted; else 1 if any run failed (whatever its error: a bug, a full disk,
    a worker killed); else 3 if any run is infeasible (or not finished); else 0."""
    if interrupted:
        return int(ExitCode.INTERRUPTED)
    if any(row["status"] == "failed" for row in rows):
        return int(ExitCode.BUG)
    if any(row["status"] != "feasible" for row in rows):
        return int(ExitCode.INFEASIBLE)
    return int(ExitCode.OK)


def _versions() -> dict[str, str]:
    import numpy
    import pinocchio

    return {"jerkplan": __version__, "pinocchio": pinocchio.__version__, "numpy": numpy.__version__}


def run_entries(
    runs: list[PlannedRun], rows: Mapping[int, Mapping[str, str]] | None = None
) -> list[dict[str, Any]]:
    """sweep.json's ``runs``: index, name, overrides, seed and problem hash of each run; a
    front run also has its ``objectives`` and ``front``: its summary from ``rows`` (runs.csv
    rows by index; None until the run is done)."""
    entries = []
    for planned in runs:
        entry: dict[str, Any] = {
            "index": planned.spec.index,
            "run": planned.spec.name,
            "overrides": planned.task.problem.overrides,
            "seed": planned.seed,
            "problem_hash": planned.problem_hash,
        }
        if planned.task.problem.has_front:
            row = (rows or {}).get(planned.spec.index)
            entry["objectives"] = list(planned.task.problem.objectives)
            entry["front"] = None if row is None else front_of_row(row)
        entries.append(entry)
    return entries


def sweep_document(
    spec: SweepSpec,
    runs: list[PlannedRun],
    shard: tuple[int, int] | None,
    run: dict[str, Any],
    rows: Mapping[int, Mapping[str, str]] | None = None,
) -> dict[str, Any]:
    """sweep.json: the sweep as understood, every run's overrides, seed and hash (and a front
    run's summary, from ``rows``: runs.csv rows by index)."""
    return {
        "schema_version": MANIFEST_VERSION,
        "sweep_file": str(spec.path.resolve()),
        "problem": str(spec.problem),
        "set": recorded(spec.fixed),
        "dimensions": [
            {
                "kind": dimension.kind,
                "paths": [spec_key for spec_key in _keys(dimension.paths)],
                "values": [list(step) for step in dimension.values],
            }
            for dimension in spec.dimensions
        ],
        "axes": list(spec.axis_keys),
        "solve": spec.solve,
        "count": len(runs),
        "sweep_hash": sweep_hash(runs),
        "runs": run_entries(runs, rows),
        "shard": None if shard is None else {"index": shard[0], "count": shard[1]},
        "versions": _versions(),
        "run": run,
    }


def _keys(paths: tuple[Any, ...]) -> list[str]:
    from jerkplan.problem.schema_errors import format_field

    return [format_field(path) for path in paths]


def _utc_now() -> str:
    return datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%dT%H:%M:%SZ")


@contextlib.contextmanager
def _uninterruptible() -> Iterator[None]:
    """Ctrl-C and SIGTERM wait while the manifest is written after an interruption."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = {s: signal.signal(s, signal.SIG_IGN) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, handler)


def _completed_row(planned: PlannedRun, folder: Path) -> dict[str, str] | None:
    """The row of a run whose folder holds a complete result of the same problem, or None."""
    run_folder = folder / planned.spec.name
    record = RunRecord.read(run_folder / RUN_JSON)
    if (
        record is None
        or record.status not in COMPLETE
        or record.problem_hash != planned.problem_hash
    ):
        return None
    result = optional_json_object(run_folder / RESULT_JSON, "result.json", MAX_RESULT_JSON_BYTES)
    if result is None or result.get("status") != record.status:
        return None
    needed = [RESULT_CSV, *([RESULT_FRONT_CSV] if "front" in result else [])]
    if not all(_regular_file(run_folder / name) for name in needed):
        return None
    try:
        return _row(planned, record.status, record, result)
    except (KeyError, TypeError, ValueError, AttributeError):  # a result.json edited by hand
        return None


def _regular_file(path: Path) -> bool:
    return path.is_file() and not path.is_symlink()


def _row(
    planned: PlannedRun,
    status: str,
    record: RunRecord | None = None,
    result: dict[str, Any] | None = None,
) -> dict[str, str]:
    return run_row(
        planned.spec.index,
        planned.spec.name,
        planned.spec.axis_values,
        seed=planned.seed,
        status=status,
        problem_hash=planned.problem_hash,
        record=record,
        result=result,
    )


def _record_of(planned: PlannedRun, output: RunOutput) -> RunRecord:
    return RunRecord(
        run=planned.spec.name,
        index=planned.spec.index,
        status=output.status,
        exit_code=output.exit_code,
        problem_hash=planned.problem_hash,
        overrides=planned.task.problem.overrides,
        seed=planned.seed,
        host=output.host,
        wall_time_s=output.wall_time_s,
        error=output.error,
    )


def _store(planned: PlannedRun, output: RunOutput, folder: Path) -> dict[str, str]:
    """Write what a worker returned into the run's folder; its manifest row.

    Raises:
        InputError: a file could not be written (a full disk, a permission).
    """
    import json

    run_folder = folder / planned.spec.name
    record = _record_of(planned, output)
    if output.csv is not None and output.json is not None:
        result = json.loads(output.json)
        record = replace(record, front=front_summary(result))
        write_files_atomically(
            [
                (run_folder / RESULT_CSV, output.csv),
                (run_folder / RESULT_JSON, output.json),
                *((run_folder / name, data) for name, data in output.files),
                (run_folder / RUN_JSON, record.to_bytes()),
            ]
        )
        return _row(planned, output.status, record, result)
    for stale in (RESULT_CSV, RESULT_JSON, RESULT_FRONT_CSV):
        with contextlib.suppress(FileNotFoundError):
            (run_folder / stale).unlink()
    write_files_atomically([(run_folder / RUN_JSON, record.to_bytes())])
    return _row(planned, output.status, record)


def _store_or_fail(planned: PlannedRun, output: RunOutput, folder: Path) -> dict[str, str]:
    """`_store`; a result that cannot be written (a full disk) fails its run instead of the
    sweep: the run is ``failed`` with the reason, and its run.json is written if it can be."""
    try:
        return _store(planned, output, folder)
    except InputError as exc:
        failed = replace(
            output,
            status="failed",
            exit_code=int(ExitCode.BUG),
            csv=None,
            json=None,
            files=(),
            error=f"cannot store the result: {exc}",
        )
        try:
            return _store(planned, failed, folder)
        except InputError:
            return _row(planned, "failed", _record_of(planned, failed))


class ManifestWriteError(JerkplanError):
    """runs.csv or sweep.json could not be written (a full disk): exit 1, the runs stored so
    far are kept and ``--resume`` continues."""

    exit_code = ExitCode.BUG
    label = "failed"


def _write_manifest(folder: Path, *args: Any) -> None:
    try:
        write_manifest(folder, *args)
    except InputError as exc:
        raise ManifestWriteError(f"{exc}; the runs stored so far are kept: --resume") from None


def _failure(planned: PlannedRun, error: BaseException) -> RunOutput:
    """A run whose executor failed it (a worker died, a scheduler error)."""
    return RunOutput(
        index=planned.spec.index,
        name=planned.spec.name,
        status="failed",
        exit_code=int(ExitCode.BUG),
        csv=None,
        json=None,
        error=f"{type(error).__name__}: {error}",
        host=host_label(),
        wall_time_s=0.0,
    )


def _submit(executor: Executor, run: PlannedRun) -> Future[RunOutput]:
    """Submit ``run``; an executor that refuses it (a broken pool) fails that run only."""
    try:
        return executor.submit(run_task, run.task)
    except Exception as exc:
        future: Future[RunOutput] = Future()
        future.set_exception(exc)
        return future


def run_sweep(
    spec: SweepSpec,
    options: SweepOptions,
    on_run: ProgressCallback | None = None,
    on_start: Callable[[int, int, str], None] | None = None,
) -> SweepOutcome:
    """Run the sweep ``spec`` as ``options`` say; see the module docstring.

    Args:
        on_run: told of each run as it finishes.
        on_start: told the number of runs of this shard, how many are already done, and
            the executor, before the first run starts.

    Raises:
        InputError: a bad sweep (any run's problem), a folder that exists without
            ``--resume``, or a bad executor option; nothing is written then.
    """
    check_scheduler(options.scheduler)  # before any work: a bad option is refused at once
    planned = plan_sweep(spec)
    mine = shard_of(planned, options.shard)
    with claimed_folder(options.output, resume=options.resume):
        return _run_claimed(spec, planned, mine, options, on_run, on_start)


def _run_claimed(
    spec: SweepSpec,
    planned: list[PlannedRun],
    mine: list[PlannedRun],
    options: SweepOptions,
    on_run: ProgressCallback | None,
    on_start: Callable[[int, int, str], None] | None,
) -> SweepOutcome:
    """`run_sweep` in its folder, which this process holds."""
    folder = options.output
    rows: dict[int, dict[str, str]] = {}
    todo: deque[PlannedRun] = deque()
    for run in mine:
        done = _completed_row(run, folder) if options.resume else None
        if done is not None:
            rows[run.spec.index] = done
        else:
            rows[run.spec.index] = _row(run, "pending")
            todo.append(run)
    skipped = len(mine) - len(todo)
    started_utc, clock = _utc_now(), time.perf_counter()
    interrupted = False

    with open_executor(options.workers, options.scheduler, len(todo)) as opened:
        run_block: dict[str, Any] = {
            "executor": opened.description,
            "client": host_label(),
            "started_utc": started_utc,
            "resumed": options.resume,
            "skipped": skipped,
        }
        _write_manifest(
            folder,
            spec.axis_keys,
            list(rows.values()),
            sweep_document(spec, planned, options.shard, run_block),
        )
        if on_start is not None:
            on_start(len(mine), skipped, opened.description)
        in_flight: dict[Future[RunOutput], PlannedRun] = {}
        handled: set[Future[RunOutput]] = set()
        finished = skipped

        def handle(future: Future[RunOutput], run: PlannedRun) -> bool:
            """Store a finished run; False when it reports an interruption."""
            nonlocal finished
            try:
                output = future.result()
            except Exception as exc:
                output = _failure(run, exc)
            if output.status == "interrupted":
                rows[run.spec.index] = _row(run, "interrupted")
                return False
            rows[run.spec.index] = _store_or_fail(run, output, folder)
            handled.add(future)
            finished += 1
            _write_manifest(folder, spec.axis_keys, list(rows.values()))
            if on_run is not None:
                on_run(rows[run.spec.index], finished, len(mine))
            return True

        try:
            while (todo or in_flight) and not interrupted:
                while todo and len(in_flight) < opened.capacity:
                    run = todo.popleft()
                    in_flight[_submit(opened.executor, run)] = run
                finished_now, _ = wait(list(in_flight), return_when=FIRST_COMPLETED)
                for future in finished_now:
                    if not handle(future, in_flight[future]):
                        interrupted = True
                    del in_flight[future]
        except KeyboardInterrupt:
            interrupted = True
        if interrupted:
            with _uninterruptible():
                for future, run in list(in_flight.items()):
                    if future in handled:  # stored before the signal cut the loop short
                        continue
                    if future.done() and not future.cancelled():
                        handle(future, run)
                    else:
                        rows[run.spec.index] = _row(run, "interrupted")
                opened.stop()
    ordered = [rows[run.spec.index] for run in mine]
    run_block.update(
        {
            "finished_utc": _utc_now(),
            "wall_time_s": time.perf_counter() - clock,
            "interrupted": interrupted,
        }
    )
    with _uninterruptible():
        _write_manifest(
            folder,
            spec.axis_keys,
            ordered,
            sweep_document(spec, planned, options.shard, run_block, rows),
        )
    counts: dict[str, int] = {}
    for row in ordered:
        counts[row["status"]] = counts.get(row["status"], 0) + 1
    return SweepOutcome(
        folder=folder,
        rows=ordered,
        exit_code=exit_code_of(ordered, interrupted),
        interrupted=interrupted,
        skipped=skipped,
        executor=opened.description,
        counts=counts,
    )
