"""Vectorised free-floating inverse dynamics: any batch of states, no Python loop over samples.

Featherstone's floating-base inverse dynamics with every spatial quantity expressed at the base
frame's origin, in base axes (where, with zero gravity, nothing depends on the base pose).
Spatial vectors are [linear; angular], as in Pinocchio. The only Python loops run over joints.

Every body's spatial inertia is kept as its mass m, centre of mass c and rotational inertia J
about c (base axes), and applied in that form: I (v, w) = (m u, c x m u + J w) with
u = v + w x c the velocity of the centre of mass. Each component of a batched quantity is a
(B,) array, a constant or an identical zero (see ``vec3.Entry``); constant folding removes the
work that a chain's structure makes vanish (e.g. planar motion, fixed or planar roots), and each
component is one fused sum of products (``Algebra.lc``), so few intermediate arrays are made.

Work arrays come from a caller-owned ``DynamicsWorkspace`` (or fresh ones without it); results
are always copied out of it, so they stay valid whatever the workspace does next.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from jerkplan.robot.attitude import attitude_angles
from jerkplan.robot.chain import Chain
from jerkplan.robot.model import Robot
from jerkplan.robot.vec3 import (
    M3,
    V3,
    ZERO_TOL,
    Algebra,
    Entry,
    Term,
    WorkArrays,
    const3,
    cross_terms,
    dense,
    matvec_terms,
)

Array = NDArray[np.float64]
Vec = tuple[V3, V3]  # a spatial vector (linear, angular)

__all__ = [
    "BatchDynamics",
    "DynamicsWorkspace",
    "base_attitude",
    "base_attitude_of",
    "base_velocity",
    "free_floating_dynamics",
]

_NONE3: V3 = (None, None, None)
_IDENTITY: M3 = ((1.0, None, None), (None, 1.0, None), (None, None, 1.0))


class DynamicsWorkspace(WorkArrays):
    """Work arrays for ``free_floating_dynamics``, ``base_velocity`` and ``base_attitude``.

    Create one per problem and thread, keep it, and pass it to every call: the (B,) work
    arrays (a few hundred: about 450 for a UR5, 550 for panda_arm, 8 B bytes each) are then
    allocated once and reused, instead of being allocated (and page-faulted) on every call,
    which makes a call about twice as fast at B = 15000. The workspace holds no
    result: every returned array is a fresh copy, valid after any later call. Calls may
    switch robots and batch sizes freely; the arrays grow to the largest batch seen
    (``nbytes``; ``clear`` frees them). Not thread-safe: concurrent or nested use of one
    workspace raises RuntimeError (best-effort detection).
    """


@dataclass(frozen=True)
class BatchDynamics:
    """Free-floating inverse dynamics of a batch of states with leading shape ``...``.

    Every array is owned by the caller (never a view of a workspace).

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


@dataclass
class _Kinematics:
    """Joint frames and bodies in base coordinates for a batch of configurations."""

    B: int
    p: list[V3]  # joint origins
    a: list[V3]  # joint axes
    body: list[_Body]
    base_body: _Body


def _clean(M: Array) -> Array:
    """M with entries below ZERO_TOL (rounding noise) set to exact zeros."""
    return np.where(np.abs(M) < ZERO_TOL, 0.0, M)


def _rotation(al: Algebra, ch: Chain, k: int, RP: M3, q: Array) -> M3:
    """R_k = R_P L_k with L = place_rot_k Rot(axis_k, q_k) (prismatic: place_rot_k).

    L = C0 + cos(q) C1 + sin(q) C2 with constants C0 = P A, C1 = P (E - A), C2 = P [axis]x,
    A = axis axis^T, so identically zero entries are known once and skipped; each entry of R_k
    is one fused sum sum_a R_P[i, a] L[a, j].
    """
    P = ch.place_rot[k]
    if not ch.revolute[k]:
        C = _clean(P)
        return _matrix(al, lambda i, j: [(float(C[a, j]), RP[i][a], 1.0) for a in range(3)])
    ax = ch.axis[k]
    A = np.outer(ax, ax)
    K = np.array([[0.0, -ax[2], ax[1]], [ax[2], 0.0, -ax[0]], [-ax[1], ax[0], 0.0]])
    C0, C1, C2 = _clean(P @ A), _clean(P @ (np.eye(3) - A)), _clean(P @ K)
    cos, sin = np.cos(q[k], out=al.take()), np.sin(q[k], out=al.take())

    def terms(i: int, j: int) -> list[Term]:
        out: list[Term] = []
        for a in range(3):
            r = RP[i][a]
            out += [(float(C0[a, j]), r, 1.0), (float(C1[a, j]), r, cos)]
            out.append((float(C2[a, j]), r, sin))
        return out

    return _matrix(al, terms)


