"""A front's figures: ``solve --plots`` draws them from memory, ``jerkplan plot FRONT.csv``
redraws the same bytes from the files, and a front file that does not fit is exit 2 naming
the file and the field."""

from __future__ import annotations

import csv
import json
import shutil
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from typer.testing import CliRunner

from jerkplan.cli.app import app
from jerkplan.output import figures, front_reader
from jerkplan.output.front_figures import end_result, front_picture
from jerkplan.output.front_reader import read_front_result
from jerkplan.output.result_reader import read_result
from tests.support.planar_tasks import REPO

pytestmark = pytest.mark.slow  # a front solve, its figures drawn twice

TRADEOFF = REPO / "configs" / "planar2dof-tradeoff.yaml"


@pytest.fixture(scope="module")
def solved(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A short front solve of configs/planar2dof-tradeoff.yaml with --plots, which must not
    read its files back; returns the folder (``r-front.csv``, ``r.csv``, ``r.json``, PNGs)."""
    folder = tmp_path_factory.mktemp("front")

    def no_reading(path: Path) -> None:
        raise AssertionError(f"solve --plots read {path} back")

    command = ["solve", str(TRADEOFF), "-o", str(folder / "r.csv"), "-q", "--plots"]
    command += ["--generations", "20", "--population", "20"]
    with pytest.MonkeyPatch.context() as patch:
        for module, name in [
            (figures, "read_result"),
            (figures, "read_front_result"),
            (front_reader, "read_result"),
        ]:
            patch.setattr(module, name, no_reading)
        run = CliRunner().invoke(app, command)
    assert run.exit_code == 0, run.output
    return folder


def test_front_pngs_from_memory_and_from_the_files_are_byte_identical(
    solved: Path, tmp_path: Path
) -> None:
    drawn = sorted(p.name for p in solved.glob("*.png"))
    assert {"r-front.png", "r-front-motion.png", "r-motion.png", "r-overview.png"} <= set(drawn)

    run = CliRunner().invoke(app, ["plot", str(solved / "r-front.csv"), "-o", str(tmp_path)])

    assert run.exit_code == 0, run.output
    assert sorted(p.name for p in tmp_path.glob("*.png")) == drawn
    for name in drawn:
        assert (tmp_path / name).read_bytes() == (solved / name).read_bytes(), name


def test_front_read_back_draws_the_front_and_the_trajectories_the_solve_wrote(
    solved: Path,
) -> None:
    with (solved / "r-front.csv").open() as file:
        rows = list(csv.DictReader(file))
    block = json.loads((solved / "r.json").read_text())["front"]
    kinds = block["objectives"]

    front = read_front_result(solved / "r-front.csv")
    picture = front_picture(front)

    assert len(rows) >= 3 and picture.kinds == tuple(kinds)
    np.testing.assert_array_equal(
        picture.objectives, [[float(row[k]) for k in kinds] for row in rows]
    )
    assert "knee" in rows[picture.knee]["role"].split(";")
    for kind, end in zip(kinds, picture.ends, strict=True):
        assert f"end:{kind}" in rows[end]["role"].split(";")
    # the knee is the picked point: its trajectory rebuilt from its knots and the task in
    # result.json is, bit for bit, the one the solver wrote to r.csv
    knee = end_result(front, picture.knee)
    written = read_result(solved / "r.csv")
    for name in ("time", "q", "qd", "qdd", "jerk", "base_position", "base_quaternion"):
        np.testing.assert_array_equal(getattr(knee, name), getattr(written, name), name)
    # an end passes through its own knots (the front CSV's q<k>_<j>) at the knot times
    end = picture.ends[1]
    trajectory = end_result(front, end)
    at_knots = trajectory.q[np.flatnonzero(np.diff(trajectory.segment)) + 1]
    joints = written.joint_names
    expected = [[float(rows[end][f"q{k}_{j}"]) for j in joints] for k in (1, 2)]
    np.testing.assert_allclose(at_knots, expected, rtol=0, atol=1e-12)


Edit = Callable[[Path], None]


def _csv_edit(change: Callable[[list[list[str]]], None]) -> Edit:
    def edit(folder: Path) -> None:
        path = folder / "r-front.csv"
        with path.open() as file:
            table = list(csv.reader(file))
        change(table)
        with path.open("w", newline="") as file:
            csv.writer(file, lineterminator="\n").writerows(table)

    return edit


def _json_edit(change: Callable[[dict[str, Any]], None]) -> Edit:
    def edit(folder: Path) -> None:
        path = folder / "r.json"
        doc = json.loads(path.read_text())
        change(doc)
        path.write_text(json.dumps(doc, indent=2))

    return edit


def _drop_column(name: str) -> Edit:
    def change(table: list[list[str]]) -> None:
        i = table[0].index(name)
        for row in table:
            del row[i]

    return _csv_edit(change)


def _set_cell(row: int, name: str, value: str) -> Edit:
    def change(table: list[list[str]]) -> None:
        table[row][table[0].index(name)] = value

    return _csv_edit(change)


def _remove(name: str) -> Edit:
    return lambda folder: (folder / name).unlink()


BAD: dict[str, tuple[Edit, str, str]] = {
    # case: (edit, file the message names, field or text it names)
    "knot column gone": (_drop_column("q2_joint1"), "r-front.csv:1", "q2_joint1"),
    "objective column gone": (_drop_column("base-attitude"), "r-front.csv:1", "base-attitude"),
    "text in an objective": (
        _set_cell(2, "base-attitude", "high"),
        "r-front.csv:3",
        "base-attitude",
    ),
    "nan knot": (_set_cell(1, "v2_joint2", "nan"), "r-front.csv:2", "v2_joint2"),
    "points misnumbered": (_set_cell(2, "point", "7"), "r-front.csv:3", "point"),
    "a point dropped": (_csv_edit(lambda t: t.pop()), "r-front.csv", "point"),
    "ragged row": (_csv_edit(lambda t: t[1].pop()), "r-front.csv:2", "cells"),
    "knee not a point": (_json_edit(lambda d: d["front"].update(knee=999)), "r.json", "front.knee"),
    "no front block": (_json_edit(lambda d: d.pop("front")), "r.json", "front"),
    "units missing": (_json_edit(lambda d: d["front"].pop("units")), "r.json", "front.units"),
    "no result.json": (_remove("r.json"), "r-front.csv", "r.json"),
    "no picked CSV": (_remove("r.csv"), "r-front.csv", "r.csv"),
}


@pytest.mark.parametrize("case", list(BAD), ids=list(BAD))
def test_bad_front_files_are_exit_2_naming_the_file_and_field(
    solved: Path, tmp_path: Path, case: str
) -> None:
    edit, file, field = BAD[case]
    folder = tmp_path / "in"
    folder.mkdir()
    for name in ("r-front.csv", "r.csv", "r.json"):
        shutil.copy(solved / name, folder / name)
    edit(folder)
    out = tmp_path / "out"

    run = CliRunner().invoke(app, ["plot", str(folder / "r-front.csv"), "-o", str(out)])

    assert run.exit_code == 2, run.output
    assert "Traceback" not in run.output
    message = " ".join(run.stderr.split())
    assert f"{folder / file}" in message and field in message, message
    assert not out.exists() or not any(out.iterdir())


def test_a_front_csv_not_named_stem_front_is_exit_2(solved: Path, tmp_path: Path) -> None:
    renamed = tmp_path / "pareto.csv"
    shutil.copy(solved / "r-front.csv", renamed)

    run = CliRunner().invoke(app, ["plot", str(renamed), "-o", str(tmp_path / "out")])

    assert run.exit_code == 2
    assert str(renamed) in run.stderr and "-front.csv" in run.stderr
