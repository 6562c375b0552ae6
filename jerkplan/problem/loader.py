"""Load a problem file: parse, validate strictly, load the robot, resolve every default.

All checking happens here, once; everything downstream trusts a `Problem`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path
from typing import Any, cast

import numpy as np
from pydantic import ValidationError

from jerkplan.errors import InputError
from jerkplan.problem.clearance_loader import (
    clearance_config,
    link_radius_config,
    problem_clearance,
    required_clearance,
    zones_config,
)
from jerkplan.problem.free_durations import (
    TIME_OBJECTIVE,
    FreeDurations,
    FreeDurationsBlock,
    check_time_objectives,
    resolve_free,
)
from jerkplan.problem.model import FloatArray, JointBounds, Limits, Problem
from jerkplan.problem.overrides import Override, apply_overrides, attribute_error, recorded
from jerkplan.problem.schema import (
    EndEffectorBlock,
    LimitsBlock,
    ProblemFile,
    RobotBlock,
    SearchBlock,
    StateBlock,
    TaskBlock,
)
from jerkplan.problem.schema_errors import format_field, validation_error
from jerkplan.problem.target_durations import target_durations_trouble
from jerkplan.problem.values import (
    MAX_SEGMENT_S,
    MIN_SEGMENT_S,
    Interval,
    PerJointValue,
    SubfieldError,
    first_bad_number,
)
from jerkplan.problem.vias import resolve_vias
from jerkplan.problem.yaml_source import FieldPath, YamlDocument, read_yaml_mapping
from jerkplan.robot.end_pose import PoseTarget, quaternion_rotation, rpy_rotation
from jerkplan.robot.inverse import solve_inverse
from jerkplan.robot.loading import load_robot
from jerkplan.robot.model import Robot
from jerkplan.robot.spec import RobotSpec, SpacecraftSpec
from jerkplan.trajectory.objectives import JERK_OBJECTIVES, ObjectiveKind
from jerkplan.trajectory.spline import BoundaryState, KnotSpline


class _Resolver:
    """Turns the validated file into arrays sized for the robot, raising located errors."""

    def __init__(self, document: YamlDocument, robot: Robot) -> None:
        self.document = document
        self.robot = robot
        self.n = robot.n_joints

    def error(self, path: FieldPath, message: str) -> InputError:
        return InputError(
            message,
            file=self.document.path,
            line=self.document.line_of(path),
            field=format_field(path),
        )

    def per_joint(self, value: PerJointValue, path: FieldPath) -> FloatArray:
        if isinstance(value, tuple):
            if len(value) != self.n:
                names = ", ".join(self.robot.joint_names)
                raise self.error(
                    path,
                    f"expected {self.n} values (one per joint: {names}), found {len(value)}",
                )
            return np.array(value, dtype=np.float64)
        return np.full(self.n, float(value))

    def bounds(
        self,
        interval: Interval | None,
        path: FieldPath,
        default_lower: FloatArray,
        default_upper: FloatArray,
        unit: str,
    ) -> JointBounds:
        lower = default_lower.copy()
        upper = default_upper.copy()
        if interval is not None:
            lower_path = path if interval.symmetric else (*path, "lower")
            upper_path = path if interval.symmetric else (*path, "upper")
            if interval.lower is not None:
                lower = self.per_joint(interval.lower, lower_path)
            if interval.upper is not None:
                upper = self.per_joint(interval.upper, upper_path)
        for j in range(self.n):
            if not lower[j] < upper[j]:
                where = (
                    (*path, "lower") if interval is not None and not interval.symmetric else path
                )
                raise self.error(
                    (*where, j) if isinstance(where[-1], str) else where,
                    f"lower bound {lower[j]:g} {unit} is not below upper bound {upper[j]:g} "
                    f"{unit} for joint {self.robot.joint_names[j]}",
                )
        return JointBounds(lower=lower, upper=upper)

    def state(self, block: StateBlock, path: FieldPath) -> BoundaryState:
        return BoundaryState(
            q=self.per_joint(block.q, (*path, "q")),
            v=self.per_joint(block.v, (*path, "v")),
            a=self.per_joint(block.a, (*path, "a")),
        )

    def durations(self, task: TaskBlock) -> FloatArray:
        path: FieldPath = ("task", "durations")
        n_segments = task.knots + 1
        if isinstance(task.durations, FreeDurationsBlock):
            free = self.free_durations(task.durations, n_segments)
            return free.total_max * free.fractions
        if isinstance(task.durations, tuple):
            if len(task.durations) != n_segments:
                raise self.error(
                    path,
                    f"expected {n_segments} durations (knots + 1 = {task.knots} + 1 segments) "
                    f"or one total, found {len(task.durations)}",
                )
            durations = np.array(task.durations, dtype=np.float64)
        else:
            durations = np.full(n_segments, float(task.durations) / n_segments)
        for index, duration in enumerate(durations):
            if not MIN_SEGMENT_S <= duration <= MAX_SEGMENT_S:
                where = (*path, index) if isinstance(task.durations, tuple) else path
                each = "" if isinstance(task.durations, tuple) else f" ({n_segments} segments)"
                raise self.error(
                    where,
                    f"a segment of {duration:g} s{each} is outside the range jerkplan plans "
                    f"in, {MIN_SEGMENT_S:g} s to {MAX_SEGMENT_S:g} s per segment",
                )
        return durations

    def free_durations(self, block: FreeDurationsBlock, n_segments: int) -> FreeDurations:
        try:
            return resolve_free(block, n_segments)
        except SubfieldError as exc:
            raise self.error(("task", "durations", *exc.path), str(exc)) from None

    def limits(self, block: LimitsBlock, target: PoseTarget | None = None) -> Limits:
        robot = self.robot
        infinite = np.full(self.n, np.inf)
        position = np.inf if target is None else target.position_tolerance
        orientation = np.inf
        if target is not None and target.rotation is not None:
            orientation = target.orientation_tolerance
        return Limits(
            q=self.bounds(block.q, ("limits", "q"), robot.q_lower, robot.q_upper, "rad"),
            v=self.bounds(block.v, ("limits", "v"), -robot.v_limit, robot.v_limit, "rad/s"),
            a=self.bounds(block.a, ("limits", "a"), -infinite, infinite, "rad/s^2"),
            tau=self.bounds(block.tau, ("limits", "tau"), -robot.tau_limit, robot.tau_limit, "N m"),
            base_force=_or_inf(block.base_force),
            base_moment=_or_inf(block.base_moment),
            base_attitude=_or_inf(block.base_attitude),
            jerk=self.bounds(block.jerk, ("limits", "jerk"), -infinite, infinite, "rad/s^3"),
            end_effector_position=position,
            end_effector_orientation=orientation,
            clearance=required_clearance(block.clearance),
        )

    def target(
        self, block: EndEffectorBlock, path: FieldPath = ("task", "goal", "end_effector")
    ) -> PoseTarget:
        """The end-effector target of ``block``, at ``path`` in the file."""
        # a planar arm (its joints all turn about z: task rows x, y) reaches x, y and one angle
        planar = self.robot.base == "planar" or self.robot.task_rows == (0, 1)
        size = len(block.position)
        if size == 2 and not planar:
            raise self.error(
                (*path, "position"),
                f"expected a position [x, y, z] in m, found {size} values ([x, y] is for "
                "a planar arm)",
            )
        position = np.zeros(3)
        position[:size] = block.position
        rotation = None
        orientation = block.orientation
        if orientation is not None:
            where = (*path, "orientation")
            if planar and orientation.angle is None:
                raise self.error(
                    where, "a planar arm's orientation is one angle: give {angle: rad about z}"
                )
            if not planar and orientation.angle is not None:
                raise self.error(
                    where, "'angle' is for a planar arm: give rpy [r, p, y] or a quaternion"
                )
            if orientation.rpy is not None:
                rotation = rpy_rotation(np.array(orientation.rpy))
            elif orientation.quaternion is not None:
                rotation = quaternion_rotation(np.array(orientation.quaternion))
            elif orientation.angle is not None:
                rotation = rpy_rotation(np.array([0.0, 0.0, orientation.angle]))
        return PoseTarget(
            frame=block.frame,
            position=position,
            rotation=rotation,
            axes=np.arange(size, dtype=np.int64),
            position_tolerance=float(block.tolerance.position),
            orientation_tolerance=float(block.tolerance.orientation),
        )

    def check_state_in_limits(self, state: BoundaryState, limits: Limits, path: FieldPath) -> None:
        checks = (
            ("q", state.q, limits.q, "rad", "position"),
            ("v", state.v, limits.v, "rad/s", "velocity"),
            ("a", state.a, limits.a, "rad/s^2", "acceleration"),
        )
        for key, values, bounds, unit, quantity in checks:
            for j in range(self.n):
                if not bounds.lower[j] <= values[j] <= bounds.upper[j]:
                    # a value beyond a full turn is most likely written in degrees
                    hint = (
                        "; values are radians (90 deg is pi/2)"
                        if abs(values[j]) > 2 * np.pi
                        else ""
                    )
                    raise self.error(
                        (*path, key, j) if self._is_list((*path, key)) else (*path, key),
                        f"{quantity} {values[j]:g} {unit} of joint {self.robot.joint_names[j]} "
                        f"is outside limits.{key} [{bounds.lower[j]:g}, {bounds.upper[j]:g}]"
                        + (hint if key == "q" else ""),
                    )

    def _is_list(self, path: FieldPath) -> bool:
        current: Any = self.document.data
        for part in path:
            if not isinstance(current, dict) or part not in current:
                return False
            current = current[part]
        return isinstance(current, list)

    def search_box(
        self,
        block: SearchBlock,
        limits: Limits,
        start: BoundaryState,
        goal: BoundaryState,
        total_time: float,
        free_goal: bool = False,
    ) -> tuple[JointBounds, JointBounds]:
        """The search box: the file's, or by default the joint limits (positions) and three
        times the mean speed (velocities); where a joint has no limit, the reach around
        start and goal (at least 0.1 rad; a half turn for a ``free_goal``, whose final
        positions are searched for, and its speeds as if it travelled that far)."""
        span = np.abs(goal.q - start.q)
        reach = np.maximum(span, np.pi if free_goal else 0.1)
        if free_goal:
            span = reach
        q_default_lower = np.where(
            np.isfinite(limits.q.lower), limits.q.lower, np.minimum(start.q, goal.q) - reach
        )
        q_default_upper = np.where(
            np.isfinite(limits.q.upper), limits.q.upper, np.maximum(start.q, goal.q) + reach
        )
        speed = np.maximum(3.0 * span / total_time, 0.1)
        v_default_lower = np.where(np.isfinite(limits.v.lower), limits.v.lower, -speed)
        v_default_upper = np.where(np.isfinite(limits.v.upper), limits.v.upper, speed)
        q_box = self.bounds(block.q, ("search", "q"), q_default_lower, q_default_upper, "rad")
        v_box = self.bounds(block.v, ("search", "v"), v_default_lower, v_default_upper, "rad/s")
        for name, box in (("q", q_box), ("v", v_box)):
            bad = ~(np.isfinite(box.lower) & np.isfinite(box.upper))
            if bad.any():
                raise self.error(("search", name), "the search box must be finite")
        return q_box, v_box


def _or_inf(value: float | None) -> float:
    return float("inf") if value is None else float(value)


def _robot_spec(block: RobotBlock, document: YamlDocument) -> RobotSpec:
    urdf = None
    if block.urdf is not None:
        urdf = (document.path.parent / block.urdf).resolve()
    spacecraft = None
    if block.spacecraft is not None:
        spacecraft = SpacecraftSpec(
            mass=block.spacecraft.mass,
            inertia=np.array(block.spacecraft.inertia, dtype=np.float64),
            com=np.array(block.spacecraft.com, dtype=np.float64),
        )
    return RobotSpec(
        urdf=urdf,
        example=block.example,
        base=block.base,
        end_effector=block.end_effector,
        spacecraft=spacecraft,
    )


def _listed(values: FloatArray) -> list[float | None]:
    return [float(v) if np.isfinite(v) else None for v in values]


def _bounds_config(bounds: JointBounds) -> dict[str, list[float | None]]:
    return {"lower": _listed(bounds.lower), "upper": _listed(bounds.upper)}


def _finite_or_none(value: float) -> float | None:
    return float(value) if np.isfinite(value) else None


def _config(
    raw: ProblemFile,
    robot: Robot,
    spline: KnotSpline,
    limits: Limits,
    q_box: JointBounds,
    v_box: JointBounds,
    ga: dict[str, Any],
) -> dict[str, Any]:
    goal: dict[str, Any] = {k: getattr(spline.goal, k).tolist() for k in ("q", "v", "a")}
    target = raw.task.goal.end_effector
    if target is not None:  # its q: the initial guess of the final positions
        goal["end_effector"] = target.model_dump(mode="json", exclude_none=True)
    spacecraft = None
    if raw.robot.spacecraft is not None:
        spacecraft = raw.robot.spacecraft.model_dump(mode="json")
    return {
        "robot": {
            "urdf": str(robot.urdf_path),
            "example": raw.robot.example,
            "name": robot.name,
            "base": raw.robot.base,
            "end_effector": robot.ee_frame_name,
            "spacecraft": spacecraft,
            "joint_names": list(robot.joint_names),
            **link_radius_config(raw),
        },
        "task": {
            "start": {k: getattr(spline.start, k).tolist() for k in ("q", "v", "a")},
            "goal": goal,
            "knots": spline.n_knots,
            "durations": spline.durations.tolist(),
            **_vias_config(raw),
        },
        "limits": {
            "q": _bounds_config(limits.q),
            "v": _bounds_config(limits.v),
            "a": _bounds_config(limits.a),
            "tau": _bounds_config(limits.tau),
            "base_force": _finite_or_none(limits.base_force),
            "base_moment": _finite_or_none(limits.base_moment),
            "base_attitude": _finite_or_none(limits.base_attitude),
            "jerk": _bounds_config(limits.jerk),
            **_goal_limits(limits),
            **clearance_config(limits.clearance),
        },
        "objective": raw.objective,
        "search": {"q": _bounds_config(q_box), "v": _bounds_config(v_box)},
        "ga": ga,
        "sampling": {"per_segment": raw.sampling.per_segment},
        **zones_config(raw),
    }


def _vias_config(raw: ProblemFile) -> dict[str, Any]:
    """``task.via`` as read, when there are vias (else nothing)."""
    if not raw.task.via:
        return {}
    return {"via": [via.model_dump(mode="json", exclude_none=True) for via in raw.task.via]}


def _goal_limits(limits: Limits) -> dict[str, float | None]:
    """The end-effector goal's tolerances, when there is one (else nothing)."""
    if not np.isfinite(limits.end_effector_position):
        return {}
    return {
        "end_effector_position": limits.end_effector_position,
        "end_effector_orientation": _finite_or_none(limits.end_effector_orientation),
    }


