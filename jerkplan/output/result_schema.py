"""The schema of ``result.json``: pydantic models the writer builds and the reader validates.

Version rule (:data:`SCHEMA_VERSION`): ``schema_version`` is an integer. A file without it was
written before the key existed and reads as version 0; versions 0 to :data:`SCHEMA_VERSION`
read with these same models. The version goes up only when a key is renamed, removed or
changes meaning; adding a key does not change it (every object accepts keys it does not know,
and keeps them). A file with a higher version than this jerkplan knows is refused.

Strictness: every key the writer always writes is required, numbers must be finite (``null``
where the writer has nothing finite to say), integers must be integers, strings strings, and
per-joint lists must have one entry per joint of ``robot.joint_names``. Keys that only some
commands write (``bound``, ``polish``, ``source``, ``evaluations`` from ``solve``) are
optional; so are the ``ga`` keys beyond the search's settings, cost and history.
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Sequence
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import (
    BaseModel,
    ConfigDict,
    Discriminator,
    Field,
    Tag,
    ValidationError,
    model_validator,
)
from pydantic_core import InitErrorDetails, PydanticCustomError

from jerkplan.errors import InputError

SCHEMA_VERSION = 1
"""The version this jerkplan writes, and the highest it reads."""

MAX_DEPTH = 32
"""Deepest nesting of JSON objects and lists a result may have (the writer's is 5)."""

MAX_MAGNITUDE = 1e100
"""Largest magnitude of any number of a result (JSON or CSV): far beyond any physical value,
and small enough that the plots' arithmetic (squares, norms) cannot overflow."""

MAX_COUNT = 10**15
"""Largest count (population, generations, evaluations, ...) taken as meaningful."""

Status = Literal["feasible", "infeasible", "interrupted"]
Count = Annotated[int, Field(ge=0, le=MAX_COUNT)]
Name = Annotated[str, Field(min_length=1)]
NonNegative = Annotated[float, Field(ge=0.0)]


class _Part(BaseModel):
    """Base of every object of result.json: strict types, finite numbers, unknown keys kept."""

    model_config = ConfigDict(strict=True, allow_inf_nan=False, extra="allow", frozen=True)


class Objective(_Part):
    """The objective of the trajectory."""

    kind: Name = Field(description="objective kind of the problem, e.g. segment-peak-sum")
    value: float = Field(description="its exact value, in the kind's unit")


class Knots(_Part):
    """The m inter-knots: the trajectory's decision variables (``evaluate --knots`` reads them)."""

    time: list[float] = Field(description="m inter-knot times [s]")
    q: list[list[float]] = Field(description="m rows of n joint positions [rad]")
    v: list[list[float]] = Field(description="m rows of n joint velocities [rad/s]")
    goal_q: list[float] | None = Field(
        default=None,
        description="an end-effector goal's final joint positions [rad], n (searched for)",
    )


class LimitPeak(_Part):
    """Where a limit comes closest over the whole motion, and how that was found."""

    value: float = Field(description="the quantity there, in unit (a minimum for a lower side)")
    bound: float = Field(description="the bound it is held to, in unit")
    side: Literal["upper", "lower"] = Field(description="which bound")
    channel: Name = Field(description="the joint, or the limit kind for a norm or angle")
    time: float = Field(description="when [s]")
    method: Literal["exact", "located", "sampled"] = Field(
        description="exact: a polynomial extreme (q, v, a, jerk); located: a maximum of the "
        "exact dynamics found between samples by a bracketing search; sampled: a grid sample "
        "(a knot or an end of the motion)"
    )
    bracket: list[float] | None = Field(
        None, description="time bracket [s] of a located maximum: [start, end]"
    )
    margin_bound: float | None = Field(
        None,
        description="a lower bound of the margin over every instant from the samples' "
        "curvature (dynamic limits), in unit",
    )
    grid_margin: float | None = Field(
        None, description="the margin at the grid samples alone, in unit"
    )
    integrated_value: float | None = Field(
        None, description="base attitude: the maximum by error-controlled integration [rad]"
    )
    error_estimate: float | None = Field(
        None, description="base attitude: error estimate of integrated_value [rad]"
    )


class LimitEntry(_Part):
    """How the trajectory meets one limit kind of the problem."""

    worst_margin: float | None = Field(
        description="limit minus the worst value over the whole motion (every instant: "
        "see peak), in unit; negative = violated; null when not finite"
    )
    violated: bool = Field(description="whether the limit is broken beyond the tolerance")
    violation: float = Field(description="normalised violation, 0 = met")
    unit: str = Field(description="unit of worst_margin")
    peak: LimitPeak | None = Field(
        None, description="the continuous-time maximum: where, and how it was obtained"
    )


class Extremes(_Part):
    """Exact minimum and maximum of one quantity per joint, over the whole trajectory."""

    min: list[float] = Field(description="n per-joint minima")
    max: list[float] = Field(description="n per-joint maxima")


class ExactExtremes(_Part):
    """Exact extremes from the polynomials (not the samples)."""

    q: Extremes = Field(description="joint position [rad]")
    v: Extremes = Field(description="joint velocity [rad/s]")
    a: Extremes = Field(description="joint acceleration [rad/s^2]")


class Baseline(_Part):
    """The non-optimised reference trajectory."""

    objective: float = Field(description="its objective")
    description: str = Field(description="how it is built")


class History(_Part):
    """Per generation of the search; null where a value was not finite."""

    best: list[float | None] = Field(description="objective of the best individual")
    mean: list[float | None] = Field(description="mean objective of the population")
    best_violation: list[float | None] | None = Field(
        None, description="total violation of the best individual"
    )
    feasible_fraction: list[float | None] | None = Field(
        None, description="fraction of the population that meets every limit"
    )


class GaBlock(_Part):
    """The genetic search that produced the knots."""

    seed: Annotated[int, Field(ge=0)] = Field(description="seed of the run's random generator")
    preset: str | None = Field(None, description="GA preset that filled the settings")
    population: Count = Field(description="individuals per generation")
    generations: Count = Field(description="generations asked for")
    generations_run: Count | None = Field(None, description="generations actually run")
    evaluations: Count = Field(description="fitness evaluations done")
    stop_reason: str | None = Field(None, description="why the search stopped")
    best_objective: float | None = Field(None, description="objective of the GA's best")
    feasible: bool | None = Field(None, description="whether the GA's best meets every limit")
    settings: dict[str, Any] | None = Field(None, description="every GA setting, resolved")
    history: History


class RobotInfo(_Part):
    """The robot of the result."""

    name: Name = Field(description="robot name")
    joint_names: list[Name] = Field(min_length=1, description="the n joints, model order")


class JointBounds(_Part):
    """Per-joint bounds; null where a joint has none."""

    lower: list[float | None]
    upper: list[float | None]


class ConfigRobot(_Part):
    """The problem's robot, resolved."""

    urdf: str | None
    example: str | None
    name: Name
    base: str
    end_effector: str | None
    spacecraft: dict[str, Any] | None
    joint_names: list[Name]


class ConfigState(_Part):
    """A boundary state: n positions [rad], velocities [rad/s], accelerations [rad/s^2]."""

    q: list[float]
    v: list[float]
    a: list[float]


class ConfigTask(_Part):
    """The task: boundary states, inter-knot count and segment durations."""

    start: ConfigState
    goal: ConfigState
    knots: Annotated[int, Field(ge=1)]
    durations: list[Annotated[float, Field(gt=0.0)]] = Field(description="m+1 durations [s]")


class ConfigLimits(_Part):
    """Every limit of the problem; null (or all-null lists) = no limit."""

    q: JointBounds = Field(description="joint position [rad]")
    v: JointBounds = Field(description="joint velocity [rad/s]")
    a: JointBounds = Field(description="joint acceleration [rad/s^2]")
    tau: JointBounds = Field(description="joint torque [N m]")
    base_force: float | None = Field(description="norm of the force on the base [N]")
    base_moment: float | None = Field(description="norm of the moment on the base [N m]")
    base_attitude: float | None = Field(description="base attitude change [rad]")
    jerk: JointBounds | None = Field(None, description="joint jerk [rad/s^3]")


class ConfigSearch(_Part):
    """The box the search draws inter-knots from."""

    q: JointBounds
    v: JointBounds


class ConfigSampling(_Part):
    """The sampling of each segment."""

    per_segment: Annotated[int, Field(ge=2)]


class Config(_Part):
    """The problem as jerkplan understood it (``jerkplan validate --json`` prints the same)."""

    robot: ConfigRobot
    task: ConfigTask
    limits: ConfigLimits
    objective: Name | list[Name] = Field(
        description="the objective kind, or the list of a multi-objective problem"
    )
    search: ConfigSearch
    ga: dict[str, Any] = Field(description="every GA setting, resolved")
    sampling: ConfigSampling


class Versions(_Part):
    """Versions of the software that wrote the result."""

    jerkplan: str
    pinocchio: str
    numpy: str


class BoundInfo(_Part):
    """The certified kinematic lower bound (``solve``)."""

    status: str = Field(description="optimal, infeasible, or why there is no bound")
    value: float | None = Field(description="the bound, when there is one")
    message: str = Field(description="what the bound computation says")
    binding_family: str | None = Field(
        description="the limit family that makes the problem infeasible, if it is"
    )


class ProofInfo(_Part):
    """The branch and bound's proven lower bound (``solve --prove``)."""

    bound: float = Field(description="proven lower bound of every feasible objective")
    gap: float = Field(description="(incumbent - bound) / incumbent")
    tolerance: float = Field(description="the relative gap the tree stops at")
    nodes: Count = Field(description="boxes of knots bounded")
    open: Count = Field(description="boxes left unexplored when it stopped")
    proven: bool = Field(description="whether gap <= tolerance")
    incumbent: float = Field(description="the feasible objective the gap is measured against")
    relaxed: list[str] = Field(description="set limits the bound does not model")


class PolishInfo(_Part):
    """The local refinement of the GA's best (``solve`` with polish)."""

    objective_before: float = Field(description="objective of the GA's best")
    objective_after: float = Field(description="objective after the refinement")
    iterations: Count = Field(description="iterations run")
    accepted: Count = Field(description="steps accepted")
    message: str = Field(description="why it stopped")
    stop: str | None = Field(None, description="why the SLP stopped, as a code")
    hops: Count | None = Field(None, description="hops to a better vertex of the grid")
    restarts: Count | None = Field(None, description="SLSQP restarts")
    evaluations: Count | None = Field(None, description="trajectories the polish judged")


class RestorationInfo(_Part):
    """The feasibility restoration of the solve's start (``solve``)."""

    feasible: bool = Field(description="whether it reached a point that meets every limit")
    violation_before: NonNegative = Field(description="largest normalised violation before")
    violation_after: NonNegative = Field(description="largest normalised violation after")
    iterations: Count = Field(description="linear programmes solved")
    evaluations: Count = Field(description="trajectories evaluated")
    message: str = Field(description="why it stopped")


class BrokenLimit(_Part):
    """A limit the written (least-violating) trajectory breaks."""

    kind: Name = Field(description="limit kind, e.g. tau or base_moment")
    quantity: str = Field(description="what it bounds, in words")
    violation: NonNegative = Field(description="largest normalised violation")
    excess: float = Field(description="worst sampled value beyond the limit, in unit")
    unit: str = Field(description="unit of excess")


class TimeUpperBound(_Part):
    """The shortest total found (objective ``time``)."""

    value: float | None = Field(description="a total at which the motion meets every limit [s]")
    meaning: str = Field(description="what the value is, in words")


class TimeLowerBound(_Part):
    """The kinematic total below which no knots meet the kinematic limits."""

    value: float = Field(description="the linear programme's infeasible total [s] (0 = none)")
    certified: bool = Field(description="whether it bounds every motion of the problem")
    limits: str = Field(description="the limits it sees")
    meaning: str = Field(description="what the value is, in words")


class TieBreaker(_Part):
    """The jerk objective of the written motion at the shortest total."""

    kind: Name = Field(description="the jerk objective kind")
    value: float | None = Field(description="its value, or null without a feasible motion")


class TimeStep(_Part):
    """One total the outer search judged."""

    total: float = Field(description="the total [s]")
    feasible: bool = Field(description="whether a motion met every limit there")
    how: Literal["lp", "scaled", "solve"] = Field(
        description="lp: the kinematic bisection; scaled: a feasible motion time-scaled and "
        "judged; solve: a solve's answer judged"
    )


class SplitSearchInfo(_Part):
    """The search of a free split (``split: free``)."""

    seed: Annotated[int, Field(ge=0)] = Field(description="seed of its random starts")
    scored: Count = Field(description="splits scored")
    floor: float = Field(description="the smallest fraction allowed")
    best_score: float | None = Field(description="best split's cheap shortest total [s]")
    even_score: float | None = Field(description="even split's cheap shortest total [s]")
    chosen: Literal["searched", "even"] = Field(description="which split was written")


class PinnedDurations(_Part):
    """Durations pinned by vias: at total T they are ``offset + T slope``."""

    offset: list[float] = Field(description="the m+1 offsets [s]")
    slope: list[float] = Field(description="the m+1 slopes (fractions of T)")
    smallest: float = Field(description="the smallest total allowed [s]")
    meaning: str


class TimeInfo(_Part):
    """The outer search over the total duration (objective ``time``, alone or in a front)."""

    total: float | None = Field(description="the shortest total found [s], null if none")
    durations: list[float] | None = Field(description="its m+1 durations [s]")
    split: Literal["even", "given", "free"] = Field(description="how the total is split")
    fractions: list[float] = Field(description="the m+1 fractions of the split")
    upper_bound: TimeUpperBound
    lower_bound: TimeLowerBound
    tolerance: float = Field(description="relative tolerance of the bisections")
    bracketed: bool = Field(description="whether the two bounds are within tolerance")
    search_failed_at: float | None = Field(
        description="the largest total at which a solve found nothing [s] (no proof)"
    )
    tie_breaker: TieBreaker
    solves: Count = Field(description="solves run, the tie-breaker included")
    evaluations: Count = Field(description="trajectories evaluated by the solves")
    programmes: Count = Field(description="linear programmes of the kinematic bisection")
    judgements: Count = Field(description="exact judgements of time-scaled motions")
    steps: list[TimeStep] = Field(description="every total judged, in order")
    split_search: SplitSearchInfo | None = Field(None, description="a free split's search")
    front_totals: list[float] | None = Field(
        None, description="a jerk-time front: the totals it was solved at [s]"
    )
    front_durations_of_point: str | None = Field(
        None, description="a jerk-time front: how a point's durations follow from its total"
    )
    pinned: PinnedDurations | None = Field(None, description="durations pinned by vias")


class EvaluatedTime(_Part):
    """The durations an ``evaluate`` of a problem with the time objective judged the knots
    at: the ones they were planned at (read with them), not searched."""

    total: float = Field(description="the total of the durations [s]")
    durations: list[float] = Field(description="the m+1 durations [s]")
    split: Literal["even", "given", "free"] = Field(description="the problem's split")
    fractions: list[float] = Field(description="the m+1 fractions of the total")
    tie_breaker: TieBreaker = Field(description="the jerk objective of the knots there")
    source: Literal["knots"] = Field(description="knots: durations read with the knots")
    meaning: str = Field(description="what the durations are, in words")


class ShortestKinematic(_Part):
    """The shortest total at which the kinematic limits can be met (split kept)."""

    feasible_total: float | None = Field(None, description="a total that meets them [s]")
    infeasible_total: float | None = Field(None, description="a total that cannot [s]")
    certified: bool | None = Field(None, description="whether the bracket is monotone")
    fractions: list[float] | None = Field(None, description="the split kept")
    error: str | None = Field(None, description="why the bisection failed, instead")


class FamilyVerdict(_Part):
    """One combination of kinematic families and whether knots meet it."""

    families: list[Name]
    met_on_grid: bool = Field(description="whether knots meet it at the samples")


class KinematicDiagnosisInfo(_Part):
    """Why no knots meet the kinematic limits (``diagnosis`` of a proved-infeasible solve)."""

    families: list[Name] = Field(description="the set kinematic families")
    box_alone_met: bool = Field(description="whether knots in the search box exist at all")
    cannot_be_met_alone: list[Name] = Field(description="families no knots meet alone")
    cannot_be_met_together: list[list[Name]] = Field(
        description="smallest combinations no knots meet (each proper subset met)"
    )
    combinations: list[FamilyVerdict] = Field(description="every combination decided")
    shortest_kinematic_duration: ShortestKinematic | None
    dynamic: str = Field(description="what is said of the dynamic limits")
    programmes: Count = Field(description="linear programmes solved")


class TimeScalingInfo(_Part):
    """The written motion slowed down until it meets every limit."""

    total: float | None = Field(description="the total at which it does [s], or null")
    why_not: str | None = Field(None, description="why time scaling does not apply")
    scale: float | None = Field(None, description="the factor on every duration")
    infeasible_scale: float | None = Field(None, description="the largest factor that fails")
    meaning: str | None = Field(None, description="what the total is, in words")
    judgements: Count | None = Field(None, description="exact judgements spent")
    tolerance: float | None = Field(None, description="the judgement's tolerance")


class DynamicDiagnosisInfo(_Part):
    """The limits an infeasible answer breaks (``diagnosis`` of a search that met none)."""

    not_met_within_budget: list[Name] = Field(description="the limit kinds broken")
    meaning: str = Field(description="what that says, in words")
    time_scaling: TimeScalingInfo | None


class FrontEnd(_Part):
    """The best point of a front in one objective."""

    point: Annotated[int, Field(ge=0)] = Field(description="its row in the front CSV")
    values: list[float] = Field(description="its objective values, in their units")


class FrontHistory(_Part):
    """Per generation of a front search."""

    hypervolume: list[float] = Field(description="hypervolume of the front so far")
    front_size: list[Count] = Field(description="points on the front so far")
    evaluations: list[Count] = Field(description="evaluations so far")


class FrontInfo(_Part):
    """A multi-objective solve's front, as seen from its picked point (``solve``).

    The keys after ``jerk_objective`` are optional: files written before them lack them.
    """

    objectives: list[Name] = Field(min_length=1, description="the objective kinds (M)")
    units: list[str] = Field(description="their SI units (M)")
    file: str = Field(description="the front CSV's name")
    size: Annotated[int, Field(ge=1)] = Field(description="points on the front (F)")
    feasible: bool = Field(description="whether the points meet every limit")
    pick: Annotated[int, Field(ge=0)] | None = Field(None, description="this point's row")
    knee: Annotated[int, Field(ge=0)] = Field(description="the knee's row")
    values: list[float] | None = Field(None, description="this point's objective values")
    ends: dict[Name, FrontEnd] = Field(description="objective kind -> its best point")
    hypervolume: float | None = Field(None, description="of the front against reference")
    reference: list[float] | None = Field(None, description="the hypervolume's reference")
    jerk_objective: Name = Field(description="the problem's jerk objective")
    jerk_lower_bound: float | None = Field(None, description="its LP lower bound")
    jerk_optimum: float | None = Field(None, description="its LP-certified optimum")
    seeded: list[str] | None = Field(None, description="what the initial population held")
    polished_jerk_end: bool = Field(False, description="the jerk end was polished")
    problem: str | None = Field(None, description="the problem file's name")
    history: FrontHistory | None = Field(None, description="per generation of the search")


def _time_kind(value: object) -> str:
    """Which ``time`` block ``value`` is: ``knots`` (an evaluate's, `EvaluatedTime`) when its
    ``source`` says so, else ``search`` (a solve's outer search, `TimeInfo`)."""
    source = value.get("source") if isinstance(value, dict) else getattr(value, "source", None)
    return "knots" if source == "knots" else "search"


TimeBlock = Annotated[
    Annotated[TimeInfo, Tag("search")] | Annotated[EvaluatedTime, Tag("knots")],
    Discriminator(_time_kind),
]
"""result.json's ``time``: a solve's search over durations (`TimeInfo`), or the durations an
``evaluate`` judged the knots at (`EvaluatedTime`, ``source: knots``)."""

TAGGED_FIELDS = frozenset({"time"})
"""Top-level keys whose validation errors carry the union's tag after the key (dropped from
the field path an error names)."""

DiagnosisInfo = KinematicDiagnosisInfo | DynamicDiagnosisInfo
"""result.json's ``diagnosis``: of a kinematically infeasible problem, or of an answer the
search could not make meet its limits."""


class ResultFile(_Part):
    """The whole ``result.json``, beside the trajectory CSV with the same stem."""

    model_config = ConfigDict(
        strict=True,
        allow_inf_nan=False,
        extra="allow",
        frozen=True,
        title="jerkplan result",
        json_schema_extra={"x-jerkplan-schema-version": SCHEMA_VERSION},
    )

    schema_version: Annotated[int, Field(ge=0, le=SCHEMA_VERSION)] = Field(
        0,
        description="format version; absent in files written before it existed (read as 0)",
    )
    status: Status = Field(description="feasible, infeasible, or interrupted (Ctrl-C)")
    command: Name = Field(description="the command that wrote it: solve, evaluate or bound")
    objective: Objective
    knots: Knots
    limits: dict[Name, LimitEntry] = Field(description="one entry per limit kind that is set")
    exact_extremes: ExactExtremes
    baseline: Baseline
    lower_bound: float | None = Field(description="certified lower bound of the objective")
    gap: float | None = Field(description="(objective - lower_bound) / lower_bound")
    certified: bool = Field(description="whether the result is proved globally optimal")
    ga: GaBlock | None = Field(description="the search; null when there was none")
    robot: RobotInfo
    config: Config
    versions: Versions
    wall_time_s: NonNegative = Field(description="seconds the command took")
    bound: BoundInfo | None = Field(None, description="the lower bound's details (solve)")
    polish: PolishInfo | None = Field(None, description="the refinement (solve); null if none")
    source: str | None = Field(None, description="where the knots came from (solve)")
    evaluations: Count | None = Field(None, description="fitness evaluations in all (solve)")
    front: FrontInfo | None = Field(None, description="a multi-objective solve's front")
    overrides: dict[str, Any] | None = Field(
        None, description="the --set overrides applied to the problem file: PATH -> value"
    )
    stop_reason: str | None = Field(None, description="why the solve stopped (solve)")
    restoration: RestorationInfo | None = Field(
        None, description="the feasibility restoration of the start (solve); null if none"
    )
    proof: ProofInfo | None = Field(
        None, description="the branch and bound's proven bound (solve --prove); absent if none"
    )
    proof_skipped: str | None = Field(
        None, description="why the solve ran no branch and bound (solve); absent if it ran one"
    )
    infeasible_limits: list[BrokenLimit] | None = Field(
        None, description="the limits an infeasible result breaks, worst first (solve)"
    )
    time: TimeBlock | None = Field(
        None,
        description="the outer search over durations (objective time), or the durations an "
        "evaluate judged the knots at (source knots); absent if none",
    )
    diagnosis: DiagnosisInfo | None = Field(
        None, description="why an infeasible one-objective solve is infeasible (solve)"
    )

    @property
    def joint_names(self) -> tuple[str, ...]:
        """The n joints, model order."""
        return tuple(self.robot.joint_names)

    @model_validator(mode="after")
    def _consistent(self) -> ResultFile:
        """Per-joint lists have n entries, per-knot lists m; the config agrees with robot."""
        n = len(self.robot.joint_names)
        m = len(self.knots.time)
        errors: list[InitErrorDetails] = []

        def length(
            loc: tuple[str | int, ...], values: Sequence[object], size: int, what: str
        ) -> None:
            if len(values) != size:
                found = len(values)
                errors.append(_error(loc, f"expected {size} entries ({what}), found {found}"))

        for key in ("q", "v"):
            rows: list[list[float]] = getattr(self.knots, key)
            length(("knots", key), rows, m, "one row per inter-knot time")
            for i, row in enumerate(rows):
                length(("knots", key, i), row, n, "one per joint")
        for key in ("q", "v", "a"):
            extremes: Extremes = getattr(self.exact_extremes, key)
            for end in ("min", "max"):
                length(("exact_extremes", key, end), getattr(extremes, end), n, "one per joint")
        config = self.config
        if config.robot.joint_names != self.robot.joint_names:
            errors.append(
                _error(("config", "robot", "joint_names"), "differs from robot.joint_names")
            )
        for state in ("start", "goal"):
            for key in ("q", "v", "a"):
                values = getattr(getattr(config.task, state), key)
                length(("config", "task", state, key), values, n, "one per joint")
        length(("config", "task", "durations"), config.task.durations, m + 1, "one per segment")
        blocks = [("limits", k, getattr(config.limits, k)) for k in ("q", "v", "a", "tau")]
        blocks += [("search", k, getattr(config.search, k)) for k in ("q", "v")]
        for block, key, bounds in blocks:
            for end in ("lower", "upper"):
                length(("config", block, key, end), getattr(bounds, end), n, "one per joint")
        if errors:
            raise ValidationError.from_exception_data(type(self).__name__, errors[:1])
        return self


def _error(loc: tuple[str | int, ...], message: str) -> InitErrorDetails:
    return InitErrorDetails(
        type=PydanticCustomError("jerkplan_result", message), loc=loc, input=None
    )


# ------------------------------------------------------------------------------------ reading


def dotted(loc: Sequence[str | int]) -> str:
    """``("knots", "q", 1, 0)`` -> ``knots.q[1][0]``."""
    out = ""
    for part in loc:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out


def _shown(value: object) -> str:
    text = json.dumps(value) if isinstance(value, str | bool) or value is None else repr(value)
    if isinstance(value, dict):
        text = "an object"
    elif isinstance(value, list):
        text = f"a list of {len(value)}"
    return text if len(text) <= 40 else text[:39] + "…"


_STRING = re.compile(r'"(?:[^"\\]|\\.)*"')


def check_depth(text: str, path: Path, limit: int = MAX_DEPTH) -> None:
    """Refuse JSON nested deeper than ``limit`` before parsing it (no RecursionError)."""
    depth = 0
    for char in _STRING.sub("", text):
        if char in "[{":
            depth += 1
            if depth > limit:
                raise InputError(
                    f"JSON nested deeper than {limit} levels: not a jerkplan result", file=path
                )
        elif char in "]}":
            depth -= 1


def _first_unusable(
    value: object, loc: tuple[str | int, ...] = ()
) -> tuple[tuple[str | int, ...], str] | None:
    """Where the first NaN, infinity or absurdly large number of a parsed document is."""
    if isinstance(value, bool):
        return None
    if isinstance(value, float) and not math.isfinite(value):
        return loc, "expected a finite number, found NaN or infinity (or beyond a double's range)"
    if isinstance(value, int | float) and abs(value) > MAX_MAGNITUDE:
        return loc, f"expected a number of magnitude at most {MAX_MAGNITUDE:g}, found {value:.3g}"
    items: list[tuple[str | int, object]] = []
    if isinstance(value, dict):
        items = [(str(key), item) for key, item in value.items()]
    elif isinstance(value, list):
        items = list(enumerate(value))
    for key, item in items:
        found = _first_unusable(item, (*loc, key))
        if found is not None:
            return found
    return None


def _integer(text: str) -> int | float:
    """A JSON integer; one too long to be meaningful becomes inf, reported at its field."""
    return int(text) if len(text) <= 100 else math.inf


def parse_result_json(text: str, path: Path) -> ResultFile:
    """Validate the text of a result.json.

    Raises:
        InputError: not JSON (with its line), nested too deep, a NaN or infinity or a number
            too large to hold, a ``schema_version`` this jerkplan does not read, or any key
            missing or of the wrong type (``field`` = its dotted path).
    """
    check_depth(text, path)
    try:
        doc = json.loads(text, parse_int=_integer)
    except json.JSONDecodeError as exc:
        raise InputError(f"not valid JSON: {exc.msg}", file=path, line=exc.lineno) from None
    except (ValueError, RecursionError) as exc:  # e.g. an integer of more than 4300 digits
        raise InputError(f"not a usable JSON document: {exc}", file=path) from None
    return result_from_document(doc, path)


def result_from_document(doc: object, path: Path) -> ResultFile:
    """Validate a parsed result.json (see :func:`parse_result_json`)."""
    if not isinstance(doc, dict):
        raise InputError(f"expected a JSON object at the top level, found {_shown(doc)}", file=path)
    version = doc.get("schema_version", 0)
    if isinstance(version, bool) or not isinstance(version, int) or version < 0:
        raise InputError(
            f"expected a non-negative integer, found {_shown(version)}",
            file=path,
            field="schema_version",
        )
    if version > SCHEMA_VERSION:
        raise InputError(
            f"result format version {version} is newer than this jerkplan reads "
            f"(up to {SCHEMA_VERSION}): upgrade jerkplan to read it",
            file=path,
            field="schema_version",
        )
    unusable = _first_unusable(doc)
    if unusable is not None:
        raise InputError(unusable[1], file=path, field=dotted(unusable[0]))
    try:
        return ResultFile.model_validate(doc)
    except ValidationError as exc:
        first = exc.errors(include_url=False)[0]
        loc = tuple(first["loc"])
        if len(loc) > 2 and loc[0] in TAGGED_FIELDS:
            loc = (loc[0], *loc[2:])  # the union's tag is no key of the file
        field = dotted(loc) or None
        message = first["msg"]
        if first["type"] == "missing":
            message = "missing: a jerkplan result always has this key"
        elif not str(first["type"]).startswith("jerkplan_"):
            message = f"{message}, found {_shown(first.get('input'))}"
        raise InputError(message, file=path, field=field) from None


def result_json_bytes(document: ResultFile) -> bytes:
    """The bytes of ``result.json``: two-space indent, no NaN or infinity, final newline."""
    data = document.model_dump(mode="json", exclude_unset=True)
    return (json.dumps(data, indent=2, allow_nan=False) + "\n").encode("utf-8")
