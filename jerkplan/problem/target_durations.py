"""Free durations (``task.durations`` as a mapping) with end-effector targets and vias.

An end-effector goal takes a free total, split evenly or by given fractions: the outer
search over the total keeps the final positions among the inner problem's decisions, and
uniform time scaling keeps a path's end pose (docs/method.md, section 8.5). Vias take a free
total too: each pins its knot's time (resolved at the nominal durations, the largest total
split as given), the segments after the last via sharing what is left
(`jerkplan.planning.pinned_durations`). A free split is refused with either (it is scored by
the kinematic programme, which relaxes a target and scales every segment), and so is a
jerk-time front with vias (its points are time-scaled from one another).
"""

from __future__ import annotations

from jerkplan.problem.free_durations import FreeDurations
from jerkplan.problem.yaml_source import FieldPath


def target_durations_trouble(
    free: FreeDurations | None, goal_pose: bool, vias: bool, time_front: bool
) -> tuple[FieldPath, str] | None:
    """Where and why free durations ``free`` do not go with an end-effector goal
    (``goal_pose``) or via-points (``vias``) in a jerk-time front (``time_front``) or
    alone, or None."""
    if free is None:
        return None
    if vias and free.split == "free":
        return ("task", "durations", "split"), (
            "expected split even or a list of fractions with via-points (a via pins its "
            "knot's time, which a searched split would move)"
        )
    if vias and time_front:
        return ("objective",), (
            "expected objective time alone with via-points and free durations (the points "
            "of a jerk-time front are time-scaled from one another; a via's time does not "
            "scale)"
        )
    if goal_pose and free.split == "free":
        return ("task", "durations", "split"), (
            "expected split even or a list of fractions with an end-effector goal (a free "
            "split is scored by the kinematic programme, which relaxes the target)"
        )
    return None
