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

``--save FILE.json`` stores every repeat's times (`bench.store`); ``--load FILE.json`` prints
the table of a stored run.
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

from bench import store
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


NAME = "bench.bench_sweep"
"""The module, as stored files name their bench."""
EXECUTORS = (
    ("1 worker", "`--workers 1` (this process)"),
    ("pool of 2", "`--workers 2` (pool; spawn start-up included)"),
    ("dask 2", "Dask `LocalCluster`, 2 workers (started and warmed before the clock)"),
)


def measure() -> dict[str, Any]:
    """Per executor, every repeat's sweep wall time, overhead per run and median run time."""
    load = os.getloadavg()
    print(f"bench_sweep: {RUNS} runs, median of {REPEATS}; load average {load}", file=sys.stderr)
    with tempfile.TemporaryDirectory(prefix="bench-sweep-") as scratch:
        base = Path(scratch)
        spec_path = base / "sweep.yaml"
        spec_path.write_text(SWEEP)
        times: dict[str, list[float]] = {name: [] for name, _ in EXECUTORS}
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
                    print(f"  repeat {repeat + 1} {name:10s} {wall:7.2f} s", file=sys.stderr)
    return {
        "runs": RUNS,
        "repeats": REPEATS,
        "wall_s": times,
        "overhead_s": {name: [o for o, _ in pairs] for name, pairs in overheads.items()},
        "run_s": {name: [r for _, r in pairs] for name, pairs in overheads.items()},
        "load_after": list(os.getloadavg()),
    }


def report(data: dict[str, Any]) -> str:
    """Median wall time, speed-up against ``--workers 1`` and overhead per run per executor."""
    serial = statistics.median(data["wall_s"]["1 worker"])
    after = " ".join(f"{value:.1f}" for value in data["load_after"])
    lines = [
        f"A {data['runs']}-run sweep, median of {data['repeats']} alternated repeats "
        f"(load average {after} after them).",
        "",
        "| executor | median wall [s] | speed-up | overhead per run |",
        "|---|---|---|---|",
    ]
    for name, label in EXECUTORS:
        median = statistics.median(data["wall_s"][name])
        per_run = statistics.median(data["overhead_s"][name])
        share = per_run / statistics.median(data["run_s"][name])
        lines.append(
            f"| {label} | {median:.2f} | **{serial / median:.2f}x** | "
            f"{per_run:.3f} s ({share:.1%} of a run) |"
        )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    """Run (or ``--load``) and print the table; ``--save`` stores the run."""
    return store.run_without_options(NAME, __doc__, measure, report, argv)


if __name__ == "__main__":
    sys.exit(main())
