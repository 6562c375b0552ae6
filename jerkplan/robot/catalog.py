"""The robots a problem file can name: bundled URDFs and example-robot-data examples."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Literal

from jerkplan.errors import InputError
from jerkplan.robot.examples import EXAMPLES, INSTEAD, LOCKED, example_urdf
from jerkplan.robot.loading import load_urdf

Source = Literal["bundled", "example-robot-data"]


@dataclass(frozen=True)
class RobotEntry:
    """One robot of ``jerkplan robots``.

    Attributes:
        name: what to write in a problem file (``urdf:`` path stem or ``example:`` name).
        source: where it comes from.
        path: its URDF file.
        n_joints: number of plannable joints, None if it does not load.
        problem: why it does not load, else None.
    """

    name: str
    source: Source
    path: Path
    n_joints: int | None
    problem: str | None = None


def bundled_folder() -> Path:
    """The repository's ``robots/`` folder, found relative to this package."""
    return Path(__file__).resolve().parents[2] / "robots"


def _entry(name: str, source: Source, path: Path) -> RobotEntry:
    try:
        locked = LOCKED.get(name) if source == "example-robot-data" else None
        robot = load_urdf(path, base="fixed", locked=locked)
    except InputError as exc:
        instead = INSTEAD.get(name) if source == "example-robot-data" else None
        hint = f"; use example {instead!r}" if instead else ""
        return RobotEntry(name, source, path, None, exc.message + hint)
    return RobotEntry(name, source, path, robot.n_joints)


def list_robots() -> list[RobotEntry]:
    """Bundled URDFs (sorted by name), then the example-robot-data names (sorted)."""
    folder = bundled_folder()
    bundled = sorted(folder.glob("*.urdf")) if folder.is_dir() else []
    entries = [_entry(p.stem, "bundled", p) for p in bundled]
    for name in sorted(EXAMPLES):
        path = example_urdf(name)
        if path is not None:
            entries.append(_entry(name, "example-robot-data", path))
    return entries
