"""Read a jerkplan result back: the trajectory CSV and, if present, the JSON summary beside it.

The reader is the inverse of the CSV and JSON writers (see ``shared/design/interfaces.md``) and
the only way the plots see a result. It validates what it reads once, so that the figures can
trust it: a file that is not a jerkplan CSV raises :class:`~jerkplan.errors.InputError` naming
the file, the line and the column, and nothing is drawn.

Columns (one row per sample, SI units, radians; ``<j>`` are the joint names in model order)::

    time, segment, q_<j>, qd_<j>, qdd_<j>, jerk_<j>          # always
    tau_<j>, base_px..pz, base_qx..qw, base_force, base_moment, base_attitude,
    ee_px..pz, manipulability, baseline_jerk_<j>             # optional groups

An optional group is either complete or absent; unknown extra columns are ignored, so that
writers may add columns without breaking old readers.
"""

from __future__ import annotations

import csv
import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, NoReturn

import numpy as np
from numpy.typing import NDArray

from jerkplan.errors import InputError

FloatArray = NDArray[np.float64]

#: Per-joint column groups: prefix -> meaning. ``q_`` defines the joints and their order.
REQUIRED_JOINT_PREFIXES = ("q_", "qd_", "qdd_", "jerk_")
OPTIONAL_JOINT_PREFIXES = ("tau_", "baseline_jerk_")
#: Fixed-name optional groups; a group is all-or-nothing.
BASE_POSITION_COLUMNS = ("base_px", "base_py", "base_pz")
BASE_QUATERNION_COLUMNS = ("base_qx", "base_qy", "base_qz", "base_qw")
EE_POSITION_COLUMNS = ("ee_px", "ee_py", "ee_pz")
SCALAR_COLUMNS = ("base_force", "base_moment", "base_attitude", "manipulability")
#: Limit kinds of ``config.limits`` that are per joint, and the CSV quantity each bounds.
JOINT_LIMIT_KINDS = ("q", "v", "a", "tau")


@dataclass(frozen=True)
class JointLimits:
    """Per-joint lower and upper bounds of one quantity.

    Attributes:
        lower: shape (n,), in the quantity's SI unit; NaN where a joint has no lower bound.
        upper: shape (n,), same; NaN where a joint has no upper bound.
    """

    lower: FloatArray
    upper: FloatArray


@dataclass(frozen=True)
class ResultSummary:
    """What the plots use from ``result.json``; every part is optional (None when absent).

    Attributes:
        path: the JSON file read.
        status: ``feasible`` | ``infeasible`` | ``interrupted`` (or whatever the file says).
        objective_kind, objective_value: the objective's name and value (jerk units, rad/s^3
            or its integral, depending on the kind).
        knot_times: shape (m,), s, the inter-knot times from ``knots.time``.
        baseline_objective, baseline_description: the baseline trajectory's objective and what
            it is.
        lower_bound: a proven lower bound of the objective, when known.
        ga_seed, ga_population, ga_generations, ga_evaluations: the search's settings and cost.
        history_best, history_mean: shape (G,), objective of the best individual and the
            population mean per generation; None when the result has no search history.
        joint_limits: ``q`` [rad], ``v`` [rad/s], ``a`` [rad/s^2], ``tau`` [N m] -> limits;
            only the kinds the file gives.
        base_force_limit [N], base_moment_limit [N m], base_attitude_limit [rad]: norm limits.
        durations: shape (m+1,), s, the segment durations.
        robot_name: the robot's name.
        joint_names: the joint names in model order, as the JSON gives them.
    """

    path: Path
    status: str | None = None
    objective_kind: str | None = None
    objective_value: float | None = None
    knot_times: FloatArray | None = None
    baseline_objective: float | None = None
    baseline_description: str | None = None
    lower_bound: float | None = None
    ga_seed: int | None = None
    ga_population: int | None = None
    ga_generations: int | None = None
    ga_evaluations: int | None = None
    history_best: FloatArray | None = None
    history_mean: FloatArray | None = None
    joint_limits: Mapping[str, JointLimits] = field(default_factory=dict)
    base_force_limit: float | None = None
    base_moment_limit: float | None = None
    base_attitude_limit: float | None = None
    durations: FloatArray | None = None
    robot_name: str | None = None
    joint_names: tuple[str, ...] | None = None


