"""Hostile batch input: tampered shard folders and manifests, resumes over broken results,
sweep files that would expand without bound, bad options and output folders, runs.csv files
that break the figure, ``--set`` values that would not end.

Every case holds the contract (`tests.support.hostile_helpers.assert_contract`): an allowed
exit code, no traceback, bounded CPU; exit 2 prints one line naming the culprit and changes
nothing, here or anywhere under the test's folder (so nothing escapes ``-o``).
"""

from __future__ import annotations

import csv
import io
import json
import os
import shutil
from collections.abc import Callable
from pathlib import Path

import pytest

from tests.support.batch_files import write_sweep
from tests.support.hostile_helpers import assert_contract, invoke, snapshot

TWO_RUNS = "grid:\n  ga.seed: [1, 2]\n"


@pytest.fixture(scope="module")
def made(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A sweep of two runs, run whole (``whole``) and as two shards (``shard1``, ``shard2``)."""
    folder = tmp_path_factory.mktemp("made")
    sweep = write_sweep(folder / "study", TWO_RUNS)
    for args in (["-o", folder / "whole"], ["-o", folder / "shard1", "--shard", "1/2"],
                 ["-o", folder / "shard2", "--shard", "2/2"]):  # fmt: skip
        assert invoke(["sweep", sweep, "--workers", "1", "-q", *args]).code == 0
    return folder


@pytest.fixture()
def copy(made: Path, tmp_path: Path) -> Path:
    """A copy of `made` in this test's folder (the original stays untouched)."""
    shutil.copytree(made, tmp_path / "w", symlinks=True)
    return tmp_path / "w"


def _rows(path: Path) -> tuple[list[str], list[dict[str, str]]]:
    reader = csv.DictReader(io.StringIO(path.read_text()))
    return list(reader.fieldnames or []), list(reader)


def _write_rows(path: Path, columns: list[str], rows: list[dict[str, str]]) -> None:
    stream = io.StringIO()
    writer = csv.DictWriter(stream, fieldnames=columns, lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    path.write_text(stream.getvalue())


def _edit_row(path: Path, **cells: str) -> None:
    columns, rows = _rows(path)
    rows[0].update(cells)
    _write_rows(path, columns, rows)


def _edit_json(path: Path, edit: Callable[[dict], object]) -> None:  # type: ignore[type-arg]
    data = json.loads(path.read_text())
    result = edit(data)
    path.write_text(json.dumps(data if result is None else result))


def _first_run(shard: Path) -> str:
    return _rows(shard / "runs.csv")[1][0]["run"]


# -- shard folders given to --merge ---------------------------------------------------------


def _escape_by_name(w: Path) -> None:
    (w / "src").mkdir()
    (w / "src" / "secret.txt").write_text("outside the shards")
    _edit_row(w / "shard1" / "runs.csv", run="../../src")


def _another_sweeps_name(w: Path) -> None:
    old = _first_run(w / "shard1")
    (w / "shard1" / old).rename(w / "shard1" / "seed=9")
    _edit_row(w / "shard1" / "runs.csv", run="seed=9")


def _shard_block_text(w: Path) -> None:
    _edit_json(w / "shard1" / "sweep.json", lambda d: d.update(shard={"index": "x", "count": 2}))


def _a_billion_shards(w: Path) -> None:
    _edit_json(w / "shard1" / "sweep.json", lambda d: d.update(shard={"index": 1, "count": 10**9}))
    _edit_json(w / "shard2" / "sweep.json", lambda d: d.update(shard={"index": 2, "count": 10**9}))


def _a_billion_runs(w: Path) -> None:
    for shard in ("shard1", "shard2"):
        _edit_json(w / shard / "sweep.json", lambda d: d.update(count=10**9))


def _feasible_without_files(w: Path) -> None:
    (w / "shard1" / _first_run(w / "shard1") / "result.csv").unlink()


def _run_folder_is_a_link(w: Path) -> None:
    run = w / "shard1" / _first_run(w / "shard1")
    shutil.move(run, w / "elsewhere")
    run.symlink_to(w / "elsewhere")


def _result_is_a_link(w: Path) -> None:
    (w / "passwords").write_text("root:x:0:0\n")
    result = w / "shard1" / _first_run(w / "shard1") / "result.csv"
    result.unlink()
    result.symlink_to(w / "passwords")


def _sweep_json_is_a_list(w: Path) -> None:
    (w / "shard1" / "sweep.json").write_text("[]")


def _sweep_json_deep(w: Path) -> None:
    (w / "shard1" / "sweep.json").write_text("[" * 100_000 + "]" * 100_000)


def _status_claims_feasible(w: Path) -> None:
    _edit_row(w / "shard1" / "runs.csv", status="feasible", problem_hash="0" * 64)


def _huge_cell(w: Path) -> None:
    _edit_row(w / "shard1" / "runs.csv", error="x" * 200_000)


def _unknown_status(w: Path) -> None:
    _edit_row(w / "shard1" / "runs.csv", status="excellent")


def _index_not_a_number(w: Path) -> None:
    _edit_row(w / "shard1" / "runs.csv", index="²")


def _unfinished(w: Path) -> None:
    _edit_row(w / "shard1" / "runs.csv", status="pending")


def _run_json_disagrees(w: Path) -> None:
    run_json = w / "shard1" / _first_run(w / "shard1") / "run.json"
    _edit_json(run_json, lambda d: d.update(status="infeasible"))


MERGES = [
    ("a run name ../../src", _escape_by_name, "../../src"),
    ("a run name of no run of the sweep", _another_sweeps_name, "seed=9"),
    ("a shard block of text", _shard_block_text, "shard"),
    ("a billion shards claimed", _a_billion_shards, "shard"),
    ("a billion runs claimed", _a_billion_runs, "count"),
    ("a feasible run without its result.csv", _feasible_without_files, "result.csv"),
    ("a run folder that is a link", _run_folder_is_a_link, "link"),
    ("a result.csv that is a link", _result_is_a_link, "result.csv"),
    ("a sweep.json that is []", _sweep_json_is_a_list, "sweep.json"),
    ("a sweep.json nested 100,000 deep", _sweep_json_deep, "sweep.json"),
    ("a row of another problem hash", _status_claims_feasible, "not the sweep's run"),
    ("a cell of 200,000 characters", _huge_cell, "runs.csv"),
    ("an unknown status", _unknown_status, "status"),
    ("an index that is not a number", _index_not_a_number, "index"),
    ("an unfinished run", _unfinished, "--resume"),
    ("a run.json that disagrees", _run_json_disagrees, "run.json"),
]


@pytest.mark.parametrize(("name", "tamper", "word"), MERGES, ids=[c[0] for c in MERGES])
def test_a_tampered_shard_is_refused_and_nothing_escapes(
    copy: Path, name: str, tamper: Callable[[Path], None], word: str
) -> None:
    tamper(copy)
    before = snapshot(copy)
    outcome = invoke(["sweep", "--merge", copy / "shard1", copy / "shard2", "-o", copy / "merged"])
    assert_contract(outcome, before, copy, kind="batch artifact")
    assert outcome.code == 2 and word in outcome.stderr, outcome
    assert not (copy / "merged").exists()


def test_untampered_shards_merge(copy: Path) -> None:
    """The cases above fail for their tampering only: the same shards merge cleanly."""
    outcome = invoke(["sweep", "--merge", copy / "shard1", copy / "shard2", "-o", copy / "merged"])
    assert outcome.code == 0, outcome
    runs = sorted(p.name for p in (copy / "merged").iterdir() if p.is_dir())
    assert runs == sorted(p.name for p in (copy / "whole").iterdir() if p.is_dir())


# -- --resume over broken run folders --------------------------------------------------------


def _result_json(w: Path, text: str) -> None:
    (w / "whole" / _first_run(w / "whole") / "result.json").write_text(text)


RESUMES = [
    ("a result.json that is []", lambda w: _result_json(w, "[]")),
    ("a result.json nested 100,000 deep", lambda w: _result_json(w, "[" * 100_000 + "]" * 100_000)),
    ("a result.json with NaN", lambda w: _result_json(w, '{"status": NaN}')),
    (
        "a run.json of wrong types",
        lambda w: (w / "whole" / _first_run(w / "whole") / "run.json").write_text(
            '{"status": 5, "run": [], "index": "0"}'
        ),
    ),
    (
        "a run.json that is binary",
        lambda w: (w / "whole" / _first_run(w / "whole") / "run.json").write_bytes(b"\xff\xfe\x00"),
    ),
]


@pytest.mark.parametrize(("name", "tamper"), RESUMES, ids=[c[0] for c in RESUMES])
def test_resume_over_a_broken_run_reruns_it(
    copy: Path, name: str, tamper: Callable[[Path], None]
) -> None:
    tamper(copy)
    before = snapshot(copy)
    sweep = copy / "study" / "sweep.yaml"
    outcome = invoke(["sweep", sweep, "-o", copy / "whole", "--resume", "--workers", "1"])
    changed = {name for name in snapshot(copy) if name.startswith("whole/")} | set(before)
    assert_contract(outcome, before, copy, kind="batch artifact", may_change=changed)
    assert outcome.code == 0 and "1 already done" in outcome.stdout, outcome
    json.loads((copy / "whole" / _first_run(copy / "whole") / "result.json").read_text())


# -- sweep files that would expand without bound ----------------------------------------------

SWEEP_FILES = [
    ("a range end of 5,000 digits", "grid:\n  ga.seed: 1.." + "9" * 5000 + "\n", "digits"),
    ("an axis 1..10^8", "grid:\n  ga.seed: 1..100000000\n", "more than 10000"),
    (
        "a linspace of 10^9",
        "grid:\n  task.durations: {linspace: [1, 2, 1000000000]}\n",
        "more than 10000",
    ),
    (
        "60 axes",
        "grid:\n" + "".join(f"  limits.tau[{i}]: 1..1000\n" for i in range(60)),
        "runs",
    ),
    (
        "60 axes of one value",
        "grid:\n" + "".join(f"  ga.x{i}: [1]\n" for i in range(60)),
        "axes",
    ),
    ("a product of 10^12", "grid:\n" + "".join(f"  ga.s{i}: 1..1000\n" for i in range(4)), "runs"),
    (
        "zipped axes of 10^8 and 2",
        "zip:\n  ga.seed: 1..100000000\n  task.knots: [1, 2]\n",
        "more than 10000",
    ),
]


@pytest.mark.parametrize(("name", "body", "word"), SWEEP_FILES, ids=[c[0] for c in SWEEP_FILES])
def test_a_sweep_file_that_would_not_end_is_refused_at_once(
    tmp_path: Path, name: str, body: str, word: str
) -> None:
    sweep = write_sweep(tmp_path / "study", body)
    before = snapshot(tmp_path)
    outcome = invoke(["sweep", sweep, "-o", tmp_path / "out", "--workers", "1"])
    assert_contract(outcome, before, tmp_path, kind="batch sweep file")
    assert outcome.code == 2 and word in outcome.stderr, outcome
    assert outcome.seconds < 1.0, outcome.seconds


# -- options and output folders ----------------------------------------------------------------

OPTIONS = [
    ("--shard ²/2", ["--shard", "²/2"], "--shard"),
    ("--shard 3/2", ["--shard", "3/2"], "--shard"),
    ("--shard 1/0", ["--shard", "1/0"], "--shard"),
    ("--shard of 5,000 digits", ["--shard", "1/" + "9" * 5000], "--shard"),
    ("a tls:// scheduler", ["--scheduler", "tls://127.0.0.1:8786"], "tls://"),
    ("a ucx:// scheduler", ["--scheduler", "ucx://127.0.0.1:8786"], "ucx://"),
    ("an inproc:// scheduler", ["--scheduler", "inproc://x"], "inproc://"),
    ("a ws:// scheduler", ["--scheduler", "ws://127.0.0.1:8786"], "ws://"),
    ("a scheduler of no scheme", ["--scheduler", "127.0.0.1"], "tcp://HOST:PORT"),
    ("a tcp:// scheduler without a port", ["--scheduler", "tcp://"], "tcp://HOST:PORT"),
]


@pytest.mark.parametrize(("name", "args", "word"), OPTIONS, ids=[c[0] for c in OPTIONS])
def test_a_bad_option_is_exit_2_before_any_work(
    tmp_path: Path, name: str, args: list[str], word: str
) -> None:
    sweep = write_sweep(tmp_path / "study", TWO_RUNS)
    before = snapshot(tmp_path)
    outcome = invoke(["sweep", sweep, "-o", tmp_path / "out", "--workers", "1", *args])
    assert_contract(outcome, before, tmp_path, kind="batch option")
    assert outcome.code == 2 and word in outcome.stderr, outcome


def _parent_is_a_file(tmp_path: Path) -> Path:
    (tmp_path / "f").write_text("keep me")
    return tmp_path / "f" / "sub"


def _dangling_link(tmp_path: Path) -> Path:
    (tmp_path / "link").symlink_to(tmp_path / "nowhere")
    return tmp_path / "link"


def _read_only(tmp_path: Path) -> Path:
    (tmp_path / "ro").mkdir()
    (tmp_path / "ro").chmod(0o555)
    return tmp_path / "ro" / "sub"


@pytest.fixture()
def as_user(monkeypatch: pytest.MonkeyPatch) -> None:
    """Root writes into a read-only folder: make mkdir refuse there as it would a user."""
    if os.geteuid() != 0:
        return
    real = Path.mkdir

    def mkdir(self: Path, *args: object, **kwargs: object) -> None:
        if self.parent.name == "ro" and self.parent.stat().st_mode & 0o222 == 0:
            raise PermissionError(13, "Permission denied", str(self))
        real(self, *args, **kwargs)  # type: ignore[arg-type]

    monkeypatch.setattr(Path, "mkdir", mkdir)


def _a_file(tmp_path: Path) -> Path:
    (tmp_path / "out.txt").write_text("keep me")
    return tmp_path / "out.txt"


OUTPUTS = [
    ("-o below a file", _parent_is_a_file, "cannot create"),
    ("-o a dangling link", _dangling_link, "does not exist"),
    ("-o in a read-only folder", _read_only, "cannot create"),
    ("-o a file", _a_file, "not a folder"),
]


@pytest.mark.parametrize(("name", "make", "word"), OUTPUTS, ids=[c[0] for c in OUTPUTS])
def test_an_output_folder_that_cannot_be_written_is_exit_2(
    tmp_path: Path, name: str, make: Callable[[Path], Path], word: str, as_user: None
) -> None:
    sweep = write_sweep(tmp_path / "study", TWO_RUNS)
    out = make(tmp_path)
    before = snapshot(tmp_path)
    try:
        outcome = invoke(["sweep", sweep, "-o", out, "--workers", "1"])
    finally:
        for path in tmp_path.rglob("*"):
            if path.is_dir() and not path.is_symlink():
                path.chmod(0o755)
    assert_contract(outcome, before, tmp_path, kind="batch output")
    assert outcome.code == 2 and word in outcome.stderr, outcome


# -- runs.csv given to plot ---------------------------------------------------------------------


def _plot_case(copy: Path, **cells: str) -> tuple[Path, dict[str, bytes | None]]:
    _edit_row(copy / "whole" / "runs.csv", **cells)
    return copy / "whole" / "runs.csv", snapshot(copy)


PLOTS = [
    ("an objective of 1e308", {"objective": "1e308", "gap": "1e308"}, 0, "sweep.png"),
    ("NaN and inf", {"objective": "nan", "gap": "-inf", "wall_time_s": "inf"}, 0, "sweep.png"),
    ("a dollar axis value", {"ga.seed": "arm$^$.urdf"}, 0, "sweep.png"),
    ("an unknown status", {"status": "excellent"}, 2, "status"),
]


@pytest.mark.parametrize(("name", "cells", "code", "word"), PLOTS, ids=[c[0] for c in PLOTS])
def test_plot_of_a_hostile_runs_csv(
    copy: Path, name: str, cells: dict[str, str], code: int, word: str
) -> None:
    manifest, before = _plot_case(copy, **cells)
    outcome = invoke(["plot", manifest])
    assert_contract(outcome, before, copy, kind="batch plot", may_change=["whole/sweep.png"])
    assert outcome.code == code and word in outcome.stdout + outcome.stderr, outcome


@pytest.mark.slow
def test_a_sweep_over_a_urdf_named_with_dollars_draws_its_figure(tmp_path: Path) -> None:
    from tests.support.batch_files import BASE
    from tests.support.problem_files import URDF

    urdf = tmp_path / "arm$^$.urdf"
    urdf.write_text(URDF.read_text())
    body = f"grid:\n  robot.urdf: ['{URDF}', '{urdf}']\n"
    sweep = write_sweep(tmp_path / "study", body, base=BASE)
    outcome = invoke(["sweep", sweep, "-o", tmp_path / "out", "--workers", "1", "--plots", "-q"])
    assert outcome.code == 0, outcome
    assert (tmp_path / "out" / "sweep.png").read_bytes()[:4] == b"\x89PNG"


# -- --set values the bounded reader refuses ----------------------------------------------------

BOMB = (
    "[&a [1,1,1,1,1,1,1,1,1,1]"
    + "".join(
        f", &{b} [{', '.join([f'*{a}'] * 10)}]" for a, b in zip("abcdefgh", "bcdefghi", strict=True)
    )
    + "]"
)

SETS = [
    ("an alias bomb of 10^9 values", f"ga.seed={BOMB}", "more than"),
    ("5,000 levels of nesting", "ga.seed=" + "[" * 5000 + "]" * 5000, "--set"),
    ("an integer of 5,000 digits", "ga.seed=" + "9" * 5000, "digits"),
]


@pytest.mark.parametrize(("name", "override", "word"), SETS, ids=[c[0] for c in SETS])
def test_a_set_value_goes_through_the_bounded_reader(
    tmp_path: Path, name: str, override: str, word: str
) -> None:
    from tests.support.batch_files import BASE

    problem = tmp_path / "p.yaml"
    problem.write_text(BASE)
    before = snapshot(tmp_path)
    outcome = invoke(["validate", problem, "--set", override])
    assert_contract(outcome, before, tmp_path, kind="batch override")
    assert outcome.code == 2 and word in outcome.stderr, outcome
    assert len(outcome.stderr) < 500, len(outcome.stderr)


# -- evaluate --front ----------------------------------------------------------------------------


@pytest.mark.parametrize("bad", ["nan", "inf", "-inf"])
def test_evaluate_front_with_a_knot_not_finite_is_exit_2(tmp_path: Path, bad: str) -> None:
    from jerkplan.api import load_problem
    from jerkplan.output.front import knot_columns
    from tests.support.problem_files import PAPER_LIMITS, paper_task

    problem_file = tmp_path / "p.yaml"
    problem_file.write_text(paper_task(PAPER_LIMITS) + "objective: [segment-peak-sum, effort]\n")
    problem = load_problem(problem_file)
    columns = knot_columns(problem.joint_names, problem.spline.n_knots)
    values = ["0.1"] * len(columns)
    values[1] = bad
    front = tmp_path / "f-front.csv"
    front.write_text(
        f"point,role,segment-peak-sum,effort,violation,{','.join(columns)}\n"
        f"0,knee,1.0,2.0,0.0,{','.join(values)}\n"
    )
    before = snapshot(tmp_path)
    outcome = invoke(
        ["evaluate", problem_file, "--front", front, "--pick", "0", "-o", tmp_path / "e.csv"]
    )
    assert_contract(outcome, before, tmp_path, kind="batch artifact")
    assert outcome.code == 2 and columns[1] in outcome.stderr, outcome
