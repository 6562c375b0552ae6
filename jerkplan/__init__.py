"""jerkplan: global minimum-jerk trajectory planning for free-floating space manipulators.

The public API (`jerkplan.api`)::

    from jerkplan import load_problem, solve, evaluate, lower_bound
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from jerkplan.version import __version__

if TYPE_CHECKING:
    from jerkplan.api import Solution, evaluate, load_problem, lower_bound, solve

__all__ = ["Solution", "__version__", "evaluate", "load_problem", "lower_bound", "solve"]


def __getattr__(name: str) -> Any:
    """The API on first use: ``jerkplan --help`` need not import numpy, scipy and Pinocchio."""
    if name in __all__:
        import jerkplan.api

        return getattr(jerkplan.api, name)
    raise AttributeError(f"module 'jerkplan' has no attribute {name!r}")
