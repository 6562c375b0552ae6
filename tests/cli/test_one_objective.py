"""A problem with one objective runs the one-objective solve, whatever the kind or preset.

Issue 24: ``--set objective=base-attitude`` on a trade-off file (preset ``front``) ran the
front engine, wrote a ``-front.csv`` and reported ``segment-peak-sum`` in result.json.
"""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest

from jerkplan.cli.app import run

ROOT = Path(__file__).resolve().parents[2]
TRADEOFF = ROOT / "configs" / "planar2dof-tradeoff.yaml"

pytestmark = pytest.mark.slow  # two short GA runs


def _columns(path: Path) -> dict[str, np.ndarray]:
    with path.open() as stream:
        rows = list(csv.DictReader(stream))
    return {key: np.array([float(row[key]) for row in rows]) for key in rows[0]}


def _solve(tmp_path: Path, objective: str) -> tuple[Path, dict[str, object]]:
    out = tmp_path / "one.csv"
    code = run(
        [
            "solve", str(TRADEOFF), "--set", f"objective={objective}", "--generations", "3",
            "--population", "12", "--no-polish", "-q", "-o", str(out),
        ]
    )  # fmt: skip
    assert code in (0, 3)  # a 3-generation search may end infeasible; the files are written
    return out, json.loads(out.with_suffix(".json").read_text())


def test_one_attitude_objective_is_minimised_and_reported(tmp_path: Path) -> None:
    out, summary = _solve(tmp_path, "base-attitude")
    assert not (tmp_path / "one-front.csv").exists() and "front" not in summary
    assert summary["ga"]["preset"] == "front"  # the file's preset, its operators on one column
    assert summary["objective"]["kind"] == "base-attitude"
    assert summary["lower_bound"] is None  # the LP bounds jerk, not the attitude
    # independent: the rotation angle of the base from its start, from the CSV's quaternions
    columns = _columns(out)
    quaternion = np.stack([columns[f"base_q{axis}"] for axis in "xyzw"], axis=1)
    cosine = np.clip(np.abs(quaternion @ quaternion[0]), 0.0, 1.0)
    sampled = float(np.max(2.0 * np.arccos(cosine)))
    value = summary["objective"]["value"]
    assert isinstance(value, float)
    # the reported value is the located peak: at least every sample's, and at 50 samples a
    # segment the samples come within 1e-3 rad of it (the attitude moves about 1 rad)
    assert sampled - 1e-9 <= value <= sampled + 1e-3


def test_a_list_of_one_jerk_kind_is_that_objective(tmp_path: Path) -> None:
    out, summary = _solve(tmp_path, "[peak]")
    assert not (tmp_path / "one-front.csv").exists() and "front" not in summary
    assert summary["objective"]["kind"] == "peak"
    jerk = np.stack([c for k, c in _columns(out).items() if k.startswith("jerk_")], axis=1)
    # the peak |jerk| is at a sample or between two on a quadratic: at least the samples'
    value = summary["objective"]["value"]
    assert isinstance(value, float)
    assert float(np.abs(jerk).max()) - 1e-9 <= value <= 1.05 * float(np.abs(jerk).max())
