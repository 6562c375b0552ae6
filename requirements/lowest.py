"""Print jerkplan's runtime dependencies pinned at their declared lower bounds.

`make lock` resolves this (with the test tools at their newest compatible versions) into
requirements/oldest.txt, which `make test-oldest` installs: every ``name>=X`` of
pyproject.toml's ``[project] dependencies`` becomes ``name==X``, so the lower bounds users
are promised are the versions that are tested.
"""

from __future__ import annotations

import re
import sys
import tomllib
from pathlib import Path

PYPROJECT = Path(__file__).resolve().parents[1] / "pyproject.toml"


def lowest_pins(pyproject: Path) -> list[str]:
    """``name==X`` for every runtime dependency ``name>=X``; others exit 2 naming the entry."""
    dependencies = tomllib.loads(pyproject.read_text())["project"]["dependencies"]
    pins = []
    for entry in dependencies:
        match = re.fullmatch(r"([A-Za-z0-9_.\-]+)\s*>=\s*([0-9][0-9A-Za-z.]*)", entry)
        if match is None:
            sys.exit(f"{pyproject}: dependency {entry!r}: expected 'name>=version'")
        pins.append(f"{match[1]}=={match[2]}")
    return pins


if __name__ == "__main__":
    print("\n".join(lowest_pins(PYPROJECT)))
