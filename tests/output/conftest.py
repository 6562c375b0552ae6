"""A real solve result shared by the output and plot tests."""

from __future__ import annotations

import pytest

from jerkplan.output.writer import WrittenResult
from tests.support.plot_data import solved


@pytest.fixture(scope="session")
def solved_result(tmp_path_factory: pytest.TempPathFactory) -> WrittenResult:
    """``tests.support.plot_data.solved``, written once per test process (a short GA search,
    bound and polish). Read it, never change it: tests of several files share it."""
    return solved(tmp_path_factory.mktemp("solved"))
