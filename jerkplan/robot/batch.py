"""Vectorised free-floating inverse dynamics: any batch of states, no Python loop over samples.

Featherstone's floating-base inverse dynamics with every spatial quantity expressed at the base
frame's origin, in base axes (where, with zero gravity, nothing depends on the base pose).
Spatial vectors are [linear; angular], as in Pinocchio. The only Python loops run over joints.
Internally a batch of 3-vectors is (3, B) (see ``vec3``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from jerkplan.robot.attitude import attitude_angles
from jerkplan.robot.chain import Chain
from jerkplan.robot.model import Robot
from jerkplan.robot.vec3 import cross, dot, matvec, skew_sq_inertia, sym_inverse

Array = NDArray[np.float64]
Vec = tuple[Array, Array]  # a spatial vector (linear (3, B), angular (3, B))

__all__ = [
    "BatchDynamics",
    "base_attitude",
    "base_attitude_of",
    "base_velocity",
    "free_floating_dynamics",
]


@dataclass(frozen=True)
class BatchDynamics:
    """Free-floating inverse dynamics of a batch of states with leading shape ``...``.

    Attributes:
        tau: shape (..., n), joint torques, N m (N for prismatic joints).
        base_twist: shape (..., 6), base velocity [m/s; rad/s] in the base (LOCAL) frame.
        base_accel: shape (..., 6), its time derivative.
        base_force: shape (..., 3), N, force the arm applies to the base, base axes.
        base_moment: shape (..., 3), N m, moment the arm applies to the base about the base's
            centre of mass (root link plus spacecraft), base axes.
    """

    tau: Array
    base_twist: Array
    base_accel: Array
    base_force: Array
    base_moment: Array


@dataclass
class _Inertia:
    """A spatial inertia about the base origin: mass, first moment h = m c (3, B), and the
    rotational inertia about the origin Io (3, 3, B)."""

    m: float
    h: Array
    Io: Array

    def apply(self, v: Vec) -> Vec:
        """I v = (m v + w x h, h x v + Io w)."""
        lin, ang = v
        return self.m * lin + cross(ang, self.h), cross(self.h, lin) + matvec(self.Io, ang)

    def plus(self, other: _Inertia) -> _Inertia:
        return _Inertia(self.m + other.m, self.h + other.h, self.Io + other.Io)


@dataclass
class _Kinematics:
    """Joint frames and body inertias in base coordinates for a batch of configurations."""

    p: list[Array]  # joint origins (3, B)
    a: list[Array]  # joint axes (3, B)
    body: list[_Inertia]
    composite: list[_Inertia]
    base_body: _Inertia
    base_composite: _Inertia


_ZERO = 1e-15  # constants below this (rounding noise of rpy rotations) are skipped as zeros

Entry = float | Array | None  # a matrix entry: None = zero, float = constant, (B,) = varying


def _local_rotation(ch: Chain, k: int, q: Array) -> list[list[Entry]]:
    """Entries of L = place_rot_k Rot(axis_k, q_k) (prismatic: place_rot_k), 3x3.

    L = C0 + cos(q) C1 + sin(q) C2 with constants C0 = P A, C1 = P (E - A), C2 = P [axis]x,
    A = axis axis^T, so identically zero entries are known once and skipped.
    """
    P = ch.place_rot[k]
    if not ch.revolute[k]:
        return [
            [None if abs(P[i, j]) < _ZERO else float(P[i, j]) for j in range(3)] for i in range(3)
        ]
    ax = ch.axis[k]
    A = np.outer(ax, ax)
    K = np.array([[0.0, -ax[2], ax[1]], [ax[2], 0.0, -ax[0]], [-ax[1], ax[0], 0.0]])
    C0, C1, C2 = P @ A, P @ (np.eye(3) - A), P @ K
    c, s = np.cos(q[k]), np.sin(q[k])
    out: list[list[Entry]] = []
    for i in range(3):
        row: list[Entry] = []
        for j in range(3):
            c0, c1, c2 = (float(C[i, j]) if abs(C[i, j]) >= _ZERO else 0.0 for C in (C0, C1, C2))
            e: Entry = None
            if c1 != 0.0 or c2 != 0.0:
                e = c0 + c1 * c + c2 * s
            elif c0 != 0.0:
                e = c0
            row.append(e)
        out.append(row)
    return out


def _combo(cols: list[tuple[Array, Entry]], shape: tuple[int, ...]) -> Array:
    """sum_l X_l * e_l over the non-zero entries e_l; zeros of ``shape`` if there are none."""
    acc: Array | None = None
    for X, e in cols:
        if e is None:
            continue
        term = X * e
        acc = term if acc is None else acc + term
    return np.zeros(shape) if acc is None else np.asarray(acc)


def _const_entries(v: Array) -> list[Entry]:
    return [None if abs(x) < _ZERO else float(x) for x in v]


def _rotate_inertia(R: Array, Ic: Array, m: float, c: Array) -> Array:
    """R Ic R^T + m (|c|^2 E - c c^T) for R (3, 3, B), a constant symmetric Ic (3, 3), a mass
    m and a centre of mass c (3, B): the rotational inertia about the origin, (3, 3, B).

    Only the 6 distinct entries are computed, the parallel-axis term fused into them."""
    B = R.shape[-1]
    G = [
        _combo([(R[:, i], e) for i, e in enumerate(_const_entries(Ic[:, j]))], (3, B))
        for j in range(3)
    ]  # G[j] = column j of R Ic, shape (3, B)
    mc = m * c
    mcc = mc[0] * c[0] + mc[1] * c[1] + mc[2] * c[2]
    out = np.empty((3, 3, B))
    for i in range(3):
        for j in range(i, 3):
            x = G[0][i] * R[j, 0]
            x += G[1][i] * R[j, 1]
            x += G[2][i] * R[j, 2]
            x -= mc[i] * c[j]
            if i == j:
                x += mcc
            out[i, j] = x
            if i != j:
                out[j, i] = x
    return out


def _kinematics(ch: Chain, q: Array) -> _Kinematics:
    """Forward kinematics of every joint for q of shape (n, B)."""
    B = q.shape[1]
    R: list[Array] = []
    p: list[Array] = []
    a: list[Array] = []
    body: list[_Inertia] = []
    for k in range(ch.n):
        P = int(ch.parent[k])
        L = _local_rotation(ch, k, q)
        u = ch.place_rot[k] @ ch.axis[k]  # joint axis in the parent frame
        Rk = np.empty((3, 3, B))
        if P < 0:
            for i in range(3):
                for j in range(3):
                    e = L[i][j]
                    Rk[i, j] = 0.0 if e is None else e
            pk = np.broadcast_to(ch.place_pos[k][:, None], (3, B))
            ak = np.broadcast_to(u[:, None], (3, B))
        else:
            RP = R[P]
            for j in range(3):
                Rk[:, j] = _combo([(RP[:, i], L[i][j]) for i in range(3)], (3, B))
            pk = p[P] + _combo(
                list(zip(RP.transpose(1, 0, 2), _const_entries(ch.place_pos[k]), strict=True)),
                (3, B),
            )
            ak = _combo(list(zip(RP.transpose(1, 0, 2), _const_entries(u), strict=True)), (3, B))
        if not ch.revolute[k]:
            pk = pk + ak * q[k]
        c = pk + _combo(
            list(zip(Rk.transpose(1, 0, 2), _const_entries(ch.com[k]), strict=True)), (3, B)
        )
        m = float(ch.mass[k])
        Io = _rotate_inertia(Rk, ch.inertia[k], m, c)
        R.append(Rk)
        p.append(np.asarray(pk))
        a.append(np.asarray(ak))
        body.append(_Inertia(m, m * c, Io))
    c0 = ch.base_com[:, None]
    base_body = _Inertia(
        ch.base_mass,
        np.broadcast_to(ch.base_mass * c0, (3, B)),
        np.broadcast_to(
            (ch.base_inertia + skew_sq_inertia(ch.base_mass, c0)[..., 0])[..., None], (3, 3, B)
        ),
    )
    # composite inertias: new arrays on every sum, so the bodies' arrays stay untouched
    composite = list(body)
    base_composite = base_body
    for k in reversed(range(ch.n)):
        P = int(ch.parent[k])
        if P < 0:
            base_composite = base_composite.plus(composite[k])
        else:
            composite[P] = composite[P].plus(composite[k])
    return _Kinematics(p, a, body, composite, base_body, base_composite)


class _BaseSolver:
    """Solves Ic_0 x = f restricted to the base's motion subspace (batched)."""

    def __init__(self, base: str, Ic: _Inertia) -> None:
        self.base = base
        self.m = Ic.m
        if base == "free-flyer":
            self.c = Ic.h / Ic.m
            self.inv = sym_inverse(Ic.Io - skew_sq_inertia(Ic.m, self.c))
        elif base == "planar":
            hx, hy = Ic.h[0], Ic.h[1]
            mm = np.full_like(hx, Ic.m)
            zero = np.zeros_like(hx)
            M3 = np.stack(
                (
                    np.stack((mm, zero, -hy)),
                    np.stack((zero, mm, hx)),
                    np.stack((-hy, hx, Ic.Io[2, 2])),
                )
            )
            self.inv = sym_inverse(M3)

    def solve(self, f: Vec) -> Vec:
        """x in the base subspace with S^T (Ic_0 x - f) = 0; returns (lin (3, B), ang (3, B))."""
        fl, fn = f
        if self.base == "free-flyer":
            xw = matvec(self.inv, fn - cross(self.c, fl))
            return fl / self.m + cross(self.c, xw), xw
        zero3 = np.zeros_like(fl)
        if self.base == "planar":
            u = matvec(self.inv, np.stack((fl[0], fl[1], fn[2])))
            zero = np.zeros_like(u[0])
            return np.stack((u[0], u[1], zero)), np.stack((zero, zero, u[2]))
        return zero3, zero3


