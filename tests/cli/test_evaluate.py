"""``jerkplan evaluate`` end to end on the paper's published knots."""

from __future__ import annotations

import csv
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from tests.support.spline_reference import reference_coefficients, reference_evaluate

pytestmark = pytest.mark.slow  # each test runs jerkplan as a subprocess

ROOT = Path(__file__).resolve().parents[2]
CONFIG = ROOT / "configs" / "planar2dof.yaml"
KNOTS = ROOT / "configs" / "paper-knots.yaml"
JOINTS = ("joint1", "joint2")
PAPER_Q = np.array([[-0.8779, 0.0302], [0.2613, 1.8693]])
PAPER_V = np.array([[-1.2203, 0.0557], [3.8885, 2.0571]])
DURATIONS = np.array([2.0, 2.0, 2.0])


def _evaluate(knots: Path, out: Path) -> subprocess.CompletedProcess[str]:
    """Run the real ``jerkplan evaluate`` on the paper's task."""
    command = ["evaluate", str(CONFIG), "--knots", str(knots), "-o", str(out)]
    return subprocess.run(
        [sys.executable, "-m", "jerkplan", *command], capture_output=True, text=True, check=False
    )


@pytest.fixture(scope="module")
def evaluated(
    tmp_path_factory: pytest.TempPathFactory,
) -> tuple[Path, subprocess.CompletedProcess[str]]:
    out = tmp_path_factory.mktemp("evaluate") / "paper.csv"
    process = _evaluate(KNOTS, out)
    return out, process


def _paper_reference() -> list[np.ndarray]:
    """The paper's task with its published knots, by the independent per-segment solve."""
    pi = np.pi
    return reference_coefficients(
        np.array([pi / 18, pi / 25]),
        np.zeros(2),
        np.zeros(2),
        np.array([4 * pi / 3, 6 * pi / 5]),
        np.zeros(2),
        np.zeros(2),
        PAPER_Q,
        PAPER_V,
        DURATIONS,
    )


def _read_csv(path: Path) -> tuple[list[str], np.ndarray]:
    with path.open() as stream:
        rows = list(csv.reader(stream))
    return rows[0], np.array(rows[1:], dtype=np.float64)


def test_paper_knots_are_infeasible_and_both_files_are_written(
    evaluated: tuple[Path, subprocess.CompletedProcess[str]],
) -> None:
    out, process = evaluated
    assert process.returncode == 3, process.stderr  # infeasible: files written, marked so
    assert out.exists() and out.with_suffix(".json").exists()
    assert "Traceback" not in process.stderr


def test_csv_has_the_documented_columns(
    evaluated: tuple[Path, subprocess.CompletedProcess[str]],
) -> None:
    header, table = _read_csv(evaluated[0])
    documented = ["time", "segment"]
    for prefix in ("q", "qd", "qdd", "jerk", "tau"):
        documented += [f"{prefix}_{j}" for j in JOINTS]
    documented += [
        "base_px",
        "base_py",
        "base_pz",
        "base_qx",
        "base_qy",
        "base_qz",
        "base_qw",
        "base_force",
        "base_moment",
        "ee_px",
        "ee_py",
        "ee_pz",
        "manipulability",
    ]
    assert set(documented) <= set(header)
    assert header[:2] == ["time", "segment"]
    assert table.shape == (3 * 50, len(header))
    segment = table[:, header.index("segment")]
    time = table[:, header.index("time")]
    # knot times are sample rows twice, once per segment
    for knot_time in (2.0, 4.0):
        rows = np.flatnonzero(np.isclose(time, knot_time, atol=1e-12))
        assert len(rows) == 2 and segment[rows[0]] + 1 == segment[rows[1]]


def test_kinematic_columns_match_an_independent_spline_to_1e_9(
    evaluated: tuple[Path, subprocess.CompletedProcess[str]],
) -> None:
    header, table = _read_csv(evaluated[0])
    reference = _paper_reference()
    time = table[:, header.index("time")]
    segment = table[:, header.index("segment")].astype(np.int64)
    for order, prefix in enumerate(("q", "qd", "qdd", "jerk")):
        expected = reference_evaluate(reference, DURATIONS, time, segment, order)
        got = table[:, [header.index(f"{prefix}_{j}") for j in JOINTS]]
        np.testing.assert_allclose(got, expected, rtol=0, atol=1e-9 * (1 + np.abs(expected).max()))


