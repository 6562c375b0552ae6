"""``python -m bench``: every benchmark in one run (dynamics speed, then search quality).

Pass ``--quick`` for a short quality run. Each module also runs alone:
``python -m bench.bench_dynamics`` and ``python -m bench.bench_quality``.
"""

from __future__ import annotations

import sys

from bench import bench_dynamics, bench_quality

if __name__ == "__main__":
    bench_dynamics.main()
    sys.exit(bench_quality.main(sys.argv[1:]))
