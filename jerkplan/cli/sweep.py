"""``jerkplan sweep``: the command line of `jerkplan.batch` (progress, summary, exit code)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer
from rich.markup import escape

from jerkplan.cli.console import guarded, stdout
from jerkplan.cli.signals import handle_interrupts
from jerkplan.errors import ExitCode, InputError, JerkplanError, RunInterruptedError

if TYPE_CHECKING:
    from rich.progress import Progress, TaskID

    from jerkplan.batch import SweepOutcome


class RunFailedError(JerkplanError):
    """A run of a sweep failed (exit 1); the others ran, the manifest names it and its error."""

    exit_code = ExitCode.BUG
    label = "failed"


class SweepInfeasibleError(JerkplanError):
    """Some runs of a sweep met no trajectory within every limit (exit 3)."""

    exit_code = ExitCode.INFEASIBLE
    label = "infeasible"


def _line(row: dict[str, str], done: int, total: int) -> str:
    """One run's progress line: its objective and gap, or a front run's size and hypervolume."""
    if row.get("front_size"):
        knee = ", ".join(f"{value:.6g}" for value in json.loads(row["front_knee"]))
        points = "point" if row["front_size"] == "1" else "points"
        what = (
            f"front of {row['front_size']} {points}, hypervolume "
            f"{float(row['front_hypervolume']):.6g}, knee ({knee})"
        )
    else:
        gap = f" gap {100 * float(row['gap']):.3g} %" if row["gap"] else ""
        what = f"objective {row['objective'] or '-'}{gap}"
    wall = f" {float(row['wall_time_s']):.2f} s" if row["wall_time_s"] else ""
    error = f" {row['error']}" if row["error"] else ""
    return f"[{done}/{total}] {row['run']}: {row['status']} {what}{wall}{error}"


class _Reporter:
    """A progress bar over runs on a terminal, a plain line per run otherwise."""

    def __init__(self, quiet: bool) -> None:
        self.quiet = quiet
        self.progress: Progress | None = None
        self.task: TaskID | None = None
        self.counts: dict[str, int] = {}

    def start(self, total: int, skipped: int, executor: str) -> None:
        if self.quiet:
            return
        already = f", {skipped} already done" if skipped else ""
        stdout.print(f"{total} runs{already}; on {escape(executor)}")
        if not stdout.is_terminal:
            return
        from rich.progress import (
            BarColumn,
            MofNCompleteColumn,
            Progress,
            TextColumn,
            TimeElapsedColumn,
        )

        self.progress = Progress(
            TextColumn("runs"),
            MofNCompleteColumn(),
            BarColumn(),
            TextColumn("{task.fields[counts]}"),
            TimeElapsedColumn(),
            console=stdout,
            transient=True,
        )
        self.task = self.progress.add_task("runs", total=total, completed=skipped, counts="")
        self.progress.start()

    def run(self, row: dict[str, str], done: int, total: int) -> None:
        if self.quiet:
            return
        self.counts[row["status"]] = self.counts.get(row["status"], 0) + 1
        if self.progress is not None and self.task is not None:
            counts = ", ".join(f"{n} {status}" for status, n in sorted(self.counts.items()))
            self.progress.update(self.task, completed=done, counts=counts)
        else:
            stdout.print(escape(_line(row, done, total)))

    def stop(self) -> None:
        if self.progress is not None:
            self.progress.stop()


def _summary(outcome: SweepOutcome) -> str:
    counts = ", ".join(f"{n} {status}" for status, n in outcome.counts.items())
    skipped = f" ({outcome.skipped} skipped: already done)" if outcome.skipped else ""
    return f"{len(outcome.rows)} runs: {counts}{skipped}"


def _finish(rows: list[dict[str, str]], code: int, folder: Path) -> None:
    """Raise the error the sweep's exit code names."""
    manifest = folder / "runs.csv"
    if code == ExitCode.INTERRUPTED:
        raise RunInterruptedError(
            f"finished runs are kept; {manifest} marks the rest; rerun with --resume"
        )
    if code == ExitCode.BUG:
        failed = [row for row in rows if row["status"] == "failed"]
        first = failed[0]
        raise RunFailedError(
            f"{len(failed)} run(s) failed, first {first['run']}: {first['error'][:300]} "
            f"(see {manifest})"
        )
    if code == ExitCode.INFEASIBLE:
        bad = [row["run"] for row in rows if row["status"] != "feasible"]
        raise SweepInfeasibleError(
            f"{len(bad)} of {len(rows)} runs met no trajectory within every limit: "
            f"{', '.join(bad[:5])}{' ...' if len(bad) > 5 else ''} (see {manifest})"
        )


