"""``jerkplan sweep``: expansion and names, bad sweep files, the same bytes on every executor,
resume after a kill, shards and merge, exit codes, the summary figure."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from typer.testing import CliRunner

from jerkplan.api import load_problem, solve
from jerkplan.batch.merge import merge_shards
from jerkplan.batch.naming import run_names
from jerkplan.batch.spec import read_sweep
from jerkplan.batch.sweep import SweepOptions, run_sweep
from jerkplan.cli.app import app
from jerkplan.errors import InputError
from tests.support.batch_files import BASE, FOUR_RUNS, runs_table, same_sweep, write_sweep


def test_grid_and_zip_expand_in_file_order_with_ranges_and_linspace(tmp_path: Path) -> None:
    sweep = write_sweep(
        tmp_path,
        "set: {ga.generations: 3}\n"
        "grid:\n  task.knots: 1..3\n"
        "zip:\n  task.durations: {linspace: [4, 5, 3]}\n  ga.seed: [7, 8, 9]\n",
    )
    spec = read_sweep(sweep)
    runs = spec.runs()
    assert len(runs) == 9
    # the last dimension (the zip group) varies fastest; the zip moves its axes together
    assert [(r.axis_values["task.knots"], r.axis_values["ga.seed"]) for r in runs[:4]] == [
        (1, 7), (1, 8), (1, 9), (2, 7),
    ]  # fmt: skip
    assert [r.axis_values["task.durations"] for r in runs[:3]] == [4.0, 4.5, 5.0]
    assert runs[0].name == "knots=1_durations=4.0_seed=7"
    assert [o.text for o in runs[0].overrides] == [
        "ga.generations=3", "task.knots=1", "task.durations=4.0", "ga.seed=7",
    ]  # fmt: skip
    assert len({r.name for r in runs}) == 9


def test_names_are_filesystem_safe_unique_and_short() -> None:
    paths = [("task", "start", "q", 0), ("task", "goal", "q", 0), ("objective",)]
    runs = [
        {paths[0]: "pi/4", paths[1]: [1, -2.5], paths[2]: "peak"},
        {paths[0]: "pi_4", paths[1]: [1, -2.5], paths[2]: "Peak"},
        {paths[0]: "x" * 300, paths[1]: 0, paths[2]: "peak"},
    ]
    names = run_names(paths, runs)
    assert names[0].startswith("start.q.0=pi%2F4_goal.q.0=1,-2.5_objective=peak")
    assert len(set(names)) == 3 and len({n.lower() for n in names}) == 3
    assert all(len(n) <= 120 for n in names)
    for name in names:
        assert all(c.isalnum() or c in "._,+-=%~" for c in name), name


BAD_SWEEPS = [
    ("unknown key", "grids:\n  task.knots: [1]\n", "unknown key 'grids'"),
    ("axis of a scalar", "grid:\n  task.knots: 3\n", "expected a list of values"),
    ("empty range", "grid:\n  task.knots: 3..1\n", "empty range"),
    ("bad linspace", "grid:\n  task.durations: {linspace: [1, 2]}\n", "linspace takes"),
    ("zip lengths", "zip:\n  ga.seed: [1, 2]\n  task.knots: [1]\n", "as many values"),
    ("set twice", "set: {ga.seed: 1}\ngrid:\n  ga.seed: [1, 2]\n", "also set by ga.seed"),
    ("bad path", "grid:\n  task..knots: [1]\n", "dotted field path"),
    ("unknown solve option", "solve: {polsh: false}\n", "unknown solve option"),
    ("solve option type", "solve: {polish: 3}\n", "solve.polish"),
    ("seed in solve", "solve: {seed: 3}\n", "set it as an override"),
    ("a run's problem is bad", "grid:\n  task.knots: 0..1\n", "run knots=0"),
    ("unknown field in an axis", "grid:\n  task.knotz: [1]\n", "--set task.knotz=1"),
    (
        "a scalar target for a front run",
        "set: {objective: [segment-peak-sum, effort], ga.target_gap: 0.01}\n",
        "front has no single objective",
    ),
]


@pytest.mark.parametrize(("name", "body", "word"), BAD_SWEEPS, ids=[c[0] for c in BAD_SWEEPS])
def test_bad_sweep_is_exit_2_one_line_nothing_written(
    tmp_path: Path, name: str, body: str, word: str
) -> None:
    sweep = write_sweep(tmp_path, body)
    out = tmp_path / "out"
    result = CliRunner().invoke(app, ["sweep", str(sweep), "-o", str(out), "--workers", "1"])
    assert result.exit_code == 2, result.output
    message = result.stderr.strip()
    assert len(message.splitlines()) == 1 and "Traceback" not in result.output
    assert str(sweep) in message and word in message, message
    assert not out.exists()


def test_existing_folder_is_refused_without_resume(tmp_path: Path) -> None:
    sweep = write_sweep(tmp_path, "grid:\n  ga.seed: [1]\n")
    out = tmp_path / "out"
    out.mkdir()
    (out / "notes.txt").write_text("mine")
    result = CliRunner().invoke(app, ["sweep", str(sweep), "-o", str(out)])
    assert result.exit_code == 2 and "--resume" in result.stderr
    assert sorted(p.name for p in out.iterdir()) == ["notes.txt"]


@pytest.mark.slow
def test_every_executor_gives_the_same_files_as_solve(tmp_path: Path) -> None:
    """A serial run, a local pool of 2 and a real Dask LocalCluster (127.0.0.1, 2 worker
    processes) write the same manifests and results, timing and host fields aside; and each
    result is the one `jerkplan solve --set ...` writes."""
    pytest.importorskip("distributed")
    sweep = write_sweep(tmp_path, FOUR_RUNS)
    spec = read_sweep(sweep)
    serial = run_sweep(spec, SweepOptions(tmp_path / "serial", workers=1))
    pool = run_sweep(spec, SweepOptions(tmp_path / "pool", workers=2))
    dask = run_sweep(spec, SweepOptions(tmp_path / "dask", workers=2, scheduler="local"))
    assert serial.executor.startswith("this process")
    assert pool.executor == "process pool, 2 workers"
    assert dask.executor.startswith("dask local cluster, 2 workers")
    assert len(serial.rows) == 4 and serial.exit_code in (0, 3)
    assert same_sweep(tmp_path / "serial", tmp_path / "pool")
    assert same_sweep(tmp_path / "serial", tmp_path / "dask")
    hosts = {row["host"] for row in pool.rows}
    assert all("/" in host for host in hosts)
    # the independent reference: the API's solve of the same overrides, written as solve does
    run = spec.runs()[3]
    reference = solve(
        load_problem(spec.problem, [o.text for o in run.overrides]), **spec.solve
    ).write(tmp_path / "reference" / "result.csv")
    assert (tmp_path / "dask" / run.name / "result.csv").read_bytes() == (
        reference.csv_path.read_bytes()
    )
    written = json.loads((tmp_path / "dask" / run.name / "result.json").read_text())
    assert written["overrides"] == {
        "task.knots": 2,
        "ga.seed": 2,
    }
    assert written["ga"]["seed"] == 2 and written["config"]["task"]["knots"] == 2


def _row_done(manifest: Path) -> bool:
    try:
        return any(r["status"] not in ("pending",) for r in runs_table(manifest.parent))
    except (OSError, KeyError):
        return False


@pytest.mark.slow
def test_a_killed_sweep_resumes_to_the_same_manifest(tmp_path: Path) -> None:
    body = (
        "set: {ga.generations: 150, ga.population: 20}\n"
        "grid:\n  ga.seed: 1..3\nsolve: {force_search: true, polish: false}\n"
    )
    sweep = write_sweep(tmp_path, body)
    straight = run_sweep(read_sweep(sweep), SweepOptions(tmp_path / "straight", workers=1))
    out = tmp_path / "killed"
    command = [sys.executable, "-m", "jerkplan", "sweep", str(sweep), "-o", str(out)]
    process = subprocess.Popen([*command, "--workers", "1"], stdout=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 120
    while not _row_done(out / "runs.csv"):
        assert process.poll() is None and time.monotonic() < deadline
        time.sleep(0.05)
    process.send_signal(signal.SIGTERM)
    assert process.wait(timeout=60) == 130
    statuses = [row["status"] for row in runs_table(out)]
    # the run in flight is interrupted; if the signal came between two runs, none was
    assert statuses[0] in ("feasible", "infeasible"), statuses
    # the in flight run may also finish: an interrupt raised inside a ctypes callback (the
    # oldest threadpoolctl's library scan) is printed and lost, and the sweep stops after it
    done = ("feasible", "infeasible")
    assert statuses[1] in ("interrupted", "pending", *done), statuses
    assert set(statuses[2:]) <= {"interrupted", "pending"} and statuses[-1] == "pending"
    first = out / straight.rows[0]["run"] / "result.csv"
    stamp = first.stat().st_mtime_ns
    resumed = subprocess.run(
        [*command, "--resume", "--workers", "1"], capture_output=True, text=True, timeout=300
    )
    assert resumed.returncode == straight.exit_code, resumed.stderr
    assert f"{sum(status in done for status in statuses)} already done" in resumed.stdout
    assert first.stat().st_mtime_ns == stamp  # the finished run was not run again
    assert same_sweep(tmp_path / "straight", out)


@pytest.mark.slow
def test_resume_reruns_a_run_whose_urdf_changed(tmp_path: Path) -> None:
    from tests.support.problem_files import URDF

    urdf = tmp_path / "robot.urdf"
    urdf.write_text(URDF.read_text())
    sweep = write_sweep(
        tmp_path,
        "grid:\n  ga.seed: [1, 2]\n",
        base=BASE.replace(str(URDF), str(urdf)),
    )
    out = tmp_path / "out"
    run_sweep(read_sweep(sweep), SweepOptions(out, workers=1))
    again = run_sweep(read_sweep(sweep), SweepOptions(out, resume=True, workers=1))
    assert again.skipped == 2
    urdf.write_text(URDF.read_text() + "\n<!-- edited -->\n")
    edited = run_sweep(read_sweep(sweep), SweepOptions(out, resume=True, workers=1))
    assert edited.skipped == 0


@pytest.mark.slow
def test_shards_merge_into_the_unsharded_sweep(tmp_path: Path) -> None:
    sweep = write_sweep(tmp_path, FOUR_RUNS.replace("1..2", "1..3"))
    spec = read_sweep(sweep)
    whole = run_sweep(spec, SweepOptions(tmp_path / "whole", workers=1))
    shards = [tmp_path / f"shard{i}" for i in (1, 2, 3)]
    for i, folder in enumerate(shards, start=1):
        part = run_sweep(spec, SweepOptions(folder, shard=(i, 3), workers=1))
        assert [int(r["index"]) % 3 for r in part.rows] == [i - 1] * 2
    with pytest.raises(InputError, match="shards 3 of 3 are missing"):
        merge_shards(shards[:2], tmp_path / "merged")
    assert not (tmp_path / "merged").exists()
    result = CliRunner().invoke(
        app, ["sweep", "--merge", *map(str, reversed(shards)), "-o", str(tmp_path / "merged")]
    )
    assert result.exit_code == whole.exit_code, result.output
    assert same_sweep(tmp_path / "whole", tmp_path / "merged")
    other = write_sweep(tmp_path / "other", FOUR_RUNS)
    run_sweep(read_sweep(other), SweepOptions(tmp_path / "alien", shard=(3, 3), workers=1))
    with pytest.raises(InputError, match="another sweep"):
        merge_shards([shards[0], shards[1], tmp_path / "alien"], tmp_path / "merged2")


@pytest.mark.slow
def test_a_failing_run_is_exit_1_named_and_the_others_run(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import jerkplan.api

    real = jerkplan.api.solve

    def flaky(problem, **options):  # type: ignore[no-untyped-def]
        if problem.ga.seed == 2:
            raise RuntimeError("boom")
        return real(problem, **options)

    monkeypatch.setattr(jerkplan.api, "solve", flaky)
    sweep = write_sweep(tmp_path, "grid:\n  ga.seed: 1..3\n")
    out = tmp_path / "out"
    result = CliRunner().invoke(app, ["sweep", str(sweep), "-o", str(out), "--workers", "1"])
    assert result.exit_code == 1, result.output
    assert "seed=2" in result.stderr and "boom" in result.stderr
    rows = runs_table(out)
    assert [r["status"] for r in rows][1] == "failed" and rows[1]["exit_code"] == "1"
    assert "RuntimeError: boom" in rows[1]["error"]
    assert rows[0]["result_csv"] and rows[2]["result_csv"] and not rows[1]["result_csv"]


@pytest.mark.slow
def test_plot_draws_the_summary_of_a_runs_csv(tmp_path: Path) -> None:
    sweep = write_sweep(tmp_path, FOUR_RUNS)
    run_sweep(read_sweep(sweep), SweepOptions(tmp_path / "out", workers=1))
    result = CliRunner().invoke(app, ["plot", str(tmp_path / "out" / "runs.csv")])
    assert result.exit_code == 0, result.output
    png = tmp_path / "out" / "sweep.png"
    header = png.read_bytes()[:24]
    width, height = int.from_bytes(header[16:20], "big"), int.from_bytes(header[20:24], "big")
    assert (width, height) == (round((3.2 * 2 + 0.6) * 150), round(7.6 * 150))
    assert os.path.getsize(png) > 10_000


@pytest.mark.slow
def test_every_run_solves_with_one_blas_thread(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A multi-threaded BLAS sums in another order (the polish's last digits change with the
    thread count), so every executor, this process included, runs with one thread."""
    threadpoolctl = pytest.importorskip("threadpoolctl")
    import jerkplan.api

    real = jerkplan.api.solve
    seen: list[int] = []

    def recording(problem, **options):  # type: ignore[no-untyped-def]
        blas = [pool for pool in threadpoolctl.threadpool_info() if pool["user_api"] == "blas"]
        seen.extend(pool["num_threads"] for pool in blas)
        return real(problem, **options)

    monkeypatch.setattr(jerkplan.api, "solve", recording)
    with threadpoolctl.threadpool_limits(limits=2):
        sweep = write_sweep(tmp_path, "grid:\n  ga.seed: [1]\n")
        run_sweep(read_sweep(sweep), SweepOptions(tmp_path / "out", workers=1))
    assert seen and set(seen) == {1}


