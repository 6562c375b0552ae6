"""The problem file's clearance keys: ``limits.clearance``, ``robot.link_radius``, ``zones``.

``limits.clearance`` is one distance (m) for every category, or a mapping of some of
``spacecraft``, ``self`` and ``zones`` (a category left out is not checked). ``zones`` lists
keep-out zones, each a named sphere, capsule or box in the ``spacecraft`` frame (moving with
the base) or the ``inertial`` one (the base's frame at t = 0, fixed in space).
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator

from jerkplan.problem.values import Number, Vector3

Distance = Annotated[Number, Field(ge=0.0, le=100.0)]
"""A clearance, m."""

Length = Annotated[Number, Field(gt=0.0, le=100.0)]
"""A radius or an edge length, m."""


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class ClearanceBlock(_Strict):
    spacecraft: Distance | None = None
    self: Distance | None = None
    zones: Distance | None = None

    @model_validator(mode="after")
    def _some(self) -> ClearanceBlock:
        if self.spacecraft is None and self.self is None and self.zones is None:
            raise ValueError("give at least one of spacecraft, self, zones (m)")
        return self

    def required(self) -> tuple[float, float, float]:
        """(spacecraft, self, zones), m; inf where not checked."""
        values = (self.spacecraft, self.self, self.zones)
        return tuple(float("inf") if v is None else float(v) for v in values)  # type: ignore[return-value]


ClearanceField = Distance | ClearanceBlock
"""``limits.clearance``: one distance for every category, or a `ClearanceBlock`."""


class ZoneBlock(_Strict):
    name: Annotated[str, Field(min_length=1, max_length=100)]
    frame: Literal["spacecraft", "inertial"] = "spacecraft"
    shape: Literal["sphere", "capsule", "box"]
    centre: Vector3 | None = None
    start: Vector3 | None = None
    end: Vector3 | None = None
    radius: Length | None = None
    size: tuple[Length, Length, Length] | None = None

    @model_validator(mode="after")
    def _fields(self) -> ZoneBlock:
        needs = {
            "sphere": ("centre", "radius"),
            "capsule": ("start", "end", "radius"),
            "box": ("centre", "size"),
        }
        for name in needs[self.shape]:
            if getattr(self, name) is None:
                raise ValueError(f"a {self.shape} zone needs {', '.join(needs[self.shape])}")
        extra = [
            n
            for n in ("centre", "start", "end", "radius", "size")
            if n not in needs[self.shape] and getattr(self, n) is not None
        ]
        if extra:
            raise ValueError(
                f"a {self.shape} zone takes {', '.join(needs[self.shape])}, not {', '.join(extra)}"
            )
        return self
