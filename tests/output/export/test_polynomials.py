"""The exported polynomials against the CSV the solver wrote, and the quintic re-interpolation."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
from numpy.polynomial import polynomial as npp

from jerkplan.api import export_result
from jerkplan.output.export.reinterpolation import quintic_hermite
from jerkplan.output.result_reader import read_result


def test_coefficients_rebuild_the_csv_to_1e_12(bound_result: Path) -> None:
    written = export_result(bound_result, "coefficients")
    document = json.loads(written.path.read_text())
    knots = np.array(document["knot_times"])
    c = np.array(document["coefficients"])  # (S, n, 6)
    data = read_result(bound_result)
    segment = data.segment.astype(int)
    tau = data.time - knots[segment]
    for order, column in enumerate([data.q, data.qd, data.qdd, data.jerk]):
        # numpy's own polynomial evaluation, per sample and joint
        rebuilt = np.array(
            [
                [
                    npp.polyval(tau[i], npp.polyder(c[segment[i], j], order))
                    for j in range(c.shape[1])
                ]
                for i in range(tau.shape[0])
            ]
        )
        # the CSV holds 15 significant digits: 1e-12 of the column's scale leaves 1000x room
        scale = max(float(np.abs(column).max()), 1e-300)
        assert np.abs(rebuilt - column).max() <= 1e-12 * scale, order


def test_the_quintic_through_both_ends_reproduces_any_quintic() -> None:
    rng = np.random.default_rng(7)
    for _ in range(50):
        coefficients = rng.normal(size=(1, 3, 6))
        # h >= 0.1: the coefficients divide by h^5, so a shorter interval loses digits to
        # cancellation (its values on [0, h] stay accurate; the coefficients do not)
        h = np.array([rng.uniform(0.1, 2.0)])
        ends = []
        for t in (0.0, h[0]):
            ends.append(
                np.stack(
                    [[npp.polyval(t, npp.polyder(c, k)) for k in range(3)] for c in coefficients[0]]
                )[None]
            )
        got = quintic_hermite(ends[0], ends[1], h)
        np.testing.assert_allclose(got, coefficients, rtol=1e-8, atol=1e-8)