@dataclass(frozen=True)
class ResultData:
    """One jerkplan result, as read from its CSV (and JSON, if any).

    N samples, n joints. Knot times appear twice (last sample of one segment, first of the
    next), so ``time`` is non-decreasing, not increasing.

    Attributes:
        csv_path: the CSV read.
        joint_names: the n joint names, model order, from the ``q_<j>`` headers.
        time: shape (N,), s.
        segment: shape (N,), int, segment index of each sample (0..m).
        q, qd, qdd, jerk: shape (N, n); rad, rad/s, rad/s^2, rad/s^3.
        tau: shape (N, n), N m, or None.
        base_position: shape (N, 3), m, base frame origin in the inertial frame, or None.
        base_quaternion: shape (N, 4), (x, y, z, w), base orientation, or None.
        base_force: shape (N,), N, norm of the force on the base, or None.
        base_moment: shape (N,), N m, norm of the moment about the base centre of mass, or None.
        base_attitude: shape (N,), rad, attitude change of the base, or None.
        ee_position: shape (N, 3), m, end-effector origin in the inertial frame, or None.
        manipulability: shape (N,), free-floating manipulability, or None.
        baseline_jerk: shape (N, n), rad/s^3, the baseline trajectory's jerk, or None.
        summary: the JSON summary beside the CSV, or None when there is none.
        blank: optional column groups present in the CSV but all NaN, hence None here
            (``tau_<j>``, ``base_p*``, ``base_q*``, ``ee_p*``, ``baseline_jerk_<j>`` or the
            scalar column's name).
    """

    csv_path: Path
    joint_names: tuple[str, ...]
    time: FloatArray
    segment: NDArray[np.int64]
    q: FloatArray
    qd: FloatArray
    qdd: FloatArray
    jerk: FloatArray
    tau: FloatArray | None = None
    base_position: FloatArray | None = None
    base_quaternion: FloatArray | None = None
    base_force: FloatArray | None = None
    base_moment: FloatArray | None = None
    base_attitude: FloatArray | None = None
    ee_position: FloatArray | None = None
    manipulability: FloatArray | None = None
    baseline_jerk: FloatArray | None = None
    summary: ResultSummary | None = None
    blank: frozenset[str] = frozenset()

    @property
    def n_joints(self) -> int:
        """Number of joints n."""
        return len(self.joint_names)

    @property
    def knot_times(self) -> FloatArray:
        """Shape (k,), s: the times where ``segment`` changes, else the JSON's knot times."""
        change = np.flatnonzero(np.diff(self.segment) != 0) + 1
        if change.size:
            return np.asarray(self.time[change], dtype=np.float64)
        if self.summary is not None and self.summary.knot_times is not None:
            return self.summary.knot_times
        return np.empty(0, dtype=np.float64)


# --------------------------------------------------------------------------------------- CSV