def test_an_executor_that_refuses_runs_fails_them_and_the_manifest_says_so(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A broken pool (a worker died) refuses new runs: each is failed, none crashes the sweep."""
    import contextlib
    from concurrent.futures import Executor

    import jerkplan.batch.sweep as sweep_module
    from jerkplan.batch.executors import OpenExecutor

    class Refusing(Executor):
        def submit(self, fn, /, *args, **kwargs):  # type: ignore[no-untyped-def]
            raise RuntimeError("the pool is broken")

    @contextlib.contextmanager
    def refusing(*_: object):  # type: ignore[no-untyped-def]
        yield OpenExecutor(Refusing(), 2, "refusing", lambda: None)

    monkeypatch.setattr(sweep_module, "open_executor", refusing)
    sweep = write_sweep(tmp_path, "grid:\n  ga.seed: 1..3\n")
    outcome = run_sweep(read_sweep(sweep), SweepOptions(tmp_path / "out", workers=2))
    assert outcome.exit_code == 1
    rows = runs_table(tmp_path / "out")
    assert [r["status"] for r in rows] == ["failed"] * 3
    assert all("RuntimeError: the pool is broken" in r["error"] for r in rows)


def test_a_run_over_the_memory_budget_is_refused_before_any_run(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("JERKPLAN_MAX_MEMORY", "50MB")
    sweep = write_sweep(tmp_path, "grid:\n  ga.population: [10, 1000000]\n")
    out = tmp_path / "out"
    result = CliRunner().invoke(app, ["sweep", str(sweep), "-o", str(out), "--workers", "1"])
    assert result.exit_code == 2, result.output
    assert "run population=1000000" in result.stderr and "lower ga.population" in result.stderr
    assert not out.exists()
