"""The bodies whose distances a clearance limit holds, the pairs it checks, and their distances.

Bodies are capsules (the arm's stand-ins, `jerkplan.robot.geometry`, and the root link's, and
capsule or sphere keep-out zones) and boxes (the spacecraft, box keep-out zones), each fixed
to an arm joint's frame, to the base frame, or (an inertial keep-out zone) to the inertial
frame, moved into the base frame by the base's pose where one is given
(`jerkplan.robot.clearance_inertial`). Pairs come in three categories:

- ``spacecraft``: every arm stand-in against the spacecraft box and the root link's stand-ins;
- ``self``: arm stand-ins of different links, those the robot's SRDF disables left out;
- ``zones``: every arm stand-in against every keep-out zone.

A pair whose distance never changes (two bodies on one rigid group) or that overlaps in every
configuration (a mount) is excluded (`ClearanceGeometry.excluded`): a few hundred seeded
random configurations in the joint limits decide it.

`ClearanceGeometry.distances` evaluates every pair's signed distance (negative: penetration
depth) at B configurations at once; `ClearanceGeometry.reach` gives, per pair and joint, how
far that joint's axis can be from the bodies it moves relative to each other, so that the
pair's distance changes no faster than ``sum_j reach[c, j] |qd_j|`` (m/s).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from jerkplan.robot.clearance_inertial import inertial_reach, to_base_frame
from jerkplan.robot.distance import (
    point_box_signed_distance,
    segment_box_signed_distance,
    segment_distance,
)
from jerkplan.robot.frames import joint_frames
from jerkplan.robot.geometry import StandIns
from jerkplan.robot.model import Robot

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]
BasePose = tuple[FloatArray, FloatArray]
"""The base's pose at B rows: rotation (B, 3, 3) and origin (B, 3), m (inertial from base)."""

CATEGORIES: tuple[str, ...] = ("spacecraft", "self", "zones")
"""The clearance categories, in channel order."""

EXCLUSION_SAMPLES = 256
"""Random configurations that decide which pairs are excluded."""

CONSTANT_TOLERANCE = 1e-9
"""A pair whose distance varies less than this (m) over those samples never changes."""


@dataclass(frozen=True)
class Box:
    """An oriented box fixed to the base frame (or, ``frame`` ``inertial``, to the inertial
    frame: the base frame at t = 0).

    Attributes:
        name: its name (``spacecraft`` or a zone's).
        centre: (3,), m, in ``frame``.
        axes: (3, 3), its axes as columns, in ``frame``.
        half: (3,), m, half the edge lengths.
        frame: ``spacecraft`` or ``inertial``.
    """

    name: str
    centre: FloatArray
    axes: FloatArray
    half: FloatArray
    frame: str = "spacecraft"


@dataclass(frozen=True)
class Capsule:
    """A capsule (a sphere when both ends coincide) fixed to the base frame, m (or, ``frame``
    ``inertial``, to the inertial frame)."""

    name: str
    start: FloatArray
    end: FloatArray
    radius: float
    frame: str = "spacecraft"


@dataclass(frozen=True)
class Excluded:
    """A pair left out, and why (``constant`` at ``distance``, or ``touching``)."""

    first: str
    second: str
    reason: str
    distance: float


def spacecraft_box(mass: float, inertia: FloatArray, centre: FloatArray) -> Box | None:
    """The uniform box of ``mass`` (kg) and inertia ``inertia`` (3, 3) about ``centre`` (3,):
    edges ``a^2 = 6 (I_b + I_c - I_a) / m`` along the principal axes (the box the motion
    figures draw for the base body); None for a massless body."""
    if not mass > 0.0:
        return None
    sym = 0.5 * (np.asarray(inertia, dtype=np.float64) + np.asarray(inertia, dtype=np.float64).T)
    moments, vectors = np.linalg.eigh(sym)
    squares = 6.0 * (float(moments.sum()) - 2.0 * moments) / float(mass)
    half = 0.5 * np.sqrt(np.clip(squares, 0.0, None))
    return Box("spacecraft", np.asarray(centre, dtype=np.float64).copy(), vectors, half)


