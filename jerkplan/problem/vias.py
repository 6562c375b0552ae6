"""``task.via``: waypoints at inter-knot times, resolved against the problem's knots.

A joint via fixes its inter-knot's positions (`Problem.knot_q`: the search box is closed
there); a Cartesian via is an end-effector target at its inter-knot, a constraint with its
tolerance (`Problem.via_poses`, `Limits.via_position`). A via's time must be an inter-knot
time: anything else is bad input naming the nearest knots.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from jerkplan.errors import InputError
from jerkplan.problem.model import FloatArray, JointBounds
from jerkplan.problem.schema import EndEffectorBlock, ViaBlock
from jerkplan.problem.values import PerJointValue
from jerkplan.problem.yaml_source import FieldPath
from jerkplan.robot.end_pose import PoseTarget

KNOT_TIME_TOLERANCE = 1e-9
"""s per s of the total duration: how close a via's time must be to an inter-knot's."""


class _Resolves(Protocol):
    """What the loader's resolver offers the vias (`jerkplan.problem.loader`)."""

    def error(self, path: FieldPath, message: str) -> InputError: ...

    def per_joint(self, value: PerJointValue, path: FieldPath) -> FloatArray: ...

    def target(self, block: EndEffectorBlock, path: FieldPath = ...) -> PoseTarget: ...


@dataclass(frozen=True)
class Vias:
    """Resolved vias.

    Attributes:
        knot_q: shape (m, n), rad, the positions joint vias fix (NaN where free), or None.
        poses: per Cartesian via, its inter-knot (1..m) and target, in the file's order.
    """

    knot_q: FloatArray | None
    poses: tuple[tuple[int, PoseTarget], ...]

    @property
    def position_tolerances(self) -> tuple[float, ...]:
        """m, per Cartesian via."""
        return tuple(target.position_tolerance for _, target in self.poses)

    @property
    def orientation_tolerances(self) -> tuple[float, ...]:
        """rad, per Cartesian via (inf for one without an orientation)."""
        return tuple(
            target.orientation_tolerance if target.rotation is not None else float("inf")
            for _, target in self.poses
        )


def knot_of(resolver: _Resolves, time: float, knot_times: FloatArray, path: FieldPath) -> int:
    """The inter-knot (1..m) at ``time`` (s) of ``knot_times`` (m+2,), or bad input naming
    the nearest knots."""
    inner = knot_times[1:-1]
    close = np.abs(inner - time) <= KNOT_TIME_TOLERANCE * max(1.0, float(knot_times[-1]))
    if close.any():
        return int(np.argmax(close)) + 1
    names = [f"knot {k} at {t:g} s" for k, t in enumerate(inner, start=1)]
    below = [name for t, name in zip(inner, names, strict=True) if t < time]
    above = [name for t, name in zip(inner, names, strict=True) if t > time]
    nearest = [*below[-1:], *above[:1]]
    raise resolver.error(
        path,
        f"a via is at an inter-knot time; {time:g} s is none (the nearest: "
        f"{' and '.join(nearest)}; the inter-knots are at the segment ends of task.durations)",
    )


def resolve_vias(
    resolver: _Resolves,
    blocks: Sequence[ViaBlock],
    knot_times: FloatArray,
    q_limits: JointBounds,
    joint_names: tuple[str, ...],
) -> Vias:
    """The vias of ``task.via`` for a spline with ``knot_times`` (m+2,), joint vias held to
    the position limits ``q_limits``."""
    m, n = knot_times.size - 2, len(joint_names)
    knot_q: FloatArray | None = None
    poses: list[tuple[int, PoseTarget]] = []
    seen: dict[int, int] = {}
    for i, block in enumerate(blocks):
        path: FieldPath = ("task", "via", i)
        knot = knot_of(resolver, float(block.time), knot_times, (*path, "time"))
        if block.q is not None:
            if knot in seen:
                raise resolver.error(
                    (*path, "time"), f"task.via[{seen[knot]}] already fixes knot {knot}'s q"
                )
            seen[knot] = i
            q = resolver.per_joint(block.q, (*path, "q"))
            for j in range(n):
                if not q_limits.lower[j] <= q[j] <= q_limits.upper[j]:
                    raise resolver.error(
                        (*path, "q"),
                        f"position {q[j]:g} rad of joint {joint_names[j]} is outside limits.q "
                        f"[{q_limits.lower[j]:g}, {q_limits.upper[j]:g}]",
                    )
            knot_q = np.full((m, n), np.nan) if knot_q is None else knot_q
            knot_q[knot - 1] = q
        else:
            assert block.end_effector is not None  # the schema asks for one of the two
            poses.append((knot, resolver.target(block.end_effector, (*path, "end_effector"))))
    return Vias(knot_q=knot_q, poses=tuple(poses))