def read_result(csv_path: Path) -> ResultData:
    """Read a trajectory CSV and the JSON summary beside it (same stem, ``.json``), if any.

    Args:
        csv_path: the CSV written by ``jerkplan solve`` / ``evaluate``.

    Returns:
        The validated result.

    Raises:
        InputError: the file is missing, empty, not text, has no ``time``/``segment``/``q_<j>``
            columns or an incomplete column group (``field`` = the missing column), a
            non-numeric cell or a ragged row (``line`` = the 1-based line in the file), a time
            or segment index that decreases; or the JSON beside it is malformed.
    """
    csv_path = Path(csv_path)
    header, rows, lines = _read_table(csv_path)
    columns = _parse_columns(csv_path, header)
    if not rows:
        raise InputError("no sample rows after the header", file=csv_path, line=1)
    table = _to_numbers(csv_path, header, rows, lines)

    def col(name: str) -> FloatArray:
        return np.ascontiguousarray(table[:, columns[name]])

    def joint_block(prefix: str, joints: Sequence[str]) -> FloatArray:
        return np.ascontiguousarray(table[:, [columns[prefix + j] for j in joints]])

    joints = tuple(name[2:] for name in header if name.startswith("q_"))
    time = col("time")
    segment_f = col("segment")
    _check_time_and_segment(csv_path, time, segment_f, lines)
    segment = segment_f.astype(np.int64)

    present = {p: _joint_group(csv_path, columns, p, joints) for p in OPTIONAL_JOINT_PREFIXES}
    for prefix in REQUIRED_JOINT_PREFIXES:
        if not _joint_group(csv_path, columns, prefix, joints):
            raise InputError(
                f"no column {prefix}{joints[0]!s}: a jerkplan CSV has {prefix}<joint> for "
                f"every joint {list(joints)}",
                file=csv_path,
                field=f"{prefix}{joints[0]}",
            )

    def group(names: Sequence[str]) -> FloatArray | None:
        found = [n for n in names if n in columns]
        if not found:
            return None
        missing = [n for n in names if n not in columns]
        if missing:
            raise InputError(
                f"column {missing[0]} is missing while {found[0]} is present "
                f"(expected all of {', '.join(names)})",
                file=csv_path,
                field=missing[0],
            )
        return np.ascontiguousarray(table[:, [columns[n] for n in names]])

    def scalar(name: str) -> FloatArray | None:
        return col(name) if name in columns else None

    blank: set[str] = set()

    def filled(values: FloatArray | None, label: str) -> FloatArray | None:
        """None for a group that holds no number at all (a writer's "not computed")."""
        if values is not None and bool(np.all(np.isnan(values))):
            blank.add(label)
            return None
        return values

    summary = read_summary(csv_path.with_suffix(".json"), joints)
    return ResultData(
        csv_path=csv_path,
        joint_names=joints,
        time=time,
        segment=segment,
        q=joint_block("q_", joints),
        qd=joint_block("qd_", joints),
        qdd=joint_block("qdd_", joints),
        jerk=joint_block("jerk_", joints),
        tau=filled(joint_block("tau_", joints) if present["tau_"] else None, "tau_<j>"),
        base_position=filled(group(BASE_POSITION_COLUMNS), "base_p*"),
        base_quaternion=filled(group(BASE_QUATERNION_COLUMNS), "base_q*"),
        base_force=filled(scalar("base_force"), "base_force"),
        base_moment=filled(scalar("base_moment"), "base_moment"),
        base_attitude=filled(scalar("base_attitude"), "base_attitude"),
        ee_position=filled(group(EE_POSITION_COLUMNS), "ee_p*"),
        manipulability=filled(scalar("manipulability"), "manipulability"),
        baseline_jerk=filled(
            joint_block("baseline_jerk_", joints) if present["baseline_jerk_"] else None,
            "baseline_jerk_<j>",
        ),
        summary=summary,
        blank=frozenset(blank),
    )


def _read_table(path: Path) -> tuple[list[str], list[list[str]], list[int]]:
    """Header, data rows and the 1-based file line of each row; blank lines are skipped."""
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError("no such file", file=path) from None
    except IsADirectoryError:
        raise InputError("is a folder, expected a result CSV file", file=path) from None
    except UnicodeDecodeError:
        raise InputError("not a text file, expected a result CSV", file=path) from None
    except OSError as exc:
        raise InputError(f"cannot read: {exc.strerror}", file=path) from None
    if "\x00" in text:
        raise InputError("not a text file, expected a result CSV", file=path)
    reader = csv.reader(text.splitlines())
    header: list[str] | None = None
    rows: list[list[str]] = []
    lines: list[int] = []
    try:
        for record in reader:
            if not record or all(not cell.strip() for cell in record):
                continue
            if header is None:
                header = [cell.strip() for cell in record]
            else:
                rows.append(record)
                lines.append(reader.line_num)
    except csv.Error as exc:
        raise InputError(f"not a CSV: {exc}", file=path, line=reader.line_num) from None
    if header is None:
        raise InputError("empty file, expected a header row and sample rows", file=path)
    return header, rows, lines


