"""write_plots: every figure a result allows is a PNG of its documented pixel size, written
atomically; the figures a result cannot feed are skipped with a reason."""

from __future__ import annotations

import dataclasses
import struct
from pathlib import Path

import numpy as np
import pytest
from matplotlib.figure import Figure

from jerkplan.output.plots import (
    FIGURES,
    FigureSpec,
    base,
    joints,
    pixel_size,
    search,
    task,
    write_plots,
)
from jerkplan.output.plots._common import save_png
from jerkplan.output.result_reader import ResultData, read_result
from jerkplan.output.writer import WrittenResult
from tests.support.plot_data import evaluated, kinematic_only

pytestmark = pytest.mark.slow  # draws every figure

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
KINEMATIC = {"joint_position", "joint_velocity", "joint_acceleration", "joint_jerk", "overview"}


def png_size(path: Path) -> tuple[int, int]:
    """(width, height) from the PNG's IHDR chunk, which the format puts first."""
    head = path.read_bytes()[:24]
    assert head[:8] == PNG_SIGNATURE, f"{path.name} is not a PNG"
    assert head[12:16] == b"IHDR"
    width, height = struct.unpack(">II", head[16:24])
    return int(width), int(height)


@pytest.fixture(scope="module")
def full_result(solved_result: WrittenResult) -> ResultData:
    return read_result(solved_result.csv_path)


def test_figures_have_stable_names_in_a_stable_order() -> None:
    assert [spec.name for spec in FIGURES] == [
        "joint_position",
        "joint_velocity",
        "joint_acceleration",
        "joint_jerk",
        "joint_torque",
        "base_reaction",
        "base_motion",
        "end_effector_path",
        "manipulability",
        "ga_convergence",
        "jerk_vs_baseline",
        "overview",
        "motion",
    ]


# One test per figure, so that pytest-xdist can draw them on both cores.
@pytest.mark.parametrize("spec", FIGURES, ids=[spec.name for spec in FIGURES])
def test_full_result_writes_the_figure_at_its_documented_pixel_size(
    full_result: ResultData, tmp_path: Path, spec: FigureSpec
) -> None:
    report = write_plots(full_result, tmp_path, only={spec.name})

    assert report.skipped == []
    assert report.written == [tmp_path / f"{full_result.csv_path.stem}-{spec.name}.png"]
    path = report.written[0]
    assert path.stat().st_size > 20_000, f"{path.name} looks blank"
    assert png_size(path) == pixel_size(spec)
    assert [p.name for p in tmp_path.iterdir()] == [path.name], "temporary file left"


def test_kinematic_result_without_json_draws_kinematics_and_says_why_it_skips(
    tmp_path: Path,
) -> None:
    result = read_result(kinematic_only(evaluated(tmp_path).csv_path))

    report = write_plots(result, tmp_path / "figures")

    stem = result.csv_path.stem
    assert {p.stem for p in report.written} == {f"{stem}-{name}" for name in KINEMATIC}
    skipped = dict(report.skipped)
    assert set(skipped) == {spec.name for spec in FIGURES} - KINEMATIC
    assert "tau_<j>" in skipped["joint_torque"]
    assert "base_force" in skipped["base_reaction"]
    assert "ee_p*" in skipped["end_effector_path"]
    assert "manipulability" in skipped["manipulability"]
    assert "baseline_jerk_<j>" in skipped["jerk_vs_baseline"]
    assert "result.json" in skipped["ga_convergence"]
    overview = next(p for p in report.written if p.stem == f"{stem}-overview")
    assert png_size(overview) == pixel_size(next(s for s in FIGURES if s.name == "overview"))


def test_all_nan_columns_count_as_absent_and_say_so(tmp_path: Path) -> None:
    csv_path = evaluated(tmp_path).csv_path
    lines = csv_path.read_text().splitlines()
    tau = [i for i, name in enumerate(lines[0].split(",")) if name.startswith("tau_")]
    rows = [row.split(",") for row in lines[1:]]
    for row in rows:
        for i in tau:
            row[i] = "nan"
    csv_path.write_text("\n".join([lines[0], *(",".join(row) for row in rows)]) + "\n")

    result = read_result(csv_path)

    assert result.tau is None and result.blank == {"tau_<j>"}
    reason = joints.missing_columns(joints.TORQUE, result)
    assert reason is not None and "all NaN" in reason


def test_planar_base_yaw_from_quaternions_matches_the_attitude_column(
    full_result: ResultData,
) -> None:
    # the planar arm turns its free-floating base about z only: base_attitude = |yaw|
    assert full_result.base_attitude is not None and full_result.base_quaternion is not None
    attitude = base.attitude_change(full_result)

    assert attitude is not None and attitude[0] == "base yaw change [rad]"
    np.testing.assert_allclose(np.abs(attitude[1]), full_result.base_attitude, atol=1e-9)
    qz, qw = full_result.base_quaternion[-1, 2:]
    assert np.sign(attitude[1][-1]) == np.sign(qz * qw)  # the sign of the turn is kept


def test_evaluate_result_without_history_skips_convergence(tmp_path: Path) -> None:
    result = read_result(evaluated(tmp_path).csv_path)
    assert result.document is not None and result.document.ga is None

    reason = search.missing_history(result)

    assert reason is not None and "no GA history" in reason


def test_spatial_path_is_drawn_as_projections_and_a_3d_view(
    full_result: ResultData, tmp_path: Path
) -> None:
    assert full_result.ee_position is not None
    ee = full_result.ee_position.copy()
    ee[:, 2] = 0.3 * np.sin(full_result.time)
    spatial = dataclasses.replace(full_result, ee_position=ee)
    assert not task.is_planar(spatial)

    fig = task.path_figure(spatial)
    save_png(fig, tmp_path / "path.png")

    assert len(fig.axes) == 4 and fig.axes[3].name == "3d"
    assert png_size(tmp_path / "path.png") == (1200, 900)


def test_failed_write_leaves_neither_a_partial_nor_a_temporary_file(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    target = tmp_path / "joint_position.png"
    target.write_bytes(b"previous figure")

    def broken_savefig(self: Figure, fh: object, **kwargs: object) -> None:
        assert hasattr(fh, "write")
        fh.write(b"half a png")
        raise OSError("disk full")

    monkeypatch.setattr(Figure, "savefig", broken_savefig)
    with pytest.raises(OSError, match="disk full"):
        save_png(Figure(), target)

    assert target.read_bytes() == b"previous figure"
    assert [p.name for p in tmp_path.iterdir()] == ["joint_position.png"]
