"""`jerkplan export`: the files it writes, the same bytes twice, and bad input refused."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest
from scipy.io import loadmat
from typer.testing import CliRunner

from jerkplan.cli.app import app
from jerkplan.output.export import FORMATS, default_path
from jerkplan.output.export.polynomials import Polynomials
from jerkplan.output.result_reader import read_document, read_result


@pytest.mark.parametrize("format", FORMATS)
def test_every_format_is_written_beside_the_result_and_twice_the_same(
    bound_result: Path, format: str, tmp_path: Path
) -> None:
    csv = tmp_path / "r.csv"
    shutil.copy(bound_result, csv)
    shutil.copy(bound_result.with_suffix(".json"), csv.with_suffix(".json"))
    first = CliRunner().invoke(app, ["export", str(csv), "--format", format])
    assert first.exit_code == 0, first.output
    path = default_path(csv, format)
    assert path.name.startswith("r-") and path.is_file()
    written = path.read_bytes()
    again = CliRunner().invoke(app, ["export", str(csv), "-f", format, "-o", str(tmp_path / "b")])
    assert again.exit_code == 0, again.output
    assert (tmp_path / "b").read_bytes() == written  # no date, no path: one result, one file
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(["r.csv", "r.json", path.name, "b"])


def test_the_mat_file_holds_the_samples_and_the_polynomials(
    bound_result: Path, tmp_path: Path
) -> None:
    out = tmp_path / "t.mat"
    assert (
        CliRunner()
        .invoke(app, ["export", str(bound_result), "-f", "mat", "-o", str(out)])
        .exit_code
        == 0
    )
    mat = loadmat(out)
    data = read_result(bound_result)
    polynomials = Polynomials.of(read_document(bound_result.with_suffix(".json")))
    np.testing.assert_array_equal(mat["time"][:, 0], data.time)
    for key in ("q", "qd", "qdd", "jerk"):
        np.testing.assert_array_equal(mat[key], getattr(data, key))
    np.testing.assert_array_equal(mat["coefficients"], polynomials.coefficients)
    np.testing.assert_array_equal(mat["knot_times"][:, 0], polynomials.knot_times)
    assert [str(n[0]) for n in mat["joint_names"][:, 0]] == list(data.joint_names)


def test_json_says_what_was_written_and_the_safe_rate(bound_result: Path, tmp_path: Path) -> None:
    out = tmp_path / "t.yaml"
    result = CliRunner().invoke(
        app, ["export", str(bound_result), "-f", "ros2", "--rate", "7", "-o", str(out), "--json"]
    )
    assert result.exit_code == 0, result.output
    document = json.loads(result.stdout)
    assert document["file"] == str(out) and document["rate_hz"] == 7.0
    assert document["points"] == out.read_text().count("time_from_start")
    assert document["reinterpolation"]["kept"] is True


@pytest.mark.parametrize(
    ("args", "field"),
    [
        (["-f", "urdf"], "--format"),
        (["-f", "ros2", "--rate", "0"], "--rate"),
        (["-f", "ros2", "--rate", "nan"], "--rate"),
        (["-f", "ros2", "--rate", "10000"], "--rate"),  # 10 s at 10 kHz is 1e5 points: fine
    ],
)
def test_bad_options_exit_2_naming_the_option_and_write_nothing(
    bound_result: Path, args: list[str], field: str, tmp_path: Path
) -> None:
    out = tmp_path / "out"
    result = CliRunner().invoke(app, ["export", str(bound_result), *args, "-o", str(out)])
    if args[-1] == "10000":
        assert result.exit_code == 0, result.output
        return
    assert result.exit_code == 2, result.output
    assert field in result.stderr and "Traceback" not in result.output
    assert not out.exists()


def test_a_result_without_its_json_or_a_bad_csv_exits_2(bound_result: Path, tmp_path: Path) -> None:
    lonely = tmp_path / "lonely.csv"
    shutil.copy(bound_result, lonely)
    result = CliRunner().invoke(app, ["export", str(lonely), "-f", "coefficients"])
    assert result.exit_code == 2 and "lonely.json" in result.stderr
    broken = tmp_path / "broken.csv"
    broken.write_text("time,segment\n0,0\n")
    result = CliRunner().invoke(app, ["export", str(broken), "-f", "ros2"])
    assert result.exit_code == 2 and "broken.csv" in result.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["broken.csv", "lonely.csv"]


def test_evaluate_exports_what_it_wrote_as_export_does(tmp_path: Path) -> None:
    from tests.support.problem_files import ROOT

    out = tmp_path / "e.csv"
    args = ["evaluate", str(ROOT / "configs" / "planar2dof.yaml"), "--knots",
            str(ROOT / "configs" / "paper-knots.yaml"), "-o", str(out), "--quiet"]  # fmt: skip
    run = CliRunner().invoke(app, [*args, "--export", "ros2", "--export", "mat", "--rate", "20"])
    assert run.exit_code == 3, run.output  # the paper's knots break limits: still exported
    assert "the plan itself breaks a limit" in run.stderr
    again = tmp_path / "again.yaml"
    export = ["export", str(out), "-f", "ros2", "--rate", "20", "-o", str(again)]
    assert CliRunner().invoke(app, export).exit_code == 0
    assert (tmp_path / "e-ros2.yaml").read_bytes() == again.read_bytes()
    assert (tmp_path / "e-trajectory.mat").is_file()
    refused = CliRunner().invoke(
        app, [*args[:-3], "-o", str(tmp_path / "x.csv"), "--export", "pdf"]
    )
    assert refused.exit_code == 2 and "--export" in refused.stderr
    assert not (tmp_path / "x.csv").exists()


def test_the_result_itself_is_never_the_output(bound_result: Path, tmp_path: Path) -> None:
    csv = tmp_path / "r.csv"
    shutil.copy(bound_result, csv)
    shutil.copy(bound_result.with_suffix(".json"), csv.with_suffix(".json"))
    before = (csv.read_bytes(), csv.with_suffix(".json").read_bytes())
    for target in (csv, csv.with_suffix(".json")):
        run = CliRunner().invoke(app, ["export", str(csv), "-f", "ros2", "-o", str(target)])
        assert run.exit_code == 2 and "-o" in run.stderr, run.output
    assert (csv.read_bytes(), csv.with_suffix(".json").read_bytes()) == before