def _matrix(al: Algebra, terms: Callable[[int, int], list[Term]]) -> M3:
    """The 3x3 matrix whose (i, j) entry is the sum of ``terms(i, j)``."""
    r0, r1, r2 = ((al.lc(*terms(i, 0)), al.lc(*terms(i, 1)), al.lc(*terms(i, 2))) for i in range(3))
    return r0, r1, r2


def _rotate_inertia(al: Algebra, R: M3, Ic: Array) -> M3:
    """R Ic R^T for a constant symmetric Ic: J_ij = sum_ab Ic_ab R_ia R_jb, 6 distinct entries."""
    C = _clean(Ic)
    J: dict[tuple[int, int], Entry] = {}
    for i in range(3):
        for j in range(i, 3):
            J[i, j] = J[j, i] = al.lc(
                *((float(C[a, b]), R[i][a], R[j][b]) for a in range(3) for b in range(3))
            )
    return (
        (J[0, 0], J[0, 1], J[0, 2]),
        (J[1, 0], J[1, 1], J[1, 2]),
        (J[2, 0], J[2, 1], J[2, 2]),
    )


def _kinematics(al: Algebra, ch: Chain, q: Array) -> _Kinematics:
    """Forward kinematics of every joint for q of shape (n, B)."""
    R: list[M3] = []
    p: list[V3] = []
    a: list[V3] = []
    body: list[_Body] = []
    for k in range(ch.n):
        P = int(ch.parent[k])
        RP = _IDENTITY if P < 0 else R[P]
        pP = _NONE3 if P < 0 else p[P]
        u = const3(ch.place_rot[k] @ ch.axis[k])  # joint axis in the parent frame
        pos = const3(ch.place_pos[k])
        Rk = _rotation(al, ch, k, RP, q)
        ak = u if P < 0 else al.matvec3(RP, u)
        qk = 0.0 if ch.revolute[k] else q[k]  # a prismatic joint moves its origin along ak
        pk = al.vec3(
            [[(1.0, pP[i], 1.0), *matvec_terms(RP, pos, i), (1.0, ak[i], qk)] for i in range(3)]
        )
        com = const3(ch.com[k])
        c = al.vec3([[(1.0, pk[i], 1.0), *matvec_terms(Rk, com, i)] for i in range(3)])
        R.append(Rk)
        p.append(pk)
        a.append(ak)
        body.append(_Body(float(ch.mass[k]), c, _rotate_inertia(al, Rk, ch.inertia[k])))
    base = _Body(ch.base_mass, const3(ch.base_com), _const_matrix(ch.base_inertia))
    return _Kinematics(q.shape[1], p, a, body, base)


def _const_matrix(M: Array) -> M3:
    return const3(M[0]), const3(M[1]), const3(M[2])


