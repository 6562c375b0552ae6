"""Vectorised free-floating inverse dynamics: any batch of states, no Python loop over samples.

Featherstone's floating-base inverse dynamics with every spatial quantity expressed at the base
frame's origin, in base axes (where, with zero gravity, nothing depends on the base pose).
Spatial vectors are [linear; angular], as in Pinocchio. The only Python loops run over joints.

Every body's spatial inertia is kept as its mass m, centre of mass c and rotational inertia J
about c (base axes), and applied in that form: I (v, w) = (m u, c x m u + J w) with
u = v + w x c the velocity of the centre of mass. Each component of a batched quantity is a
(B,) array, a constant or an identical zero (see ``vec3.Entry``); constant folding removes the
work that a chain's structure makes vanish (e.g. planar motion, fixed or planar roots).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from jerkplan.robot.attitude import attitude_angles
from jerkplan.robot.chain import Chain
from jerkplan.robot.model import Robot
from jerkplan.robot.vec3 import (
    V3,
    Entry,
    Term,
    add,
    add3,
    const,
    const3,
    cross3,
    dense,
    div,
    dot3,
    lc,
    matvec3,
    scale3,
    sub3,
    sym_inverse3,
    work,
)

Array = NDArray[np.float64]
M3 = tuple[V3, V3, V3]  # a 3x3 matrix by rows
Vec = tuple[V3, V3]  # a spatial vector (linear, angular)

__all__ = [
    "BatchDynamics",
    "base_attitude",
    "base_attitude_of",
    "base_velocity",
    "free_floating_dynamics",
]

_NONE3: V3 = (None, None, None)
Terms3 = list[list[Term]]  # terms of the 3 components of a sum of vectors


def _terms3() -> Terms3:
    return [[], [], []]


def _push3(t: Terms3, v: V3, sign: float = 1.0) -> None:
    for i in range(3):
        t[i].append((sign, v[i], 1.0))


def _sum3(t: Terms3) -> V3:
    return lc(*t[0]), lc(*t[1]), lc(*t[2])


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
class _Body:
    """A body in base coordinates: mass, centre of mass c and rotational inertia J about c
    (symmetric, rows)."""

    m: float
    c: V3
    J: M3

    def apply(self, v: Vec) -> Vec:
        """I v = (m u, c x m u + J w), u = v + w x c."""
        lin, w = v
        p = scale3(add3(lin, cross3(w, self.c)), self.m)
        return p, add3(cross3(self.c, p), matvec3(self.J, w))


@dataclass
class _Kinematics:
    """Joint frames and bodies in base coordinates for a batch of configurations."""

    B: int
    p: list[V3]  # joint origins
    a: list[V3]  # joint axes
    body: list[_Body]
    base_body: _Body


def _local_rotation(ch: Chain, k: int, q: Array) -> M3:
    """Entries of L = place_rot_k Rot(axis_k, q_k) (prismatic: place_rot_k).

    L = C0 + cos(q) C1 + sin(q) C2 with constants C0 = P A, C1 = P (E - A), C2 = P [axis]x,
    A = axis axis^T, so identically zero entries are known once and skipped.
    """
    P = ch.place_rot[k]
    if not ch.revolute[k]:
        return const3(P[0]), const3(P[1]), const3(P[2])
    ax = ch.axis[k]
    A = np.outer(ax, ax)
    K = np.array([[0.0, -ax[2], ax[1]], [ax[2], 0.0, -ax[0]], [-ax[1], ax[0], 0.0]])
    C0, C1, C2 = P @ A, P @ (np.eye(3) - A), P @ K
    c, s = np.cos(q[k], out=work(q.shape[1])), np.sin(q[k], out=work(q.shape[1]))

    def entry(i: int, j: int) -> Entry:
        return lc((1.0, const(C0[i, j]), 1.0), (1.0, const(C1[i, j]), c), (1.0, const(C2[i, j]), s))

    return (
        (entry(0, 0), entry(0, 1), entry(0, 2)),
        (entry(1, 0), entry(1, 1), entry(1, 2)),
        (entry(2, 0), entry(2, 1), entry(2, 2)),
    )


def _matmul(A: M3, L: M3) -> M3:
    rows = []
    for i in range(3):
        Ai = A[i]
        rows.append(
            tuple(
                lc((1.0, Ai[0], L[0][j]), (1.0, Ai[1], L[1][j]), (1.0, Ai[2], L[2][j]))
                for j in range(3)
            )
        )
    return rows[0], rows[1], rows[2]  # type: ignore[return-value]


def _rotate_inertia(R: M3, Ic: Array) -> M3:
    """R Ic R^T for a constant symmetric Ic, only the 6 distinct entries computed."""
    Icc = [[const(Ic[i, j]) for j in range(3)] for i in range(3)]
    G = [
        [
            lc((1.0, R[i][0], Icc[0][j]), (1.0, R[i][1], Icc[1][j]), (1.0, R[i][2], Icc[2][j]))
            for j in range(3)
        ]
        for i in range(3)
    ]  # G = R Ic
    J = [[None] * 3 for _ in range(3)]  # type: list[list[Entry]]
    for i in range(3):
        for j in range(i, 3):
            x = lc((1.0, G[i][0], R[j][0]), (1.0, G[i][1], R[j][1]), (1.0, G[i][2], R[j][2]))
            J[i][j] = x
            J[j][i] = x
    return (J[0][0], J[0][1], J[0][2]), (J[1][0], J[1][1], J[1][2]), (J[2][0], J[2][1], J[2][2])


def _const_matrix(M: Array) -> M3:
    return const3(M[0]), const3(M[1]), const3(M[2])


def _kinematics(ch: Chain, q: Array) -> _Kinematics:
    """Forward kinematics of every joint for q of shape (n, B)."""
    R: list[M3] = []
    p: list[V3] = []
    a: list[V3] = []
    body: list[_Body] = []
    for k in range(ch.n):
        P = int(ch.parent[k])
        L = _local_rotation(ch, k, q)
        u = const3(ch.place_rot[k] @ ch.axis[k])  # joint axis in the parent frame
        pos = const3(ch.place_pos[k])
        if P < 0:
            Rk, pk, ak = L, pos, u
        else:
            Rk = _matmul(R[P], L)
            pk = add3(p[P], matvec3(R[P], pos))
            ak = matvec3(R[P], u)
        if not ch.revolute[k]:
            pk = add3(pk, scale3(ak, q[k]))
        c = add3(pk, matvec3(Rk, const3(ch.com[k])))
        R.append(Rk)
        p.append(pk)
        a.append(ak)
        body.append(_Body(float(ch.mass[k]), c, _rotate_inertia(Rk, ch.inertia[k])))
    base = _Body(ch.base_mass, const3(ch.base_com), _const_matrix(ch.base_inertia))
    return _Kinematics(q.shape[1], p, a, body, base)


def _origin_inertia(
    bodies: list[_Body], entries: list[tuple[int, int]]
) -> dict[tuple[int, int], Entry]:
    """Entries of sum (J + m (|c|^2 E - c c^T)), the rotational inertia about the origin."""
    out: dict[tuple[int, int], Entry] = {}
    for i, j in entries:
        terms: list[Term] = []
        for b in bodies:
            terms.append((1.0, b.J[i][j], 1.0))
            if i == j:
                for o in range(3):
                    if o != i:
                        terms.append((b.m, b.c[o], b.c[o]))
            else:
                terms.append((-b.m, b.c[i], b.c[j]))
        out[i, j] = lc(*terms)
    return out


class _BaseSolver:
    """Solves Ic_0 x = f restricted to the base's motion subspace (batched)."""

    def __init__(self, base: str, kin: _Kinematics) -> None:
        self.base = base
        bodies = [kin.base_body, *kin.body]
        self.m = sum(b.m for b in bodies)
        H = tuple(lc(*((b.m, b.c[i], 1.0) for b in bodies)) for i in range(3))
        if base == "free-flyer":
            Io = _origin_inertia(bodies, [(0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)])
            self.c: V3 = (div(H[0], self.m), div(H[1], self.m), div(H[2], self.m))
            m, c = self.m, self.c
            Ig: list[list[Entry]] = [[None] * 3 for _ in range(3)]
            for i in range(3):
                for j in range(i, 3):
                    if i == j:
                        x = lc(
                            (1.0, Io[i, i], 1.0), *((-m, c[o], c[o]) for o in range(3) if o != i)
                        )
                    else:
                        x = lc((1.0, Io[i, j], 1.0), (m, c[i], c[j]))
                    Ig[i][j] = Ig[j][i] = x
            self.inv = sym_inverse3(
                (
                    (Ig[0][0], Ig[0][1], Ig[0][2]),
                    (Ig[1][0], Ig[1][1], Ig[1][2]),
                    (Ig[2][0], Ig[2][1], Ig[2][2]),
                )
            )
        elif base == "planar":
            Izz = _origin_inertia(bodies, [(2, 2)])[2, 2]
            hx, hy = H[0], H[1]
            nhy = lc((-1.0, hy, 1.0))
            self.inv = sym_inverse3(((self.m, None, nhy), (None, self.m, hx), (nhy, hx, Izz)))

    def solve(self, f: Vec) -> Vec:
        """x in the base subspace with S^T (Ic_0 x - f) = 0."""
        fl, fn = f
        if self.base == "free-flyer":
            xw = matvec3(self.inv, sub3(fn, cross3(self.c, fl)))
            return add3(scale3(fl, 1.0 / self.m), cross3(self.c, xw)), xw
        if self.base == "planar":
            u = matvec3(self.inv, (fl[0], fl[1], fn[2]))
            return (u[0], u[1], None), (None, None, u[2])
        return _NONE3, _NONE3


