"""A bad goal in a problem file: exit 2, one message naming the file's field."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def _validate(tmp_path: Path, goal: str) -> subprocess.CompletedProcess[str]:
    """``jerkplan validate`` of configs/ur5-spacecraft.yaml with its goal line replaced."""
    text = (ROOT / "configs" / "ur5-spacecraft.yaml").read_text()
    lines = [
        f"  goal: {goal}" if line.startswith("  goal:") else line for line in text.splitlines()
    ]
    path = tmp_path / "bad.yaml"
    path.write_text("\n".join(lines) + "\n")
    return subprocess.run(
        [sys.executable, "-m", "jerkplan", "validate", str(path)],
        capture_output=True,
        text=True,
        check=False,
        timeout=120,
    )


@pytest.mark.parametrize(
    ("goal", "field", "expected"),
    [
        ("{end_effector: {position: [0.1, 0.2]}}", "task.goal.end_effector.position", "[x, y, z]"),
        (
            "{end_effector: {position: [0.1, 0.2, 0.3], orientation: {angle: 0.5}}}",
            "task.goal.end_effector.orientation",
            "planar arm",
        ),
        (
            "{end_effector: {position: [0.1, 0.2, 0.3], orientation: {rpy: [0, 0, 0], "
            "angle: 0.5}}}",
            "task.goal.end_effector.orientation",
            "exactly one",
        ),
        (
            "{q: [0, 0, 0, 0, 0, 0], end_effector: {position: [0.1, 0.2, 0.3]}}",
            "task.goal",
            "exactly one",
        ),
    ],
)
def test_a_bad_end_effector_goal_is_exit_2_naming_the_field(
    goal: str, field: str, expected: str, tmp_path: Path
) -> None:
    done = _validate(tmp_path, goal)
    message = done.stdout + done.stderr
    assert done.returncode == 2, message
    assert field in message and expected in message and "Traceback" not in message


def test_a_joint_goal_beyond_a_full_turn_hints_at_radians(tmp_path: Path) -> None:
    done = _validate(tmp_path, "{q: [90, -1.0, 1.4, -1.9, -1.5708, 0.6]}")
    message = done.stdout + done.stderr
    assert done.returncode == 2
    assert "task.goal.q[0]" in message and "radians" in message
    # within a turn (but outside the limits) there is no such hint
    done = _validate(tmp_path, "{q: [0.0, -1.0, 4.0, -1.9, -1.5708, 0.6]}")
    message = done.stdout + done.stderr
    assert done.returncode == 2 and "radians" not in message


def test_an_end_effector_goal_with_a_front_is_no_longer_refused(tmp_path: Path) -> None:
    text = (ROOT / "configs" / "ur5-reach.yaml").read_text()
    path = tmp_path / "front.yaml"
    front = text.replace("objective: segment-peak-sum", "objective: [peak, effort]")
    path.write_text(front.replace("  preset: default\n", ""))  # its target_gap: no front's
    done = subprocess.run(
        [sys.executable, "-m", "jerkplan", "validate", str(path)],
        capture_output=True,
        text=True,
        check=False,
        timeout=120,
    )
    message = done.stdout + done.stderr
    assert done.returncode == 0, message
    assert "effort" in message