def srdf_disabled(path: Path) -> set[frozenset[str]]:
    """The link pairs an SRDF's ``<disable_collisions>`` elements name."""
    root = ET.parse(path).getroot()
    return {
        frozenset((str(e.get("link1")), str(e.get("link2"))))
        for e in root.iter("disable_collisions")
    }


@dataclass(frozen=True)
class ClearanceGeometry:
    """Bodies and pairs of one robot's clearance limit.

    Attributes:
        arm: the arm's (and root link's) capsule stand-ins; ``joint`` -1 is the base frame.
        boxes: boxes fixed to the base or the inertial frame (the spacecraft first, if any,
            then zones).
        capsules: capsules fixed to the base or the inertial frame (capsule and sphere zones).
        cc_first, cc_second: (Ccc,), capsule-capsule pairs, indices into the concatenation of
            ``arm`` and ``capsules``.
        cb_capsule, cb_box: (Ccb,), capsule-box pairs: an ``arm`` index and a ``boxes`` index.
        category: (C,), C = Ccc + Ccb, index into `CATEGORIES` of each pair (cc pairs first).
        names: (C,) each pair's two body names.
        reach: (C, n), m, per pair and joint the largest distance from the joint's axis to a
            point of a body it moves relative to the other (0 for joints moving both).
        excluded: pairs left out (module docstring).
    """

    arm: StandIns
    boxes: tuple[Box, ...]
    capsules: tuple[Capsule, ...]
    cc_first: IntArray
    cc_second: IntArray
    cb_capsule: IntArray
    cb_box: IntArray
    category: IntArray
    names: tuple[tuple[str, str], ...]
    reach: FloatArray
    excluded: tuple[Excluded, ...]
    chain_robot: Robot

    @property
    def count(self) -> int:
        """C, the pairs checked."""
        return int(self.category.size)

    def _capsule_table(self) -> tuple[IntArray, FloatArray, FloatArray, FloatArray]:
        joint = np.concatenate([self.arm.joint, -np.ones(len(self.capsules), dtype=np.int64)])
        start = np.concatenate([self.arm.start, _stack([c.start for c in self.capsules])])
        end = np.concatenate([self.arm.end, _stack([c.end for c in self.capsules])])
        radius = np.concatenate([self.arm.radius, [c.radius for c in self.capsules]])
        return joint, start, end, radius

    def segments(
        self, q: FloatArray, base: BasePose | None = None
    ) -> tuple[FloatArray, FloatArray]:
        """Every capsule's segment ends in the base frame at configurations ``q`` (B, n):
        each (B, G + Z, 3), m (arm stand-ins, then capsule zones); inertial zones where the
        base's pose ``base`` puts them (None: the base at the inertial origin, as at t = 0)."""
        joint, start, end, _ = self._capsule_table()
        R, p = joint_frames(self.chain_robot.chain, q)  # (B, n, 3, 3), (B, n, 3)
        B = q.shape[0]
        moving = joint >= 0
        a = np.broadcast_to(start, (B, *start.shape)).copy()
        b = np.broadcast_to(end, (B, *end.shape)).copy()
        if moving.any():
            Rk, pk = R[:, joint[moving]], p[:, joint[moving]]
            a[:, moving] = np.einsum("bgij,gj->bgi", Rk, start[moving]) + pk
            b[:, moving] = np.einsum("bgij,gj->bgi", Rk, end[moving]) + pk
        fixed = self._inertial_capsules()
        if base is not None and fixed.any():
            a[:, fixed] = to_base_frame(start[fixed], *base)
            b[:, fixed] = to_base_frame(end[fixed], *base)
        return a, b

    def _inertial_capsules(self) -> NDArray[np.bool_]:
        """(G + Z,): the capsules of `segments` fixed in inertial space."""
        return np.array(
            [False] * self.arm.count + [c.frame == "inertial" for c in self.capsules], dtype=bool
        )

    @property
    def inertial(self) -> NDArray[np.bool_]:
        """(C,): the pairs with a body fixed in inertial space (an inertial keep-out zone)."""
        cc = self._inertial_capsules()[self.cc_second]
        cb = np.array([self.boxes[k].frame == "inertial" for k in self.cb_box], dtype=bool)
        return np.concatenate([cc, cb]).astype(bool)

    def _box_arrays(self) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Centres (X, 3), axes (X, 3, 3) and half sizes (X, 3) of the boxes."""
        if not self.boxes:
            return np.zeros((1, 3)), np.eye(3)[None], np.zeros((1, 3))
        return (
            np.stack([x.centre for x in self.boxes]),
            np.stack([x.axes for x in self.boxes]),
            np.stack([x.half for x in self.boxes]),
        )

    def _moved_boxes(self, base: BasePose) -> tuple[FloatArray, FloatArray]:
        """Centres (B, X, 3) and axes (B, X, 3, 3) of the boxes in the base frame of the B
        poses ``base``: the inertial ones moved there, the others as they are."""
        centres, axes, _ = self._box_arrays()
        R, _ = base
        B = R.shape[0]
        c = np.broadcast_to(centres, (B, *centres.shape)).copy()
        x = np.broadcast_to(axes, (B, *axes.shape)).copy()
        fixed = np.array([box.frame == "inertial" for box in self.boxes], dtype=bool)
        c[:, fixed] = to_base_frame(centres[fixed], *base)
        x[:, fixed] = np.einsum("bji,xjk->bxik", R, axes[fixed])
        return c, x

    def distances(
        self,
        q: FloatArray,
        pairs: IntArray | None = None,
        cutoff: float | None = None,
        base: BasePose | None = None,
    ) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Signed distance of every pair at configurations ``q`` (B, n), m, shape (B, C);
        with ``pairs`` (B,), only pair ``pairs[b]`` at row b, shape (B,). ``base``: the
        base's pose at each row, for inertial zones (`segments`).

        With ``cutoff`` (m), a box pair whose cheap lower bound (the signed distance of the
        segment's midpoint less half its length: the signed distance is 1-Lipschitz) is at
        least ``cutoff`` gets that bound instead of its exact value (a lower bound of it).

        Also returns witness points on each pair's first and second body, (..., 3), m, base
        frame (on the capsules' surfaces; for a box pair, the capsule segment's point)."""
        a, b = self.segments(q, base)
        _, _, _, radius = self._capsule_table()
        centres, axes, halves = self._box_arrays()
        moved = None
        if base is not None and any(box.frame == "inertial" for box in self.boxes):
            moved = self._moved_boxes(base)
        Ccc = self.cc_first.size
        rows = np.arange(q.shape[0])

        def take(values: FloatArray, index: IntArray) -> FloatArray:
            return values[:, index] if pairs is None else values[rows, index]

        if pairs is None:
            first, second = self.cc_first, self.cc_second
            capsule, box = self.cb_capsule, self.cb_box
        else:
            pairs = np.asarray(pairs, dtype=np.int64)
            is_cc = pairs < Ccc
            ccp = np.where(is_cc, pairs, 0) if Ccc else np.zeros_like(pairs)
            cbp = np.where(is_cc, 0, pairs - Ccc) if self.cb_box.size else np.zeros_like(pairs)
            first = self.cc_first[ccp] if Ccc else np.zeros_like(pairs)
            second = self.cc_second[ccp] if Ccc else np.zeros_like(pairs)
            capsule = self.cb_capsule[cbp] if self.cb_box.size else np.zeros_like(pairs)
            box = self.cb_box[cbp] if self.cb_box.size else np.zeros_like(pairs)
        A0, A1, B0, B1 = take(a, first), take(b, first), take(a, second), take(b, second)
        d_cc, s, t = segment_distance(A0, A1, B0, B1)
        pa = A0 + s[..., None] * (A1 - A0)
        pb = B0 + t[..., None] * (B1 - B0)
        unit = (pb - pa) / np.maximum(np.linalg.norm(pb - pa, axis=-1, keepdims=True), 1e-300)
        wa_cc = pa + radius[first][..., None] * unit
        wb_cc = pb - radius[second][..., None] * unit
        value_cc = d_cc - radius[first] - radius[second]
        C0, C1 = take(a, capsule), take(b, capsule)
        if moved is None:
            R, c = axes[box], centres[box]
        else:
            R, c = take(moved[1], box), take(moved[0], box)
        h = halves[box]
        local0 = np.einsum("...ji,...j->...i", R, C0 - c)
        local1 = np.einsum("...ji,...j->...i", R, C1 - c)
        h = np.broadcast_to(h, local0.shape)
        if cutoff is None:
            d_cb, s_cb = segment_box_signed_distance(local0, local1, h)
        else:
            mid = 0.5 * (local0 + local1)
            cheap = point_box_signed_distance(mid, h) - 0.5 * np.linalg.norm(
                local1 - local0, axis=-1
            )
            near = cheap - radius[capsule] < cutoff
            d_cb, s_cb = cheap, np.full(cheap.shape, 0.5)
            if near.any():
                exact, where = segment_box_signed_distance(local0[near], local1[near], h[near])
                d_cb[near], s_cb[near] = exact, where
        value_cb = d_cb - radius[capsule]
        w_cb = C0 + s_cb[..., None] * (C1 - C0)
        if pairs is None:
            return (
                np.concatenate([value_cc, value_cb], axis=1),
                np.concatenate([wa_cc, w_cb], axis=1),
                np.concatenate([wb_cc, w_cb], axis=1),
            )
        value = np.where(is_cc, value_cc, value_cb)
        wa = np.where(is_cc[:, None], wa_cc, w_cb)
        wb = np.where(is_cc[:, None], wb_cc, w_cb)
        return value, wa, wb

    def subset(self, keep: NDArray[np.bool_]) -> ClearanceGeometry:
        """The same bodies with only the pairs ``keep`` (C,) selects."""
        Ccc = self.cc_first.size
        return replace(
            self,
            cc_first=self.cc_first[keep[:Ccc]],
            cc_second=self.cc_second[keep[:Ccc]],
            cb_capsule=self.cb_capsule[keep[Ccc:]],
            cb_box=self.cb_box[keep[Ccc:]],
            category=self.category[keep],
            names=tuple(n for n, k in zip(self.names, keep, strict=True) if k),
            reach=self.reach[keep],
        )

    def speed_bound(self, qd_abs: FloatArray) -> FloatArray:
        """Bound on ``|d distance / dt|`` of every pair, m/s, shape (..., C), from bounds
        ``qd_abs`` (..., n) on the joints' speeds (rad/s, m/s)."""
        return np.asarray(qd_abs @ self.reach.T)