def _parse_columns(path: Path, header: list[str]) -> dict[str, int]:
    """Column name -> index; checks names are unique and the required ones are there."""
    columns: dict[str, int] = {}
    for index, name in enumerate(header):
        if not name:
            raise InputError(f"column {index + 1} has an empty name", file=path, line=1)
        if name in columns:
            raise InputError("column appears twice in the header", file=path, line=1, field=name)
        columns[name] = index
    for name in ("time", "segment"):
        if name not in columns:
            shown = ", ".join(header[:4]) + (", ..." if len(header) > 4 else "")
            raise InputError(
                f"no '{name}' column: not a jerkplan result CSV (header: {shown})",
                file=path,
                line=1,
                field=name,
            )
    if not any(name.startswith("q_") and len(name) > 2 for name in header):
        raise InputError(
            "no joint position columns q_<joint>: not a jerkplan result CSV",
            file=path,
            line=1,
            field="q_<joint>",
        )
    return columns


def _to_numbers(
    path: Path, header: list[str], rows: list[list[str]], lines: list[int]
) -> FloatArray:
    """Shape (N, columns): every cell as a float (``nan``/``inf`` accepted, text is not)."""
    width = len(header)
    table = np.empty((len(rows), width), dtype=np.float64)
    for r, (row, line) in enumerate(zip(rows, lines, strict=True)):
        if len(row) != width:
            raise InputError(
                f"row has {len(row)} cells, the header has {width} columns",
                file=path,
                line=line,
            )
        for c, cell in enumerate(row):
            try:
                table[r, c] = float(cell)
            except ValueError:
                raise InputError(
                    f"expected a number, found {cell.strip()!r}",
                    file=path,
                    line=line,
                    field=header[c],
                ) from None
    return table


def _check_time_and_segment(
    path: Path, time: FloatArray, segment: FloatArray, lines: list[int]
) -> None:
    """Time finite and non-decreasing; segment a non-negative, non-decreasing integer."""
    for name, values in (("time", time), ("segment", segment)):
        bad = np.flatnonzero(~np.isfinite(values))
        if bad.size:
            raise InputError(
                f"expected a finite number, found {values[bad[0]]}",
                file=path,
                line=lines[bad[0]],
                field=name,
            )
    bad = np.flatnonzero((segment != np.round(segment)) | (segment < 0))
    if bad.size:
        raise InputError(
            f"expected a segment index 0, 1, 2, ..., found {segment[bad[0]]:g}",
            file=path,
            line=lines[bad[0]],
            field="segment",
        )
    for name, values, unit in (("time", time, " s"), ("segment", segment, "")):
        drop = np.flatnonzero(np.diff(values) < 0)
        if drop.size:
            i = int(drop[0]) + 1
            raise InputError(
                f"{name} decreases from {values[i - 1]:g}{unit} to {values[i]:g}{unit}; "
                "samples must be in time order",
                file=path,
                line=lines[i],
                field=name,
            )


def _joint_group(
    path: Path, columns: Mapping[str, int], prefix: str, joints: Sequence[str]
) -> bool:
    """True when every ``prefix<j>`` column exists, False when none does; error when some do."""
    have = [prefix + j in columns for j in joints]
    if all(have):
        return True
    if any(have):
        missing = next(prefix + j for j, h in zip(joints, have, strict=True) if not h)
        raise InputError(
            f"column {missing} is missing while other {prefix}<joint> columns are present",
            file=path,
            field=missing,
        )
    return False


