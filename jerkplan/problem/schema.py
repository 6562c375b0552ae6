"""The problem file's schema, as written by a person: strict, every key known.

This layer checks types and ranges that need no robot. `jerkplan.problem.loader` then
resolves it against the robot (joint counts, defaults from the URDF) into a `Problem`.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator
from pydantic_core import PydanticCustomError

from jerkplan.ga.settings import GASettings
from jerkplan.problem.clearance_schema import ClearanceField, ZoneBlock
from jerkplan.problem.free_durations import TIME_OBJECTIVE, DurationsField
from jerkplan.problem.values import (
    MIN_POSITIVE,
    Bound,
    Inertia,
    IntervalField,
    Number,
    PerJoint,
    Vector3,
)
from jerkplan.trajectory.objectives import JERK_OBJECTIVES

DynamicObjectiveKind = Literal["base-attitude", "base-attitude-final", "base-moment", "effort"]
DYNAMIC_OBJECTIVES: tuple[str, ...] = (
    "base-attitude",
    "base-attitude-final",
    "base-moment",
    "effort",
)
ALL_OBJECTIVES: tuple[str, ...] = (*JERK_OBJECTIVES, *DYNAMIC_OBJECTIVES)
MAX_OBJECTIVES = 3


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class SpacecraftBlock(_Strict):
    mass: Annotated[Number, Field(gt=0)]
    inertia: Inertia
    com: Vector3 = (0.0, 0.0, 0.0)


class RobotBlock(_Strict):
    urdf: str | None = None
    example: str | None = None
    base: Literal["free-flyer", "planar", "fixed"] = "free-flyer"
    end_effector: str | None = None
    spacecraft: SpacecraftBlock | None = None
    link_radius: Annotated[Number, Field(gt=0, le=10)] | None = None

    @model_validator(mode="after")
    def _one_source(self) -> RobotBlock:
        if (self.urdf is None) == (self.example is None):
            raise ValueError("give exactly one of 'urdf' (a path) and 'example' (a robot name)")
        return self


class StateBlock(_Strict):
    q: PerJoint
    v: PerJoint = 0.0
    a: PerJoint = 0.0


class OrientationBlock(_Strict):
    """Exactly one of: roll-pitch-yaw (rad, about fixed x, y, z: Rz(yaw) Ry(pitch) Rx(roll)), a
    quaternion [x, y, z, w] (normalised on reading), or one angle about z (planar robots)."""

    rpy: Vector3 | None = None
    quaternion: tuple[Number, Number, Number, Number] | None = None
    angle: Number | None = None

    @model_validator(mode="after")
    def _one_form(self) -> OrientationBlock:
        given = [name for name in ("rpy", "quaternion", "angle") if getattr(self, name) is not None]
        if len(given) != 1:
            raise ValueError(
                "give exactly one of 'rpy' ([roll, pitch, yaw], rad), 'quaternion' "
                "([x, y, z, w]) and 'angle' (rad about z, planar robots)"
            )
        if self.quaternion is not None and not sum(v * v for v in self.quaternion) > 1e-12:
            raise ValueError("expected a nonzero quaternion [x, y, z, w]")
        return self


class ToleranceBlock(_Strict):
    position: Annotated[Number, Field(ge=1e-12, le=1.0)] = 1e-4
    """m: largest distance from the target position counted as reached."""
    orientation: Annotated[Number, Field(ge=1e-12, le=3.14)] = 1e-3
    """rad: largest rotation angle from the target orientation counted as reached."""


def _sized(value: Any) -> str:
    """A found value's type, with its length when it is a list."""
    return describe_type(value) + (f" of {len(value)}" if isinstance(value, list) else "")


class EndEffectorBlock(_Strict):
    """An end-effector target: a position (x, y, z in m; x, y for a planar robot), an optional
    orientation, the frame both are given in, and the tolerance of each."""

    position: tuple[Number, ...]
    orientation: OrientationBlock | None = None
    frame: Literal["inertial", "spacecraft"] = "inertial"
    tolerance: ToleranceBlock = Field(default_factory=ToleranceBlock)

    @field_validator("position", mode="before")
    @classmethod
    def _position(cls, value: Any) -> Any:
        if isinstance(value, list) and len(value) in (2, 3):
            return value
        raise PydanticCustomError(
            "jerkplan_position",
            "expected a position [x, y, z] in m ([x, y] for a planar robot), found {found}",
            {"found": _sized(value)},
        )


