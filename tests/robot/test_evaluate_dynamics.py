"""``jerkplan evaluate`` end to end: the trajectory CSV's dynamics columns against references.

Each test runs the real command (typer's CliRunner on ``jerkplan.cli.app:app``), reads the CSV
back with the csv module and recomputes its columns independently: the planar robot with the
hand-derived Lagrangian model of ``tests.support.robot_helpers`` (numpy only, no Pinocchio), the UR5
and the Panda with Pinocchio's centroidal momentum and the generalised Jacobian.
"""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from numpy.typing import NDArray
from typer.testing import CliRunner

from jerkplan.cli.app import app
from jerkplan.problem.knots_file import load_knots
from jerkplan.problem.loader import load_problem
from jerkplan.robot.configuration import pin_configuration, pin_velocity
from jerkplan.robot.model import Robot
from jerkplan.robot.pinocchio_dynamics import generalized_jacobian
from jerkplan.trajectory.baseline import baseline_knots
from tests.support.robot_helpers import lagrangian_dynamics, mass_matrix

Array = NDArray[np.float64]
CONFIGS = Path(__file__).resolve().parents[2] / "configs"


def _evaluate(config: Path, knots: Path, out: Path) -> tuple[int, dict[str, Array]]:
    """Run ``jerkplan evaluate``; return its exit code and the CSV's columns by name."""
    res = CliRunner().invoke(
        app, ["evaluate", str(config), "--knots", str(knots), "-o", str(out), "--no-plots"]
    )
    assert out.is_file() and out.with_suffix(".json").is_file(), res.output
    with out.open(newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], np.array(rows[1:], dtype=float)
    return res.exit_code, {name: body[:, i] for i, name in enumerate(header)}


def _joint_block(cols: dict[str, Array], prefix: str, names: tuple[str, ...]) -> Array:
    return np.stack([cols[f"{prefix}_{j}"] for j in names], axis=1)


def _write_knots(path: Path, q: Array, v: Array) -> Path:
    def rows(a: Array) -> str:
        return "".join("  - [" + ", ".join(repr(float(x)) for x in r) + "]\n" for r in a)

    path.write_text("q:\n" + rows(q) + "v:\n" + rows(v))
    return path


def _planar_w(q: Array, qd: Array) -> Array:
    """Zero-momentum base angular rate of the Lagrangian model for rows of q, qd (N, 2)."""
    out = np.empty(len(q))
    for i in range(len(q)):
        M = mass_matrix(np.array([0.0, 0.0, 0.0, q[i, 0], q[i, 1]]))
        out[i] = -np.linalg.solve(M[:3, :3], M[:3, 3:] @ qd[i])[2]
    return out


def test_paper_knots_csv_matches_the_hand_derived_lagrangian_model(tmp_path: Path) -> None:
    config, knots = CONFIGS / "planar2dof.yaml", CONFIGS / "paper-knots.yaml"
    code, cols = _evaluate(config, knots, tmp_path / "paper.csv")
    assert code == 3  # the paper's knots break the velocity limit: written, marked infeasible
    names = ("joint1", "joint2")
    q, qd, qdd = (_joint_block(cols, p, names) for p in ("q", "qd", "qdd"))
    tau = _joint_block(cols, "tau", names)
    ref = [
        lagrangian_dynamics(np.array([0.0, 0.0, 0.0, *q[i]]), qd[i], qdd[i]) for i in range(len(q))
    ]
    ref_tau = np.array([r["tau"] for r in ref])
    ref_force = np.array([np.linalg.norm(r["force"]) for r in ref])
    ref_moment = np.array([abs(float(r["moment_z"])) for r in ref])  # about the base com (origin)
    # 1e-4 relative to each column's peak (the CSV holds 15 significant digits; both sides are
    # exact formulas, so the observed agreement is far tighter).
    for got, want in (
        (tau, ref_tau),
        (cols["base_force"], ref_force),
        (cols["base_moment"], ref_moment),
    ):
        np.testing.assert_allclose(got, want, rtol=1e-4, atol=1e-4 * np.abs(want).max())
    assert np.abs(ref_tau).max() > 1.0 and ref_force.max() > 0.1  # a non-trivial motion

    # attitude: theta(t) = integral of the reference base rate along the exact spline, by
    # 5-point Gauss-Legendre on every sample interval (exact to ~1e-12 here)
    problem = load_problem(config)
    x = load_knots(knots, problem)
    t = cols["time"]
    gx, gw = np.polynomial.legendre.leggauss(5)
    a, b = t[:-1], t[1:]
    tg = (0.5 * (a + b))[:, None] + 0.5 * (b - a)[:, None] * gx[None, :]
    w = _planar_w(
        problem.spline.evaluate(x, tg.ravel(), 0), problem.spline.evaluate(x, tg.ravel(), 1)
    )
    theta = np.concatenate([[0.0], np.cumsum(0.5 * (b - a) * (w.reshape(tg.shape) @ gw))])
    ref_att = np.abs(theta)
    assert ref_att.max() < np.pi  # no fold of the angle at pi
    got_att = cols["base_attitude"]
    err = np.abs(got_att - ref_att).max() / ref_att.max()
    print(f"attitude: peak {ref_att.max():.6f} rad, max error relative to the peak {err:.2e}")
    assert err < 1e-4
    # the planar base stays in its plane: its quaternion is a pure yaw of the same angle
    yaw = 2.0 * np.arctan2(cols["base_qz"], cols["base_qw"])
    np.testing.assert_allclose(np.abs(yaw), ref_att, atol=1e-4 * ref_att.max())
    np.testing.assert_allclose(cols["base_qx"], 0.0, atol=1e-12)
    np.testing.assert_allclose(cols["base_qy"], 0.0, atol=1e-12)


