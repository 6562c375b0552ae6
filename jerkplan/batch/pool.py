"""A pool of spawned worker processes that survives the death of one of them.

`concurrent.futures.ProcessPoolExecutor` breaks as a whole when one worker dies: every run
in flight fails with ``BrokenProcessPool`` (a SIGKILL of one worker, as the OOM killer
sends it, failed 4 of 6 runs). Here each worker process is driven by its own thread in the
client, which sends it one call at a time and so knows what it holds: a worker that dies
fails that call only (`WorkerDiedError`), the other workers go on, and a new process takes
the thread's next call. Each worker has a private temporary folder (its ``TMPDIR``), which
the client removes when the worker ends, however it ends.
"""

from __future__ import annotations

import contextlib
import multiprocessing
import os
import queue
import shutil
import signal
import tempfile
import threading
from collections.abc import Callable
from concurrent.futures import Executor, Future
from dataclasses import dataclass
from multiprocessing.connection import Connection
from typing import Any, ParamSpec, TypeVar

from jerkplan.batch.worker import init_worker

P = ParamSpec("P")
T = TypeVar("T")

_Job = tuple[Future[Any], Callable[..., Any], tuple[Any, ...], dict[str, Any]]


class WorkerDiedError(RuntimeError):
    """The worker process running a call died before it answered (a signal, the OOM killer)."""


def _serve(connection: Connection, temporary: str, blas_threads: int | None) -> None:
    """A worker's loop: receive a call, run it, send back (True, result) or (False, error)."""
    init_worker(blas_threads)
    os.environ["TMPDIR"] = temporary
    tempfile.tempdir = temporary
    while True:
        try:
            job = connection.recv()
        except (EOFError, OSError):
            return
        if job is None:
            return
        function, args, kwargs = job
        try:
            answer: tuple[bool, Any] = (True, function(*args, **kwargs))
        except Exception as exc:
            answer = (False, exc)
        try:
            connection.send(answer)
        except Exception as exc:  # a result or an error that does not pickle
            connection.send((False, RuntimeError(f"{type(exc).__name__}: {exc}")))


@dataclass
class _Worker:
    process: Any
    connection: Connection
    temporary: str


def _death(worker: _Worker) -> str:
    worker.process.join(timeout=5)
    code = worker.process.exitcode
    if code is not None and code < 0:
        with contextlib.suppress(ValueError):
            return f"killed by {signal.Signals(-code).name}"
    return f"exit code {code}"


class WorkerPool(Executor):
    """``workers`` spawned processes, one call at a time each; see the module docstring."""

    def __init__(self, workers: int, blas_threads: int | None = 1) -> None:
        self._context = multiprocessing.get_context("spawn")
        self._blas_threads = blas_threads
        self._jobs: queue.SimpleQueue[_Job | None] = queue.SimpleQueue()
        self._workers: dict[int, _Worker] = {}
        self._lock = threading.Lock()
        self._closed = False
        self._threads = [
            threading.Thread(target=self._drive, args=(k,), name=f"jerkplan-pool-{k}", daemon=True)
            for k in range(workers)
        ]
        for thread in self._threads:
            thread.start()

    def submit(self, fn: Callable[P, T], /, *args: P.args, **kwargs: P.kwargs) -> Future[T]:
        if self._closed:
            raise RuntimeError("cannot submit to a pool that is shut down")
        future: Future[T] = Future()
        self._jobs.put((future, fn, tuple(args), dict(kwargs)))
        return future

    def pids(self) -> list[int]:
        """The live workers' process ids."""
        with self._lock:
            return [worker.process.pid for worker in self._workers.values()]

    def _start(self, slot: int) -> _Worker:
        temporary = tempfile.mkdtemp(prefix="jerkplan-worker-")
        ours, theirs = self._context.Pipe(duplex=True)
        process = self._context.Process(
            target=_serve, args=(theirs, temporary, self._blas_threads), daemon=True
        )
        try:
            process.start()
        except BaseException:
            shutil.rmtree(temporary, ignore_errors=True)
            raise
        theirs.close()  # the worker holds the only other end: its death is EOF here
        worker = _Worker(process, ours, temporary)
        with self._lock:
            self._workers[slot] = worker
        return worker

    def _end(self, slot: int, worker: _Worker, *, polite: bool) -> None:
        with self._lock:
            self._workers.pop(slot, None)
        if polite:
            with contextlib.suppress(OSError, ValueError):
                worker.connection.send(None)
            worker.process.join(timeout=10)
        if worker.process.is_alive():
            worker.process.kill()
            worker.process.join(timeout=10)
        worker.connection.close()
        shutil.rmtree(worker.temporary, ignore_errors=True)

    def _drive(self, slot: int) -> None:
        """One worker's thread: its calls, one at a time, and a new process after a death."""
        worker: _Worker | None = None
        try:
            while (job := self._jobs.get()) is not None:
                future, function, args, kwargs = job
                if not future.set_running_or_notify_cancel():
                    continue
                try:
                    if worker is None:
                        worker = self._start(slot)
                    worker.connection.send((function, args, kwargs))
                except (OSError, ValueError) as exc:  # could not start, or it died idle
                    if worker is not None:
                        self._end(slot, worker, polite=False)
                        worker = None
                    future.set_exception(
                        WorkerDiedError(f"the worker could not take the run: {exc}")
                    )
                    continue
                except Exception as exc:  # the call does not pickle: the worker is fine
                    future.set_exception(exc)
                    continue
                try:
                    ok, value = worker.connection.recv()
                except (EOFError, OSError):
                    pid, how = worker.process.pid, _death(worker)
                    self._end(slot, worker, polite=False)
                    worker = None
                    future.set_exception(
                        WorkerDiedError(f"the worker process {pid} died ({how}) while running it")
                    )
                    continue
                except Exception as exc:  # an answer that does not unpickle
                    future.set_exception(exc)
                    continue
                if ok:
                    future.set_result(value)
                else:
                    future.set_exception(value)
        finally:
            if worker is not None:
                self._end(slot, worker, polite=True)

    def _cancel_queued(self) -> None:
        while True:
            try:
                job = self._jobs.get_nowait()
            except queue.Empty:
                return
            if job is not None:
                job[0].cancel()

    def kill(self) -> None:
        """End every worker at once, dropping the calls they run and those queued."""
        self._closed = True
        self._cancel_queued()
        with self._lock:
            workers = list(self._workers.values())
        for worker in workers:
            with contextlib.suppress(Exception):
                worker.process.kill()
        for _ in self._threads:
            self._jobs.put(None)

    def shutdown(self, wait: bool = True, *, cancel_futures: bool = False) -> None:
        if not self._closed:
            self._closed = True
            if cancel_futures:
                self._cancel_queued()
            for _ in self._threads:
                self._jobs.put(None)
        if wait:
            for thread in self._threads:
                thread.join()
