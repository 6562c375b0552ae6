"""A 16-run sweep on 1 worker, on a pool of 2, and on a Dask cluster of 2: speed-up and the
executors' overhead per run.

Run: ``.venv/bin/python -m bench.bench_sweep``. Workload: the paper's planar task
(configs/planar2dof.yaml) with 60 generations of 40 and the polish, 2 inter-knots, over
``ga.seed: 1..16`` (every run does the same work, its own seed). Every run solves with one
BLAS thread (the sweep sets it for every executor). Each configuration runs 3 times,
alternating, in the same process; medians are printed.

- "1 worker" is ``--workers 1`` (this process), "pool of 2" ``--workers 2`` (spawned
  processes; their start-up, about 2 s each here, is inside the sweep's wall time, as a user
  sees it), "dask 2" a ``LocalCluster`` of 2 worker processes of one thread on 127.0.0.1,
  started (and its workers warmed by importing jerkplan) before the clock starts, reached
  through ``--scheduler tcp://127.0.0.1:PORT``.
- overhead per run = (sweep wall time x slots - sum of the runs' own wall times) / runs:
  the time a run's slot spent on anything but solving it (sending the problem, returning
  and writing the files, the manifest, the scheduler), as a fraction of the median run.
"""

from __future__ import annotations

import contextlib
import logging
import os
import shutil
import statistics
import sys
import tempfile
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from jerkplan.batch.spec import read_sweep
from jerkplan.batch.sweep import SweepOptions, SweepOutcome, run_sweep

ROOT = Path(__file__).resolve().parents[1]
RUNS = 16
REPEATS = 3
SWEEP = f"""problem: {ROOT / "configs" / "planar2dof.yaml"}
set:
  task.durations: 6
  ga.population: 40
  ga.generations: 60
  sampling.per_segment: 20
grid:
  ga.seed: 1..{RUNS}
solve: {{polish: true}}
"""


@contextlib.contextmanager
def _cluster(workers: int) -> Iterator[str]:
    from distributed import Client, LocalCluster

    with (
        LocalCluster(  # type: ignore[no-untyped-call]
            n_workers=workers,
            threads_per_worker=1,
            processes=True,
            host="127.0.0.1",
            dashboard_address="127.0.0.1:0",  # its HTTP server: loopback, any free port
            silence_logs=logging.ERROR,
        ) as cluster,
        Client(cluster) as client,  # type: ignore[no-untyped-call]
    ):
        client.run(__import__, "jerkplan.api")  # warm: imports are start-up, not overhead
        yield str(cluster.scheduler_address)


def _run(spec_path: Path, folder: Path, **options: Any) -> tuple[float, SweepOutcome]:
    shutil.rmtree(folder, ignore_errors=True)
    started = time.perf_counter()
    outcome = run_sweep(read_sweep(spec_path), SweepOptions(folder, **options))
    return time.perf_counter() - started, outcome


def _overhead(wall: float, slots: int, outcome: SweepOutcome) -> tuple[float, float]:
    """Overhead per run [s] and the median run's own wall time [s]."""
    own = [float(row["wall_time_s"]) for row in outcome.rows]
    return (wall * slots - sum(own)) / len(own), statistics.median(own)


def main() -> int:
    print(f"bench_sweep: {RUNS} runs, median of {REPEATS}; load average {os.getloadavg()}")
    with tempfile.TemporaryDirectory(prefix="bench-sweep-") as scratch:
        base = Path(scratch)
        spec_path = base / "sweep.yaml"
        spec_path.write_text(SWEEP)
        times: dict[str, list[float]] = {"1 worker": [], "pool of 2": [], "dask 2": []}
        overheads: dict[str, list[tuple[float, float]]] = {name: [] for name in times}
        with _cluster(2) as address:
            for repeat in range(REPEATS):
                for name, slots, options in (
                    ("1 worker", 1, {"workers": 1}),
                    ("pool of 2", 2, {"workers": 2}),
                    ("dask 2", 2, {"scheduler": address}),
                ):
                    wall, outcome = _run(spec_path, base / f"out-{repeat}-{slots}", **options)
                    assert len(outcome.rows) == RUNS and outcome.exit_code in (0, 3)
                    times[name].append(wall)
                    overheads[name].append(_overhead(wall, slots, outcome))
                    print(f"  repeat {repeat + 1} {name:10s} {wall:7.2f} s", flush=True)
    serial = statistics.median(times["1 worker"])
    header = f"{'executor':12s} {'median s':>9s} {'speed-up':>9s} {'overhead/run':>13s}"
    print(f"{header} {'of a run':>9s}")
    for name, walls in times.items():
        median = statistics.median(walls)
        per_run = statistics.median(o for o, _ in overheads[name])
        run = statistics.median(r for _, r in overheads[name])
        share = per_run / run
        print(f"{name:12s} {median:9.2f} {serial / median:8.2f}x {per_run:12.3f}s {share:8.1%}")
    print(f"load average after: {os.getloadavg()}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
