"""Fixtures shared by the test folders (a folder's own conftest.py holds what only it shares).

Helpers that are not fixtures are in :mod:`tests.support`.
"""

from __future__ import annotations

import pytest
from typer.testing import CliRunner


@pytest.fixture
def runner(monkeypatch: pytest.MonkeyPatch) -> CliRunner:
    """typer's CliRunner for ``jerkplan.cli.app:app``, with no ``COLUMNS`` from the caller's
    terminal: what a command prints does not depend on the width of the shell running pytest."""
    monkeypatch.delenv("COLUMNS", raising=False)
    return CliRunner()
