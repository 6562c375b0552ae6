"""``python -m bench``: every benchmark in one run (dynamics speed, search quality, fronts,
sweeps, speed to the optimum).

Pass ``--quick`` for short quality, front and speed runs. Each module also runs alone:
``python -m bench.bench_dynamics``, ``python -m bench.bench_quality``,
``python -m bench.bench_pareto``, ``python -m bench.bench_motion``,
``python -m bench.bench_sweep``, ``python -m bench.bench_speed``,
``python -m bench.bench_continuous`` (limits between samples: what holding them costs) and
``python -m bench.bench_cli`` (the commands' wall times). Each of those takes ``--save
FILE.json`` and ``--load FILE.json`` (bench_pareto: ``.npz``); docs/benchmarks.md is
rendered from the stored runs in bench/results/ by ``python -m bench.report``.
"""

from __future__ import annotations

import sys

from bench import (
    bench_cli,
    bench_continuous,
    bench_dynamics,
    bench_motion,
    bench_pareto,
    bench_quality,
    bench_speed,
    bench_sweep,
)

if __name__ == "__main__":
    quick_flag = "--quick" in sys.argv[1:]
    bench_dynamics.main([])
    bench_motion.main([])
    bench_cli.main(["--repeats", "1"] if quick_flag else [])
    bench_continuous.main(["--repeats", "1"] if quick_flag else [])
    status = bench_quality.main(sys.argv[1:])
    quick = ["--seeds", "3", "--evaluations", "4000"] if quick_flag else []
    status = status or bench_pareto.main(quick)
    status = status or bench_sweep.main([])
    sys.exit(status or bench_speed.main(["--quick"] if quick_flag else []))
