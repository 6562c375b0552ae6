"""Validators for the problem file's flexible values: a scalar for every joint or one per joint.

Each raises `SubfieldError` so that an error inside a list or mapping keeps its exact place
(``limits.v.upper[1]``), which pydantic's own union errors would blur.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Annotated, Any, TypeVar

import numpy as np
from pydantic import BeforeValidator, PlainSerializer

from jerkplan.problem.expressions import MAX_MAGNITUDE as EXPRESSION_MAX_MAGNITUDE
from jerkplan.problem.expressions import ExpressionError, parse_number

Path = tuple[str | int, ...]
T = TypeVar("T")


class SubfieldError(ValueError):
    """A validation error at ``path`` below the field being validated."""

    def __init__(self, message: str, path: Path = ()) -> None:
        super().__init__(message)
        self.path = path


def _number(value: object, path: Path = ()) -> float:
    try:
        return parse_number(value)
    except ExpressionError as exc:
        raise SubfieldError(str(exc), path) from None


PerJointValue = float | tuple[float, ...]

MAX_MAGNITUDE = EXPRESSION_MAX_MAGNITUDE
"""Largest magnitude of any number in a problem or knots file (1e12): beyond every physical
quantity jerkplan handles (N, kg m^2, rad), and small enough that the sums and squares the
planner forms stay finite."""
MAX_INTEGER = 2**63 - 1
"""Largest integer in a problem file (a seed is at most this)."""
MIN_POSITIVE = 1e-9
"""Smallest value of a positive limit (a magnitude, a base limit) or of a mass, in its unit;
violations are divided by the limit, so a denormal one would make them infinite."""
MIN_SEGMENT_S = 1e-3
MAX_SEGMENT_S = 1e5
"""Each segment of the spline lasts from 1 ms to 1e5 s (27.8 h): the range in which the
spline's coefficients (up to 1/T^5) and the bound's LP stay well conditioned."""


def first_bad_number(data: object) -> tuple[Path, str] | None:
    """The first number anywhere in ``data`` that is not finite or is too large, and why.

    Walks lists and mappings iteratively (no recursion); strings are left to the fields'
    own validators (`parse_number`).
    """
    stack: list[tuple[object, Path]] = [(data, ())]
    while stack:
        value, path = stack.pop()
        if isinstance(value, dict):
            stack.extend((item, (*path, str(key))) for key, item in reversed(value.items()))
        elif isinstance(value, list | tuple):
            stack.extend((item, (*path, index)) for index, item in reversed(list(enumerate(value))))
        elif isinstance(value, bool):
            continue
        elif isinstance(value, int) and abs(value) > MAX_INTEGER:
            return path, f"expected an integer of magnitude at most 2^63 - 1, found {value:.3e}"
        elif isinstance(value, float) and not math.isfinite(value):
            return path, f"expected a finite number, found {value}"
        elif isinstance(value, float) and abs(value) > MAX_MAGNITUDE:
            return (
                path,
                f"expected a number of magnitude at most {MAX_MAGNITUDE:g}, found {value:g}",
            )
    return None


def _per_joint(value: object, path: Path = ()) -> PerJointValue:
    if isinstance(value, list | tuple):
        if not value:
            raise SubfieldError("expected one number per joint, found an empty list", path)
        return tuple(_number(item, (*path, index)) for index, item in enumerate(value))
    if isinstance(value, dict):
        raise SubfieldError(
            f"expected a number or a list with one number per joint, found a mapping {value!r}",
            path,
        )
    return _number(value, path)


@dataclass(frozen=True)
class Interval:
    """``lower`` and ``upper`` as written; None where the file leaves them to the defaults."""

    lower: PerJointValue | None = None
    upper: PerJointValue | None = None
    symmetric: bool = False


def _interval(value: object, path: Path = ()) -> Interval:
    if isinstance(value, Interval):
        return value
    if isinstance(value, dict):
        unknown = sorted(str(key) for key in value if key not in ("lower", "upper"))
        if unknown:
            raise SubfieldError(
                f"unknown key {unknown[0]!r}: expected 'lower' and/or 'upper'", (*path, unknown[0])
            )
        lower = None if value.get("lower") is None else _per_joint(value["lower"], (*path, "lower"))
        upper = None if value.get("upper") is None else _per_joint(value["upper"], (*path, "upper"))
        return Interval(lower=lower, upper=upper)
    raise SubfieldError(f"expected a mapping with 'lower' and/or 'upper', found {value!r}", path)


NO_LIMIT = "none"
"""Written as a limit, lifts a default the URDF would supply (``tau: none``)."""


def _bound(value: object) -> Interval:
    """A symmetric magnitude (scalar or per joint, > 0), an explicit interval, or ``none``."""
    if isinstance(value, dict | Interval):
        return _interval(value)
    if isinstance(value, str) and value.strip().lower() == NO_LIMIT:
        return Interval(lower=-math.inf, upper=math.inf, symmetric=True)
    magnitude = _per_joint(value)
    values = magnitude if isinstance(magnitude, tuple) else (magnitude,)
    for index, item in enumerate(values):
        if item < MIN_POSITIVE:
            where: Path = (index,) if isinstance(magnitude, tuple) else ()
            raise SubfieldError(
                f"a symmetric limit is a magnitude and must be > 0 (at least {MIN_POSITIVE:g}), "
                f"found {item:g}",
                where,
            )
    negated = tuple(-v for v in magnitude) if isinstance(magnitude, tuple) else -magnitude
    return Interval(lower=negated, upper=magnitude, symmetric=True)


def _durations(value: object) -> PerJointValue:
    result = _per_joint(value)
    values = result if isinstance(result, tuple) else (result,)
    for index, item in enumerate(values):
        if item <= 0.0:
            where: Path = (index,) if isinstance(result, tuple) else ()
            raise SubfieldError(f"a duration must be > 0 s, found {item:g}", where)
    return result


def _vector3(value: object) -> tuple[float, float, float]:
    if not isinstance(value, list | tuple) or len(value) != 3:
        raise SubfieldError(f"expected a list of 3 numbers, found {value!r}")
    x, y, z = (_number(item, (index,)) for index, item in enumerate(value))
    return (x, y, z)


def _inertia(value: object) -> tuple[tuple[float, float, float], ...]:
    """Principal moments [ixx, iyy, izz] or a full symmetric 3x3 matrix, kg m^2."""
    if (
        isinstance(value, list | tuple)
        and len(value) == 3
        and not any(isinstance(row, list | tuple) for row in value)
    ):
        d = _vector3(value)
        matrix: tuple[tuple[float, float, float], ...] = (
            (d[0], 0.0, 0.0),
            (0.0, d[1], 0.0),
            (0.0, 0.0, d[2]),
        )
    elif isinstance(value, list | tuple) and len(value) == 3:
        rows = []
        for index, row in enumerate(value):
            try:
                rows.append(_vector3(row))
            except SubfieldError as exc:
                raise SubfieldError(str(exc), (index, *exc.path)) from None
        matrix = tuple(rows)
    else:
        raise SubfieldError(
            f"expected 3 principal moments or a 3x3 matrix (kg m^2), found {value!r}"
        )
    for i in range(3):
        for j in range(i):
            if abs(matrix[i][j] - matrix[j][i]) > 1e-9 * (1.0 + abs(matrix[i][j])):
                raise SubfieldError("an inertia matrix must be symmetric", (i, j))
    _check_physical(matrix)
    return matrix


def _check_physical(matrix: Sequence[Sequence[float]]) -> None:
    eigenvalues = np.linalg.eigvalsh(np.asarray(matrix, dtype=np.float64))
    a, b, c = sorted(float(v) for v in eigenvalues)
    if a <= 0.0 or a + b < c * (1.0 - 1e-9):
        raise SubfieldError(
            "an inertia must be positive definite with principal moments meeting the "
            f"triangle inequality, found principal moments {a:g}, {b:g}, {c:g}"
        )


def _serialise(value: Any) -> Any:
    if isinstance(value, Interval):
        return {"lower": value.lower, "upper": value.upper}
    return value


def _whole_field(parse: Callable[[object, Path], T]) -> Callable[[object], T]:
    """``parse`` at the field's own place, as a validator of one argument.

    pydantic before 2.7 passes its ``ValidationInfo`` to any validator with a second
    positional parameter, which would arrive here as the path.
    """

    def validate(value: object) -> T:
        return parse(value, ())

    return validate


PerJoint = Annotated[PerJointValue, BeforeValidator(_whole_field(_per_joint))]
Bound = Annotated[Interval, BeforeValidator(_bound), PlainSerializer(_serialise)]
IntervalField = Annotated[
    Interval, BeforeValidator(_whole_field(_interval)), PlainSerializer(_serialise)
]
Durations = Annotated[PerJointValue, BeforeValidator(_durations)]
Vector3 = Annotated[tuple[float, float, float], BeforeValidator(_vector3)]
Inertia = Annotated[tuple[tuple[float, float, float], ...], BeforeValidator(_inertia)]
Number = Annotated[float, BeforeValidator(_whole_field(_number))]