def _mcross(v: Vec, m: Vec) -> Vec:
    """Motion cross product v x m = (w x m_v + v x m_w, w x m_w)."""
    return cross(v[1], m[0]) + cross(v[0], m[1]), cross(v[1], m[1])


def _fcross(v: Vec, f: Vec) -> Vec:
    """Force cross product v x* f = (w x f, v x f + w x n)."""
    return cross(v[1], f[0]), cross(v[0], f[0]) + cross(v[1], f[1])


def _flatten(robot: Robot, *xs: Array) -> tuple[tuple[int, ...], list[Array]]:
    n = robot.n_joints
    arrs = [np.asarray(x, dtype=float) for x in xs]
    lead = arrs[0].shape[:-1]
    for x in arrs:
        if x.shape[-1:] != (n,) or x.shape[:-1] != lead:
            raise ValueError(f"expected arrays of shape (..., {n}) = {(*lead, n)}, got {x.shape}")
    return lead, [np.ascontiguousarray(x.reshape(-1, n).T) for x in arrs]


def _subspace(kin: _Kinematics, revolute: bool, k: int) -> Vec:
    """Motion subspace S_k in base coordinates: (p x a, a) revolute, (a, 0) prismatic."""
    if revolute:
        return cross(kin.p[k], kin.a[k]), kin.a[k]
    return kin.a[k], np.zeros_like(kin.a[k])