class GoalBlock(_Strict):
    """The goal: joint positions (``q``, with optional ``v`` and ``a``), or an end-effector
    target (``end_effector``; the final velocities and accelerations are zero)."""

    q: PerJoint | None = None
    v: PerJoint = 0.0
    a: PerJoint = 0.0
    end_effector: EndEffectorBlock | None = None

    @model_validator(mode="before")
    @classmethod
    def _one_kind(cls, data: Any) -> Any:
        if not isinstance(data, dict):
            return data
        if ("q" in data) == ("end_effector" in data):
            raise ValueError(
                "give exactly one of 'q' (joint positions) and 'end_effector' (a pose: "
                "{position: [x, y, z], orientation: {rpy: [r, p, y]}, frame: inertial})"
            )
        if "end_effector" in data and ("v" in data or "a" in data):
            raise ValueError(
                "an end-effector goal ends at rest: leave 'v' and 'a' out (they are zero)"
            )
        return data


class ViaBlock(_Strict):
    """A waypoint at an inter-knot's time: joint positions ``q`` (that knot's, fixed) or an
    end-effector pose ``end_effector`` (a constraint with its tolerance)."""

    time: Annotated[Number, Field(gt=0.0)]
    q: PerJoint | None = None
    end_effector: EndEffectorBlock | None = None

    @model_validator(mode="before")
    @classmethod
    def _one_kind(cls, data: Any) -> Any:
        if isinstance(data, dict) and ("q" in data) == ("end_effector" in data):
            raise ValueError(
                "give exactly one of 'q' (joint positions) and 'end_effector' (a pose)"
            )
        return data


class TaskBlock(_Strict):
    start: StateBlock
    goal: GoalBlock
    knots: Annotated[int, Field(ge=1, le=50, strict=True)]
    durations: DurationsField
    via: list[ViaBlock] = Field(default_factory=list)
    """Waypoints at inter-knot times, in any order."""


PositiveNumber = Annotated[Number, Field(ge=MIN_POSITIVE)]
"""A limit: at least `MIN_POSITIVE` (a limit of 5e-324 N made every violation inf)."""


class LimitsBlock(_Strict):
    q: Bound | None = None
    v: Bound | None = None
    a: Bound | None = None
    tau: Bound | None = None
    base_force: PositiveNumber | None = None
    base_moment: PositiveNumber | None = None
    base_attitude: PositiveNumber | None = None
    jerk: Bound | None = None
    clearance: ClearanceField | None = None


class SearchBlock(_Strict):
    q: IntervalField | None = None
    v: IntervalField | None = None


class SamplingBlock(_Strict):
    per_segment: Annotated[int, Field(ge=2, le=2000, strict=True)] = 50


class ProblemFile(_Strict):
    """The whole problem file."""

    robot: RobotBlock
    task: TaskBlock
    limits: LimitsBlock = Field(default_factory=LimitsBlock)
    objective: str | list[str] = "segment-peak-sum"
    """One objective kind, or a list of 1 to 3 distinct ones (the GA returns their front)."""
    search: SearchBlock = Field(default_factory=SearchBlock)
    ga: GASettings = Field(default_factory=GASettings)
    sampling: SamplingBlock = Field(default_factory=SamplingBlock)
    zones: list[ZoneBlock] = Field(default_factory=list)

    @model_validator(mode="before")
    @classmethod
    def _front_preset(cls, data: Any) -> Any:
        """A problem with several objectives defaults to the ``front`` preset."""
        if not isinstance(data, dict):
            return data
        objective = data.get("objective")
        if not isinstance(objective, list) or len(objective) < 2 or TIME_OBJECTIVE in objective:
            return data  # a jerk-time front is made of one-objective solves
        ga = data.get("ga")
        if ga is None:
            return {**data, "ga": {"preset": "front"}}
        if isinstance(ga, dict) and "preset" not in ga:
            return {**data, "ga": {"preset": "front", **ga}}
        return data

    @field_validator("objective", mode="before")
    @classmethod
    def _objective(cls, value: Any) -> Any:
        kinds = value if isinstance(value, list) else [value]
        known = all(isinstance(k, str) and k in (*ALL_OBJECTIVES, TIME_OBJECTIVE) for k in kinds)
        if isinstance(value, list) and known and 1 <= len(kinds) <= MAX_OBJECTIVES:
            if len(set(kinds)) == len(kinds):
                return value
        elif known and not isinstance(value, list):
            return value
        raise PydanticCustomError(
            "jerkplan_objective",
            "expected one of {kinds}, or a list of 1 to {most} distinct ones",
            {"kinds": ", ".join((*ALL_OBJECTIVES, TIME_OBJECTIVE)), "most": MAX_OBJECTIVES},
        )

    @property
    def objective_kinds(self) -> tuple[str, ...]:
        """Every objective, in the file's order."""
        return (self.objective,) if isinstance(self.objective, str) else tuple(self.objective)


def describe_type(value: Any) -> str:
    """A short human name of a YAML value's type, for error messages."""
    return {
        bool: "a boolean",
        int: "an integer",
        float: "a number",
        str: "a string",
        list: "a list",
        dict: "a mapping",
        type(None): "nothing",
    }.get(type(value), type(value).__name__)
