"""Rigorous enclosures of the joint torques over a box of knots, as first-order Taylor models.

The spline is affine in the knots ``x`` (shape (D,)), so at a sample time the joint angles,
rates and accelerations are exact affine functions of ``x``. With zero momentum and zero
gravity the free-floating arm obeys the Euler-Lagrange equations of its reduced kinetic
energy ``qd^T H*(q) qd / 2`` (Routh reduction at momentum zero), with the generalised
inertia ``H* = H_m - H_bm^T H_b^-1 H_bm``:

    tau = H* qdd + c*,   c*_k = sum_ij (dH*_ki/dq_j - dH*_ij/dq_k / 2) qd_i qd_j,
    dH*/dq_j = dH_m - dH_bm^T W - W^T dH_bm + W^T dH_b W,   W = H_b^-1 H_bm.

``H`` and its derivatives are exact trigonometric polynomials of ``q``
(`jerkplan.bound.inertia_series`); each term ``Re(c e^{i k.q})`` is expanded to first order
in ``x`` with the remainder ``|c| (k.dq)^2 / 2`` (``|e^{i d} - 1 - i d| <= d^2 / 2``), and
the products, the inverse and the sums above are first-order Taylor models
(`jerkplan.bound.taylor`). The result: for every sample, joint and ``x`` in the box,
``tau(x) = value + grad . (x - x0) + r``, ``|r| <= rem``: valid linear cuts of a torque
limit over the box, tight to the square of its size. The identity with the project's
recipe (docs/method.md, Pinocchio's crba and nonLinearEffects) is checked by the tests.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from jerkplan.bound.inertia_series import DEGREE_CHECK, InertiaSeries
from jerkplan.bound.taylor import Taylor, inverse
from jerkplan.problem.model import FloatArray
from jerkplan.robot.model import Robot
from jerkplan.trajectory.spline import KnotSpline

Index = slice | NDArray[np.int64]
"""Rows or columns of a matrix: a slice or an index array."""


class TorqueEnclosure:
    """Torque models of one robot and spline at fixed sample points, for any box.

    Attributes:
        series: the robot's mass matrix as a Fourier series.
        n_base: base degrees of freedom (0, 3 or 6).
        coefficients: shape (T, k, k), the series restricted to the k coupled base dofs and
            joints (`coupled_base_dofs`).
        base_dofs, joint_dofs: where those are in the restricted matrix.
        Pq, Pv, Pa: shape (B, n, D), the affine maps of q, v, a at the B points.
        oq, ov, oa: shape (B, n), their offsets (rad, rad/s, rad/s^2).
    """

    def __init__(
        self,
        robot: Robot,
        spline: KnotSpline,
        segments: NDArray[np.int64],
        t: FloatArray,
        series: InertiaSeries | None = None,
    ) -> None:
        """Args: segments, t: shape (B,), segment index and normalised time of each point."""
        self.series = InertiaSeries(robot) if series is None else series
        self.n_base = robot.n_base
        coupled = coupled_base_dofs(self.series, robot.n_base)
        n = self.series.n
        # only the coupled base dofs and the joints enter: the rest of H is never read
        kept = np.concatenate([coupled, np.arange(robot.n_base, robot.n_base + n)])
        self.coefficients = np.ascontiguousarray(self.series.coefficients[:, kept][:, :, kept])
        self.base_dofs = np.arange(coupled.size, dtype=np.int64)
        self.joint_dofs = slice(coupled.size, coupled.size + n)
        self.Pq, self.oq = spline.point_map(segments, t, 0)
        self.Pv, self.ov = spline.point_map(segments, t, 1)
        self.Pa, self.oa = spline.point_map(segments, t, 2)

    @property
    def local_map(self) -> tuple[FloatArray, FloatArray]:
        """``u = P x + o``: the local variables (q, v, a) of every point, shapes (B, 3n, D)
        and (B, 3n)."""
        P = np.concatenate([self.Pq, self.Pv, self.Pa], axis=1)
        o = np.concatenate([self.oq, self.ov, self.oa], axis=1)
        return P, o

    def _inertia(self, q0: FloatArray, rho: FloatArray) -> tuple[Taylor, list[Taylor]]:
        """Models of ``H`` and of ``dH/dq_j`` for every joint j over the local boxes
        ``u0 +- rho`` (q the first n of the 3n variables), restricted to the coupled base
        dofs and the joints: (B, k, k)."""
        s = self.series
        n = s.n
        theta = q0 @ s.modes.T  # (B, T)
        theta_grad = np.zeros((q0.shape[0], s.modes.shape[0], 3 * n))
        theta_grad[:, :, :n] = s.modes
        reach = np.abs(s.modes) @ rho[:, :n].T  # (T, B), |k . dq| over the box
        z = np.exp(1j * theta)[:, :, None, None] * self.coefficients[None]  # (B, T, k, k)
        half_square = 0.5 * reach.T**2
        pad = DEGREE_CHECK * s.scale

        def model(w: NDArray[np.complex128], weight: float) -> Taylor:
            value = w.real.sum(axis=1)
            grad = np.einsum("btij,btk->bijk", -w.imag, theta_grad)
            rem = np.einsum("btij,bt->bij", np.abs(w), half_square) + pad * weight
            return Taylor(value, grad, rem, rho).padded()

        H = model(z, 1.0)
        dH = [model(1j * s.modes[None, :, j, None, None] * z, 2.0) for j in range(n)]
        return H, dH

    def local_torque(self, u0: FloatArray, rho: FloatArray) -> Taylor:
        """Models of the joint torques over boxes of the local variables.

        Args:
            u0, rho: shape (B, 3n), centre and half-widths of each point's box of
                ``(q, v, a)`` (rad, rad/s, rad/s^2).

        Returns:
            a model of shape (B, n), N m, its gradient in ``(q, v, a)``: (B, n, 3n).

        Raises:
            ValueError: the base inertia cannot be inverted over a box (far too wide).
        """
        n = self.series.n
        H, dH = self._inertia(u0[:, :n], rho)

        def block(M: Taylor, rows: Index, cols: Index) -> Taylor:
            if isinstance(rows, np.ndarray) and isinstance(cols, np.ndarray):
                return M.entries((slice(None), rows[:, None], cols[None, :]))
            return M.entries((slice(None), rows, cols))

        b, m = self.base_dofs, self.joint_dofs
        Hm = block(H, m, m)
        if b.size:
            Hbm = block(H, b, m)
            W = inverse(block(H, b, b)) @ Hbm
            Hstar = Hm - Hbm.transposed() @ W
            dstar = [
                block(d, m, m)
                - block(d, b, m).transposed() @ W
                - W.transposed() @ block(d, b, m)
                + W.transposed() @ block(d, b, b) @ W
                for d in dH
            ]
        else:
            Hstar, dstar = Hm, [block(d, m, m) for d in dH]
        unit = np.eye(3 * n)
        v = Taylor.affine(
            u0[:, n : 2 * n], np.broadcast_to(unit[n : 2 * n], (u0.shape[0], n, 3 * n)), rho
        )
        a = Taylor.affine(
            u0[:, 2 * n :], np.broadcast_to(unit[2 * n :], (u0.shape[0], n, 3 * n)), rho
        )
        G = _stack(dstar)  # (B, j, k, i): dH*_ki / dq_j
        column = v.column().expanded(1)  # (B, 1, n, 1)
        row = column.transposed()  # (B, 1, 1, n)
        v_j = v.expanded(2).expanded(3)  # (B, n, 1, 1)
        first = ((G @ column) * v_j).sum(1)  # (B, k, 1): sum_ij G_j[k, i] v_i v_j
        second = (row @ G @ column).entries((slice(None), slice(None), 0, 0))  # (B, k)
        inertial = (Hstar @ a.column()).entries((slice(None), slice(None), 0))
        bias = first.entries((slice(None), slice(None), 0)) - second.scaled(0.5)
        return (inertial + bias).padded()

    def torque(self, x0: FloatArray, rho: FloatArray) -> Taylor:
        """Models of the joint torques at the B points over the box of knots ``x0 +- rho``.

        Args:
            x0, rho: shape (D,), the box's centre and half-widths (knot units).

        Returns:
            a model of shape (B, n), N m, its gradient in the knots: (B, n, D).
        """
        P, o = self.local_map
        local = self.local_torque(P @ x0 + o, np.abs(P) @ rho)
        grad = np.einsum("bjk,bkd->bjd", local.grad, P)
        box = np.broadcast_to(rho, (P.shape[0], rho.size))
        return Taylor(local.value, grad, local.rem, box)


PATTERN_TOLERANCE = 1e-13
"""An entry of ``H`` whose Fourier coefficients are all below this, relative to the largest
entry, is identically zero (round-off of the transform of exact zeros is about 1e-16)."""


def coupled_base_dofs(series: InertiaSeries, n_base: int) -> NDArray[np.int64]:
    """The base degrees of freedom the arm's motion can reach, shape (k,), sorted.

    ``H_bm^T H_b^-1 H_bm`` only involves the base dofs connected to a joint through entries
    of ``H`` that are not identically zero; the others (the out-of-plane dofs of a planar
    arm) form a block of ``H_b`` that the inverse never mixes in. Leaving them out keeps the
    inverse's enclosure tight.
    """
    pattern = np.abs(series.coefficients).max(axis=0) > PATTERN_TOLERANCE * series.scale
    reached = np.zeros(pattern.shape[0], dtype=bool)
    reached[n_base:] = True
    while True:
        grown = reached | pattern[reached].any(axis=0)
        if np.array_equal(grown, reached):
            break
        reached = grown
    return np.flatnonzero(reached[:n_base]).astype(np.int64)


def _stack(models: list[Taylor]) -> Taylor:
    """Models of one shape stacked on a new entry axis 1."""
    return Taylor(
        np.stack([t.value for t in models], axis=1),
        np.stack([t.grad for t in models], axis=1),
        np.stack([t.rem for t in models], axis=1),
        models[0].rho,
    )
