"""The in-memory result holds the CSV's numbers: `as_written` against the CSV's own cells."""

from __future__ import annotations

import numpy as np

from jerkplan.output.columns import NUMBER_FORMAT, as_written


def test_as_written_is_the_cell_read_back_and_writes_the_same_cell() -> None:
    # 100,000 seeded values over the whole double range, and the special ones
    rng = np.random.default_rng(7)
    magnitudes = 10.0 ** rng.integers(-300, 300, 100_000)
    values = np.concatenate(
        [rng.standard_normal(100_000) * magnitudes, [np.nan, np.inf, -np.inf, 0.0, -0.0, 5e-324]]
    )
    rounded = as_written(values)
    cells = [NUMBER_FORMAT.format(v) for v in values]
    np.testing.assert_array_equal(rounded, np.array([float(c) for c in cells]))
    # rounding is idempotent: the in-memory result writes the CSV the report would
    assert [NUMBER_FORMAT.format(v) for v in rounded] == cells
    assert np.any(rounded != values)  # the case is not vacuous: 15 digits do round
