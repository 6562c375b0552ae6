"""An end-effector goal's exported polynomials end at the solved final positions."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from jerkplan import api
from jerkplan.output.export.polynomials import Polynomials
from jerkplan.trajectory.baseline import baseline_knots

ROOT = Path(__file__).resolve().parents[2]


def test_polynomials_of_a_reach_result_follow_its_final_positions(tmp_path: Path) -> None:
    problem = api.load_problem(ROOT / "configs" / "planar2dof-reach.yaml")
    x = baseline_knots(problem.spline)
    x[-2:] += [0.3, -0.2]  # final positions other than the IK's (config's goal.q) answer
    written = api.evaluate(problem, x).write(tmp_path / "r.csv")
    result = api.read_result(written.csv_path)
    assert result.document is not None
    polynomials = Polynomials.of(result.document)
    # against the written samples, the last row included: 1e-12 rad is rounding of the
    # CSV's 17 digits and of Horner's sums
    q = polynomials.evaluate(result.time, 0, result.segment)
    np.testing.assert_allclose(q, result.q, rtol=0, atol=1e-12)
    np.testing.assert_allclose(q[-1], x[-2:], rtol=0, atol=1e-12)
