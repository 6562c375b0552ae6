"""A synthetic but realistic jerkplan result (CSV + JSON) for the reader and plot tests.

A planar 2-joint arm (links 1 m) on a free-floating base, three 2 s segments through the
paper's two inter-knots, each segment a quintic in (q, v, a) with zero knot accelerations;
torque, base reaction and base motion are made up but smooth and of the right size; the
baseline is one quintic from start to goal over 6 s.
"""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

JOINTS = ("shoulder", "elbow")
DURATIONS = (2.0, 2.0, 2.0)
PER_SEGMENT = 40
KNOT_Q = np.array(
    [
        [math.pi / 18, math.pi / 25],
        [-0.8779, 0.0302],
        [0.2613, 1.8693],
        [4 * math.pi / 3, 1.2 * math.pi],
    ]
)
KNOT_V = np.array([[0.0, 0.0], [-1.2203, 0.0557], [3.8885, 2.0571], [0.0, 0.0]])

Array = NDArray[np.float64]


def quintic(q0: Array, v0: Array, q1: Array, v1: Array, T: float, s: Array) -> list[Array]:
    """q, qd, qdd, jerk at local times s (k,) of the quintic with zero end accelerations.

    Returns four arrays of shape (k, n).
    """
    A = np.array(
        [
            [1, 0, 0, 0, 0, 0],
            [0, 1, 0, 0, 0, 0],
            [0, 0, 2, 0, 0, 0],
            [1, T, T**2, T**3, T**4, T**5],
            [0, 1, 2 * T, 3 * T**2, 4 * T**3, 5 * T**4],
            [0, 0, 2, 6 * T, 12 * T**2, 20 * T**3],
        ]
    )
    b = np.stack([q0, v0, np.zeros_like(q0), q1, v1, np.zeros_like(q0)])  # (6, n)
    c = np.linalg.solve(A, b)  # (6, n)
    S = s[:, None]
    q = sum(c[i] * S**i for i in range(6))
    qd = sum(i * c[i] * S ** (i - 1) for i in range(1, 6))
    qdd = sum(i * (i - 1) * c[i] * S ** (i - 2) for i in range(2, 6))
    jerk = sum(i * (i - 1) * (i - 2) * c[i] * S ** (i - 3) for i in range(3, 6))
    return [np.asarray(x, dtype=np.float64) for x in (q, qd, qdd, jerk)]


def trajectory(*, full: bool = True) -> tuple[list[str], Array]:
    """Header and rows (N, columns) of the CSV; ``full=False`` keeps the guaranteed columns."""
    blocks: list[Array] = []
    t0 = 0.0
    for k, T in enumerate(DURATIONS):
        s = np.linspace(0.0, T, PER_SEGMENT + 1)
        q, qd, qdd, jerk = quintic(KNOT_Q[k], KNOT_V[k], KNOT_Q[k + 1], KNOT_V[k + 1], T, s)
        seg = np.full((s.size, 1), float(k))
        blocks.append(np.hstack([(t0 + s)[:, None], seg, q, qd, qdd, jerk]))
        t0 += T
    data = np.vstack(blocks)
    header = ["time", "segment"] + [f"{p}_{j}" for p in ("q", "qd", "qdd", "jerk") for j in JOINTS]
    if not full:
        return header, data
    t = data[:, 0]
    q, qd, qdd = data[:, 2:4], data[:, 4:6], data[:, 6:8]
    tau = np.stack([1.9 * qdd[:, 0] + 0.4 * qdd[:, 1], 0.5 * qdd[:, 0] + 0.45 * qdd[:, 1]], axis=1)
    tau += 0.1 * qd * qd[:, ::-1]
    yaw = -0.08 * (q[:, 0] - q[0, 0]) - 0.03 * (q[:, 1] - q[0, 1])
    base_p = np.stack([-0.02 * np.sin(q[:, 0]), 0.015 * (np.cos(q[:, 0]) - 1), 0 * t], axis=1)
    quat = np.stack([0 * t, 0 * t, np.sin(yaw / 2), np.cos(yaw / 2)], axis=1)
    force = np.hypot(4.0 * qdd[:, 0], 2.0 * qdd[:, 1]) + 0.2 * qd[:, 0] ** 2
    moment = np.abs(2.1 * qdd[:, 0] + 0.6 * qdd[:, 1])
    phi = q[:, 0] + yaw
    ee = np.stack(
        [
            base_p[:, 0] + 0.5 * np.cos(yaw) + np.cos(phi) + np.cos(phi + q[:, 1]),
            base_p[:, 1] + 0.5 * np.sin(yaw) + np.sin(phi) + np.sin(phi + q[:, 1]),
            0 * t,
        ],
        axis=1,
    )
    manip = np.abs(np.sin(q[:, 1])) * 0.9 + 0.02
    _, _, _, base_jerk = quintic(KNOT_Q[0], KNOT_V[0], KNOT_Q[-1], KNOT_V[-1], 6.0, t)
    header += [f"tau_{j}" for j in JOINTS]
    header += ["base_px", "base_py", "base_pz", "base_qx", "base_qy", "base_qz", "base_qw"]
    header += ["base_force", "base_moment", "base_attitude", "ee_px", "ee_py", "ee_pz"]
    header += ["manipulability"] + [f"baseline_jerk_{j}" for j in JOINTS]
    extra = [tau, base_p, quat, force[:, None], moment[:, None], np.abs(yaw)[:, None], ee]
    extra += [manip[:, None], 3.0 * base_jerk]
    return header, np.hstack([data, *extra])


def summary() -> dict[str, Any]:
    """A JSON summary like ``jerkplan solve`` writes."""
    g = np.arange(120)
    best = 2.4 + 9.0 * np.exp(-g / 15.0)
    mean = best * (1.0 + 2.5 * np.exp(-g / 40.0)) + 0.3
    return {
        "status": "feasible",
        "objective": {"kind": "segment-peak-sum", "value": 2.513},
        "knots": {"time": [2.0, 4.0], "q": KNOT_Q[1:3].tolist(), "v": KNOT_V[1:3].tolist()},
        "baseline": {"objective": 7.2, "description": "one quintic, start to goal"},
        "lower_bound": 1.9,
        "ga": {
            "seed": 1,
            "population": 100,
            "generations": 120,
            "evaluations": 12100,
            "history": {"best": best.tolist(), "mean": mean.tolist()},
        },
        "config": {
            "limits": {
                "q": {"lower": [-2 * math.pi, None], "upper": [2 * math.pi, None]},
                "v": {"lower": [-4.5, -4.5], "upper": [4.5, 4.5]},
                "a": {"lower": [-6.0, -5.0], "upper": [6.0, 5.0]},
                "tau": {"lower": [-12.0, None], "upper": [12.0, None]},
                "base_force": 30.0,
                "base_moment": 15.0,
                "base_attitude": 0.5,
            },
            "task": {"durations": list(DURATIONS)},
            "objective": "segment-peak-sum",
        },
        "robot": {"name": "planar2dof", "joint_names": list(JOINTS)},
    }


def write_result(
    folder: Path, stem: str = "result", *, full: bool = True, with_json: bool = True
) -> Path:
    """Write ``<stem>.csv`` (and ``<stem>.json``) into ``folder``; returns the CSV path."""
    header, rows = trajectory(full=full)
    path = folder / f"{stem}.csv"
    with path.open("w", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(header)
        writer.writerows([[repr(float(x)) for x in row] for row in rows])
    if with_json:
        path.with_suffix(".json").write_text(json.dumps(summary(), indent=2))
    return path
