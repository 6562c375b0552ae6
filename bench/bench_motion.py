"""Cost of the motion picture and its GIF, against the overview sheet drawn in the same run.

Run: ``.venv/bin/python -m bench.bench_motion``. Workload: the straight-line baseline knots of
``configs/planar2dof.yaml`` (planar, one view) and ``configs/ur5-spacecraft.yaml`` (3-D, two
views), judged and written once; then, interleaved, 5 times each: ``overview.png`` (the
existing 1800 x 1650 sheet, the baseline), ``motion.png`` (robot rebuilt from result.json,
forward kinematics of every sample, drawing, PNG; the robot is loaded once and cached, as in
one ``jerkplan plot``) and ``motion.gif`` (36 frames, 640 x 400).
CPU time (``time.process_time``) medians are the figure of merit on a shared machine; wall
medians are printed for reference, with the GIF's size.
"""

from __future__ import annotations

import tempfile
import time
from functools import partial
from pathlib import Path

from bench.timing import interleaved_medians
from jerkplan.output.plots import write_plots
from jerkplan.output.plots.animation import write_result_gif
from jerkplan.output.result_reader import read_result
from jerkplan.output.writer import write_trajectory
from jerkplan.problem.loader import load_problem
from jerkplan.trajectory.baseline import baseline_knots

ROOT = Path(__file__).resolve().parents[1]
CONFIGS = ("planar2dof", "ur5-spacecraft")
REPEATS = 5


def main() -> None:
    """Print one table row per config."""
    print("bench_motion: CPU (wall) medians of", REPEATS, "interleaved runs")
    print(
        f"{'config':<16} {'overview.png':>14} {'motion.png':>20} {'motion.gif':>20} {'gif kB':>7}"
    )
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
            (ov, ov_w), (mo, mo_w), (gif, gif_w) = interleaved_medians(
                [
                    partial(write_plots, result, out, only={"overview"}),
                    partial(write_plots, result, out, only={"motion"}),
                    partial(write_result_gif, result, out),
                ],
                REPEATS,
            )
            size = (out / "motion.gif").stat().st_size / 1000.0
            print(
                f"{name:<16} {ov:6.2f} s ({ov_w:4.2f}) "
                f"{mo:5.2f} s x{mo / ov:4.2f} ({mo_w:4.2f}) "
                f"{gif:5.2f} s x{gif / ov:4.2f} ({gif_w:4.2f}) {size:7.0f}"
            )


if __name__ == "__main__":
    main()