@pytest.fixture(scope="module", params=["ur5", "panda"])
def spacecraft_run(
    request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory
) -> tuple[str, dict[str, Array]]:
    """``evaluate`` of the spacecraft problem on its baseline knots (straight line, mean speed)."""
    name = str(request.param)
    config = CONFIGS / f"{name}-spacecraft.yaml"
    problem = load_problem(config)
    x = baseline_knots(problem.spline)
    m, n = problem.spline.n_knots, problem.spline.n_joints
    folder = tmp_path_factory.mktemp(name)
    knots = _write_knots(folder / "knots.yaml", x[: m * n].reshape(m, n), x[m * n :].reshape(m, n))
    code, cols = _evaluate(config, knots, folder / "result.csv")
    assert code == 0  # the configs' limits admit their baseline
    return name, cols


def _weights(t: Array, i: int) -> tuple[float, float]:
    """Second-order derivative weights (w-, w+) at t[i] on an uneven grid: f'(t_i) ~
    w+ (f(t_{i+1}) - f(t_i)) - w- (f(t_{i-1}) - f(t_i)) (a knot joins segments of unequal step)."""
    h1, h2 = t[i] - t[i - 1], t[i + 1] - t[i]
    return h2 / (h1 * (h1 + h2)), h1 / (h2 * (h1 + h2))


def _unique_rows(cols: dict[str, Array]) -> Array:
    """Row indices with distinct times (the second row of a repeated knot time dropped)."""
    return np.flatnonzero(np.diff(cols["time"], prepend=-1.0) > 0.0)


def _csv_motion(
    name: str, cols: dict[str, Array]
) -> tuple[Robot, NDArray[np.int64], Array, Array, Array, Array]:
    """The robot and the CSV's distinct-time rows: indices, t, q, qd, base pose (N, 7)."""
    robot = load_problem(CONFIGS / f"{name}-spacecraft.yaml").robot
    names = robot.joint_names
    idx = _unique_rows(cols)
    q, qd = _joint_block(cols, "q", names)[idx], _joint_block(cols, "qd", names)[idx]
    columns = ("px", "py", "pz", "qx", "qy", "qz", "qw")
    pose = np.stack([cols[f"base_{c}"] for c in columns], 1)[idx]
    return robot, idx, cols["time"][idx], q, qd, pose