def _velocities(
    robot: Robot, kin: _Kinematics, qd: Array
) -> tuple[list[Vec], list[Vec], list[Vec], Vec, _BaseSolver]:
    """Subspaces S_k, joint velocities S_k qd_k, body velocities, the zero-momentum base
    twist and the base solver."""
    ch = robot.chain
    S = [_subspace(kin, bool(ch.revolute[k]), k) for k in range(ch.n)]
    VJ: list[Vec] = []
    vrel: list[Vec] = []
    mom_l = np.zeros((3, qd.shape[1]))
    mom_a = np.zeros((3, qd.shape[1]))
    for k in range(ch.n):
        P = int(ch.parent[k])
        vJ = (S[k][0] * qd[k], S[k][1] * qd[k])
        VJ.append(vJ)
        v = vJ if P < 0 else (vrel[P][0] + vJ[0], vrel[P][1] + vJ[1])
        vrel.append(v)
        hl, ha = kin.body[k].apply(v)
        mom_l += hl
        mom_a += ha
    solver = _BaseSolver(robot.base, kin.base_composite)
    xl, xa = solver.solve((mom_l, mom_a))
    vb = (-xl, -xa)
    return S, VJ, [(v[0] + vb[0], v[1] + vb[1]) for v in vrel], vb, solver


def base_velocity(robot: Robot, q: Array, qd: Array) -> Array:
    """Zero-momentum base twist for q, qd of shape (..., n); returns (..., 6) [lin; ang], LOCAL."""
    lead, (qT, qdT) = _flatten(robot, q, qd)
    kin = _kinematics(robot.chain, qT)
    _, _, _, vb, _ = _velocities(robot, kin, qdT)
    return np.concatenate(vb).T.reshape(*lead, 6)