def _stack(values: list[FloatArray]) -> FloatArray:
    if not values:
        return np.zeros((0, 3))
    return np.stack(values).astype(np.float64)


def _ancestors(parent: IntArray, k: int) -> list[int]:
    """Joint ``k`` and the joints above it, nearest first (empty for the base, -1)."""
    out = []
    while k >= 0:
        out.append(k)
        k = int(parent[k])
    return out


def _body_reach(robot: Robot, joint: int, start: FloatArray, end: FloatArray) -> FloatArray:
    """Per arm joint j above a body on ``joint`` (the body's segment ``start``, ``end`` in that
    frame): the largest distance (m) of a segment point from joint j's origin, bounded by the
    lengths of the links between them; for a prismatic joint, 1 (its speed is the point's)."""
    chain = robot.chain
    out = np.zeros(chain.n)
    tip = max(float(np.linalg.norm(start)), float(np.linalg.norm(end)))
    length = tip
    for k in _ancestors(chain.parent, joint):
        if chain.revolute[k]:
            out[k] = length
        else:
            out[k] = 1.0
            lower, upper = robot.q_lower[k], robot.q_upper[k]
            extent = max(abs(lower), abs(upper))
            length += extent if np.isfinite(extent) else np.inf
        length += float(np.linalg.norm(chain.place_pos[k]))
    return out