# -------------------------------------------------------------------------------------- JSON


def read_summary(json_path: Path, joint_names: Sequence[str]) -> ResultSummary | None:
    """Read the JSON summary; None when the file does not exist.

    Missing keys are fine (the plots draw what they can); a key with the wrong type or a
    per-joint list whose length is not the CSV's joint count is an error.

    Args:
        json_path: the ``result.json`` to read.
        joint_names: the n joints of the CSV, model order; per-joint lists must have n entries.

    Raises:
        InputError: the file is not JSON (with its line), not an object, or a known key has
            the wrong type (``field`` = its dotted path).
    """
    if not json_path.is_file():
        return None
    try:
        doc = json.loads(json_path.read_text(encoding="utf-8"))
    except json.JSONDecodeError as exc:
        raise InputError(f"not valid JSON: {exc.msg}", file=json_path, line=exc.lineno) from None
    except UnicodeDecodeError:
        raise InputError("not a text file, expected a JSON summary", file=json_path) from None
    except OSError as exc:
        raise InputError(f"cannot read: {exc.strerror}", file=json_path) from None
    j = _Json(json_path, len(joint_names))
    root = j.obj(doc, "")
    if root is None:
        raise InputError("expected a JSON object at the top level", file=json_path)

    objective = j.obj(root.get("objective"), "objective") or {}
    knots = j.obj(root.get("knots"), "knots") or {}
    baseline = j.obj(root.get("baseline"), "baseline") or {}
    ga = j.obj(root.get("ga"), "ga") or {}
    history = j.obj(ga.get("history"), "ga.history") or {}
    config = j.obj(root.get("config"), "config") or {}
    limits = j.obj(config.get("limits"), "config.limits") or {}
    task = j.obj(config.get("task"), "config.task") or {}
    robot = j.obj(root.get("robot"), "robot") or {}
    spec = j.obj(config.get("robot"), "config.robot") or {}  # the problem file's robot block
    urdf = j.text(spec.get("urdf"), "config.robot.urdf")
    robot_name = (
        j.text(robot.get("name"), "robot.name")
        or j.text(spec.get("name"), "config.robot.name")
        or j.text(spec.get("example"), "config.robot.example")
        or (Path(urdf).stem if urdf else None)
    )

    names = j.str_list(robot.get("joint_names"), "robot.joint_names")
    if names is not None and tuple(names) != tuple(joint_names):
        raise InputError(
            f"joints {names} do not match the CSV's {list(joint_names)}: is this JSON from "
            "another result?",
            file=json_path,
            field="robot.joint_names",
        )
    joint_limits: dict[str, JointLimits] = {}
    for kind in JOINT_LIMIT_KINDS:
        parsed = j.joint_limits(limits.get(kind), f"config.limits.{kind}")
        if parsed is not None:
            joint_limits[kind] = parsed

    def opt_int(value: object, where: str) -> int | None:
        number = j.num(value, where)
        if number is None:
            return None
        if number != int(number):
            j.fail(where, f"expected an integer, found {number}")
        return int(number)

    return ResultSummary(
        path=json_path,
        status=j.text(root.get("status"), "status"),
        objective_kind=j.text(objective.get("kind"), "objective.kind"),
        objective_value=j.num(objective.get("value"), "objective.value"),
        knot_times=j.array(knots.get("time"), "knots.time"),
        baseline_objective=j.num(baseline.get("objective"), "baseline.objective"),
        baseline_description=j.text(baseline.get("description"), "baseline.description"),
        lower_bound=j.num(root.get("lower_bound"), "lower_bound"),
        ga_seed=opt_int(ga.get("seed"), "ga.seed"),
        ga_population=opt_int(ga.get("population"), "ga.population"),
        ga_generations=opt_int(ga.get("generations"), "ga.generations"),
        ga_evaluations=opt_int(ga.get("evaluations"), "ga.evaluations"),
        history_best=j.array(history.get("best"), "ga.history.best", allow_empty=False),
        history_mean=j.array(history.get("mean"), "ga.history.mean", allow_empty=False),
        joint_limits=joint_limits,
        base_force_limit=j.num(limits.get("base_force"), "config.limits.base_force"),
        base_moment_limit=j.num(limits.get("base_moment"), "config.limits.base_moment"),
        base_attitude_limit=j.num(limits.get("base_attitude"), "config.limits.base_attitude"),
        durations=j.array(task.get("durations"), "config.task.durations"),
        robot_name=robot_name,
        joint_names=tuple(names) if names is not None else None,
    )


