"""The end pose of a free-floating motion: against Pinocchio and an independent integration."""

from __future__ import annotations

from functools import cache
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from numpy.typing import NDArray
from scipy.integrate import solve_ivp

from jerkplan.limits import LimitSet, Report
from jerkplan.problem.loader import load_problem
from jerkplan.problem.model import Problem
from jerkplan.problem.overrides import parse_override
from jerkplan.robot.configuration import pin_configuration
from jerkplan.robot.end_pose import end_pose, pose_errors
from jerkplan.robot.model import Robot
from jerkplan.robot.vec3 import exp_so3, rotation_angle
from jerkplan.trajectory.baseline import baseline_knots
from tests.support.robot_helpers import robot

Array = NDArray[np.float64]
ROOT = Path(__file__).resolve().parents[2]
CONFIGS = ROOT / "configs"


def _panda_reach(folder: Path) -> Path:
    """configs/panda-spacecraft.yaml with a position goal (no orientation) instead of q."""
    text = (CONFIGS / "panda-spacecraft.yaml").read_text()
    lines = [
        "  goal: {end_effector: {position: [0.45, 0.25, 0.35]}}"
        if line.startswith("  goal:")
        else line
        for line in text.splitlines()
    ]
    path = folder / "panda-reach.yaml"
    path.write_text("\n".join(lines) + "\n")
    return path


@cache
def _problem(name: str, folder: Path, per_segment: int) -> Problem:
    sampling = [parse_override(f"sampling.per_segment={per_segment}")]
    if name == "panda":
        return load_problem(_panda_reach(folder), sampling)
    return load_problem(CONFIGS / f"{name}-reach.yaml", sampling)


@pytest.mark.parametrize("name", ["planar", "ur5", "panda_arm"])
def test_end_pose_is_pinocchios_frame_placement_on_the_base_it_returns(name: str) -> None:
    # Given any base rotation, `end_pose` places the base so that the system's centre of mass
    # is where it was at the start; Pinocchio's frame placement on that base pose and its
    # centre of mass must agree to rounding (1e-12 m: a few hundred ulps of metre-sized sums).
    r = robot(name)
    rng = np.random.default_rng(7)
    q0 = rng.uniform(-2.0, 2.0, r.n_joints)
    q_end = rng.uniform(-2.0, 2.0, (4, r.n_joints))
    R = exp_so3(rng.normal(scale=0.5, size=(4, 3)))
    pose = end_pose(r, q0, q_end, R)
    data = r.model.createData()
    com0 = pin.centerOfMass(r.model, data, pin_configuration(r, q0))
    for b in range(4):
        base = pin.SE3(pose.base_rotation[b], pose.base_position[b])
        config = pin_configuration(r, q_end[b], base)
        pin.framesForwardKinematics(r.model, data, config)
        frame = data.oMf[r.ee_frame_id]
        np.testing.assert_allclose(pose.position[b], frame.translation, rtol=0, atol=1e-12)
        np.testing.assert_allclose(pose.rotation[b], frame.rotation, rtol=0, atol=1e-12)
        com = pin.centerOfMass(r.model, data, config)
        np.testing.assert_allclose(com, com0, rtol=0, atol=1e-12)


def _base_rate(r: Robot, q: Array, qd: Array) -> Array:
    """Zero-momentum base twist [v; w] (LOCAL) from Pinocchio's mass matrix directly."""
    M = pin.crba(r.model, r.model.createData(), pin_configuration(r, q))
    return np.asarray(-np.linalg.solve(M[:6, :6], M[:6, 6:] @ qd))


def _integrated_end_pose(
    problem: Problem, x: Array, knot: int | None = None
) -> tuple[Array, Array]:
    """End-effector position (3,) and rotation (3, 3) at the end of the motion of ``x`` (or
    at its inter-knot ``knot``), the base pose integrated by scipy's DOP853 on the base twist
    (position and quaternion)."""
    r, spline = problem.robot, problem.spline
    last = spline.n_segments if knot is None else knot

    def joints(t: float) -> tuple[Array, Array]:
        segment = int(np.clip(np.searchsorted(spline.knot_times, t, side="right") - 1, 0, None))
        segment = min(segment, spline.n_segments - 1)
        tau = (t - spline.knot_times[segment]) / spline.durations[segment]
        s, u = np.array([segment]), np.array([tau])
        values = []
        for order in (0, 1):
            matrix, offset = spline.point_map(s, u, order)
            values.append(matrix[0] @ x + offset[0])
        return values[0], values[1]

    def rate(t: float, state: Array) -> Array:
        q, qd = joints(t)
        twist = _base_rate(r, q, qd)
        R = pin.Quaternion(state[6], *state[3:6]).normalized().toRotationMatrix()
        w = twist[3:]
        quat = state[3:7]  # [x, y, z, w]; dq/dt = q * (w, 0) / 2 (body rate)
        vec, scalar = quat[:3], quat[3]
        dvec = 0.5 * (scalar * w + np.cross(vec, w))
        dscalar = -0.5 * vec @ w
        return np.concatenate([R @ twist[:3], dvec, [dscalar]])

    # each segment on its own: the jerk jumps at the knots, so one step across one loses order
    state = np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0])
    for a, b in zip(spline.knot_times[:last], spline.knot_times[1 : last + 1], strict=True):
        out = solve_ivp(rate, (a, b), state, method="DOP853", rtol=1e-12, atol=1e-13)
        state = out.y[:, -1]
    q_end, _ = joints(float(spline.knot_times[last]))
    quat = state[3:7] / np.linalg.norm(state[3:7])
    base = pin.SE3(pin.Quaternion(quat[3], *quat[:3]).toRotationMatrix(), state[:3])
    data = r.model.createData()
    pin.framesForwardKinematics(r.model, data, pin_configuration(r, q_end, base))
    frame = data.oMf[r.ee_frame_id]
    return np.array(frame.translation), np.array(frame.rotation)


