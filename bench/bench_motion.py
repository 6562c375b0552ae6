"""Cost of the motion picture and its GIF, against the overview sheet drawn in the same run.

Run: ``.venv/bin/python -m bench.bench_motion``. Workload: the straight-line baseline knots of
``configs/planar2dof.yaml`` (planar, one view) and ``configs/ur5-spacecraft.yaml`` (3-D, two
views), judged and written once; then, interleaved, 5 times each: ``overview.png`` (the
existing 1800 x 1650 sheet, the baseline), ``motion.png`` (robot rebuilt from result.json,
forward kinematics of every sample, drawing, PNG; the robot is loaded once and cached, as in
one ``jerkplan plot``) and ``motion.gif`` (36 frames, 640 x 400).
CPU time (``time.process_time``) medians are the figure of merit on a shared machine; wall
times are stored too (``--save FILE.json``, `bench.store`; ``--load FILE.json`` prints the
table of a stored run), with the GIF's size.
"""

from __future__ import annotations

import statistics
import sys
import tempfile
import time
from functools import partial
from pathlib import Path
from typing import Any

from bench import store
from bench.timing import interleaved_times
from jerkplan.output.plots import write_plots
from jerkplan.output.plots.animation import write_result_gif
from jerkplan.output.result_reader import read_result
from jerkplan.output.writer import write_trajectory
from jerkplan.problem.loader import load_problem
from jerkplan.trajectory.baseline import baseline_knots

ROOT = Path(__file__).resolve().parents[1]
CONFIGS = ("planar2dof", "ur5-spacecraft")
REPEATS = 5


NAME = "bench.bench_motion"
"""The module, as stored files name their bench."""
FIGURES = ("overview", "motion", "gif")


def measure() -> dict[str, Any]:
    """Per config and figure, the CPU and wall seconds of every run, and the GIF's size."""
    configs: dict[str, Any] = {}
    with tempfile.TemporaryDirectory(prefix="jerkplan-bench-motion-") as folder:
        for name in CONFIGS:
            out = Path(folder) / name
            problem = load_problem(ROOT / "configs" / f"{name}.yaml")
            written = write_trajectory(
                problem,
                baseline_knots(problem.spline),
                out / "result.csv",
                command="evaluate",
                started=time.perf_counter(),
            )
            result = read_result(written.csv_path)
            times = interleaved_times(
                [
                    partial(write_plots, result, out, only={"overview"}),
                    partial(write_plots, result, out, only={"motion"}),
                    partial(write_result_gif, result, out),
                ],
                REPEATS,
            )
            configs[name] = {
                figure: {"cpu_s": cpu, "wall_s": wall}
                for figure, (cpu, wall) in zip(FIGURES, times, strict=True)
            }
            gif = out / f"{written.csv_path.stem}-motion.gif"
            configs[name]["gif_bytes"] = gif.stat().st_size
    return {"repeats": REPEATS, "configs": configs}


def report(data: dict[str, Any]) -> str:
    """CPU-time medians of each figure and their ratios to the overview sheet's."""

    def cpu(config: str, figure: str) -> float:
        return float(statistics.median(data["configs"][config][figure]["cpu_s"]))

    lines = [
        f"CPU-time medians of {data['repeats']} interleaved runs, baseline knots.",
        "",
        "| config | overview.png | motion.png | motion.gif (36 frames) | GIF size |",
        "|---|---|---|---|---|",
    ]
    for config in [name for name in CONFIGS if name in data["configs"]]:
        overview, motion, gif = (cpu(config, figure) for figure in FIGURES)
        size = data["configs"][config]["gif_bytes"] / 1000.0
        lines.append(
            f"| {config} | {overview:.2f} s | {motion:.2f} s (**{motion / overview:.2f}** x "
            f"overview) | {gif:.2f} s (**{gif / overview:.1f}** x overview) | {size:.0f} kB |"
        )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    """Run (or ``--load``) and print the table; ``--save`` stores the run."""
    return store.run_without_options(NAME, __doc__, measure, report, argv)


if __name__ == "__main__":
    sys.exit(main())
