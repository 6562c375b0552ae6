"""Solve one run wherever an executor sends it, and return the files' bytes to the client.

The worker writes nothing the client can see: it writes the result into a private temporary
folder with the very writer ``jerkplan solve`` uses (so the bytes are the same), reads the
bytes back and returns them; the client writes them into the sweep's folder.
"""

from __future__ import annotations

import os
import signal
import socket
import tempfile
import time
import traceback
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from jerkplan.batch.plan import RunTask

BLAS_THREAD_VARIABLES = (
    "OMP_NUM_THREADS",
    "OPENBLAS_NUM_THREADS",
    "MKL_NUM_THREADS",
    "BLIS_NUM_THREADS",
    "VECLIB_MAXIMUM_THREADS",
    "NUMEXPR_NUM_THREADS",
)
"""Environment variables that cap the threads of numpy's BLAS and friends."""

COMPLETE = ("feasible", "infeasible")
"""Statuses of a run that finished and whose result is final."""


@dataclass(frozen=True)
class RunOutput:
    """What a worker sends back for one run.

    Attributes:
        index, name: the run.
        status: ``feasible``, ``infeasible``, ``interrupted`` or ``failed``.
        exit_code: what ``jerkplan solve`` would have exited with: 0, 3, 130 or 1.
        csv, json: the bytes of result.csv and result.json (None when failed or interrupted).
        files: any other file of the result, as (name in the run folder, bytes): a front
            run's ``result-front.csv``.
        error: the failure, one line (None unless failed).
        host: ``hostname/pid`` of the worker process.
        wall_time_s: seconds the run took on the worker.
    """

    index: int
    name: str
    status: str
    exit_code: int
    csv: bytes | None
    json: bytes | None
    error: str | None
    host: str
    wall_time_s: float
    files: tuple[tuple[str, bytes], ...] = ()


def init_worker(blas_threads: int | None) -> None:
    """Process start-up of a pool worker: one BLAS thread (set before numpy loads), and
    Ctrl-C and SIGTERM left to the client, which ends the workers itself."""
    if blas_threads is not None:
        for variable in BLAS_THREAD_VARIABLES:
            os.environ[variable] = str(blas_threads)
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_IGN)


def host_label() -> str:
    return f"{socket.gethostname()}/{os.getpid()}"


def run_task(task: RunTask) -> RunOutput:
    """Solve ``task`` and return its files' bytes; an unexpected error becomes ``failed``."""
    from threadpoolctl import threadpool_limits

    from jerkplan.api import solve
    from jerkplan.errors import ExitCode, JerkplanError

    started = time.perf_counter()

    def output(
        status: str,
        code: int,
        csv: bytes | None = None,
        json: bytes | None = None,
        error: str | None = None,
        files: tuple[tuple[str, bytes], ...] = (),
    ) -> RunOutput:
        return RunOutput(
            index=task.index,
            name=task.name,
            status=status,
            exit_code=code,
            csv=csv,
            json=json,
            error=error,
            host=host_label(),
            wall_time_s=time.perf_counter() - started,
            files=files,
        )

    try:
        # one BLAS thread wherever the run is: a multi-threaded BLAS sums in another order, and
        # the same seed would not give the same bytes on every executor
        with threadpool_limits(limits=1):
            solution = solve(task.problem, **task.solve)
        if solution.interrupted:
            return output("interrupted", int(ExitCode.INTERRUPTED))
        files: tuple[tuple[str, bytes], ...] = ()
        with tempfile.TemporaryDirectory(prefix="jerkplan-run-") as folder:
            written = solution.write(Path(folder) / "result.csv")
            if written.front_csv is not None:
                files = ((written.front_csv.name, written.front_csv.read_bytes()),)
            csv, json = written.csv_path.read_bytes(), written.json_path.read_bytes()
            status = written.summary.status
    except JerkplanError as exc:
        return output("failed", int(exc.exit_code), error=f"{exc.label}: {exc}")
    except Exception as exc:  # a bug: the run is named in the manifest, the others go on
        last = traceback.extract_tb(exc.__traceback__)[-1]
        where = f" ({Path(last.filename).name}:{last.lineno})"
        return output("failed", int(ExitCode.BUG), error=f"{type(exc).__name__}: {exc}{where}")
    code = ExitCode.OK if status == "feasible" else ExitCode.INFEASIBLE
    return output(status, int(code), csv=csv, json=json, files=files)
