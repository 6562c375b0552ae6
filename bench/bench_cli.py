"""Wall time of the commands a user runs: ``python -m bench.bench_cli``.

For each config, ``jerkplan solve CONFIG -o OUT.csv --quiet`` (the demo's command on
configs/planar2dof.yaml, without its figures) against ``jerkplan bound CONFIG`` (the LP
bound alone: start-up, loading the problem and robot, one LP), each a fresh subprocess of
this venv's Python, alternated ``--repeats`` times (default 5) after no warm-up (every
command pays its own imports, as a user's does); medians of the wall times and their ratio,
and of the commands' CPU times (less sensitive to the neighbours on a shared machine).
``jerkplan --version`` is timed in the same rotation: the start-up that every command pays;
and ``solve`` again with one BLAS thread (``OMP_NUM_THREADS=1`` and the like, as the benches
and a sweep's runs set it): numpy's default of one thread per core contends with the neighbours
on a shared machine.

Configs: the demo (configs/planar2dof.yaml, joint-1 torque binding: bound, GA, polish) and
the two example configs whose LP optimum meets every limit (configs/ur5-spacecraft.yaml,
configs/panda-spacecraft.yaml: returned certified without a search).
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from bench import store

ROOT = Path(__file__).resolve().parent.parent
CONFIGS = ("planar2dof", "ur5-spacecraft", "panda-spacecraft")
REPEATS = 5
ONE_THREAD = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
"""The environment of the ``solve, 1 BLAS thread`` column: what the benches and sweeps set."""
COMMANDS = ("bound", "solve", "solve-1")
NAME = "bench.bench_cli"
"""The module, as stored files name their bench."""


def command_seconds(arguments: list[str], one_thread: bool = False) -> tuple[float, float]:
    """Wall and CPU seconds (user + system, of the child) of ``python -m jerkplan ARGUMENTS``
    run in the repository (``one_thread``: with `ONE_THREAD` set); fails loudly when the
    command does not exit 0 or 3 (a result reported infeasible is still timed)."""
    environment = {**os.environ, **(ONE_THREAD if one_thread else {})}
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    started = time.perf_counter()
    done = subprocess.run(
        [sys.executable, "-m", "jerkplan", *arguments],
        check=False,
        capture_output=True,
        cwd=ROOT,
        env=environment,
    )
    seconds = time.perf_counter() - started
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if done.returncode not in (0, 3):
        raise SystemExit(f"jerkplan {' '.join(arguments)}: exit {done.returncode}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return seconds, cpu


def measure(configs: list[str], repeats: int) -> dict[str, Any]:
    """Per config, the wall and CPU seconds of every repeat of ``bound``, ``solve`` and
    ``solve`` with one BLAS thread (``solve-1``), alternated, with ``--version`` in the same
    rotation."""
    wall: dict[str, dict[str, list[float]]] = {c: {k: [] for k in COMMANDS} for c in configs}
    cpu: dict[str, dict[str, list[float]]] = {c: {k: [] for k in COMMANDS} for c in configs}
    version: list[float] = []

    def timed(config: str, command: str, arguments: list[str]) -> None:
        seconds, used = command_seconds(arguments, one_thread=command == "solve-1")
        wall[config][command].append(seconds)
        cpu[config][command].append(used)

    with tempfile.TemporaryDirectory(prefix="jerkplan-bench-cli-") as scratch:
        for _ in range(repeats):
            version.append(command_seconds(["--version"])[0])
            for config in configs:
                path = f"configs/{config}.yaml"
                timed(config, "bound", ["bound", path])
                out = str(Path(scratch) / f"{config}.csv")
                timed(config, "solve", ["solve", path, "-o", out, "-q"])
                timed(config, "solve-1", ["solve", path, "-o", out, "-q"])
    return {
        "repeats": repeats,
        "configs": configs,
        "seconds": wall,
        "cpu_seconds": cpu,
        "version_seconds": version,
    }


def report(data: dict[str, Any]) -> str:
    """The table: median wall (and CPU) seconds of solve and bound per config, their ratio."""
    repeats = data["repeats"]
    version = statistics.median(data["version_seconds"])
    lines = [
        f"Wall seconds, median of {repeats} (alternated), with the command's CPU seconds "
        f"(user + system) in brackets; `jerkplan --version` (start-up alone) took "
        f"{version:.2f} s wall.",
        "",
        "| command | `jerkplan bound` | `jerkplan solve` | solve / bound | min .. max solve "
        "| solve, 1 BLAS thread | / solve |",
        "|---|---|---|---|---|---|---|",
    ]
    for config in data["configs"]:
        wall, cpu = data["seconds"][config], data["cpu_seconds"][config]
        bound, solve = statistics.median(wall["bound"]), statistics.median(wall["solve"])
        one = statistics.median(wall["solve-1"])
        lines.append(
            f"| `jerkplan solve configs/{config}.yaml` | {bound:.2f} "
            f"({statistics.median(cpu['bound']):.2f}) | **{solve:.2f}** "
            f"({statistics.median(cpu['solve']):.2f}) | {solve / bound:.2f} | "
            f"{min(wall['solve']):.2f} .. {max(wall['solve']):.2f} | {one:.2f} "
            f"({statistics.median(cpu['solve-1']):.2f}) | {one / solve:.2f} |"
        )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    """Run (or ``--load``) and print the report; ``--save`` stores the run."""
    parser = argparse.ArgumentParser(prog="python -m bench.bench_cli", description=__doc__)
    parser.add_argument("--repeats", type=int, default=REPEATS)
    parser.add_argument("--configs", nargs="+", choices=CONFIGS, default=list(CONFIGS))
    return store.run(
        parser, NAME, lambda args: measure(list(args.configs), args.repeats), report, argv
    )


if __name__ == "__main__":
    sys.exit(main())