def test_total_momentum_stays_zero_along_the_csv_motion(
    spacecraft_run: tuple[str, dict[str, Array]],
) -> None:
    # The base twist is not a CSV column, so it is recovered from the CSV's base poses by a
    # second-order difference of log6(M_i^-1 M_{i+-1}) (LOCAL, O(dt^2), uneven steps); then
    # Pinocchio's centroidal momentum of (pose, q, [twist; qd]) must vanish. The reference scale
    # is the momentum of the same joint motion on a base held still: the CSV's base motion must
    # cancel it to the finite-difference error ~ dt^2 |d3v/dt3| / 6, dt up to 0.08 s (observed
    # 2.5e-3 of it for the UR5, 2.7e-3 for the Panda; bound 1e-2). A base twist in the wrong
    # frame, or without the arm's coupling, leaves an error of order 1.
    name, cols = spacecraft_run
    robot, _, t, q, qd, pose = _csv_motion(name, cols)
    M = [pin.XYZQUATToSE3(p) for p in pose]
    model, data = robot.model, robot.model.createData()
    worst_l = worst_a = scale_l = scale_a = 0.0
    for i in range(1, len(t) - 1):
        wm, wp = _weights(t, i)
        ahead = np.array(pin.log6(M[i].inverse() * M[i + 1]).vector)
        back = np.array(pin.log6(M[i].inverse() * M[i - 1]).vector)
        twist = wp * ahead - wm * back
        x = pin_configuration(robot, q[i], M[i])
        h = np.array(
            pin.computeCentroidalMomentum(model, data, x, pin_velocity(robot, qd[i], twist)).vector
        )
        h0 = np.array(
            pin.computeCentroidalMomentum(model, data, x, pin_velocity(robot, qd[i])).vector
        )
        worst_l, worst_a = max(worst_l, np.linalg.norm(h[:3])), max(worst_a, np.linalg.norm(h[3:]))
        scale_l, scale_a = (
            max(scale_l, np.linalg.norm(h0[:3])),
            max(scale_a, np.linalg.norm(h0[3:])),
        )
    print(
        f"{name}: |P| {worst_l:.2e} of {scale_l:.2e} N s, |L| {worst_a:.2e} of {scale_a:.2e} N m s"
    )
    assert scale_l > 1e-2 and scale_a > 1e-2  # the arm really moves
    assert worst_l < 1e-2 * scale_l and worst_a < 1e-2 * scale_a


def test_ee_column_velocity_matches_the_generalised_jacobian(
    spacecraft_run: tuple[str, dict[str, Array]],
) -> None:
    # Central differences of ee_p* (inertial frame) against J_g qd at the CSV's base pose,
    # J_g = J_m - J_b H_b^-1 H_bm (LOCAL_WORLD_ALIGNED linear rows). Error ~ dt^2 |p'''| / 6
    # (observed 2.9e-3 of the peak speed for the UR5, 2.8e-3 for the Panda; bound 1e-2). The
    # fixed-base Jacobian J_m (no base term J_b H_b^-1 H_bm) misses by more, checked last.
    name, cols = spacecraft_run
    robot, idx, t, q, qd, pose = _csv_motion(name, cols)
    ee = np.stack([cols["ee_px"], cols["ee_py"], cols["ee_pz"]], 1)[idx]
    data = robot.model.createData()
    fd = np.empty((len(t) - 2, 3))
    jv = np.empty_like(fd)
    fixed = np.empty_like(fd)
    for i in range(1, len(t) - 1):
        wm, wp = _weights(t, i)
        fd[i - 1] = wp * (ee[i + 1] - ee[i]) - wm * (ee[i - 1] - ee[i])
        J, oMf = generalized_jacobian(robot, q[i], pin.XYZQUATToSE3(pose[i]), data)
        np.testing.assert_allclose(np.array(oMf.translation), ee[i], atol=1e-9)
        jv[i - 1] = J[:3] @ qd[i]
        x = pin_configuration(robot, q[i], pin.XYZQUATToSE3(pose[i]))
        Jfull = pin.computeFrameJacobian(
            robot.model, data, x, robot.ee_frame_id, pin.LOCAL_WORLD_ALIGNED
        )
        fixed[i - 1] = Jfull[:3, robot.n_base :] @ qd[i]
    speed = np.abs(jv).max()
    err = np.abs(fd - jv).max()
    print(f"{name}: ee speed peak {speed:.3e} m/s, finite-difference error {err / speed:.2e}")
    assert speed > 1e-2 and err < 1e-2 * speed
    fixed_err = np.abs(fd - fixed).max() / speed
    print(f"{name}: fixed-base Jacobian error {fixed_err:.2e}")
    assert fixed_err > 3e-2
