"""Free durations (``task.durations`` as a mapping) with end-effector targets and vias.

An end-effector goal takes a free total, split evenly or by given fractions: the outer
search over the total keeps the final positions among the inner problem's decisions, and
uniform time scaling keeps a path's end pose (docs/method.md, section 8.5). A free split is
refused with one: the split search scores a split by the kinematic programme, which relaxes
the target. Via-points keep fixed durations for now: a via pins its knot's time, which the
outer search (every duration the total times a fraction) cannot hold.
"""

from __future__ import annotations

from jerkplan.problem.free_durations import FreeDurations
from jerkplan.problem.yaml_source import FieldPath


def target_durations_trouble(
    free: FreeDurations | None, goal_pose: bool, vias: bool
) -> tuple[FieldPath, str] | None:
    """Where and why free durations ``free`` do not go with an end-effector goal
    (``goal_pose``) or via-points (``vias``), or None."""
    if free is None:
        return None
    if vias:
        return ("task", "durations"), (
            "expected fixed durations with via-points (a via pins its knot's time, which an "
            "outer search over the total, every segment scaled with it, cannot hold)"
        )
    if goal_pose and free.split == "free":
        return ("task", "durations", "split"), (
            "expected split even or a list of fractions with an end-effector goal (a free "
            "split is scored by the kinematic programme, which relaxes the target)"
        )
    return None