def _origin_inertia(
    al: Algebra, bodies: list[_Body], entries: list[tuple[int, int]]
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
        out[i, j] = al.lc(*terms)
    return out


class _BaseSolver:
    """Solves Ic_0 x = f restricted to the base's motion subspace (batched)."""

    def __init__(self, al: Algebra, base: str, kin: _Kinematics) -> None:
        self.al = al
        self.base = base
        bodies = [kin.base_body, *kin.body]
        self.m = m = sum(b.m for b in bodies)
        lc = al.lc
        if base == "free-flyer":
            # centre of mass c and rotational inertia Ig about it
            self.c: V3 = al.vec3([[(b.m / m, b.c[i], 1.0) for b in bodies] for i in range(3)])
            Io = _origin_inertia(al, bodies, [(0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)])
            c = self.c
            Ig: dict[tuple[int, int], Entry] = {}
            for i in range(3):
                for j in range(i, 3):
                    if i == j:
                        x = lc(
                            (1.0, Io[i, i], 1.0), *((-m, c[o], c[o]) for o in range(3) if o != i)
                        )
                    else:
                        x = lc((1.0, Io[i, j], 1.0), (m, c[i], c[j]))
                    Ig[i, j] = Ig[j, i] = x
            self.inv = al.sym_inverse3(
                (
                    (Ig[0, 0], Ig[0, 1], Ig[0, 2]),
                    (Ig[1, 0], Ig[1, 1], Ig[1, 2]),
                    (Ig[2, 0], Ig[2, 1], Ig[2, 2]),
                )
            )
        elif base == "planar":
            Izz = _origin_inertia(al, bodies, [(2, 2)])[2, 2]
            hx = lc(*((b.m, b.c[0], 1.0) for b in bodies))
            nhy = lc(*((-b.m, b.c[1], 1.0) for b in bodies))
            self.inv = al.sym_inverse3(((m, None, nhy), (None, m, hx), (nhy, hx, Izz)))

    def solve(self, f: Vec, sign: float) -> Vec:
        """sign x for x in the base subspace with S^T (Ic_0 x - f) = 0."""
        al = self.al
        fl, fn = f
        if self.base == "free-flyer":
            c, inv = self.c, self.inv
            t = al.vec3([[(1.0, fn[i], 1.0), *cross_terms(c, fl, i, -1.0)] for i in range(3)])
            xw = al.vec3([matvec_terms(inv, t, i, sign) for i in range(3)])
            xl = al.vec3([[(sign / self.m, fl[i], 1.0), *cross_terms(c, xw, i)] for i in range(3)])
            return xl, xw
        if self.base == "planar":
            u = al.vec3([matvec_terms(self.inv, (fl[0], fl[1], fn[2]), i, sign) for i in range(3)])
            return (u[0], u[1], None), (None, None, u[2])
        return _NONE3, _NONE3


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


def _velocities(al: Algebra, robot: Robot, kin: _Kinematics, qd: Array) -> _Velocities:
    """Subspaces S_k, joint velocities S_k qd_k, body velocities, the zero-momentum base
    twist and the base solver."""
    ch = robot.chain
    S: list[Vec] = []
    VJ: list[Vec] = []
    vrel: list[Vec] = []
    mom_l: list[list[Term]] = [[], [], []]  # terms of the arm's momentum with the base still
    mom_a: list[list[Term]] = [[], [], []]
    for k in range(ch.n):
        P = int(ch.parent[k])
        # motion subspace: (p x a, a) revolute, (a, 0) prismatic
        pk, ak = kin.p[k], kin.a[k]
        Sk = (al.cross3(pk, ak), ak) if ch.revolute[k] else (ak, _NONE3)
        S.append(Sk)
        qdk = qd[k]
        vJ = (
            al.vec3([[(1.0, Sk[0][i], qdk)] for i in range(3)]),
            al.vec3([[(1.0, Sk[1][i], qdk)] for i in range(3)]),
        )
        VJ.append(vJ)
        v = vJ if P < 0 else (al.add3(vrel[P][0], vJ[0]), al.add3(vrel[P][1], vJ[1]))
        vrel.append(v)
        if robot.base == "fixed":
            continue  # no base to solve for: the momentum is not needed
        b = kin.body[k]
        # h = (p, c x p + J w), p = m (v + w x c): p is a named array, the sums are fused
        p = al.vec3([[(b.m, v[0][i], 1.0), *cross_terms(v[1], b.c, i, b.m)] for i in range(3)])
        for i in range(3):
            mom_l[i].append((1.0, p[i], 1.0))
            mom_a[i] += cross_terms(b.c, p, i)
            mom_a[i] += matvec_terms(b.J, v[1], i)
    solver = _BaseSolver(al, robot.base, kin)
    if robot.base == "fixed":
        return _Velocities(S, VJ, vrel, (_NONE3, _NONE3), solver)
    hl = al.vec3(mom_l)
    ha = al.vec3(mom_a)
    vb = solver.solve((hl, ha), -1.0)
    v_abs = [(al.add3(v[0], vb[0]), al.add3(v[1], vb[1])) for v in vrel]
    return _Velocities(S, VJ, v_abs, vb, solver)


def _stack(vs: list[Entry], B: int) -> Array:
    """A new (len(vs), B) array of the entries (copied: never a view of a work array)."""
    return np.stack([dense(x, B) for x in vs])


def _arrays(workspace: DynamicsWorkspace | None) -> WorkArrays:
    """The caller's workspace, or fresh work arrays for this call only."""
    return DynamicsWorkspace() if workspace is None else workspace


def base_velocity(
    robot: Robot, q: Array, qd: Array, *, workspace: DynamicsWorkspace | None = None
) -> Array:
    """Zero-momentum base twist for q, qd of shape (..., n); returns (..., 6) [lin; ang], LOCAL.

    ``workspace``: work arrays to reuse (see ``DynamicsWorkspace``), or None for fresh ones.
    """
    lead, (qT, qdT) = _flatten(robot, q, qd)
    B = qT.shape[1]
    with _arrays(workspace).begin(B) as al:
        kin = _kinematics(al, robot.chain, qT)
        vel = _velocities(al, robot, kin, qdT)
        return _stack([*vel.vb[0], *vel.vb[1]], B).T.reshape(*lead, 6)


def _bias_force(al: Algebra, b: _Body, v: Vec, acc: Vec) -> Vec:
    """f = I a + v x* I v = (m a_c, c x m a_c + J alpha + w x J w), with a_c the classical
    acceleration of the centre of mass, a + alpha x c + w x (v + w x c)."""
    lin, w = v
    al_, aa = acc
    m, c, J = b.m, b.c, b.J
    u = al.vec3([[(1.0, lin[i], 1.0), *cross_terms(w, c, i)] for i in range(3)])
    fl = al.vec3(
        [[(m, al_[i], 1.0), *cross_terms(aa, c, i, m), *cross_terms(w, u, i, m)] for i in range(3)]
    )
    Jw = al.matvec3(J, w)
    fn = al.vec3(
        [
            [*cross_terms(c, fl, i), *matvec_terms(J, aa, i), *cross_terms(w, Jw, i)]
            for i in range(3)
        ]
    )
    return fl, fn


def free_floating_dynamics(
    robot: Robot,
    q: Array,
    qd: Array,
    qdd: Array,
    *,
    workspace: DynamicsWorkspace | None = None,
) -> BatchDynamics:
    """Joint torques and base reaction under zero momentum and zero gravity.

    Args:
        q, qd, qdd: shape (..., n), joint positions (rad or m), rates, accelerations.
        workspace: work arrays to reuse (see ``DynamicsWorkspace``), or None for fresh ones.
            The result is the same to the last bit either way.

    Returns:
        BatchDynamics with leading shape ``...``, new arrays owned by the caller.
    """
    lead, (qT, qdT, qddT) = _flatten(robot, q, qd, qdd)
    B = qT.shape[1]
    with _arrays(workspace).begin(B) as al:
        return _dynamics(al, robot, lead, qT, qdT, qddT)


def _dynamics(
    al: Algebra, robot: Robot, lead: tuple[int, ...], qT: Array, qdT: Array, qddT: Array
) -> BatchDynamics:
    """``free_floating_dynamics`` for states of shape (n, B)."""
    ch = robot.chain
    kin = _kinematics(al, ch, qT)
    vel = _velocities(al, robot, kin, qdT)
    S, VJ, v, vb, solver = vel.S, vel.VJ, vel.v, vel.vb, vel.solver
    # accelerations with a_b = 0, and body forces f_k = I a + v x* I v
    acc: list[Vec] = []
    f: list[Vec] = []
    tot_l: list[list[Term]] = [[], [], []]
    tot_a: list[list[Term]] = [[], [], []]
    for k in range(ch.n):
        P = int(ch.parent[k])
        vP = vb if P < 0 else v[P]
        aP = (_NONE3, _NONE3) if P < 0 else acc[P]
        wP, vJ, Sk, qddk = vP[1], VJ[k], S[k], qddT[k]
        # a_k = a_P + S qdd + v_P x vJ = a_P + S qdd + (w x vJ_l + v x vJ_w, w x vJ_w)
        al_k = al.vec3(
            [
                [
                    (1.0, aP[0][i], 1.0),
                    (1.0, Sk[0][i], qddk),
                    *cross_terms(wP, vJ[0], i),
                    *cross_terms(vP[0], vJ[1], i),
                ]
                for i in range(3)
            ]
        )
        aa_k = al.vec3(
            [
                [(1.0, aP[1][i], 1.0), (1.0, Sk[1][i], qddk), *cross_terms(wP, vJ[1], i)]
                for i in range(3)
            ]
        )
        acc.append((al_k, aa_k))
        fk = _bias_force(al, kin.body[k], v[k], (al_k, aa_k))
        f.append(fk)
        for i in range(3):
            tot_l[i].append((1.0, fk[0][i], 1.0))
            tot_a[i].append((1.0, fk[1][i], 1.0))
    if robot.base != "fixed":
        f0 = _bias_force(al, kin.base_body, vb, (_NONE3, _NONE3))
        for i in range(3):
            tot_l[i].append((1.0, f0[0][i], 1.0))
            tot_a[i].append((1.0, f0[1][i], 1.0))
        ab = solver.solve((al.vec3(tot_l), al.vec3(tot_a)), -1.0)
    else:
        ab = (_NONE3, _NONE3)
    # subtree forces F_k = f_k + I_k a_b + sum over children F_child
    children: list[list[int]] = [[] for _ in range(ch.n)]
    for k in range(ch.n):
        if ch.parent[k] >= 0:
            children[int(ch.parent[k])].append(k)
    F: list[Vec] = [(_NONE3, _NONE3)] * ch.n
    for k in reversed(range(ch.n)):
        b, fk, kids = kin.body[k], f[k], children[k]
        pb = al.vec3([[(b.m, ab[0][i], 1.0), *cross_terms(ab[1], b.c, i, b.m)] for i in range(3)])
        Fl = al.vec3(
            [
                [
                    (1.0, fk[0][i], 1.0),
                    (1.0, pb[i], 1.0),
                    *((1.0, F[j][0][i], 1.0) for j in kids),
                ]
                for i in range(3)
            ]
        )
        Fa = al.vec3(
            [
                [
                    (1.0, fk[1][i], 1.0),
                    *cross_terms(b.c, pb, i),
                    *matvec_terms(b.J, ab[1], i),
                    *((1.0, F[j][1][i], 1.0) for j in kids),
                ]
                for i in range(3)
            ]
        )
        F[k] = (Fl, Fa)
    B = qT.shape[1]
    tau = np.empty_like(qT)
    for k in range(ch.n):
        Sk, Fk = S[k], F[k]
        tau[k] = dense(
            al.lc(
                *((1.0, Sk[0][i], Fk[0][i]) for i in range(3)),
                *((1.0, Sk[1][i], Fk[1][i]) for i in range(3)),
            ),
            B,
        )
    roots = [k for k in range(ch.n) if ch.parent[k] < 0]
    force = al.vec3([[(-1.0, F[k][0][i], 1.0) for k in roots] for i in range(3)])
    com = const3(ch.base_com)
    moment = al.vec3(
        [
            [*((-1.0, F[k][1][i], 1.0) for k in roots), *cross_terms(com, force, i, -1.0)]
            for i in range(3)
        ]
    )
    return BatchDynamics(
        tau=tau.T.reshape(*lead, ch.n),
        base_twist=_stack([*vb[0], *vb[1]], B).T.reshape(*lead, 6),
        base_accel=_stack([*ab[0], *ab[1]], B).T.reshape(*lead, 6),
        base_force=_stack(list(force), B).T.reshape(*lead, 3),
        base_moment=_stack(list(moment), B).T.reshape(*lead, 3),
    )


def base_attitude(
    robot: Robot,
    times: Array,
    q: Array,
    qd: Array,
    qdd: Array | None = None,
    *,
    workspace: DynamicsWorkspace | None = None,
) -> Array:
    """Angle (rad) of the base rotation from its start along trajectories.

    Args:
        times: shape (N,), s, non-decreasing (a knot may be repeated, dt = 0).
        q, qd: shape (P, N, n) (or (N, n)), joint positions and rates at ``times``.
        qdd: the joint accelerations, same shape, or None.
        workspace: work arrays to reuse (see ``DynamicsWorkspace``), or None.

    Returns:
        Shape (P, N) (or (N,)): angle of R(0)^T R(t), 0 at the first sample, composed with a
        log-depth scan; see ``attitude``. Second-order scheme (trapezoidal exp map) without
        ``qdd``; with it, the base angular acceleration enters a fourth-order Hermite-Magnus
        step (the scheme of ``report.motion_report``, so the limit and the CSV agree).
    """
    t = np.asarray(times, dtype=float)
    if qdd is None:
        return attitude_angles(t, base_velocity(robot, q, qd, workspace=workspace)[..., 3:])
    dyn = free_floating_dynamics(robot, q, qd, qdd, workspace=workspace)
    return base_attitude_of(t, dyn)


def base_attitude_of(times: Array, dyn: BatchDynamics) -> Array:
    """``base_attitude`` (fourth order) from already computed dynamics of shape (P, N) or (N,)."""
    t = np.asarray(times, dtype=float)
    return attitude_angles(t, dyn.base_twist[..., 3:], dyn.base_accel[..., 3:])
