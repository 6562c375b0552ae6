"""The README's reliability table: hostile cases tried per class and how many were handled
cleanly, from this project's own test corpus.

    python -m tests.support.hostile_report          # runs the corpus (about two minutes), prints it

A parametrised case counts once; a property test counts every example hypothesis ran
(through `tests.support.hostile_helpers.assert_contract`). "Handled cleanly" is a case whose test
passed: the contract of its class held (exit code, one line, nothing written or changed,
bounded time and memory, the best so far kept).
"""

from __future__ import annotations

import os
import sys
import tempfile
from collections import Counter
from pathlib import Path
from typing import Any

import pytest

FILES = {
    "tests/hostile/test_yaml.py": "YAML reader: complex keys, nesting, alias bombs, size, merges",
    "tests/problem/test_errors.py": "malformed problem files (the first corpus)",
    "tests/hostile/test_numbers.py": "numbers and sizes: file, knots, options, memory budget",
    "tests/hostile/test_paths.py": "output paths: inputs, folders, devices, links",
    "tests/hostile/test_markup.py": "markup in names and paths",
    "tests/hostile/test_signals.py": "signals: SIGTERM, repeated Ctrl-C during the write",
    "tests/robot/test_urdf_checks.py": "URDFs accepted by urdfdom but wrong",
    "tests/output/test_result_reader.py": "corrupt results given to plot",
    "tests/hostile/test_batch.py": "batch: tampered shards, resumes, sweep files, options, plots",
    "tests/batch/test_lock.py": "batch concurrency: two writers into one folder",
    "tests/batch/test_worker_faults.py": "batch worker faults: a worker killed mid-run",
    "tests/batch/test_outcomes.py": "batch outcomes: failed runs, a full disk",
}
PROPERTY_FILES = ("tests/hostile/test_property.py", "tests/hostile/test_batch_property.py")
KINDS = {
    "problem file": "generated problem files (mutated fields)",
    "numbers": "generated extreme numbers, judged and written",
    "YAML text": "generated YAML token soup",
    "knots file": "generated knots files",
    "URDF": "generated URDF mutations",
    "output path": "generated output paths",
    "override": "generated --set overrides",
    "sweep file": "generated sweep files",
    "shard folder": "generated tamperings of shard folders",
}


class _Outcomes:
    """Passed and failed test items per file."""

    def __init__(self) -> None:
        self.tried: Counter[str] = Counter()
        self.passed: Counter[str] = Counter()

    def pytest_runtest_logreport(self, report: Any) -> None:
        if report.when != "call" and not (report.when == "setup" and report.failed):
            return
        name = report.nodeid.split("::")[0]
        self.tried[name] += 1
        self.passed[name] += report.passed


def main() -> int:
    root = Path(__file__).resolve().parents[2]
    os.chdir(root)
    with tempfile.TemporaryDirectory() as folder:
        counts = Path(folder) / "counts.tsv"
        os.environ["JERKPLAN_CORPUS_REPORT"] = str(counts)
        outcomes = _Outcomes()
        pytest.main(["-q", "-p", "no:xdist", "-p", "no:cacheprovider", *FILES, *PROPERTY_FILES],
                    plugins=[outcomes])  # fmt: skip
        from tests.support import hostile_helpers

        hostile_helpers._write_report()  # this process's examples (atexit runs too late)
        tried: Counter[str] = Counter()
        clean: Counter[str] = Counter()
        for line in counts.read_text().splitlines() if counts.exists() else []:
            kind, n_tried, n_clean = line.split("\t")
            tried[kind] += int(n_tried)
            clean[kind] += int(n_clean)
    rows = [(FILES[f], outcomes.tried[f], outcomes.passed[f]) for f in FILES]
    rows += [(KINDS[k], tried[k], clean[k]) for k in KINDS if k in tried]
    print("| class | cases tried | handled cleanly |")
    print("|---|---:|---:|")
    for label, n_tried, n_clean in rows:
        print(f"| {label} | {n_tried} | {n_clean} |")
    total_tried = sum(r[1] for r in rows)
    total_clean = sum(r[2] for r in rows)
    print(f"| **all** | **{total_tried}** | **{total_clean}** |")
    return 0 if total_tried == total_clean else 1


if __name__ == "__main__":
    sys.exit(main())
