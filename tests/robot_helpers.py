"""Shared givens for the robot tests: robots on spacecraft and smooth polynomial motions."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from jerkplan.robot.examples import example_urdf
from jerkplan.robot.loading import load_urdf
from jerkplan.robot.model import Robot
from jerkplan.robot.spec import BaseKind, SpacecraftSpec

Array = NDArray[np.float64]
PLANAR_URDF = Path(__file__).resolve().parents[1] / "robots" / "planar2dof.urdf"
SPACECRAFT = SpacecraftSpec(300.0, np.diag([60.0, 70.0, 50.0]), np.array([0.05, -0.1, -0.6]))


def robot(name: str, base: BaseKind = "free-flyer", mass: float | None = None) -> Robot:
    """``planar`` (the bundled URDF, no extra body) or an example on a 300 kg spacecraft."""
    if name == "planar":
        return load_urdf(PLANAR_URDF, base=base)
    sc = SPACECRAFT
    if mass is not None:
        sc = SpacecraftSpec(mass, mass * np.eye(3), SPACECRAFT.com)
    path = example_urdf(name)
    assert path is not None
    return load_urdf(path, base=base, spacecraft=sc)


def polynomial_motion(
    n: int, times: Array, seed: int = 0, scale: float = 1.0
) -> tuple[Array, Array, Array]:
    """A random quintic joint motion q(t) and its derivatives, each shape (len(times), n)."""
    rng = np.random.default_rng(seed)
    T = float(times[-1]) if times[-1] > 0 else 1.0
    c = rng.normal(size=(6, n)) * scale / T ** np.arange(6)[:, None]
    t = times[:, None]
    q = sum(c[k] * t**k for k in range(6))
    qd = sum(k * c[k] * t ** (k - 1) for k in range(1, 6))
    qdd = sum(k * (k - 1) * c[k] * t ** (k - 2) for k in range(2, 6))
    return np.asarray(q), np.asarray(qd), np.asarray(qdd)


def random_states(n: int, count: int, seed: int = 1) -> tuple[Array, Array, Array]:
    """Random states (q in [-pi, pi], qd, qdd standard normal), each shape (count, n)."""
    rng = np.random.default_rng(seed)
    return (
        rng.uniform(-np.pi, np.pi, (count, n)),
        rng.normal(size=(count, n)),
        rng.normal(size=(count, n)),
    )