@pytest.mark.slow
@pytest.mark.parametrize("name", ["planar2dof", "ur5", "panda"])
def test_goal_errors_match_an_independent_integration_of_the_base(
    name: str, tmp_path_factory: pytest.TempPathFactory
) -> None:
    # jerkplan's goal errors (fourth-order attitude on the grid, the position from the
    # conserved centre of mass) against DOP853 at rtol 1e-12 on the base twist. On 100
    # samples per segment the grid's error is ~1e-8 (the planar arm's light base turns most),
    # so 1e-7 m and rad hold; on the files' 50 it is up to ~1e-7, and it shrinks ~16-fold per
    # halving (fourth order: a ratio above 10 is asked), which only the right integral does.
    folder = tmp_path_factory.mktemp(name)
    rng = np.random.default_rng(3)
    differences = []
    for per_segment in (50, 100):
        problem = _problem(name, folder, per_segment)
        assert problem.goal_pose is not None
        lo, hi = problem.search_lower, problem.search_upper
        # motions of the kind a solve judges: the baseline to the IK's answer, knots moved by
        # up to a tenth of the box (whole-box random knots swing the arms at ~10 rad/s)
        if per_segment == 50:
            centre = baseline_knots(problem.spline)
            X = np.clip(centre + 0.1 * (hi - lo) * rng.uniform(-1.0, 1.0, (3, lo.size)), lo, hi)
            reference = [_integrated_end_pose(problem, x) for x in X]
        motion = LimitSet(problem, Report()).motion(X)
        assert motion.end_pose_error is not None and motion.base_rotation is not None
        expected = np.array(
            [pose_errors(problem.goal_pose, p[None], R[None])[0] for p, R in reference]
        )
        differences.append(np.abs(motion.end_pose_error - expected).max())
        if per_segment == 100:
            np.testing.assert_allclose(motion.end_pose_error, expected, rtol=0, atol=1e-7)
            mine = end_pose(
                problem.robot,
                problem.spline.start.q,
                problem.spline.goal_positions(X),
                motion.base_rotation[:, -1, -1],
            )
            for b, (position, rotation) in enumerate(reference):
                np.testing.assert_allclose(mine.position[b], position, rtol=0, atol=1e-7)
                assert rotation_angle(mine.rotation[b].T @ rotation) < 1e-7
    print(f"{name}: largest error difference {differences} (50, 100 per segment)")
    assert differences[0] > 10.0 * differences[1] or differences[0] < 1e-10


@pytest.mark.slow
def test_goal_constraint_gradient_matches_differences_of_the_independent_integration(
    tmp_path_factory: pytest.TempPathFactory,
) -> None:
    # the restoration's and the polish's linearisation of the goal rows (central differences
    # of jerkplan's judgement, step 1e-6) against central differences (step 1e-4) of the
    # DOP853 end pose: those err by O(h^2) ~ 1e-8 and by the integrator's ~1e-12 / 1e-4, the
    # grid's error derivative is ~1e-7 of the gradient; 1e-4 of the largest entry holds with
    # room, while a gradient that left out the base's turn (or the goal's own entries) fails.
    problem = _problem("planar2dof", tmp_path_factory.mktemp("g"), 50)
    target = problem.goal_pose
    assert target is not None
    limits = LimitSet(problem, Report())
    goal = tuple(limit for limit in limits.active if limit.terminal)
    assert [limit.kind for limit in goal] == ["end_effector_position", "end_effector_orientation"]
    rng = np.random.default_rng(5)
    lo, hi = problem.search_lower, problem.search_upper
    x = np.clip(
        baseline_knots(problem.spline) + 0.05 * (hi - lo) * rng.uniform(-1, 1, lo.size), lo, hi
    )
    jacobian = limits.linearise(x, 1e-6, goal).jacobian  # (2, D)
    scale = np.array([target.position_tolerance, target.orientation_tolerance])

    def g(z: Array) -> Array:
        position, rotation = _integrated_end_pose(problem, z)
        return pose_errors(target, position[None], rotation[None])[0] / scale

    h = 1e-4
    reference = np.stack([(g(x + h * e) - g(x - h * e)) / (2 * h) for e in np.eye(x.size)], axis=1)
    assert np.abs(reference[:, -2:]).max() > 0.1 * np.abs(reference).max()  # the goal counts
    np.testing.assert_allclose(jacobian, reference, rtol=0, atol=1e-4 * np.abs(reference).max())
