"""Keep-out zones fixed in inertial space, against computations that share nothing with the limit.

The base's pose comes here from Pinocchio's centroidal momentum map (zero momentum gives the
base's twist) integrated by scipy's ``solve_ivp`` to 1e-11: rotation AND position, where the
limit integrates the rotation on its own grid and takes the position from the fixed centre of
mass. Distances to an inertial sphere are then a point-segment distance in inertial space
written here, to an inertial box coal's; the located minimum is checked against a 10 ms scan
of those independent distances, and the rate bound between samples against the speed of the
stand-ins' ends in inertial space at seeded random states.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from scipy.integrate import solve_ivp
from scipy.spatial.transform import Rotation

from jerkplan.limits import Certify, LimitSet, Screen
from jerkplan.limits.clearance_base import BasePoses
from jerkplan.problem.loader import load_problem
from jerkplan.problem.model import Problem
from jerkplan.problem.overrides import parse_override
from jerkplan.robot.clearance import ClearanceGeometry
from jerkplan.robot.configuration import pin_configuration
from jerkplan.trajectory.baseline import baseline_knots

CONFIGS = Path(__file__).resolve().parents[2] / "configs"
SCAN_STEP = 0.01
"""s: the dense scan's spacing."""

POSE_TOLERANCE = 1e-6
"""m and rad: the grid's fourth-order attitude against solve_ivp at 1e-11 (a few 1e-8 on
these motions: 50 samples per segment); the distances inherit it times a lever under 2 m."""

# a lighter spacecraft than the config's, so that the base moves by centimetres
LIGHT = ("robot.spacecraft.mass=80", "robot.spacecraft.inertia=[12, 12, 12]")


def _problem(*sets: str) -> Problem:
    return load_problem(
        CONFIGS / "ur5-spacecraft-clearance.yaml", [parse_override(s) for s in (*LIGHT, *sets)]
    )


@pytest.fixture(scope="module")
def problem() -> Problem:
    return _problem("zones[0].frame=inertial")


