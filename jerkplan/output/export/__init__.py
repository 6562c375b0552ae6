"""Exports of a result for a robot's pipeline: ROS 2, MoveIt, the exact polynomials, MATLAB.

`export_result` reads a result (the trajectory CSV and its result.json), rebuilds the exact
polynomials and writes one format atomically beside it (``<stem>-<format>.<ext>``) or at a
given path:

- ``ros2``: trajectory_msgs/JointTrajectory (YAML), points on a uniform ``rate`` grid;
- ``ros2-goal``: the same inside a control_msgs/FollowJointTrajectory goal;
- ``moveit``: moveit_msgs/RobotTrajectory (YAML);
- ``coefficients``: the piecewise polynomials per segment and joint (JSON);
- ``mat``: a MATLAB file of the samples and the polynomials.

For the sampled formats it also checks the re-interpolation a controller makes between the
points (`reinterpolation`) and returns the least safe rate.
"""

from __future__ import annotations

import io
import json
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from jerkplan.errors import InputError
from jerkplan.output.atomic import write_files_atomically
from jerkplan.output.export import messages, yaml_text
from jerkplan.output.export.polynomials import Polynomials
from jerkplan.output.export.reinterpolation import RateCheck, check, safe_rate
from jerkplan.output.result_data import ResultData
from jerkplan.output.result_reader import read_result
from jerkplan.output.result_schema import ResultFile
from jerkplan.version import __version__

SAMPLED = {
    "ros2": messages.joint_trajectory,
    "ros2-goal": messages.follow_joint_trajectory_goal,
    "moveit": messages.robot_trajectory,
}
"""The formats that sample the trajectory at a rate, and the message each writes."""

SUFFIXES = {
    "ros2": "ros2.yaml",
    "ros2-goal": "ros2-goal.yaml",
    "moveit": "moveit.yaml",
    "coefficients": "coefficients.json",
    "mat": "trajectory.mat",
}
"""Each format's file name after the result's stem and a dash."""

FORMATS = tuple(SUFFIXES)

MAX_RATE_HZ = 10_000.0
"""Highest ``rate`` accepted: a point every 0.1 ms."""

MAX_POINTS = 1_000_000
"""Most points a sampled export writes (duration x rate)."""


@dataclass(frozen=True)
class Exported:
    """What `export_result` wrote.

    path: the file; points: trajectory points in it (sampled formats; None otherwise);
    rate_check: the controller re-interpolation of ``rate`` (sampled formats);
    safe_rate: the least integer rate from which re-interpolation keeps every joint limit,
    up to the checked maximum (None when even that does not, or for the other formats).
    status: the result's own status (``feasible``, ``infeasible``, ...): the rate check is
    about what re-interpolation adds, so it says nothing of a plan that breaks a limit itself.
    """

    path: Path
    format: str
    points: int | None
    rate_check: RateCheck | None
    safe_rate: int | None
    status: str = "feasible"


def default_path(csv_path: Path, format: str) -> Path:
    """``<stem>-<suffix>`` beside the result's CSV."""
    return csv_path.with_name(f"{csv_path.stem}-{SUFFIXES[format]}")


