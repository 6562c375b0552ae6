"""The problem file's schema, as written by a person: strict, every key known.

This layer checks types and ranges that need no robot. `jerkplan.problem.loader` then
resolves it against the robot (joint counts, defaults from the URDF) into a `Problem`.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator

from jerkplan.ga.settings import GASettings
from jerkplan.problem.values import (
    Bound,
    Durations,
    Inertia,
    IntervalField,
    Number,
    PerJoint,
    Vector3,
)

ObjectiveKind = Literal["segment-peak-sum", "peak", "squared-integral"]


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

    @model_validator(mode="after")
    def _one_source(self) -> RobotBlock:
        if (self.urdf is None) == (self.example is None):
            raise ValueError("give exactly one of 'urdf' (a path) and 'example' (a robot name)")
        return self


class StateBlock(_Strict):
    q: PerJoint
    v: PerJoint = 0.0
    a: PerJoint = 0.0


class TaskBlock(_Strict):
    start: StateBlock
    goal: StateBlock
    knots: Annotated[int, Field(ge=1, le=50, strict=True)]
    durations: Durations


PositiveNumber = Annotated[Number, Field(gt=0)]


class LimitsBlock(_Strict):
    q: Bound | None = None
    v: Bound | None = None
    a: Bound | None = None
    tau: Bound | None = None
    base_force: PositiveNumber | None = None
    base_moment: PositiveNumber | None = None
    base_attitude: PositiveNumber | None = None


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
    objective: ObjectiveKind = "segment-peak-sum"
    search: SearchBlock = Field(default_factory=SearchBlock)
    ga: GASettings = Field(default_factory=GASettings)
    sampling: SamplingBlock = Field(default_factory=SamplingBlock)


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
