"""The clearance limit's geometry on the motion figure: stand-ins, keep-out zones, closest pair.

A result whose config has ``limits.clearance`` is drawn with the bodies the limit held: the
arm's capsule stand-ins as outlines at the first and last snapshots (in their colours) and at
the closest approach (in red), keep-out
zones hatched in red (an inertial zone once, where it stays; a spacecraft-frame zone at the
first snapshot, where it rides on the base), and each checked category's closest approach
(result.json's ``limits.clearance.pairs``) as a red segment between the two bodies' witness
points at the CSV sample nearest its instant, the closest of them named in the legend.

Projections are orthographic, so a capsule's silhouette is the convex hull of its two end
circles, a box's that of its corners.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import pinocchio as pin
from matplotlib.axes import Axes
from matplotlib.lines import Line2D
from matplotlib.patches import Polygon

from jerkplan.errors import InputError
from jerkplan.output.plots._common import FloatArray, hull
from jerkplan.output.plots.motion_data import RobotMotion, result_robot
from jerkplan.output.result_data import ResultData
from jerkplan.robot.clearance import ClearanceGeometry
from jerkplan.robot.clearance_setup import Zone, clearance_geometry

ZONE_COLOR = "#c0392b"
CLOSEST_COLOR = "#d00000"
STAND_IN_WIDTH = 0.7
CIRCLE_POINTS = 24


@dataclass(frozen=True)
class Closest:
    """One category's closest approach: names, time (s), distance (m) and required (m)."""

    category: str
    first: str
    second: str
    time: float
    distance: float
    required: float


@dataclass(frozen=True)
class ClearanceScene:
    """What the motion figure draws of a clearance limit (module docstring).

    Attributes:
        geometry: the limit's stand-ins, zones and pairs.
        q: (N, n), the CSV's joint positions; rotation (N, 3, 3) and position (N, 3), m, the
            base's pose (inertial from base).
        closest: per checked category, its closest pair (empty without a report).
    """

    geometry: ClearanceGeometry
    q: FloatArray
    rotation: FloatArray
    position: FloatArray
    closest: tuple[Closest, ...]


def _zones(raw: Any) -> list[Zone]:
    out = []
    for z in raw or []:
        out.append(
            Zone(
                name=str(z["name"]),
                kind=str(z["shape"]),
                frame=str(z.get("frame", "spacecraft")),
                centre=tuple(z.get("centre", (0.0, 0.0, 0.0))),
                start=tuple(z.get("start", (0.0, 0.0, 0.0))),
                end=tuple(z.get("end", (0.0, 0.0, 0.0))),
                radius=float(z.get("radius", 0.0)),
                size=tuple(z.get("size", (0.0, 0.0, 0.0))),
            )
        )
    return out


def clearance_scene(result: ResultData) -> ClearanceScene | None:
    """The scene of a result with a clearance limit, or None (none set, no pose, or its
    geometry does not rebuild)."""
    document = result.document
    if document is None or getattr(document.config.limits, "clearance", None) is None:
        return None
    try:
        robot = result_robot(result)
        radius = getattr(document.config.robot, "link_radius", None)
        geometry = clearance_geometry(robot, radius, _zones(getattr(document.config, "zones", [])))
    except InputError:
        return None
    N = result.time.size
    if robot.base == "fixed":
        rotation = np.broadcast_to(np.eye(3), (N, 3, 3)).copy()
        position = np.zeros((N, 3))
    elif result.base_position is None or result.base_quaternion is None:
        return None
    else:
        rotation = np.stack(
            [pin.Quaternion(*np.roll(v, 1)).matrix() for v in result.base_quaternion]
        )
        position = np.asarray(result.base_position)
    entry = getattr(document.limits, "get", lambda _: None)("clearance")
    pairs = [] if entry is None else (getattr(entry, "pairs", None) or [])
    closest = tuple(
        Closest(
            str(p["category"]),
            str(p["first"]),
            str(p["second"]),
            float(p["time"]),
            float(p["distance"]),
            float(p["required"]),
        )
        for p in pairs
    )
    return ClearanceScene(geometry, np.asarray(result.q), rotation, position, closest)


def _stadium(a: FloatArray, b: FloatArray, radius: float) -> FloatArray:
    """The silhouette (h, 2) of a capsule whose projected ends are ``a``, ``b`` (2,)."""
    angle = np.linspace(0.0, 2.0 * np.pi, CIRCLE_POINTS, endpoint=False)
    ring = radius * np.stack([np.cos(angle), np.sin(angle)], axis=1)
    return hull(np.concatenate([a + ring, b + ring]))


def _box_silhouette(
    centre: FloatArray, axes: FloatArray, half: FloatArray, i: int, j: int
) -> FloatArray:
    signs = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], float)
    corners = centre + (signs * half) @ axes.T
    return hull(corners[:, [i, j]])


def _inertial(scene: ClearanceScene, sample: int, points: FloatArray) -> FloatArray:
    """Base-frame points (..., 3) at ``sample`` in the inertial frame."""
    return np.asarray(points @ scene.rotation[sample].T + scene.position[sample])


def draw_stand_ins(
    ax: Axes, scene: ClearanceScene, sample: int, i: int, j: int, color: str
) -> None:
    """The arm's stand-ins at ``sample`` as outlines on the (i, j) projection."""
    geometry = scene.geometry
    a, b = geometry.segments(scene.q[sample][None, :])
    arm = geometry.arm
    for g in range(arm.count):
        ends = _inertial(scene, sample, np.stack([a[0, g], b[0, g]]))
        outline = _stadium(ends[0, [i, j]], ends[1, [i, j]], float(arm.radius[g]))
        ax.add_patch(Polygon(outline, closed=True, fill=False, edgecolor=color,
                             lw=STAND_IN_WIDTH, alpha=0.8, zorder=3.6))  # fmt: skip


