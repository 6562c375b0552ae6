"""Torque models over knot boxes: the project's dynamics at the centre, never violated inside.

The reference is `samples_dynamics` (Pinocchio's crba and nonLinearEffects, the recipe of
docs/method.md), evaluated at points of the box independently of the models.
"""

from __future__ import annotations

import numpy as np
import pytest

from jerkplan.bound.dynamics_enclosure import TorqueEnclosure, coupled_base_dofs
from jerkplan.bound.taylor import Taylor, inverse
from jerkplan.problem.loader import load_problem
from jerkplan.problem.model import FloatArray, Problem
from jerkplan.robot.pinocchio_dynamics import samples_dynamics
from tests.support.planar_tasks import CONFIG, INSIDE_START
from tests.support.planar_tasks import REPO as ROOT


@pytest.fixture(scope="module")
def problem() -> Problem:
    return load_problem(CONFIG)


@pytest.fixture(scope="module")
def enclosure(problem: Problem) -> TorqueEnclosure:
    """Models at every third grid sample of every segment."""
    spline = problem.spline
    S, Ns = spline.n_segments, spline.samples_per_segment
    segments = np.repeat(np.arange(S), Ns)[::3].astype(np.int64)
    t = np.tile(spline.normalised_grid, S)[::3]
    return TorqueEnclosure(problem.robot, spline, segments, t)


def _torques(problem: Problem, enclosure: TorqueEnclosure, X: FloatArray) -> FloatArray:
    """Torques (P, B, n) at the model's points for knots X (P, D), by Pinocchio."""
    out = []
    for x in X:
        q = enclosure.Pq @ x + enclosure.oq
        v = enclosure.Pv @ x + enclosure.ov
        a = enclosure.Pa @ x + enclosure.oa
        out.append(samples_dynamics(problem.robot, q, v, a).tau)
    return np.array(out)


def test_value_at_the_centre_is_the_projects_torque(
    problem: Problem, enclosure: TorqueEnclosure
) -> None:
    """The reduced Euler-Lagrange form equals crba + nonLinearEffects (zero momentum)."""
    x = INSIDE_START
    model = enclosure.torque(x, np.zeros_like(x))
    reference = _torques(problem, enclosure, x[None])[0]
    # round-off of two different evaluations of torques of a few N m
    assert np.abs(model.value - reference).max() <= 1e-10 * max(1.0, np.abs(reference).max())


@pytest.mark.parametrize("seed", range(4))
def test_models_hold_at_dense_samples_of_random_boxes(
    problem: Problem, enclosure: TorqueEnclosure, seed: int
) -> None:
    """Over seeded random boxes (centres near the optimum and far from it, radii 1e-3 to
    0.05 rad or rad/s), the torque at 150 points and 16 corners lies within the model."""
    rng = np.random.default_rng(seed)
    D = problem.spline.dimension
    centre = INSIDE_START + rng.normal(0.0, 0.3 if seed % 2 else 0.02, D)
    rho = 10.0 ** rng.uniform(-3.0, np.log10(0.05), D)
    model = enclosure.torque(centre, rho)
    X = centre + rng.uniform(-1.0, 1.0, (150, D)) * rho
    corners = centre + np.where(rng.random((16, D)) < 0.5, -1.0, 1.0) * rho
    X = np.concatenate([X, corners])
    tau = _torques(problem, enclosure, X)
    affine = model.value + np.einsum("bnd,pd->pbn", model.grad, X - centre)
    assert np.all(np.abs(tau - affine) <= model.rem)
    assert np.all((tau >= model.lower) & (tau <= model.upper))


def test_remainder_shrinks_with_the_square_of_the_box(enclosure: TorqueEnclosure) -> None:
    """A box a third as wide has a remainder about a ninth (at most a fifth) as large."""
    rho = np.full(INSIDE_START.size, 0.03)
    wide = enclosure.torque(INSIDE_START, rho).rem.max()
    narrow = enclosure.torque(INSIDE_START, rho / 3.0).rem.max()
    assert narrow <= wide / 5.0


def test_planar_arm_reaches_the_in_plane_base_dofs_only(enclosure: TorqueEnclosure) -> None:
    """x, y translation and rotation about z (free-flyer order: linear, then angular)."""
    assert coupled_base_dofs(enclosure.series, 6).tolist() == [0, 1, 5]


def test_taylor_products_and_inverse_hold_on_random_matrices() -> None:
    """Product and inverse of affine matrix functions of x (D = 3) against their values at
    random points of the box."""
    rng = np.random.default_rng(7)
    D, r = 3, 3
    rho = np.array([0.05, 0.02, 0.1])
    A0 = rng.normal(size=(r, r)) + 4.0 * np.eye(r)
    A1 = rng.normal(size=(r, r, D))
    B0, B1 = rng.normal(size=(r, r)), rng.normal(size=(r, r, D))
    A = Taylor.affine(A0[None], A1[None], rho[None])  # one box: a leading axis of 1
    B = Taylor.affine(B0[None], B1[None], rho[None])
    product = A @ B
    inv = inverse(A)
    for dx in rng.uniform(-1.0, 1.0, (500, D)) * rho:
        a, b = A0 + A1 @ dx, B0 + B1 @ dx
        assert np.all(np.abs(a @ b - product.value[0] - product.grad[0] @ dx) <= product.rem[0])
        assert np.all(np.abs(np.linalg.inv(a) - inv.value[0] - inv.grad[0] @ dx) <= inv.rem[0])


@pytest.mark.slow
def test_ur5_models_hold_at_random_points_of_small_boxes() -> None:
    """The method generalises to a 6-joint arm on a spacecraft (15,625 Fourier terms): at
    three instants of the UR5 task, 60 random points of boxes of radius 0.01 and 0.03 lie
    within the models."""
    from jerkplan.bound.inertia_series import InertiaSeries

    problem = load_problem(ROOT / "bench" / "tasks" / "ur5-light.yaml")
    series = InertiaSeries(problem.robot)
    enclosure = TorqueEnclosure(
        problem.robot, problem.spline, np.array([0, 1, 2]), np.array([0.3, 0.5, 0.8]), series
    )
    rng = np.random.default_rng(3)
    centre = 0.5 * (np.asarray(problem.search_lower) + np.asarray(problem.search_upper))
    for radius in (0.01, 0.03):
        rho = np.full(centre.size, radius)
        model = enclosure.torque(centre, rho)
        X = centre + rng.uniform(-1.0, 1.0, (60, centre.size)) * rho
        tau = _torques(problem, enclosure, X)
        affine = model.value + np.einsum("bnd,pd->pbn", model.grad, X - centre)
        assert np.all(np.abs(tau - affine) <= model.rem)