def build_geometry(
    robot: Robot,
    arm: StandIns,
    boxes: tuple[Box, ...],
    capsules: tuple[Capsule, ...],
    zone_names: frozenset[str],
    disabled: set[frozenset[str]] | None,
    seed: int = 0,
) -> ClearanceGeometry:
    """Pairs of the three categories (module docstring) and their reach, with the pairs that
    cannot change or always touch excluded.

    Args:
        robot: the robot.
        arm: stand-ins of the arm's links (joint >= 0) and of its root link (joint -1).
        boxes, capsules: bodies fixed to the base frame; those named in ``zone_names`` are
            keep-out zones, the others the spacecraft.
        disabled: SRDF link pairs never checked, or None (no SRDF: every pair of links).
        seed: the seed of the exclusion samples.
    """
    G = arm.count
    moving = [g for g in range(G) if arm.joint[g] >= 0]
    fixed = [g for g in range(G) if arm.joint[g] < 0]
    disabled = disabled or set()
    cc: list[tuple[int, int, int]] = []
    cb: list[tuple[int, int, int]] = []
    for g in moving:
        for f in fixed:
            if frozenset((arm.links[g], arm.links[f])) not in disabled:
                cc.append((g, f, 0))
        for index, capsule in enumerate(capsules):
            category = 2 if capsule.name in zone_names else 0
            cc.append((g, G + index, category))
        for index, box in enumerate(boxes):
            cb.append((g, index, 2 if box.name in zone_names else 0))
    for i, g in enumerate(moving):
        for h in moving[i + 1 :]:
            if arm.links[g] == arm.links[h]:
                continue
            if frozenset((arm.links[g], arm.links[h])) in disabled:
                continue
            cc.append((g, h, 1))
    names_all = [*arm.names, *(c.name for c in capsules)]
    joints_all = np.concatenate([arm.joint, -np.ones(len(capsules), dtype=np.int64)])
    starts = np.concatenate([arm.start, _stack([c.start for c in capsules])])
    ends = np.concatenate([arm.end, _stack([c.end for c in capsules])])
    pairs = [(a, b, c, True) for a, b, c in cc] + [(a, b, c, False) for a, b, c in cb]
    reach = np.zeros((len(pairs), robot.n_joints))
    names = []
    for row, (a, b, _, is_cc) in enumerate(pairs):
        ja = int(joints_all[a])
        ra = _body_reach(robot, ja, starts[a], ends[a]) if ja >= 0 else np.zeros(robot.n_joints)
        if is_cc:
            jb = int(joints_all[b])
            rb = _body_reach(robot, jb, starts[b], ends[b]) if jb >= 0 else np.zeros(robot.n_joints)
            common = set(_ancestors(robot.chain.parent, ja)) & set(
                _ancestors(robot.chain.parent, jb)
            )
            reach[row] = ra + rb
            reach[row, sorted(common)] = 0.0
            names.append((names_all[a], names_all[b]))
            inertial = b >= G and capsules[b - G].frame == "inertial"
        else:
            reach[row] = ra
            names.append((names_all[a], boxes[b].name))
            inertial = boxes[b].frame == "inertial"
        if inertial:  # the base's motion moves the arm past a zone fixed in inertial space
            reach[row] += inertial_reach(robot, ja, starts[a], ends[a])
    geometry = ClearanceGeometry(
        arm=arm,
        boxes=boxes,
        capsules=capsules,
        cc_first=np.array([p[0] for p in cc], dtype=np.int64),
        cc_second=np.array([p[1] for p in cc], dtype=np.int64),
        cb_capsule=np.array([p[0] for p in cb], dtype=np.int64),
        cb_box=np.array([p[1] for p in cb], dtype=np.int64),
        category=np.array([p[2] for p in pairs], dtype=np.int64),
        names=tuple(names),
        reach=reach,
        excluded=(),
        chain_robot=robot,
    )
    return _exclude(geometry, seed)


def _exclude(geometry: ClearanceGeometry, seed: int) -> ClearanceGeometry:
    """``geometry`` without the pairs whose distance never changes or is never positive over
    `EXCLUSION_SAMPLES` random configurations within the joint limits (+-pi where none)."""
    robot = geometry.chain_robot
    if geometry.count == 0:
        return geometry
    lower = np.where(np.isfinite(robot.q_lower), robot.q_lower, -np.pi)
    upper = np.where(np.isfinite(robot.q_upper), robot.q_upper, np.pi)
    rng = np.random.default_rng(seed)
    q = lower + (upper - lower) * rng.random((EXCLUSION_SAMPLES, robot.n_joints))
    d, _, _ = geometry.distances(q)
    constant = np.ptp(d, axis=0) <= CONSTANT_TOLERANCE
    touching = (d <= 0.0).all(axis=0)
    drop = constant | touching
    excluded = tuple(
        Excluded(
            geometry.names[c][0],
            geometry.names[c][1],
            "constant" if constant[c] else "touching",
            float(d[:, c].min()),
        )
        for c in np.flatnonzero(drop)
    )
    return replace(geometry.subset(~drop), excluded=excluded)