def free_floating_dynamics(robot: Robot, q: Array, qd: Array, qdd: Array) -> BatchDynamics:
    """Joint torques and base reaction under zero momentum and zero gravity.

    Args:
        q, qd, qdd: shape (..., n), joint positions (rad or m), rates, accelerations.

    Returns:
        BatchDynamics with leading shape ``...``.
    """
    lead, (qT, qdT, qddT) = _flatten(robot, q, qd, qdd)
    ch = robot.chain
    kin = _kinematics(ch, qT)
    S, VJ, v, vb, solver = _velocities(robot, kin, qdT)
    # accelerations with a_b = 0, and body forces f_k = I a + v x* I v
    acc: list[Vec] = []
    fc: list[Vec] = []
    for k in range(ch.n):
        P = int(ch.parent[k])
        cl, ca = _mcross(v[k], VJ[k])
        al = S[k][0] * qddT[k] + cl
        aa = S[k][1] * qddT[k] + ca
        if P >= 0:
            al = al + acc[P][0]
            aa = aa + acc[P][1]
        acc.append((al, aa))
        Ia = kin.body[k].apply((al, aa))
        g = _fcross(v[k], kin.body[k].apply(v[k]))
        fc.append((Ia[0] + g[0], Ia[1] + g[1]))
    f0 = _fcross(vb, kin.base_body.apply(vb))
    tot_l, tot_a = f0[0].copy(), f0[1].copy()
    for k in reversed(range(ch.n)):
        P = int(ch.parent[k])
        if P < 0:
            tot_l += fc[k][0]
            tot_a += fc[k][1]
        else:
            fc[P] = (fc[P][0] + fc[k][0], fc[P][1] + fc[k][1])
    xl, xa = solver.solve((tot_l, tot_a))
    ab = (-xl, -xa)
    tau = np.empty_like(qT)
    wl = np.zeros_like(tot_l)
    wa = np.zeros_like(tot_a)
    for k in range(ch.n):
        Fa = kin.composite[k].apply(ab)
        Fl, Fn = fc[k][0] + Fa[0], fc[k][1] + Fa[1]
        if ch.revolute[k]:
            tau[k] = dot(kin.a[k], Fn - cross(kin.p[k], Fl))
        else:
            tau[k] = dot(kin.a[k], Fl)
        if ch.parent[k] < 0:
            wl -= Fl
            wa -= Fn
    moment = wa - cross(ch.base_com[:, None], wl)
    return BatchDynamics(
        tau=tau.T.reshape(*lead, ch.n),
        base_twist=np.concatenate(vb).T.reshape(*lead, 6),
        base_accel=np.concatenate(ab).T.reshape(*lead, 6),
        base_force=wl.T.reshape(*lead, 3),
        base_moment=moment.T.reshape(*lead, 3),
    )


def base_attitude(
    robot: Robot, times: Array, q: Array, qd: Array, qdd: Array | None = None
) -> Array:
    """Angle (rad) of the base rotation from its start along trajectories.

    Args:
        times: shape (N,), s, non-decreasing (a knot may be repeated, dt = 0).
        q, qd: shape (P, N, n) (or (N, n)), joint positions and rates at ``times``.
        qdd: the joint accelerations, same shape, or None.

    Returns:
        Shape (P, N) (or (N,)): angle of R(0)^T R(t), 0 at the first sample, composed with a
        log-depth scan; see ``attitude``. Second-order scheme (trapezoidal exp map) without
        ``qdd``; with it, the base angular acceleration enters a fourth-order Hermite-Magnus
        step (the scheme of ``report.motion_report``, so the limit and the CSV agree).
    """
    t = np.asarray(times, dtype=float)
    if qdd is None:
        return attitude_angles(t, base_velocity(robot, q, qd)[..., 3:])
    dyn = free_floating_dynamics(robot, q, qd, qdd)
    return base_attitude_of(t, dyn)


def base_attitude_of(times: Array, dyn: BatchDynamics) -> Array:
    """``base_attitude`` (fourth order) from already computed dynamics of shape (P, N) or (N,)."""
    t = np.asarray(times, dtype=float)
    return attitude_angles(t, dyn.base_twist[..., 3:], dyn.base_accel[..., 3:])