def export_result(
    csv_path: Path, format: str, output: Path | None = None, rate: float = 100.0
) -> Exported:
    """Export the result at ``csv_path`` (with its result.json) as ``format``.

    rate: Hz, the sampled formats' grid. Raises InputError for a result that is not
    readable or has no result.json, a format or rate out of range, or a write that fails.
    """
    if format not in SUFFIXES:
        raise InputError(
            f"unknown export format '{format}'; known: {', '.join(FORMATS)}", field="--format"
        )
    data = read_result(csv_path)
    document = data.document
    if document is None:
        raise InputError(
            "no result.json beside the CSV: an export rebuilds the exact polynomials from it",
            file=csv_path.with_suffix(".json"),
        )
    polynomials = Polynomials.of(document)
    path = output if output is not None else default_path(csv_path, format)
    inputs = {Path(csv_path).resolve(), Path(csv_path).with_suffix(".json").resolve()}
    if path.resolve() in inputs:
        raise InputError("is the result being exported: give another file", file=path, field="-o")
    if format in SAMPLED:
        _check_rate(rate, polynomials.duration)
        message = SAMPLED[format](polynomials, rate)
        body = _yaml(message, document, format, rate)
        write_files_atomically([(path, body)])
        limits = document.config.limits
        return Exported(
            path, format, messages.points(message), check(polynomials, limits, rate),
            safe_rate(polynomials, limits), document.status,
        )  # fmt: skip
    writers: dict[str, Callable[[Polynomials, ResultData, ResultFile], bytes]] = {
        "coefficients": _coefficients_json,
        "mat": _mat,
    }
    write_files_atomically([(path, writers[format](polynomials, data, document))])
    return Exported(path, format, None, None, None, document.status)


def _check_rate(rate: float, duration: float) -> None:
    if not (np.isfinite(rate) and 0.0 < rate <= MAX_RATE_HZ):
        raise InputError(f"{rate:g}: expected a rate in (0, {MAX_RATE_HZ:g}] Hz", field="--rate")
    if duration * rate + 2 > MAX_POINTS:
        raise InputError(
            f"{rate:g} Hz over {duration:g} s is more than {MAX_POINTS:,} points", field="--rate"
        )


def _provenance(document: ResultFile) -> str:
    seed = document.ga.seed if document.ga is not None else None
    return f"jerkplan {__version__}, {document.command}, seed {seed}, status {document.status}"


def _yaml(message: dict[str, Any], document: ResultFile, format: str, rate: float) -> bytes:
    head = (
        f"# {format} export at {rate:g} Hz ({_provenance(document)})\n"
        "# ros2 topic pub / ros2 action send_goal read this YAML as the message\n"
    )
    return (head + yaml_text.dump(message)).encode()


def _coefficients_json(polynomials: Polynomials, data: ResultData, document: ResultFile) -> bytes:
    body = {
        "format": "jerkplan-polynomials",
        "version": 1,
        "basis": (
            "q[j](t) = sum_k coefficients[s][j][k] * (t - knot_times[s])**k "
            "for knot_times[s] <= t <= knot_times[s+1]"
        ),
        "units": {"t": "s", "q": "rad", "coefficients[s][j][k]": "rad/s^k"},
        "joint_names": list(polynomials.joint_names),
        "knot_times": polynomials.knot_times.tolist(),
        "coefficients": polynomials.coefficients.tolist(),
        "seed": document.ga.seed if document.ga is not None else None,
        "source": data.csv_path.name,
        "written_by": f"jerkplan {__version__}",
    }
    return (json.dumps(body, indent=1) + "\n").encode()


_MAT_HEADER = 116
"""Bytes of a MAT-file's descriptive text (scipy writes the date there; we write none, so
that one result gives one file byte for byte)."""


def _mat(polynomials: Polynomials, data: ResultData, document: ResultFile) -> bytes:
    from scipy.io import savemat

    names = np.empty(len(polynomials.joint_names), dtype=object)
    names[:] = list(polynomials.joint_names)
    variables = {
        "time": data.time,
        "segment": data.segment,
        "q": data.q,
        "qd": data.qd,
        "qdd": data.qdd,
        "jerk": data.jerk,
        "joint_names": names,
        "knot_times": polynomials.knot_times,
        "coefficients": polynomials.coefficients,
        "seed": -1 if document.ga is None else document.ga.seed,
    }
    buffer = io.BytesIO()
    savemat(buffer, variables, do_compression=False, oned_as="column")
    raw = bytearray(buffer.getvalue())
    text = f"MATLAB 5.0 MAT-file, written by jerkplan {__version__}".encode()
    raw[:_MAT_HEADER] = text.ljust(_MAT_HEADER, b" ")
    return bytes(raw)


__all__ = ["FORMATS", "Exported", "default_path", "export_result"]
