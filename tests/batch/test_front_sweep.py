"""``jerkplan sweep`` of a problem with two objectives: every run is a front solve, and the
manifest (runs.csv, sweep.json, run.json) holds each front's summary, the same on every
executor, after a resume and after a merge of shards."""

from __future__ import annotations

import csv
import importlib.util
import io
import json
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from jerkplan.api import load_problem, solve
from jerkplan.batch.manifest import read_manifest
from jerkplan.batch.spec import read_sweep
from jerkplan.cli.app import app
from jerkplan.ga import pareto
from jerkplan.output.front import read_front
from tests.support.batch_files import runs_table, same_sweep, write_sweep

pytestmark = pytest.mark.slow  # front sweeps

# jerk against the base's turn on the free-floating planar robot: a real trade-off
FRONT_SWEEP = (
    "set:\n  robot.base: free-flyer\n  objective: [segment-peak-sum, base-attitude]\n"
    "  ga.population: 12\n  ga.generations: 6\n"
    "grid:\n  ga.seed: [1, 2]\n"
)


def _sweep(*args: str) -> None:
    result = CliRunner().invoke(app, ["sweep", *args, "--quiet"])
    assert result.exit_code in (0, 3), result.output


def test_a_front_sweep_records_each_front_summary_on_every_executor(tmp_path: Path) -> None:
    sweep = write_sweep(tmp_path, FRONT_SWEEP)
    serial, pool, dask = tmp_path / "serial", tmp_path / "pool", tmp_path / "dask"
    _sweep(str(sweep), "-o", str(serial), "--workers", "1")
    _sweep(str(sweep), "-o", str(pool), "--workers", "2")
    assert same_sweep(serial, pool)  # the pool's workers sent back the front CSVs' bytes too
    if importlib.util.find_spec("distributed") is not None:  # and a Dask cluster's workers
        _sweep(str(sweep), "-o", str(dask), "--workers", "2", "--scheduler", "local")
        assert same_sweep(serial, dask)
    rows = runs_table(serial)
    document = json.loads((serial / "sweep.json").read_text())
    spec = read_sweep(sweep)
    for row, entry, run in zip(rows, document["runs"], spec.runs(), strict=True):
        folder = serial / row["run"]
        result = json.loads((folder / "result.json").read_text())
        block = result["front"]
        # the independent reference: the API's front solve of the same overrides, written
        # as `jerkplan solve` writes it
        problem = load_problem(spec.problem, [o.text for o in run.overrides])
        written = solve(problem).write(tmp_path / "ref" / row["run"] / "result.csv")
        assert written.front_csv is not None
        assert (folder / "result-front.csv").read_bytes() == written.front_csv.read_bytes()
        assert (folder / "result.csv").read_bytes() == written.csv_path.read_bytes()
        # the front file's points: the summary's size, ends and hypervolume are theirs
        table = read_front(folder / "result-front.csv", problem)
        F = table.objectives
        assert int(row["front_size"]) == F.shape[0] == block["size"]
        assert json.loads(row["front_objectives"]) == ["segment-peak-sum", "base-attitude"]
        ends = json.loads(row["front_ends"])
        for m, kind in enumerate(table.kinds):
            assert ends[kind] == pytest.approx(F[np.argmin(F[:, m])].tolist(), rel=1e-12)
        knee = json.loads(row["front_knee"])
        at = [i for i, role in enumerate(table.roles) if "knee" in role.split(";")]
        assert len(at) == 1 and knee == pytest.approx(F[at[0]].tolist(), rel=1e-12)
        reference = json.loads(row["front_reference"])
        hv = pareto.hypervolume(F, reference)
        assert float(row["front_hypervolume"]) == pytest.approx(hv, rel=1e-9)
        assert float(row["objective"]) == pytest.approx(knee[0], rel=1e-9)  # the knee judged
        assert row["result_front_csv"] == f"{row['run']}/result-front.csv"
        # run.json and sweep.json say the same
        record = json.loads((folder / "run.json").read_text())
        assert record["front"]["size"] == F.shape[0]
        assert record["front"]["knee"]["values"] == knee
        assert entry["objectives"] == ["segment-peak-sum", "base-attitude"]
        assert entry["front"]["ends"] == ends and entry["front"]["knee"] == knee