def draw_zones(
    ax: Axes, scene: ClearanceScene, sample: int, i: int, j: int, *, label: bool
) -> None:
    """The keep-out zones: inertial ones where they are, the others as at ``sample``."""
    geometry = scene.geometry
    first = label
    for capsule in geometry.capsules:
        ends = np.stack([capsule.start, capsule.end])
        if capsule.frame != "inertial":
            ends = _inertial(scene, sample, ends)
        outline = _stadium(ends[0, [i, j]], ends[1, [i, j]], capsule.radius)
        _zone_patch(ax, outline, f"keep-out zone ({capsule.frame})" if first else None)
        first = False
    for box in geometry.boxes:
        if box.name == "spacecraft":
            continue
        centre, axes = box.centre, box.axes
        if box.frame != "inertial":
            centre = _inertial(scene, sample, centre)
            axes = scene.rotation[sample] @ axes
        outline = _box_silhouette(centre, axes, box.half, i, j)
        _zone_patch(ax, outline, f"keep-out zone ({box.frame})" if first else None)
        first = False


def zone_window(
    scene: ClearanceScene, sample: int, i: int, j: int, pad: float
) -> tuple[float, float, float, float] | None:
    """(x0, x1, y0, y1) [m] of the zones' silhouettes on the (i, j) projection (as
    `draw_zones` draws them at ``sample``), grown by ``pad``; None without zones."""
    geometry = scene.geometry
    outlines = []
    for capsule in geometry.capsules:
        ends = np.stack([capsule.start, capsule.end])
        if capsule.frame != "inertial":
            ends = _inertial(scene, sample, ends)
        outlines.append(_stadium(ends[0, [i, j]], ends[1, [i, j]], capsule.radius))
    for box in geometry.boxes:
        if box.name == "spacecraft":
            continue
        centre, axes = box.centre, box.axes
        if box.frame != "inertial":
            centre, axes = _inertial(scene, sample, centre), scene.rotation[sample] @ axes
        outlines.append(_box_silhouette(centre, axes, box.half, i, j))
    if not outlines:
        return None
    xy = np.concatenate(outlines)
    low, high = xy.min(axis=0) - pad, xy.max(axis=0) + pad
    return float(low[0]), float(high[0]), float(low[1]), float(high[1])


def _zone_patch(ax: Axes, outline: FloatArray, label: str | None) -> None:
    ax.add_patch(Polygon(outline, closed=True, facecolor=(0.75, 0.22, 0.17, 0.15),
                         edgecolor=ZONE_COLOR, hatch="///", lw=1.0, zorder=3.4,
                         label=label if label is not None else "_zone"))  # fmt: skip


def _pair_index(geometry: ClearanceGeometry, first: str, second: str) -> int | None:
    for c, names in enumerate(geometry.names):
        if names == (first, second):
            return c
    return None


def _worst(scene: ClearanceScene) -> Closest | None:
    """The closest pair with the least margin, or None."""
    if not scene.closest:
        return None
    return min(scene.closest, key=lambda c: c.distance - c.required)


def draw_closest(
    ax: Axes, scene: ClearanceScene, times: FloatArray, i: int, j: int, *, label: bool
) -> None:
    """Each category's closest pair as a segment between its witness points (at the sample
    nearest its instant), the closest one (least margin) labelled for the legend."""
    worst = _worst(scene)
    geometry = scene.geometry
    for pair in scene.closest:
        c = _pair_index(geometry, pair.first, pair.second)
        if c is None:
            continue
        sample = int(np.argmin(np.abs(times - pair.time)))
        base = (scene.rotation[sample][None], scene.position[sample][None])
        inertial = bool(geometry.inertial[c])
        _, wa, wb = geometry.distances(
            scene.q[sample][None, :], np.array([c]), base=base if inertial else None
        )
        ends = _inertial(scene, sample, np.stack([wa[0], wb[0]]))
        text = None
        if label and pair is worst:
            text = (f"closest: {pair.first} –\n{pair.second}, {100 * pair.distance:.3g} cm\n"
                    f"at t = {pair.time:.3g} s ({pair.category})")  # fmt: skip
        ax.plot(ends[:, i], ends[:, j], "-", color=CLOSEST_COLOR, lw=1.6, zorder=6.5,
                label=text if text is not None else "_closest")  # fmt: skip
        ax.plot(ends[:, i], ends[:, j], "x", color=CLOSEST_COLOR, ms=7, mew=1.8, zorder=6.6)


def draw_clearance(
    axes: list[Axes],
    views: tuple[tuple[int, int], ...],
    scene: ClearanceScene,
    motion: RobotMotion,
    samples: list[int],
    colors: list[str],
    *,
    labels: bool = True,
) -> list[Line2D]:
    """The scene on every view: stand-ins at the first and last of ``samples`` (their
    ``colors``) and at the closest approach, zones, closest pairs; returns legend keys (zones
    and the closest pair) for the first view."""
    worst = _worst(scene)
    chosen = [(int(samples[0]), colors[0]), (int(samples[-1]), colors[-1])]
    if worst is not None:
        chosen.append((int(np.argmin(np.abs(motion.times - worst.time))), CLOSEST_COLOR))
    for v, (ax, (i, j)) in enumerate(zip(axes, views, strict=True)):
        for sample, color in chosen:
            draw_stand_ins(ax, scene, sample, i, j, color)
        draw_zones(ax, scene, int(samples[0]), i, j, label=labels and v == 0)
        draw_closest(ax, scene, motion.times, i, j, label=labels and v == 0)
    keys: list[Any] = [
        h for h in [*axes[0].patches, *axes[0].lines] if not str(h.get_label()).startswith("_")
    ]
    return keys
