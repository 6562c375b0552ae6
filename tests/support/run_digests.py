"""Byte digests of short GA runs, and the environment they are valid in.

A run's bytes depend on more than the seed: numpy's SIMD kernels for ``sin`` and ``**`` differ
by an ulp between CPU feature sets and numpy releases, and a GA amplifies an ulp into another
population within a few generations. So a recorded digest is only a claim about one locked
environment on one CPU feature set (`environment`); elsewhere the digest tests skip and the
behaviour tests (objective within tolerance, feasibility, front hypervolume) carry the check.

Record anew after a change of the lock or a deliberate change of the GA's arithmetic::

    .venv/bin/python -m tests.support.run_digests
"""

from __future__ import annotations

import hashlib
import json
import re
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path

import numpy as np
import threadpoolctl

ROOT = Path(__file__).resolve().parents[2]
LOCK = ROOT / "requirements" / "lock.txt"
RECORD = ROOT / "tests" / "data" / "run_digests.json"

_PIN = re.compile(r"^([A-Za-z0-9_.\-]+)==([^\s;\\]+)", re.MULTILINE)


def lock_mismatches() -> list[str]:
    """Packages of the lock whose installed version differs from it ("name: want != got")."""
    wrong = []
    for name, pinned in _PIN.findall(LOCK.read_text()):
        try:
            installed = version(name)
        except PackageNotFoundError:
            installed = "missing"
        if installed != pinned:
            wrong.append(f"{name}: {pinned} != {installed}")
    return wrong


def cpu_features() -> list[str]:
    """numpy's baseline and the dispatch targets this CPU enables, and the BLAS kernels.

    The BLAS kernels are the distinct ones of the BLAS libraries loaded, OpenMP and the like left
    out: a test process has loaded scipy's OpenBLAS and an OpenMP runtime besides numpy's
    OpenBLAS, which `python -m tests.support.run_digests` has not, and the same kernel loaded
    twice is the same arithmetic.
    """
    from numpy._core import _multiarray_umath as umath

    enabled = [f for f in umath.__cpu_dispatch__ if umath.__cpu_features__.get(f)]
    blas = sorted(
        {
            f"{info['internal_api']}:{info.get('architecture')}"
            for info in threadpoolctl.threadpool_info()
            if info["user_api"] == "blas"
        }
    )
    return [*umath.__cpu_baseline__, *enabled, *blas]


def environment() -> dict[str, object]:
    """What a digest is valid for: the lock's hash, numpy's version and the CPU features."""
    return {
        "lock_sha256": hashlib.sha256(LOCK.read_bytes()).hexdigest(),
        "numpy": np.__version__,
        "cpu": cpu_features(),
    }


def recorded_digests() -> tuple[dict[str, str], str | None]:
    """The recorded digests, and why they do not apply here (None when they do).

    Raises:
        AssertionError: this is the lock on the recorded CPU, but the record is of another lock
            (re-record: a stale record would otherwise skip its tests for ever).
    """
    record = json.loads(RECORD.read_text())
    wrong = lock_mismatches()
    if wrong:
        return record["digests"], f"the environment is not the lock's ({', '.join(wrong[:3])})"
    here = environment()
    if record["environment"]["cpu"] != here["cpu"]:
        return record["digests"], (
            f"digests recorded on CPU features {record['environment']['cpu']}, "
            f"these are {here['cpu']}"
        )
    if record["environment"] != here:
        raise AssertionError(
            f"{RECORD.name} is of another lock: run `python -m tests.support.run_digests` and "
            "check that only the runs whose arithmetic the lock change touched moved"
        )
    return record["digests"], None


def main() -> None:
    """Record every case of tests/ga/test_generation.py in this environment."""
    from tests.ga.test_generation import CASES, run_digest

    wrong = lock_mismatches()
    if wrong:
        raise SystemExit(f"not the locked environment: {wrong}")
    digests = {key: run_digest(key) for key in CASES}
    text = json.dumps({"environment": environment(), "digests": digests}, indent=2) + "\n"
    RECORD.write_text(text)
    print(f"recorded {len(digests)} digests in {RECORD}")


if __name__ == "__main__":
    main()