def test_json_has_the_documented_keys_and_objective(
    evaluated: tuple[Path, subprocess.CompletedProcess[str]],
) -> None:
    summary = json.loads(evaluated[0].with_suffix(".json").read_text())
    for key in (
        "status",
        "objective",
        "knots",
        "limits",
        "baseline",
        "lower_bound",
        "ga",
        "config",
        "versions",
        "wall_time_s",
    ):
        assert key in summary
    assert summary["status"] == "infeasible"
    assert summary["objective"]["kind"] == "segment-peak-sum"
    np.testing.assert_allclose(summary["knots"]["q"], PAPER_Q, rtol=0, atol=0)
    np.testing.assert_allclose(summary["knots"]["v"], PAPER_V, rtol=0, atol=0)
    # eq. 25 from the independent spline: sum over segments of the peak |jerk|, exact because
    # jerk is at most quadratic per segment (ends and the vertex).
    reference = _paper_reference()
    total = 0.0
    for c in reference:
        peaks = []
        for row in c:
            jerk = np.polynomial.polynomial.Polynomial(row).deriv(3)
            candidates = [0.0, 2.0, *[r.real for r in jerk.deriv().roots() if 0 < r.real < 2]]
            peaks.append(max(abs(jerk(t)) for t in candidates))
        total += max(peaks)
    assert summary["objective"]["value"] == pytest.approx(total, rel=1e-9)
    assert summary["limits"]["v"]["violated"] is True
    assert summary["limits"]["q"]["violated"] is False
    assert summary["config"]["limits"]["v"]["upper"] == [1.2, 1.2]


def test_evaluate_accepts_a_previous_result_json(
    evaluated: tuple[Path, subprocess.CompletedProcess[str]], tmp_path: Path
) -> None:
    again = tmp_path / "again.csv"
    process = _evaluate(evaluated[0].with_suffix(".json"), again)
    assert process.returncode == 3, process.stderr
    assert again.read_text() == evaluated[0].read_text()


def test_results_are_ordinary_files_not_private_temporaries(
    evaluated: tuple[Path, subprocess.CompletedProcess[str]],
) -> None:
    # written through a temporary (mkstemp makes 0o600), but a result follows the umask
    import os

    umask = os.umask(0)
    os.umask(umask)
    for path in (evaluated[0], evaluated[0].with_suffix(".json")):
        assert path.stat().st_mode & 0o777 == 0o666 & ~umask
    assert not list(evaluated[0].parent.glob(".*.tmp"))


def test_evaluate_plots_from_memory_the_figures_plot_draws_from_the_files(
    tmp_path: Path,
) -> None:
    run = tmp_path / "run"
    command = ["evaluate", str(CONFIG), "--knots", str(KNOTS), "-o", str(run / "p.csv"), "--plots"]
    evaluated = subprocess.run(
        [sys.executable, "-m", "jerkplan", *command], capture_output=True, text=True, check=False
    )
    assert evaluated.returncode == 3, evaluated.stderr
    plotted = subprocess.run(
        [sys.executable, "-m", "jerkplan", "plot", str(run / "p.csv"), "-o", str(tmp_path / "p")],
        capture_output=True,
        text=True,
        check=False,
    )
    assert plotted.returncode == 0, plotted.stderr

    from_memory = sorted(run.glob("*.png"))
    assert [p.stem for p in from_memory] == sorted(p.stem for p in (tmp_path / "p").glob("*.png"))
    assert "ga_convergence" not in {p.stem for p in from_memory}  # evaluate: no GA history
    for png in from_memory:
        assert png.read_bytes() == (tmp_path / "p" / png.name).read_bytes(), png.name


def test_schema_command_prints_json_schemas() -> None:
    for name in ("problem", "result"):
        process = subprocess.run(
            [sys.executable, "-m", "jerkplan", "schema", name],
            capture_output=True,
            text=True,
            check=False,
        )
        assert process.returncode == 0, process.stderr
        schema = json.loads(process.stdout)
        assert schema["$schema"] == "https://json-schema.org/draft/2020-12/schema"
        assert schema["type"] == "object" and "properties" in schema
