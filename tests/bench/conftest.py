"""The benchmarks' own operators (bench/operators.py) registered for every test here.

Registration is per process and another folder's test may forget the plug-ins
(``registry._reset_plugins``), so it is renewed before each test.
"""

from __future__ import annotations

import pytest

from bench import operators


@pytest.fixture(autouse=True)
def bench_operators() -> None:
    operators.register()