def _twist(problem: Problem, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
    """The base's local twist [v; w] (6,) of zero momentum, by Pinocchio's centroidal map."""
    robot = problem.robot
    model, data = robot.model, robot.model.createData()
    A = pin.computeCentroidalMap(model, data, pin_configuration(robot, q))
    return np.asarray(-np.linalg.solve(A[:, :6], A[:, 6:] @ qd))


def _base_path(problem: Problem, x: np.ndarray):  # type: ignore[no-untyped-def]
    """solve_ivp's dense base pose along trajectory ``x``: t -> (R (3, 3), p (3,))."""
    spline = problem.spline

    def rate(t: float, y: np.ndarray) -> np.ndarray:
        q = spline.evaluate(x, np.array([t]), 0)[0]
        qd = spline.evaluate(x, np.array([t]), 1)[0]
        v = _twist(problem, q, qd)
        R = y[:9].reshape(3, 3)
        w = v[3:]
        W = np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])
        return np.concatenate([(R @ W).ravel(), R @ v[:3]])

    y0 = np.concatenate([np.eye(3).ravel(), np.zeros(3)])
    end = float(spline.knot_times[-1])
    sol = solve_ivp(rate, (0.0, end), y0, rtol=1e-11, atol=1e-12, dense_output=True)
    assert sol.success

    def pose(t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        y = sol.sol(t).T  # (M, 12)
        R = y[:, :9].reshape(-1, 3, 3)
        u, _, vt = np.linalg.svd(R)  # back onto SO(3)
        return u @ vt, y[:, 9:]

    return pose


def _point_segment(points: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance (M, G) of a point (3,) from segments a, b (M, G, 3)."""
    ab = b - a
    s = np.clip(np.einsum("mgi,mgi->mg", points - a, ab) / np.einsum("mgi,mgi->mg", ab, ab), 0, 1)
    return np.asarray(np.linalg.norm(a + s[..., None] * ab - points, axis=-1))


def _zone_distances(problem: Problem, x: np.ndarray, times: np.ndarray, pose) -> np.ndarray:  # type: ignore[no-untyped-def]
    """Each zone pair's distance (M, Cz) at ``times``, in inertial space, independently."""
    geometry = problem.clearance
    assert geometry is not None
    zone = geometry.capsules[0]
    pairs = np.flatnonzero(geometry.inertial)
    first = geometry.cc_first[pairs]
    q = problem.spline.evaluate(x, times, 0)
    a, b = geometry.segments(q)  # base frame, arm stand-ins first
    R, p = pose(times)
    a = np.einsum("mij,mgj->mgi", R, a[:, first]) + p[:, None]
    b = np.einsum("mij,mgj->mgi", R, b[:, first]) + p[:, None]
    radius = geometry.arm.radius[first]
    return _point_segment(zone.start, a, b) - radius - zone.radius


def test_grid_pose_matches_an_independent_integration(problem: Problem) -> None:
    x = baseline_knots(problem.spline)
    poses = BasePoses(problem, problem.spline.samples(x[None]))
    R, p = poses.grid()
    times = problem.spline.sample_times.ravel()
    R_ref, p_ref = _base_path(problem, x)(times)
    angle = Rotation.from_matrix(np.swapaxes(R_ref, 1, 2) @ R).magnitude()
    assert np.linalg.norm(p_ref, axis=1).max() > 0.02  # the base does move
    assert angle.max() < POSE_TOLERANCE
    assert np.abs(p - p_ref).max() < POSE_TOLERANCE


def test_inertial_zone_distances_match_at_the_samples(problem: Problem) -> None:
    geometry = problem.clearance
    assert geometry is not None and geometry.inertial.sum() > 0
    x = baseline_knots(problem.spline)
    samples = problem.spline.samples(x[None])
    poses = BasePoses(problem, samples)
    d, _, _ = geometry.distances(samples[0, 0].reshape(-1, 6), base=poses.grid())
    times = problem.spline.sample_times.ravel()
    reference = _zone_distances(problem, x, times, _base_path(problem, x))
    assert np.abs(d[:, geometry.inertial] - reference).max() < 2.0 * POSE_TOLERANCE
    # and the frame matters: the zone in the spacecraft frame is cm away from this
    moving = _problem().clearance
    assert moving is not None
    d_moving, _, _ = moving.distances(samples[0, 0].reshape(-1, 6))
    assert np.abs(d_moving[:, moving.category == 2] - reference).max() > 0.01


def test_inertial_box_against_coal() -> None:
    """A box zone at seeded random configurations and base poses: the closed-form distance
    against coal's capsule-box distance in inertial space (1e-9 m)."""
    import coal  # type: ignore[import-untyped]

    problem = _problem(
        "zones[0].frame=inertial",
        "zones[0].shape=box",
        "zones[0].size=[0.3, 0.2, 0.25]",
        "zones[0].radius=null",
    )
    geometry = problem.clearance
    assert geometry is not None
    box = geometry.boxes[-1]
    assert box.frame == "inertial"
    rng = np.random.default_rng(3)
    B = 40
    q = rng.uniform(-np.pi, np.pi, (B, 6))
    R = Rotation.random(B, random_state=4).as_matrix()
    p = rng.uniform(-0.3, 0.3, (B, 3))
    d, _, _ = geometry.distances(q, base=(R, p))
    pairs = np.flatnonzero(geometry.inertial)
    a, b = geometry.segments(q)
    shape = coal.Box(*(2.0 * box.half))
    at_box = coal.Transform3s(box.axes, box.centre)
    request = coal.DistanceRequest()
    request.gjk_tolerance = 1e-12  # GJK to rounding (its default stops at 1e-6 m)
    request.gjk_max_iterations = 1000
    checked = 0
    for row in range(B):
        for c in pairs:
            g = int(geometry.cb_capsule[c - geometry.cc_first.size])
            ends = R[row] @ np.stack([a[row, g], b[row, g]]).T + p[row][:, None]  # (3, 2)
            axis = ends[:, 1] - ends[:, 0]
            length = float(np.linalg.norm(axis))
            radius = float(geometry.arm.radius[g])
            if length < 1e-9:
                capsule, frame = coal.Sphere(radius), np.eye(3)
            else:
                capsule = coal.Capsule(radius, length)
                z = axis / length
                helper = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.eye(3)[1]
                u = np.cross(helper, z) / np.linalg.norm(np.cross(helper, z))
                frame = np.column_stack([u, np.cross(z, u), z])
            result = coal.DistanceResult()
            centre = 0.5 * (ends[:, 0] + ends[:, 1])
            coal.distance(capsule, coal.Transform3s(frame, centre), shape, at_box, request, result)
            if result.min_distance > 1e-6:  # coal's depth inside is not a signed distance
                assert abs(d[row, c] - result.min_distance) < 1e-9
                checked += 1
    assert checked > 50


def _scan(problem: Problem, x: np.ndarray, pose) -> tuple[np.ndarray, np.ndarray]:  # type: ignore[no-untyped-def]
    """Interval index (M,) and the inertial zone pairs' smallest distance (M,) on the scan."""
    spline = problem.spline
    times = np.unique(
        np.concatenate([np.arange(0.0, spline.knot_times[-1], SCAN_STEP), spline.knot_times])
    )
    d = _zone_distances(problem, x, times, pose).min(axis=1)
    segment = np.clip(
        np.searchsorted(spline.knot_times, times, side="right") - 1, 0, spline.n_segments - 1
    )
    Ns = spline.samples_per_segment
    u = (times - spline.knot_times[segment]) / spline.durations[segment]
    sample = np.clip(np.floor(u * (Ns - 1)).astype(int), 0, Ns - 2)
    return segment * (Ns - 1) + sample, d


@pytest.mark.slow
@pytest.mark.parametrize("rule", [Screen(), Certify()], ids=lambda r: r.name)
def test_located_minimum_holds_on_a_dense_scan(problem: Problem, rule: object) -> None:
    """Every scanned instant's independent distance is above its interval's located lower
    bound (less the pose tolerance); a motion judged met is clear at every scanned instant."""
    limit_set = LimitSet(problem, rule)  # type: ignore[arg-type]
    rng = np.random.default_rng(21)
    centre = baseline_knots(problem.spline)
    width = problem.search_upper - problem.search_lower
    X = np.clip(
        centre + 0.2 * width * rng.uniform(-0.5, 0.5, (3, centre.size)),
        problem.search_lower,
        problem.search_upper,
    )
    X[0] = centre
    motion = limit_set.motion(X)
    assert motion.peaks is not None
    limit = limit_set.limits[-1]
    channel, _, rhs = limit.sides
    zones = int(np.flatnonzero(channel == 2)[0])
    lower = -rhs[zones] - motion.peaks["clearance"].excess[..., zones]  # (P, I)
    crossed = False
    for row in range(X.shape[0]):
        interval, scanned = _scan(problem, X[row], _base_path(problem, X[row]))
        assert np.all(scanned >= lower[row][interval] - 2.0 * POSE_TOLERANCE)
        crossed |= bool(scanned.min() < -rhs[zones])
        if limit.margin(motion)[row] >= 0.0:
            assert np.all(scanned >= -rhs[zones] - 1e-6)
    assert crossed  # the zone binds on these motions


def test_rate_bound_covers_the_base_motion(problem: Problem) -> None:
    """At seeded random states, the stand-ins' ends move in inertial space (Pinocchio's
    zero-momentum base twist plus their own motion, by central differences) no faster than
    the pairs' rate bound."""
    geometry: ClearanceGeometry | None = problem.clearance
    assert geometry is not None
    rng = np.random.default_rng(5)
    B, eps = 200, 1e-6
    q = rng.uniform(-np.pi, np.pi, (B, 6))
    qd = rng.uniform(-1.0, 1.0, (B, 6))
    pairs = np.flatnonzero(geometry.inertial)
    first = geometry.cc_first[pairs]
    bound = geometry.speed_bound(np.abs(qd))[:, pairs]  # (B, Cz)
    a1, b1 = geometry.segments(q + eps * qd)
    a0, b0 = geometry.segments(q - eps * qd)
    a, b = geometry.segments(q)
    worst = 0.0
    for row in range(B):
        v = _twist(problem, q[row], qd[row])
        for ends, plus, minus in ((a, a1, a0), (b, b1, b0)):
            x = ends[row, first]
            own = (plus[row, first] - minus[row, first]) / (2 * eps)
            speed = np.linalg.norm(v[:3] + np.cross(v[3:], x) + own, axis=1)
            assert np.all(speed <= bound[row] + 1e-7)
            worst = max(worst, float((speed / bound[row]).max()))
    assert worst > 0.2  # not vacuous
