"""jerkplan: global minimum-jerk trajectory planning for free-floating space manipulators."""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("jerkplan")
except PackageNotFoundError:  # pragma: no cover - running from a source tree
    __version__ = "0.0.0"

__all__ = ["__version__"]