def sweep(
    paths: Annotated[
        list[Path],
        typer.Argument(
            help="The sweep file (YAML); with --merge, the shard folders to join.",
            show_default=False,
        ),
    ],
    output: Annotated[
        Path | None,
        typer.Option(
            "-o", "--output", help="The sweep's folder (default: the sweep file's stem, here)."
        ),
    ] = None,
    resume: Annotated[
        bool,
        typer.Option(
            "--resume", help="Continue in an existing folder: skip runs complete and unchanged."
        ),
    ] = False,
    shard: Annotated[
        str | None,
        typer.Option(metavar="I/N", help="Run only shard I of N (runs whose index is I-1 mod N)."),
    ] = None,
    merge: Annotated[
        bool, typer.Option("--merge", help="Join the shard folders given into -o.")
    ] = False,
    workers: Annotated[
        int | None,
        typer.Option(min=1, help="Local worker processes (default: cores; 1: this process)."),
    ] = None,
    scheduler: Annotated[
        str | None,
        typer.Option(
            metavar="ADDRESS",
            help="Run on Dask: tcp://HOST:PORT of a running scheduler, or 'local' for a "
            "LocalCluster (needs the dask extra of jerkplan).",
        ),
    ] = None,
    plots: Annotated[
        bool, typer.Option("--plots/--no-plots", help="Also write the summary figure sweep.png.")
    ] = False,
    quiet: Annotated[bool, typer.Option("--quiet", "-q", help="No progress, no summary.")] = False,
    as_json: Annotated[
        bool, typer.Option("--json", help="Print the outcome as one JSON document.")
    ] = False,
) -> None:
    """Solve a problem over axes of overrides: one folder per run, runs.csv and sweep.json."""

    def body() -> None:
        from jerkplan.batch import SweepOptions, merge_shards, parse_shard, read_sweep, run_sweep

        if merge:
            if output is None:
                raise InputError("--merge needs -o, the merged folder", field="--merge")
            if shard is not None or resume:
                raise InputError("--merge takes no --shard or --resume", field="--merge")
            rows, code = merge_shards(paths, output)
            folder, summary_line = output, f"merged {len(paths)} shards: {len(rows)} runs"
            counts: dict[str, int] = {}
            for row in rows:
                counts[row["status"]] = counts.get(row["status"], 0) + 1
            outcome_json = {"runs": len(rows), "counts": counts, "skipped": 0}
        else:
            if len(paths) != 1:
                raise InputError(
                    f"expected one sweep file, found {len(paths)} paths (shards need --merge)"
                )
            spec = read_sweep(paths[0])
            folder = output if output is not None else Path(paths[0].stem)
            reporter = _Reporter(quiet or as_json)
            options = SweepOptions(
                output=folder,
                resume=resume,
                shard=parse_shard(shard) if shard is not None else None,
                workers=workers,
                scheduler=scheduler,
            )
            with handle_interrupts() as interrupts:
                try:
                    with interrupts.raising():  # the first Ctrl-C or SIGTERM stops the sweep
                        outcome = run_sweep(
                            spec, options, on_run=reporter.run, on_start=reporter.start
                        )
                finally:
                    reporter.stop()
            rows, code, summary_line = outcome.rows, outcome.exit_code, _summary(outcome)
            outcome_json = {
                "runs": len(rows),
                "counts": outcome.counts,
                "skipped": outcome.skipped,
                "executor": outcome.executor,
            }
        figure = None
        if plots:
            from jerkplan.batch import plot_sweep

            figure = plot_sweep(folder / "runs.csv")
        if as_json:
            document = {
                "folder": str(folder),
                "manifest": str(folder / "runs.csv"),
                "sweep_json": str(folder / "sweep.json"),
                "figure": None if figure is None else str(figure),
                **outcome_json,
                "exit_code": code,
            }
            typer.echo(json.dumps(document, indent=2))
        elif not quiet:
            stdout.print(escape(summary_line))
        if not as_json:
            written = f"wrote {folder / 'runs.csv'} and {folder / 'sweep.json'}"
            stdout.print(escape(written + (f" and {figure}" if figure is not None else "")))
        _finish(rows, code, folder)

    guarded(body)
