"""Stored bench outputs: the run's metadata, atomic JSON files, ``--save`` and ``--load``.

Every bench whose numbers docs/benchmarks.md quotes writes, with ``--save FILE.json``, one
JSON object: ``bench`` (its module), ``metadata`` (`run_metadata`: the commit and whether
the tree was dirty, the lock's sha256, numpy's version, the CPU, the load at the start, the
exact command and the UTC date) and ``data`` (its raw per-run numbers and its summary, what
its report is rendered from). ``--load FILE.json`` prints the same report from the file
without running anything; ``python -m bench.report`` renders docs/benchmarks.md from the
files in bench/results/.
"""

from __future__ import annotations

import argparse
import datetime
import hashlib
import json
import math
import os
import platform
import shlex
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
RESULTS = ROOT / "bench" / "results"
LOCK = ROOT / "requirements" / "lock.txt"
FORMAT = 1
"""The stored file's layout version (``format``)."""


def _git(*arguments: str) -> str:
    """The output of ``git ARGUMENTS`` in the repository, stripped; "" when git fails."""
    try:
        done = subprocess.run(
            ["git", *arguments], cwd=ROOT, capture_output=True, text=True, check=True
        )
    except (OSError, subprocess.CalledProcessError):
        return ""
    return done.stdout.strip()


def _cpu_model() -> str:
    """The first ``model name`` of /proc/cpuinfo, else `platform.processor`."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            key, _, value = line.partition(":")
            if key.strip() == "model name":
                return value.strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


MEASURED = ("jerkplan/", "bench/", "configs/", "robots/", "plugins/", "requirements/")
"""The folders whose uncommitted changes can change a measurement (with pyproject.toml)."""


def measured_changes(paths: Sequence[str]) -> list[str]:
    """The entries of ``git status --porcelain`` paths (``a -> b`` for a rename) that can
    change a measurement: under `MEASURED` or pyproject.toml, the stored runs left out."""
    kept = []
    for entry in paths:
        names = entry.split(" -> ")
        if any(
            (name.startswith(MEASURED) or name == "pyproject.toml")
            and not name.startswith("bench/results/")
            for name in names
        ):
            kept.append(entry)
    return kept


def run_metadata(module: str, argv: Sequence[str]) -> dict[str, Any]:
    """What a stored run records about itself, taken at its start.

    ``module`` is the bench's module (``bench.bench_speed``) and ``argv`` its arguments, so
    that ``command`` is the command line that re-runs it. ``dirty`` says whether the work
    tree had any uncommitted change, ``dirty_paths`` lists those that can change a
    measurement (`measured_changes`)."""
    # "XY path" lines; _git strips the first one's leading blank, so cut at the blank after XY
    dirty = [line[2:].strip() for line in _git("status", "--porcelain").splitlines() if line]
    return {
        "commit": _git("rev-parse", "--short", "HEAD") or "unknown",
        "dirty": bool(dirty),
        "dirty_paths": measured_changes(dirty),
        "lock_sha256": hashlib.sha256(LOCK.read_bytes()).hexdigest() if LOCK.exists() else "",
        "python": platform.python_version(),
        "numpy": np.__version__,
        "cpu": _cpu_model(),
        "nproc": os.cpu_count() or 0,
        "load_average": [round(value, 2) for value in os.getloadavg()],
        "command": shlex.join([".venv/bin/python", "-m", module, *argv]),
        "date": datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d %H:%M UTC"),
        "started_unix": round(time.time(), 1),
    }


def metadata_line(metadata: dict[str, Any]) -> str:
    """One line for a report: commit (dirty or not), lock, machine, load and date."""
    changed = measured_changes(metadata["dirty_paths"])
    benches = [path for path in changed if path.startswith("bench/")]
    named = [f"`{path}`" for path in changed if not path.startswith("bench/")]
    if benches:
        named.append(f"{len(benches)} file{'s' if len(benches) > 1 else ''} in bench/")
    commit = str(metadata["commit"])
    if changed:
        commit += " with uncommitted changes to " + ", ".join(named)
    elif metadata["dirty"]:
        commit += " (other files uncommitted)"
    load = " ".join(f"{value:.1f}" for value in metadata["load_average"])
    return (
        f"commit {commit}; lock sha256 {str(metadata['lock_sha256'])[:12]}; "
        f"Python {metadata['python']}, numpy {metadata['numpy']}; "
        f"{metadata['cpu']}, {metadata['nproc']} cores, load average {load} at the start; "
        f"{metadata['date']}"
    )


def atomic_write_text(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` through a temporary file in its folder and `os.replace`."""
    path.parent.mkdir(parents=True, exist_ok=True)
    handle, name = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".part", dir=path.parent)
    mask = os.umask(0)
    os.umask(mask)
    try:
        os.fchmod(handle, 0o666 & ~mask)  # mkstemp's 0600 would hide the file from others
        with os.fdopen(handle, "w", encoding="utf-8") as stream:
            stream.write(text)
        os.replace(name, path)
    except BaseException:
        Path(name).unlink(missing_ok=True)
        raise


