"""Batch runs: a sweep of one problem over axes of ``--set`` overrides, run on an executor.

``spec`` reads the sweep file and expands its runs, ``naming`` names their folders, ``plan``
validates every run's problem before any starts, ``worker`` solves one run wherever it is
sent, ``executors`` gives the serial, process-pool and Dask executors behind
`concurrent.futures.Executor`, ``manifest`` writes and reads runs.csv, sweep.json and each
run's run.json, ``sweep`` drives a sweep (resume, shards, interruption) and ``merge`` joins
shards. Nothing here imports numpy at import time, so a worker can cap its BLAS threads
before numpy loads.

This package's namespace is the sweep's public entry point (what ``jerkplan sweep`` and
``jerkplan plot runs.csv`` use): `read_sweep`, `run_sweep` with `SweepOptions` and
`parse_shard`, `merge_shards`, `is_manifest`, `read_manifest` and `plot_sweep`.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from jerkplan.batch.manifest import is_manifest, read_manifest
    from jerkplan.batch.merge import merge_shards
    from jerkplan.batch.spec import read_sweep
    from jerkplan.batch.sweep import SweepOptions, SweepOutcome, parse_shard, run_sweep

__all__ = [
    "SweepOptions",
    "SweepOutcome",
    "is_manifest",
    "merge_shards",
    "parse_shard",
    "plot_sweep",
    "read_manifest",
    "read_sweep",
    "run_sweep",
]

_HOMES = {
    "SweepOptions": "sweep",
    "SweepOutcome": "sweep",
    "parse_shard": "sweep",
    "run_sweep": "sweep",
    "read_sweep": "spec",
    "merge_shards": "merge",
    "is_manifest": "manifest",
    "read_manifest": "manifest",
}


def plot_sweep(runs_csv: Path, folder: Path | None = None) -> Path:
    """Draw a sweep's summary figure ``sweep.png`` from its runs.csv into ``folder`` (default:
    the runs.csv's) and return its path."""
    from jerkplan.batch.manifest import read_manifest
    from jerkplan.output.plots.sweep import write_sweep_figure

    manifest = read_manifest(runs_csv)
    target = folder if folder is not None else runs_csv.parent
    return write_sweep_figure(manifest.axis_keys, list(manifest.rows), target)


def __getattr__(name: str) -> Any:
    """The public entry points on first use (a worker imports numpy only after capping its
    BLAS threads)."""
    home = _HOMES.get(name)
    if home is None:
        raise AttributeError(f"module 'jerkplan.batch' has no attribute {name!r}")
    import importlib

    return getattr(importlib.import_module(f"jerkplan.batch.{home}"), name)
