"""One writer per output folder: a sweep or a merge holds an OS lock on its -o; a second one
is exit 2 naming the holder, and the lock dies with its process (a killed sweep resumes)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from jerkplan.batch.folder import LOCK_FILE, claimed_folder, lock_folder
from jerkplan.errors import InputError
from tests.support.batch_files import runs_table, write_sweep
from tests.support.hostile_helpers import invoke, snapshot

HOLD = (
    "import sys, time\n"
    "from pathlib import Path\n"
    "from jerkplan.batch.folder import lock_folder\n"
    "lock = lock_folder(Path(sys.argv[1]))\n"
    "print('held', flush=True)\n"
    "time.sleep(120)\n"
)


def _holder(folder: Path) -> subprocess.Popen[str]:
    """Another process holding ``folder``'s lock (as a running sweep does)."""
    folder.mkdir(parents=True, exist_ok=True)
    process = subprocess.Popen(
        [sys.executable, "-c", HOLD, str(folder)], stdout=subprocess.PIPE, text=True
    )
    assert process.stdout is not None and process.stdout.readline() == "held\n"
    return process


def test_a_second_writer_is_refused_naming_the_holder_and_the_lock_dies_with_it(
    tmp_path: Path,
) -> None:
    sweep = write_sweep(tmp_path / "study", "grid:\n  ga.seed: [1]\n")
    out = tmp_path / "out"
    holder = _holder(out)
    try:
        before = snapshot(tmp_path)
        for args in (["sweep", sweep, "-o", out, "--workers", "1"],
                     ["sweep", sweep, "-o", out, "--workers", "1", "--resume"]):  # fmt: skip
            outcome = invoke(args)
            assert outcome.code == 2, outcome
            assert f"pid {holder.pid}" in outcome.stderr and str(out) in outcome.stderr
            assert len(outcome.stderr.strip().splitlines()) == 1
            assert snapshot(tmp_path) == before
    finally:
        holder.send_signal(signal.SIGKILL)  # as the OOM killer would: no clean-up runs
        holder.wait()
    assert (out / LOCK_FILE).exists()  # left behind by the killed holder, but not held
    outcome = invoke(["sweep", sweep, "-o", out, "--workers", "1", "--resume"])
    assert outcome.code == 0, outcome
    assert not (out / LOCK_FILE).exists()  # removed by the sweep that took it
    assert [row["status"] for row in runs_table(out)] == ["feasible"]


def test_a_merge_into_a_held_folder_is_refused_naming_the_holder(tmp_path: Path) -> None:
    sweep = write_sweep(tmp_path / "study", "grid:\n  ga.seed: [1, 2]\n")
    shards = [tmp_path / "s1", tmp_path / "s2"]
    for i, shard in enumerate(shards, start=1):
        args = ["sweep", sweep, "-o", shard, "--workers", "1", "-q", "--shard", f"{i}/2"]
        assert invoke(args).code == 0
    out = tmp_path / "merged"
    holder = _holder(out)
    try:
        before = snapshot(tmp_path)
        outcome = invoke(["sweep", "--merge", *shards, "-o", out])
        assert outcome.code == 2 and f"pid {holder.pid}" in outcome.stderr, outcome
        assert snapshot(tmp_path) == before
    finally:
        holder.kill()
        holder.wait()
    outcome = invoke(["sweep", "--merge", *shards, "-o", out])
    assert outcome.code == 0, outcome
    assert sorted(p.name for p in out.iterdir()) == ["runs.csv", "seed=1", "seed=2", "sweep.json"]


def test_the_lock_is_taken_again_after_its_file_is_removed(tmp_path: Path) -> None:
    """A holder that removes its lock file as another opens it: the other retries on the
    new file instead of holding a lock nobody else can see."""
    (tmp_path / "a").mkdir()
    first = lock_folder(tmp_path / "a")
    with pytest.raises(InputError, match=f"pid {os.getpid()}"):
        lock_folder(tmp_path / "a")
    first.release()
    assert not (tmp_path / "a" / LOCK_FILE).exists()
    second = lock_folder(tmp_path / "a")
    assert os.fstat(second.fd).st_ino == os.stat(tmp_path / "a" / LOCK_FILE).st_ino
    second.release()


def test_a_refused_sweep_removes_the_folders_it_created(tmp_path: Path) -> None:
    out = tmp_path / "new" / "deeper"
    with pytest.raises(RuntimeError), claimed_folder(out, resume=False):
        assert out.is_dir() and (out / LOCK_FILE).exists()
        raise RuntimeError("refused")
    assert not (tmp_path / "new").exists()


@pytest.mark.slow
def test_two_sweeps_started_at_once_into_one_folder_do_not_mix(tmp_path: Path) -> None:
    """Both used to pass the empty-folder check: the folder ended with four runs and a
    manifest listing two. Now one runs, the other is refused (exit 2) and writes nothing."""
    one = write_sweep(tmp_path / "one", "grid:\n  ga.seed: [1, 2]\n")
    two = write_sweep(tmp_path / "two", "grid:\n  ga.seed: [3, 4]\n")
    out = tmp_path / "out"
    command = [sys.executable, "-m", "jerkplan", "sweep", "-o", str(out), "--workers", "1", "-q"]
    processes = [
        subprocess.Popen([*command, str(sweep)], stderr=subprocess.PIPE, text=True)
        for sweep in (one, two)
    ]
    codes, errors = [], []
    for process in processes:
        _, err = process.communicate(timeout=300)
        codes.append(process.returncode)
        errors.append(err)
    assert sorted(codes) == [0, 2], (codes, errors)
    refused = errors[codes.index(2)]
    assert "is writing into this folder" in refused or "not empty" in refused, refused
    listed = {row["run"] for row in runs_table(out)}
    on_disk = {path.name for path in out.iterdir() if path.is_dir()}
    assert on_disk == listed and len(listed) == 2
    assert sorted(path.name for path in out.iterdir() if not path.is_dir()) == [
        "runs.csv",
        "sweep.json",
    ]