def test_a_front_run_s_progress_line_gives_its_front_not_an_objective(tmp_path: Path) -> None:
    sweep = write_sweep(tmp_path, FRONT_SWEEP)
    result = CliRunner().invoke(app, ["sweep", str(sweep), "-o", str(tmp_path / "s")])
    assert result.exit_code in (0, 3), result.output
    rows = runs_table(tmp_path / "s")
    lines = [line for line in result.output.splitlines() if line.startswith("[")]
    assert len(lines) == len(rows) == 2, result.output
    for row in rows:  # each line names its run's own front, as runs.csv records it
        line = next(line for line in lines if f" {row['run']}: " in line)
        assert f"front of {row['front_size']} point" in line, line
        assert f"hypervolume {float(row['front_hypervolume']):.6g}" in line, line
        assert "objective" not in line, line


def test_a_front_sweep_resumes_and_merges_to_the_same_manifest(tmp_path: Path) -> None:
    sweep = write_sweep(tmp_path, FRONT_SWEEP)
    whole = tmp_path / "whole"
    _sweep(str(sweep), "-o", str(whole), "--workers", "1")
    # resume: a front run without its front CSV is not complete, and is run again
    (whole / "seed=2" / "result-front.csv").unlink()
    again = CliRunner().invoke(
        app, ["sweep", str(sweep), "-o", str(whole), "--resume", "--workers", "1"]
    )
    assert again.exit_code in (0, 3) and "1 already done" in again.output, again.output
    assert (whole / "seed=2" / "result-front.csv").is_file()
    shards = [tmp_path / "shard1", tmp_path / "shard2"]
    for i, folder in enumerate(shards, start=1):
        _sweep(str(sweep), "-o", str(folder), "--shard", f"{i}/2", "--workers", "1")
    merged = tmp_path / "merged"
    _sweep("--merge", *map(str, shards), "-o", str(merged))
    assert same_sweep(whole, merged)
    assert all(json.loads((merged / "sweep.json").read_text())["runs"][i]["front"] for i in (0, 1))


def test_an_old_runs_csv_without_the_front_columns_is_still_read(tmp_path: Path) -> None:
    sweep = write_sweep(tmp_path, "grid:\n  ga.seed: [1]\n")
    out = tmp_path / "out"
    _sweep(str(sweep), "-o", str(out), "--workers", "1")
    rows = list(csv.reader(io.StringIO((out / "runs.csv").read_text())))
    assert rows[0][-1] == "result_front_csv" and rows[1][-7:] == [""] * 7  # not a front run
    cut = io.StringIO()
    csv.writer(cut, lineterminator="\n").writerows(row[:-7] for row in rows)
    (out / "runs.csv").write_text(cut.getvalue())
    manifest = read_manifest(out / "runs.csv")
    assert manifest.axis_keys == ("ga.seed",) and manifest.rows[0]["status"] == "feasible"


def test_a_front_sweep_takes_the_stop_options_as_solve_does(tmp_path: Path) -> None:
    # the same solve: block as for one objective: each front run stops at its evaluation cap
    # and searches without the LP seed
    solve = "solve: {force_search: true, max_evaluations: 30}\n"
    sweep = write_sweep(
        tmp_path, FRONT_SWEEP.replace("ga.generations: 6", "ga.generations: 60") + solve
    )
    out = tmp_path / "out"
    _sweep(str(sweep), "-o", str(out), "--workers", "1")
    folders = sorted(p for p in out.iterdir() if p.is_dir())
    assert len(folders) == 2
    for folder in folders:
        result = json.loads((folder / "result.json").read_text())
        assert result["ga"]["stop_reason"] == "max-evaluations"
        assert result["ga"]["evaluations"] <= 30
        assert not any("LP optimum" in s for s in result["front"]["seeded"])
