"""Resolving the clearance keys of a problem file against its robot (`jerkplan.problem.loader`)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from jerkplan.errors import InputError
from jerkplan.problem.clearance_schema import ClearanceBlock, ClearanceField
from jerkplan.problem.model import Limits
from jerkplan.problem.schema import ProblemFile
from jerkplan.problem.yaml_source import YamlDocument
from jerkplan.robot.clearance import CATEGORIES, ClearanceGeometry
from jerkplan.robot.clearance_setup import Zone, clearance_geometry
from jerkplan.robot.model import Robot


def required_clearance(value: ClearanceField | None) -> tuple[float, float, float] | None:
    """(spacecraft, self, zones), m, inf where not checked; None without ``limits.clearance``."""
    if value is None:
        return None
    if isinstance(value, ClearanceBlock):
        return value.required()
    return (float(value),) * 3


def _zones(raw: ProblemFile) -> list[Zone]:
    zones = []
    for block in raw.zones:
        zones.append(
            Zone(
                name=block.name,
                kind=block.shape,
                frame=block.frame,
                centre=block.centre or (0.0, 0.0, 0.0),
                start=block.start or (0.0, 0.0, 0.0),
                end=block.end or (0.0, 0.0, 0.0),
                radius=float(block.radius or 0.0),
                size=block.size or (0.0, 0.0, 0.0),
            )
        )
    return zones


def problem_clearance(
    raw: ProblemFile, robot: Robot, limits: Limits, path: Path, document: YamlDocument
) -> ClearanceGeometry | None:
    """The clearance geometry of a problem with a clearance limit, else None.

    Raises:
        InputError: duplicate zone names; zones without a zones clearance; a robot without
            collision geometry or ``robot.link_radius`` (`clearance_geometry`).
    """
    names = [zone.name for zone in raw.zones]
    for index, name in enumerate(names):
        if name in names[:index] or name == "spacecraft":
            raise InputError(
                f"zone name {name!r} is used twice (or is 'spacecraft'); give each zone its own",
                file=path,
                line=document.line_of(("zones", index, "name")),
                field=f"zones[{index}].name",
            )
    if limits.clearance is None:
        if raw.zones:
            raise InputError(
                "keep-out zones need a clearance limit: give limits.clearance (m)",
                file=path,
                line=document.line_of(("zones",)),
                field="zones",
            )
        return None
    try:
        geometry = clearance_geometry(robot, raw.robot.link_radius, _zones(raw), file=path)
    except InputError as exc:
        raise InputError(
            exc.message, file=path, line=document.line_of(("limits", "clearance")), field=exc.field
        ) from None
    # only the categories the limit checks
    checked = np.isfinite(np.asarray(limits.clearance))[geometry.category]
    geometry = geometry.subset(checked)
    for name, state in (("start", raw.task.start), ("goal", raw.task.goal)):
        if state.q is not None:  # an end-effector goal's final q is searched for
            _check_state(geometry, limits.clearance, name, state.q, robot, path, document)
    return geometry


def _check_state(
    geometry: ClearanceGeometry,
    required: tuple[float, float, float],
    name: str,
    q: float | tuple[float, ...],
    robot: Robot,
    path: Path,
    document: YamlDocument,
) -> None:
    """Raise when the start or goal configuration is closer than the clearance it needs
    (inertial zones at the start only: the base is at the inertial origin then)."""
    if geometry.count == 0:
        return
    values = np.broadcast_to(np.asarray(q, dtype=np.float64), (robot.n_joints,))
    d, _, _ = geometry.distances(values[None, :])
    need = np.asarray(required)[geometry.category]
    if name == "goal":  # where the base is at the end depends on the path: the solve judges
        need = np.where(geometry.inertial, -np.inf, need)
    short = d[0] - need
    worst = int(np.argmin(short))
    if short[worst] < 0.0:
        first, second = geometry.names[worst]
        category = CATEGORIES[int(geometry.category[worst])]
        raise InputError(
            f"the {name} configuration has {first} {d[0, worst]:.4g} m from {second}, below "
            f"limits.clearance.{category} = {need[worst]:g} m (stand-ins of the collision "
            "geometry); lower the clearance or move the "
            f"{name}",
            file=path,
            line=document.line_of(("task", name, "q")),
            field=f"task.{name}.q",
        )


def clearance_config(required: tuple[float, float, float] | None) -> dict[str, Any]:
    """``limits.clearance`` for result.json's config: absent without one."""
    if required is None:
        return {}
    names = ("spacecraft", "self", "zones")
    return {
        "clearance": {
            k: (v if v != float("inf") else None) for k, v in zip(names, required, strict=True)
        }
    }


def link_radius_config(raw: ProblemFile) -> dict[str, Any]:
    """``robot.link_radius`` for the config: absent when not given."""
    return {} if raw.robot.link_radius is None else {"link_radius": float(raw.robot.link_radius)}


def zones_config(raw: ProblemFile) -> dict[str, Any]:
    """``zones`` for the config: absent when there are none."""
    if not raw.zones:
        return {}
    return {"zones": [zone.model_dump(mode="json", exclude_none=True) for zone in raw.zones]}