class _Json:
    """Typed access to a parsed JSON document; every failure names the dotted field."""

    def __init__(self, path: Path, n_joints: int) -> None:
        self.path = path
        self.n = n_joints

    def fail(self, where: str, message: str) -> NoReturn:
        raise InputError(message, file=self.path, field=where or None)

    def obj(self, value: object, where: str) -> dict[str, Any] | None:
        if value is None:
            return None
        if not isinstance(value, dict):
            self.fail(where, f"expected an object, found {_kind(value)}")
        return value

    def text(self, value: object, where: str) -> str | None:
        if value is None:
            return None
        if not isinstance(value, str):
            self.fail(where, f"expected a string, found {_kind(value)}")
        return str(value)

    def num(self, value: object, where: str) -> float | None:
        if value is None:
            return None
        if isinstance(value, bool) or not isinstance(value, int | float):
            self.fail(where, f"expected a number or null, found {_kind(value)}")
        return float(value)

    def str_list(self, value: object, where: str) -> list[str] | None:
        if value is None:
            return None
        if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
            self.fail(where, f"expected a list of strings, found {_kind(value)}")
        return [str(v) for v in value]

    def array(self, value: object, where: str, *, allow_empty: bool = True) -> FloatArray | None:
        """A list of numbers as shape (k,); None when absent (or empty, unless allowed)."""
        if value is None:
            return None
        if not isinstance(value, list):
            self.fail(where, f"expected a list of numbers, found {_kind(value)}")
        out = np.empty(len(value), dtype=np.float64)
        for i, v in enumerate(value):
            number = self.num(v, f"{where}[{i}]")
            out[i] = math.nan if number is None else number
        if not out.size and not allow_empty:
            return None
        return out

    def bound(self, value: object, where: str) -> FloatArray:
        """A scalar (every joint) or a list of n numbers/nulls, as shape (n,) with NaN = none."""
        if value is None:
            return np.full(self.n, math.nan)
        if isinstance(value, list):
            if len(value) != self.n:
                self.fail(where, f"expected {self.n} entries (one per joint), found {len(value)}")
            out = self.array(value, where)
            assert out is not None
            return out
        number = self.num(value, where)
        return np.full(self.n, math.nan if number is None else number)

    def joint_limits(self, value: object, where: str) -> JointLimits | None:
        """``{lower, upper}`` per joint, or one number for a symmetric ``|x| <= value``."""
        if value is None:
            return None
        if isinstance(value, dict):
            return JointLimits(
                lower=self.bound(value.get("lower"), f"{where}.lower"),
                upper=self.bound(value.get("upper"), f"{where}.upper"),
            )
        upper = self.bound(value, where)
        return JointLimits(lower=-upper, upper=upper)


def _kind(value: object) -> str:
    """A JSON-ish name of a value's type, for messages."""
    if value is None:
        return "null"
    names = {bool: "a boolean", str: "a string", list: "a list", dict: "an object"}
    for kind, name in names.items():
        if isinstance(value, kind):
            return f"{name} ({json.dumps(value)[:40]})" if kind is not dict else name
    return f"{type(value).__name__} {value!r}"
