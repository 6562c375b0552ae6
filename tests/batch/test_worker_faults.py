"""A worker that dies fails the run it held and no other; ``--resume`` runs it again; no
temporary folder is left behind."""

from __future__ import annotations

import csv
import io
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from jerkplan.batch.pool import WorkerDiedError, WorkerPool
from tests.support.batch_files import runs_table, write_sweep


def _pid(value: int) -> int:
    return os.getpid() if value < 0 else value


def _kill_self(signum: int) -> int:
    os.kill(os.getpid(), signum)
    return 0


def _sleep_then(value: int, seconds: float) -> int:
    time.sleep(seconds)
    return value


def test_a_worker_killed_fails_its_call_only_and_the_pool_goes_on(tmp_path: Path) -> None:
    os.environ["TMPDIR"] = str(tmp_path)  # the pool's own folders go here (restored below)
    try:
        pool = WorkerPool(2, blas_threads=1)
        slow = pool.submit(_sleep_then, 7, 1.0)
        killed = pool.submit(_kill_self, signal.SIGKILL)
        with pytest.raises(WorkerDiedError, match="SIGKILL"):
            killed.result(timeout=120)
        assert slow.result(timeout=120) == 7  # the other worker's call was not touched
        after = [pool.submit(_pid, -1) for _ in range(4)]
        pids = {future.result(timeout=120) for future in after}
        assert len(pids) <= 2 and os.getpid() not in pids
        with pytest.raises(ZeroDivisionError):  # an error raised in a worker is the call's
            pool.submit(divmod, 1, 0).result(timeout=60)
        pool.shutdown(wait=True)
    finally:
        del os.environ["TMPDIR"]
    assert not list(tmp_path.glob("jerkplan-worker-*"))  # the dead worker's folder too


def _done_rows(out: Path) -> list[dict[str, str]]:
    """The finished rows of runs.csv, host column included."""
    try:
        rows = list(csv.DictReader(io.StringIO((out / "runs.csv").read_text())))
    except OSError:
        return []
    return [r for r in rows if r.get("status") in ("feasible", "infeasible") and r.get("host")]


@pytest.mark.slow
def test_a_sigkilled_worker_fails_one_run_of_20_and_resume_completes_it(tmp_path: Path) -> None:
    # no branch and bound beside the runs' search: this is about the workers, not the proof
    body = "set: {ga.generations: 12}\ngrid:\n  ga.seed: 1..20\nsolve: {prove: false}\n"
    sweep = write_sweep(tmp_path / "study", body)
    out = tmp_path / "out"
    temporary = tmp_path / "tmp"
    temporary.mkdir()
    environment = {**os.environ, "TMPDIR": str(temporary)}
    command = [sys.executable, "-m", "jerkplan", "sweep", str(sweep), "-o", str(out)]
    process = subprocess.Popen(
        [*command, "--workers", "2"], env=environment, stdout=subprocess.DEVNULL, text=True
    )
    deadline = time.monotonic() + 120
    while not (done := _done_rows(out)):
        assert process.poll() is None and time.monotonic() < deadline
        time.sleep(0.02)
    victim = int(done[0]["host"].rpartition("/")[2])  # the worker that ran the first run,
    os.kill(victim, signal.SIGKILL)  # now busy with another: killed mid-run
    assert process.wait(timeout=300) == 1  # a run failed
    rows = runs_table(out)
    statuses = [row["status"] for row in rows]
    assert statuses.count("failed") == 1 and len(rows) == 20, statuses
    assert set(statuses) - {"failed"} <= {"feasible", "infeasible"}
    failed = rows[statuses.index("failed")]
    assert "SIGKILL" in failed["error"] and str(victim) in failed["error"]
    assert not list(temporary.iterdir())  # the killed worker's temporary folder is gone
    resumed = subprocess.run(
        [*command, "--workers", "2", "--resume"], env=environment, capture_output=True, text=True
    )
    assert resumed.returncode in (0, 3), resumed.stderr
    assert "19 already done" in resumed.stdout
    rows = runs_table(out)
    assert all(row["status"] in ("feasible", "infeasible") for row in rows)
    names = {row["run"] for row in rows}
    assert {path.name for path in out.iterdir() if path.is_dir()} == names  # exactly these
    assert sorted(p.name for p in out.iterdir() if not p.is_dir()) == ["runs.csv", "sweep.json"]
    assert not list(temporary.iterdir())
