"""A reused DynamicsWorkspace gives bit-identical results to fresh work arrays.

Exact equality is the claim: with or without a workspace the same numpy operations run on the
same inputs in the same order; only the memory they write into differs, and every work array is
fully written before it is read. Any stale-buffer bug (an array read before being written in a
call, or a result aliasing a work array that a later call overwrites) breaks equality, and the
NaN states interleaved below make stale values impossible to miss.
"""

from __future__ import annotations

import numpy as np
import pytest

from jerkplan.robot.batch import (
    BatchDynamics,
    DynamicsWorkspace,
    base_attitude,
    base_velocity,
    free_floating_dynamics,
)
from jerkplan.robot.examples import LOCKED, example_urdf
from jerkplan.robot.loading import load_urdf
from jerkplan.robot.model import Robot
from tests.support.robot_helpers import PLANAR_URDF, SPACECRAFT

FIELDS = ("tau", "base_twist", "base_accel", "base_force", "base_moment")


def _robots() -> list[Robot]:
    ur5, panda = example_urdf("ur5"), example_urdf("panda")
    assert ur5 is not None and panda is not None
    return [
        load_urdf(PLANAR_URDF),
        load_urdf(PLANAR_URDF, base="planar"),
        load_urdf(ur5, spacecraft=SPACECRAFT),
        load_urdf(ur5, base="fixed"),
        load_urdf(panda, spacecraft=SPACECRAFT, locked=LOCKED["panda_arm"]),
        load_urdf(panda, base="planar", spacecraft=SPACECRAFT, locked=LOCKED["panda_arm"]),
    ]


def _states(rng: np.random.Generator, lead: tuple[int, ...], n: int) -> list[np.ndarray]:
    scale = 10.0 ** rng.uniform(-2, 1)
    return [scale * rng.normal(size=(*lead, n)) for _ in range(3)]


def _equal(a: BatchDynamics, b: BatchDynamics) -> None:
    for name in FIELDS:
        x, y = getattr(a, name), getattr(b, name)
        assert x.shape == y.shape and np.array_equal(x, y), name


@pytest.mark.slow
def test_reused_workspace_equals_fresh_arrays_over_interleaved_calls() -> None:
    robots = _robots()
    rng = np.random.default_rng(2024)
    ws = DynamicsWorkspace()
    kept: list[tuple[BatchDynamics, BatchDynamics]] = []
    for step in range(60):
        r = robots[int(rng.integers(len(robots)))]
        # batch sizes that grow, shrink (leading slices of larger arrays) and repeat
        lead = [(1,), (7,), (3, 50), (2, 3, 41), (400,), (0,), (5, 1)][int(rng.integers(7))]
        q, qd, qdd = _states(rng, lead, r.n_joints)
        got = free_floating_dynamics(r, q, qd, qdd, workspace=ws)
        want = free_floating_dynamics(r, q, qd, qdd)
        _equal(got, want)
        kept.append((got, want))
        assert np.array_equal(base_velocity(r, q, qd, workspace=ws), want.base_twist)
        if step % 3 == 0:  # leave NaN in every work array before the next call
            nan = np.full((int(rng.integers(1, 500)), r.n_joints), np.nan)
            assert np.isnan(free_floating_dynamics(r, nan, nan, nan, workspace=ws).tau).all()
    for got, want in kept:  # results own their memory: later calls left them untouched
        _equal(got, want)


def test_base_attitude_with_a_workspace_equals_without() -> None:
    r = _robots()[4]
    rng = np.random.default_rng(7)
    ws = DynamicsWorkspace()
    times = np.linspace(0.0, 1.0, 30)
    for _ in range(4):
        q, qd, qdd = _states(rng, (3, 30), r.n_joints)
        for a in (None, qdd):
            got = base_attitude(r, times, q, qd, a, workspace=ws)
            assert np.array_equal(got, base_attitude(r, times, q, qd, a))


def test_workspace_keeps_its_arrays_and_refuses_nested_use() -> None:
    r = _robots()[2]
    q, qd, qdd = _states(np.random.default_rng(1), (200,), r.n_joints)
    ws = DynamicsWorkspace()
    assert ws.nbytes == 0
    free_floating_dynamics(r, q, qd, qdd, workspace=ws)
    held = ws.nbytes
    assert held >= 200 * 8 * 50  # dozens of (B,) arrays at least
    free_floating_dynamics(r, q[:10], qd[:10], qdd[:10], workspace=ws)
    assert ws.nbytes == held  # a smaller batch reuses the arrays
    with ws.begin(5), pytest.raises(RuntimeError, match="already in use"):
        free_floating_dynamics(r, q, qd, qdd, workspace=ws)
    ws.clear()
    assert ws.nbytes == 0
    _equal(
        free_floating_dynamics(r, q, qd, qdd, workspace=ws), free_floating_dynamics(r, q, qd, qdd)
    )