def _neg3(a: V3) -> V3:
    return lc((-1.0, a[0], 1.0)), lc((-1.0, a[1], 1.0)), lc((-1.0, a[2], 1.0))


def _flatten(robot: Robot, *xs: Array) -> tuple[tuple[int, ...], list[Array]]:
    n = robot.n_joints
    arrs = [np.asarray(x, dtype=float) for x in xs]
    lead = arrs[0].shape[:-1]
    for x in arrs:
        if x.shape[-1:] != (n,) or x.shape[:-1] != lead:
            raise ValueError(f"expected arrays of shape (..., {n}) = {(*lead, n)}, got {x.shape}")
    return lead, [np.ascontiguousarray(x.reshape(-1, n).T) for x in arrs]


@dataclass
class _Velocities:
    S: list[Vec]  # motion subspaces, base coordinates
    VJ: list[Vec]  # joint velocities S_k qd_k
    v: list[Vec]  # body velocities
    vb: Vec  # base twist
    solver: _BaseSolver


def _velocities(robot: Robot, kin: _Kinematics, qd: Array) -> _Velocities:
    """Subspaces S_k, joint velocities S_k qd_k, body velocities, the zero-momentum base
    twist and the base solver."""
    ch = robot.chain
    S: list[Vec] = []
    VJ: list[Vec] = []
    vrel: list[Vec] = []
    mom_l, mom_a = _terms3(), _terms3()
    for k in range(ch.n):
        P = int(ch.parent[k])
        # motion subspace: (p x a, a) revolute, (a, 0) prismatic
        Sk = (cross3(kin.p[k], kin.a[k]), kin.a[k]) if ch.revolute[k] else (kin.a[k], _NONE3)
        S.append(Sk)
        vJ = (scale3(Sk[0], qd[k]), scale3(Sk[1], qd[k]))
        VJ.append(vJ)
        v = vJ if P < 0 else (add3(vrel[P][0], vJ[0]), add3(vrel[P][1], vJ[1]))
        vrel.append(v)
        hl, ha = kin.body[k].apply(v)
        _push3(mom_l, hl)
        _push3(mom_a, ha)
    solver = _BaseSolver(robot.base, kin)
    if robot.base == "fixed":
        return _Velocities(S, VJ, vrel, (_NONE3, _NONE3), solver)
    xl, xa = solver.solve((_sum3(mom_l), _sum3(mom_a)))
    vb = (_neg3(xl), _neg3(xa))
    v_abs = [(add3(v[0], vb[0]), add3(v[1], vb[1])) for v in vrel]
    return _Velocities(S, VJ, v_abs, vb, solver)


