"""Time to a proof under binding torque limits: ``python -m bench.bench_proof``.

For each task, ``jerkplan solve configs/planar2dof.yaml [--set ...] --prove -o OUT.csv -q``
in a fresh subprocess of this venv's Python (the solve, its branch and bound beside the GA,
the search stopping at ``proven-gap`` when the tree closes), ``--repeats`` times (default
1: the proof's bytes do not depend on the run, its time does);
the medians of the command's wall and CPU seconds (user + system: less sensitive
to the neighbours on a shared machine), and what result.json's ``proof`` block says: the
proven bound against the solve's objective, the gap, the nodes, whether it closed to the
tolerance and which limits the bound relaxes. ``lower_bound`` is the kinematic LP's, the
bound without the tree.

Tasks: the paper's (D = 8, the joint-1 torque limit binding), the same with a tighter torque
limit, and both with one inter-knot (D = 4).
"""

from __future__ import annotations

import argparse
import json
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
CONFIG = "configs/planar2dof.yaml"
ONE_KNOT = ("task.knots=1", "task.durations=[3, 3]")
TASKS: dict[str, tuple[str, ...]] = {
    "paper": (),
    "paper, tau 2.8": ("limits.tau=2.8",),
    "one inter-knot": ONE_KNOT,
    "one inter-knot, tau 2.8": (*ONE_KNOT, "limits.tau=2.8"),
}
"""Task name -> the ``--set`` overrides of `CONFIG` that make it."""
NAME = "bench.bench_proof"
"""The module, as stored files name their bench."""


def prove(overrides: tuple[str, ...], folder: Path) -> dict[str, Any]:
    """Wall and CPU seconds of one ``solve --prove`` and its result.json's numbers."""
    sets = [part for item in overrides for part in ("--set", item)]
    out = folder / "result.csv"
    arguments = ["solve", CONFIG, *sets, "--prove", "-o", str(out), "-q"]
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    started = time.perf_counter()
    done = subprocess.run(
        [sys.executable, "-m", "jerkplan", *arguments], check=False, capture_output=True, cwd=ROOT
    )
    seconds = time.perf_counter() - started
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if done.returncode != 0:
        raise SystemExit(f"jerkplan {' '.join(arguments)}: exit {done.returncode}")
    result = json.loads(out.with_suffix(".json").read_text())
    proof = result["proof"]
    return {
        "seconds": seconds,
        "cpu_seconds": (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime),
        "dimension": len(result["knots"]["time"]) * 2 * len(result["knots"]["q"][0]),
        "objective": result["objective"]["value"],
        "lower_bound": result["lower_bound"],
        "proof": proof,
        "stop": result["stop_reason"],
    }


def measure(tasks: list[str], repeats: int) -> dict[str, Any]:
    """Per task, every repeat's `prove` record."""
    runs: dict[str, list[dict[str, Any]]] = {task: [] for task in tasks}
    with tempfile.TemporaryDirectory(prefix="jerkplan-bench-proof-") as scratch:
        for _ in range(repeats):
            for task in tasks:
                runs[task].append(prove(TASKS[task], Path(scratch)))
    return {"repeats": repeats, "config": CONFIG, "overrides": TASKS, "runs": runs}


def report(data: dict[str, Any]) -> str:
    """The table: per task, the bounds, the gap, the tree and the command's time."""
    lines = [
        f"`jerkplan solve {data['config']} [--set ...] --prove`, median of {data['repeats']} "
        "(wall seconds, with the command's CPU seconds in brackets; solve included).",
        "",
        "| task | `--set` | D | kinematic bound | objective | proven bound | gap | nodes "
        "| closed | relaxed | stop | wall (CPU) s |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for task, runs in data["runs"].items():
        first = runs[0]
        proof = first["proof"]
        wall = statistics.median(run["seconds"] for run in runs)
        cpu = statistics.median(run["cpu_seconds"] for run in runs)
        sets = ", ".join(f"`{item}`" for item in data["overrides"][task]) or "none"
        lines.append(
            f"| {task} | {sets} | {first['dimension']} | {first['lower_bound']:.6f} | "
            f"{first['objective']:.6f} | {proof['bound']:.6f} | {100 * proof['gap']:.3f} % | "
            f"{proof['nodes']} | {'yes' if proof['proven'] else 'no'} | "
            f"{', '.join(proof['relaxed']) or 'none'} | {first.get('stop', '-')} | "
            f"{wall:.1f} ({cpu:.1f}) |"
        )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    """Run (or ``--load``) and print the report; ``--save`` stores the run."""
    parser = argparse.ArgumentParser(prog="python -m bench.bench_proof", description=__doc__)
    parser.add_argument("--repeats", type=int, default=1)
    parser.add_argument("--tasks", nargs="+", choices=list(TASKS), default=list(TASKS))
    return store.run(
        parser, NAME, lambda args: measure(list(args.tasks), args.repeats), report, argv
    )


if __name__ == "__main__":
    sys.exit(main())