def _plain(value: Any) -> Any:
    """``value`` with numpy scalars and arrays as Python ones and non-finite floats as None
    (strict JSON has no infinity: a stored None is read back as one)."""
    if isinstance(value, dict):
        return {str(key): _plain(item) for key, item in value.items()}
    if isinstance(value, list | tuple):
        return [_plain(item) for item in value]
    if isinstance(value, np.ndarray):
        return _plain(value.tolist())
    if isinstance(value, np.generic):
        return _plain(value.item())
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def save(path: Path, bench: str, metadata: dict[str, Any], data: dict[str, Any]) -> None:
    """Store one run of ``bench`` (its module name) as JSON, atomically; the metadata gains
    ``wall_s``, the seconds since `run_metadata` took it."""
    if "started_unix" in metadata:
        metadata = {**metadata, "wall_s": round(time.time() - metadata["started_unix"], 1)}
    head = {"format": FORMAT, "bench": bench, "metadata": metadata}
    text = json.dumps(head, indent=1, sort_keys=True, allow_nan=False)
    body = json.dumps(_plain(data), sort_keys=True, allow_nan=False, separators=(",", ":"))
    # the metadata one key a line, to read; the data (long lists of runs) compact
    atomic_write_text(path, text[: text.rindex("}")].rstrip() + f',\n "data": {body}\n}}\n')


def load(path: Path, bench: str | None = None) -> dict[str, Any]:
    """A stored run (``format``, ``bench``, ``metadata``, ``data``); exits with a message when
    the file is not one of ``bench``'s."""
    try:
        document: dict[str, Any] = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError) as error:
        raise SystemExit(f"{path}: not a stored bench run: {error}") from None
    if document.get("format") != FORMAT or "data" not in document:
        raise SystemExit(f"{path}: not a stored bench run of format {FORMAT}")
    if bench is not None and document.get("bench") != bench:
        raise SystemExit(f"{path}: a run of {document.get('bench')}, not of {bench}")
    return document


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """``--save FILE.json`` and ``--load FILE.json`` (mutually exclusive)."""
    group = parser.add_mutually_exclusive_group()
    group.add_argument(
        "--save", type=Path, default=None, metavar="FILE.json", help="store this run's numbers"
    )
    group.add_argument(
        "--load",
        type=Path,
        default=None,
        metavar="FILE.json",
        help="print the report of a stored run instead of running",
    )


def arguments(argv: Sequence[str] | None) -> list[str]:
    """The arguments a bench's ``main(argv)`` was given: ``argv``, else the command line's."""
    return list(sys.argv[1:] if argv is None else argv)


def run(
    parser: argparse.ArgumentParser,
    name: str,
    measure: Callable[[argparse.Namespace], dict[str, Any]],
    report: Callable[[dict[str, Any]], str],
    argv: list[str] | None = None,
) -> int:
    """``main`` of a bench whose own options ``parser`` holds (``name``: its module, such as
    ``bench.bench_cli``): ``--save`` and ``--load`` added; run ``measure`` on the parsed
    options (or ``--load`` a stored run), print ``report`` of it, and with ``--save`` store
    the run with its metadata."""
    add_arguments(parser)
    given = arguments(argv)
    args = parser.parse_args(given)
    if args.load is not None:
        data = load(args.load, name)["data"]
    else:
        metadata = run_metadata(name, given)
        data = measure(args)
        if args.save is not None:
            save(args.save, name, metadata, data)
    print(report(data))
    return 0


def run_without_options(
    name: str,
    doc: str | None,
    measure: Callable[[], dict[str, Any]],
    report: Callable[[dict[str, Any]], str],
    argv: list[str] | None = None,
) -> int:
    """`run` for a bench with no options of its own."""
    parser = argparse.ArgumentParser(prog=f"python -m {name}", description=doc)
    return run(parser, name, lambda _: measure(), report, argv)
