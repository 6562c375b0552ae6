"""Where a sweep's runs are solved, all behind `concurrent.futures.Executor`.

- one worker (``--workers 1``): in this process, one run after the other;
- a local process pool (``--workers N``, default: the number of cores), each worker a fresh
  (spawned) process with one BLAS thread (`jerkplan.batch.pool`: a worker that dies fails
  the run it held, and only that one);
- Dask's distributed scheduler (``--scheduler tcp://HOST:PORT`` for a running cluster,
  ``--scheduler local`` for a `LocalCluster` on 127.0.0.1), from the ``jerkplan[dask]`` extra.

The client sends each run its resolved problem and receives its files' bytes, so workers
need jerkplan installed but no shared file system.
"""

from __future__ import annotations

import contextlib
import logging
import os
import re
from collections.abc import Callable, Iterator
from concurrent.futures import Executor, Future
from dataclasses import dataclass
from typing import ParamSpec, TypeVar

from jerkplan.batch.pool import WorkerPool
from jerkplan.batch.worker import BLAS_THREAD_VARIABLES
from jerkplan.errors import InputError

P = ParamSpec("P")
T = TypeVar("T")

_ADDRESS = re.compile(r"tcp://[A-Za-z0-9.\-\[\]:]{1,255}:[0-9]{1,5}", re.ASCII)
"""The scheduler addresses supported: plain TCP. TLS (``tls://``) needs Dask's security
settings, which jerkplan does not take; ``ucx://``, ``ws://`` and ``inproc://`` are refused."""


class SerialExecutor(Executor):
    """Runs each call in this process, at once, when it is submitted."""

    def submit(self, fn: Callable[P, T], /, *args: P.args, **kwargs: P.kwargs) -> Future[T]:
        future: Future[T] = Future()
        try:
            result = fn(*args, **kwargs)
        except Exception as exc:
            future.set_exception(exc)
        else:
            future.set_result(result)
        return future


@dataclass
class OpenExecutor:
    """An executor ready for runs.

    Attributes:
        executor: where to submit runs.
        capacity: how many runs to keep in flight (the workers' slots).
        description: what it is, for sweep.json and the console.
        stop: end every worker at once, dropping what they run (Ctrl-C, SIGTERM).
    """

    executor: Executor
    capacity: int
    description: str
    stop: Callable[[], None]


def default_workers() -> int:
    return os.cpu_count() or 1


@contextlib.contextmanager
def _process_pool(workers: int) -> Iterator[OpenExecutor]:
    pool = WorkerPool(workers, blas_threads=1)
    try:
        yield OpenExecutor(pool, workers, f"process pool, {workers} workers", pool.kill)
    finally:
        pool.shutdown(wait=True, cancel_futures=True)


@contextlib.contextmanager
def _dask(scheduler: str, workers: int) -> Iterator[OpenExecutor]:
    try:
        from distributed import Client, LocalCluster
    except ImportError:
        raise InputError(
            "the Dask executor needs the dask extra: pip install 'jerkplan[dask]'",
            field="--scheduler",
        ) from None
    with contextlib.ExitStack() as stack:
        if scheduler == "local":
            cluster = stack.enter_context(
                LocalCluster(  # type: ignore[no-untyped-call]
                    n_workers=workers,
                    threads_per_worker=1,
                    processes=True,
                    host="127.0.0.1",
                    dashboard_address="127.0.0.1:0",  # its HTTP server: loopback, any free port
                    silence_logs=logging.ERROR,
                    env=dict.fromkeys(BLAS_THREAD_VARIABLES, "1"),
                )
            )
            where = "local cluster"
            client = stack.enter_context(Client(cluster))  # type: ignore[no-untyped-call]
            from jerkplan.batch.dask_plugin import IgnoreInterrupts

            client.register_plugin(IgnoreInterrupts())
        else:
            try:
                client = stack.enter_context(
                    Client(scheduler, timeout="10s")  # type: ignore[no-untyped-call]
                )
            except (OSError, TimeoutError, ValueError, TypeError) as exc:
                reason = str(exc).splitlines()[0][:200] if str(exc) else type(exc).__name__
                raise InputError(
                    f"cannot reach the Dask scheduler at {scheduler}: {reason}",
                    field="--scheduler",
                ) from None
            where = scheduler
        threads = client.nthreads()
        capacity = max(1, sum(threads.values()))
        executor = client.get_executor(pure=False)

        def stop() -> None:
            executor.shutdown(wait=False)
            with contextlib.suppress(Exception):
                client.cancel(list(client.futures.values()), force=True)

        description = f"dask {where}, {len(threads)} workers, {capacity} threads"
        yield OpenExecutor(executor, capacity, description, stop)


def check_scheduler(scheduler: str | None) -> None:
    """Refuse a ``--scheduler`` other than ``local`` and ``tcp://HOST:PORT``.

    Raises:
        InputError: naming the addresses supported.
    """
    if scheduler is None or scheduler == "local" or _ADDRESS.fullmatch(scheduler):
        return
    found = scheduler if len(scheduler) <= 60 else f"{scheduler[:55]} ..."
    scheme = scheduler.partition("://")[0] if "://" in scheduler else ""
    why = (
        f"{scheme}:// is not supported (it needs security or transport settings jerkplan "
        "does not take); "
        if scheme in ("tls", "ucx", "inproc", "ws", "wss")
        else ""
    )
    raise InputError(
        f"{why}expected 'local' or a scheduler address tcp://HOST:PORT such as "
        f"tcp://10.0.0.5:8786, found {found!r}",
        field="--scheduler",
    )


@contextlib.contextmanager
def open_executor(
    workers: int | None, scheduler: str | None, n_runs: int
) -> Iterator[OpenExecutor]:
    """The executor the options name, sized for ``n_runs`` runs; closed on exit.

    Raises:
        InputError: a bad ``--workers`` or ``--scheduler``, Dask not installed, or a
            scheduler that cannot be reached.
    """
    if workers is not None and workers < 1:
        raise InputError(f"expected at least 1 worker, found {workers}", field="--workers")
    check_scheduler(scheduler)
    count = max(1, min(workers or default_workers(), n_runs))
    if scheduler is not None:
        with _dask(scheduler, workers or default_workers()) as opened:
            yield opened
    elif count == 1:
        yield OpenExecutor(SerialExecutor(), 1, "this process, 1 worker", lambda: None)
    else:
        with _process_pool(count) as opened:
            yield opened