def load_problem(path: Path, overrides: Sequence[Override] = ()) -> Problem:
    """Read a problem file, apply ``overrides`` (``--set``) to its data, validate and resolve.

    Raises:
        InputError: anything wrong with the file, its overrides or its robot, with file, line
            and field; an error that comes from an override names it instead of a line.
    """
    path = Path(path)
    document = read_yaml_mapping(path)
    if not overrides:
        return _resolve(path, document, ())
    try:
        return _resolve(path, apply_overrides(document, overrides), overrides)
    except InputError as exc:
        raise attribute_error(exc, overrides, path) from None


def _resolve(path: Path, document: YamlDocument, overrides: Sequence[Override]) -> Problem:
    """Validate the (edited) document and resolve it against its robot."""
    bad = first_bad_number(document.data)
    if bad is not None:
        where, message = bad
        raise InputError(
            message, file=path, line=document.line_of(where), field=format_field(where)
        )
    try:
        raw = ProblemFile.model_validate(document.data)
    except ValidationError as exc:
        raise validation_error(exc, document) from None
    try:
        robot = load_robot(_robot_spec(raw.robot, document), file=path)
    except InputError as exc:
        if exc.line is not None or exc.field is None or exc.file != str(path):
            raise
        where = tuple(exc.field.split("."))
        raise InputError(
            exc.message, file=path, line=document.line_of(where), field=exc.field
        ) from None
    listed = not (isinstance(raw.objective, str) and raw.objective in JERK_OBJECTIVES)
    # a jerk-time front is made of one-objective solves, which may stop at a target
    front = len(raw.objective_kinds) > 1 and TIME_OBJECTIVE not in raw.objective_kinds
    for name in ("target", "target_gap"):
        if front and getattr(raw.ga, name) is not None:
            raise InputError(
                f"a front has no single objective to stop at; leave ga.{name} out (or give "
                "one jerk objective)",
                file=path,
                line=document.line_of(("ga", name)),
                field=f"ga.{name}",
            )
    resolver = _Resolver(document, robot)
    start = resolver.state(raw.task.start, ("task", "start"))
    block = raw.task.goal.end_effector
    target = None if block is None else resolver.target(block)
    durations = resolver.durations(raw.task)
    free = (
        resolver.free_durations(raw.task.durations, raw.task.knots + 1)
        if isinstance(raw.task.durations, FreeDurationsBlock)
        else None
    )
    time_front = len(raw.objective_kinds) > 1 and TIME_OBJECTIVE in raw.objective_kinds
    trouble = target_durations_trouble(free, target is not None, bool(raw.task.via), time_front)
    if trouble is not None:
        raise resolver.error(*trouble)
    trouble = check_time_objectives(raw.objective_kinds, free)
    if trouble is not None:
        where, message = trouble
        raise resolver.error(where, message)
    limits = resolver.limits(raw.limits, target)
    resolver.check_state_in_limits(start, limits, ("task", "start"))
    # a free total: the box's default speeds are those of the shortest total
    shortest = float(durations.sum()) if free is None else free.total_min
    guess = None
    if target is None:
        goal_q = raw.task.goal.q
        assert goal_q is not None  # the schema asks for q or end_effector
        goal = resolver.state(
            StateBlock(q=goal_q, v=raw.task.goal.v, a=raw.task.goal.a), ("task", "goal")
        )
        resolver.check_state_in_limits(goal, limits, ("task", "goal"))
        q_box, v_box = resolver.search_box(raw.search, limits, start, goal, shortest)
    else:
        # the final positions are searched for: the box reaches a half turn where the joints
        # have no limits, and the initial guess is the free-floating IK's answer in it
        q_box, v_box = resolver.search_box(
            raw.search, limits, start, start, shortest, free_goal=True
        )
        guess = solve_inverse(robot, target, start.q, q_box.lower, q_box.upper)
        rest = np.zeros(robot.n_joints)
        goal = BoundaryState(q=guess.q, v=rest, a=rest)
    spline = KnotSpline(
        start=start,
        goal=goal,
        durations=durations,
        samples_per_segment=raw.sampling.per_segment,
        free_goal=target is not None,
    )
    vias = resolve_vias(resolver, raw.task.via, spline.knot_times, limits.q, robot.joint_names)
    if vias.poses:
        limits = replace(
            limits,
            via_position=vias.position_tolerances,
            via_orientation=vias.orientation_tolerances,
        )
    ga_config = raw.ga.resolved()
    config = _config(raw, robot, spline, limits, q_box, v_box, ga_config)
    if free is not None:
        config["task"]["free_durations"] = free.config()
    return Problem(
        path=path,
        robot=robot,
        spline=spline,
        limits=limits,
        objective=_jerk_objective(raw.objective_kinds),
        search_q=q_box,
        search_v=v_box,
        ga=raw.ga,
        config=config,
        overrides=recorded(overrides),
        objectives=raw.objective_kinds if listed else (),
        goal_pose=target,
        goal_start=None if guess is None else guess.errors,
        knot_q=vias.knot_q,
        via_poses=vias.poses,
        free_durations=free,
        clearance=problem_clearance(raw, robot, limits, path, document),
    )


def _jerk_objective(kinds: tuple[str, ...]) -> ObjectiveKind:
    """The first jerk objective of ``kinds``, or segment-peak-sum."""
    for kind in kinds:
        if kind in JERK_OBJECTIVES:
            return cast(ObjectiveKind, kind)
    return "segment-peak-sum"