def _stack(vs: list[Entry], B: int) -> Array:
    return np.stack([dense(x, B) for x in vs])


def base_velocity(robot: Robot, q: Array, qd: Array) -> Array:
    """Zero-momentum base twist for q, qd of shape (..., n); returns (..., 6) [lin; ang], LOCAL."""
    lead, (qT, qdT) = _flatten(robot, q, qd)
    kin = _kinematics(robot.chain, qT)
    vel = _velocities(robot, kin, qdT)
    return _stack([*vel.vb[0], *vel.vb[1]], kin.B).T.reshape(*lead, 6)


def _bias_force(b: _Body, v: Vec, acc: Vec) -> Vec:
    """f = I a + v x* I v = (m a_c, c x m a_c + J alpha + w x J w), with a_c the classical
    acceleration of the centre of mass, a + alpha x c + w x (v + w x c)."""
    lin, w = v
    al, aa = acc
    u = add3(lin, cross3(w, b.c))
    ac = add3(add3(al, cross3(aa, b.c)), cross3(w, u))
    fl = scale3(ac, b.m)
    Jw = matvec3(b.J, w)
    fn = add3(add3(cross3(b.c, fl), matvec3(b.J, aa)), cross3(w, Jw))
    return fl, fn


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
    vel = _velocities(robot, kin, qdT)
    S, VJ, v, vb, solver = vel.S, vel.VJ, vel.v, vel.vb, vel.solver
    # accelerations with a_b = 0, and body forces f_k = I a + v x* I v
    acc: list[Vec] = []
    fc: list[Vec] = []
    tot_l, tot_a = _terms3(), _terms3()
    for k in range(ch.n):
        P = int(ch.parent[k])
        vP = vb if P < 0 else v[P]
        aP = (_NONE3, _NONE3) if P < 0 else acc[P]
        wP, vJ = vP[1], VJ[k]
        # a_k = a_P + S qdd + v_P x vJ, (w x vJ_l + v x vJ_w, w x vJ_w)
        cl = add3(cross3(wP, vJ[0]), cross3(vP[0], vJ[1]))
        ca = cross3(wP, vJ[1])
        al = add3(add3(aP[0], scale3(S[k][0], qddT[k])), cl)
        aa = add3(add3(aP[1], scale3(S[k][1], qddT[k])), ca)
        acc.append((al, aa))
        f = _bias_force(kin.body[k], v[k], (al, aa))
        fc.append(f)
        _push3(tot_l, f[0])
        _push3(tot_a, f[1])
    if robot.base != "fixed":
        f0 = _bias_force(kin.base_body, vb, (_NONE3, _NONE3))
        _push3(tot_l, f0[0])
        _push3(tot_a, f0[1])
        xl, xa = solver.solve((_sum3(tot_l), _sum3(tot_a)))
        ab: Vec = (_neg3(xl), _neg3(xa))
        # add I_k a_b to every body force
        for k in range(ch.n):
            Ia = kin.body[k].apply(ab)
            fc[k] = (add3(fc[k][0], Ia[0]), add3(fc[k][1], Ia[1]))
    else:
        ab = (_NONE3, _NONE3)
    # subtree forces
    wl, wa = _terms3(), _terms3()
    for k in reversed(range(ch.n)):
        P = int(ch.parent[k])
        if P < 0:
            _push3(wl, fc[k][0], -1.0)
            _push3(wa, fc[k][1], -1.0)
        else:
            fc[P] = (add3(fc[P][0], fc[k][0]), add3(fc[P][1], fc[k][1]))
    B = kin.B
    tau = np.empty_like(qT)
    for k in range(ch.n):
        tau[k] = dense(add(dot3(S[k][0], fc[k][0]), dot3(S[k][1], fc[k][1])), B)
    fl3, fa3 = _sum3(wl), _sum3(wa)
    moment = sub3(fa3, cross3(const3(ch.base_com), fl3))
    return BatchDynamics(
        tau=tau.T.reshape(*lead, ch.n),
        base_twist=_stack([*vb[0], *vb[1]], B).T.reshape(*lead, 6),
        base_accel=_stack([*ab[0], *ab[1]], B).T.reshape(*lead, 6),
        base_force=_stack(list(fl3), B).T.reshape(*lead, 3),
        base_moment=_stack(list(moment), B).T.reshape(*lead, 3),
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
