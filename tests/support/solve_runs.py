"""``jerkplan solve`` as a subprocess: the kinematic paper task, run to completion or started
in the background, and a wait on the child's CPU time (for the Ctrl-C and signal tests)."""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

from tests.support.problem_files import paper_task

KINEMATIC = paper_task(
    '  q: {lower: "-2*pi", upper: "2*pi"}\n'
    "  v: 1.2\n"
    "  a: 1.0\n"
    "  tau: 1000.0   # the URDF's 3 N m would bind; this generous limit never does\n",
    ga="  population: 20\n  generations: 40\n",
)


def solve_command(problem: Path, out: Path, *extra: str) -> list[str]:
    """``jerkplan solve PROBLEM -o OUT --quiet EXTRA...`` as a subprocess argument list."""
    return [
        sys.executable,
        "-m",
        "jerkplan",
        "solve",
        str(problem),
        "-o",
        str(out),
        "--quiet",
        *extra,
    ]


def run_solve(problem: Path, out: Path, *extra: str) -> subprocess.CompletedProcess[str]:
    """Run `solve_command` to completion, capturing its output."""
    return subprocess.run(
        solve_command(problem, out, *extra),
        capture_output=True,
        text=True,
        check=False,
        timeout=300,
    )


def start_solve(problem: Path, out: Path, *extra: str) -> subprocess.Popen[str]:
    """Start `solve_command` in the background with piped, unbuffered output."""
    return subprocess.Popen(
        solve_command(problem, out, *extra),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env={**os.environ, "PYTHONUNBUFFERED": "1"},
    )


def wait_for_cpu(process: subprocess.Popen[str], seconds: float, timeout: float = 180.0) -> None:
    """Wait until `process` has used `seconds` of CPU time (or has ended, or `timeout` passes).

    CPU time, not wall time: on a loaded machine the imports alone can take longer than any
    fixed sleep, while the work a child has done is measured the same whatever the load.
    Reads /proc (Linux); elsewhere it falls back to sleeping `seconds` of wall time.
    """
    stat = Path(f"/proc/{process.pid}/stat")
    if not stat.exists():
        time.sleep(seconds)
        return
    ticks = os.sysconf("SC_CLK_TCK")
    deadline = time.monotonic() + timeout
    while process.poll() is None and time.monotonic() < deadline:
        fields = stat.read_text().rsplit(")", 1)[1].split()
        if (int(fields[11]) + int(fields[12])) / ticks >= seconds:  # utime + stime
            return
        time.sleep(0.05)
