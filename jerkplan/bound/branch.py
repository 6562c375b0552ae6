"""Branch and bound over the knot box: a lower bound that sees the torque limits.

A node is a box of knots with proven ranges of every grid sample's joint angles, rates and
accelerations (``u = (q, v, a)``, affine in the knots) and some ranges it was split on. Its
bound is the kinematic convex programme (`jerkplan.bound.program`) restricted to the box
and its split ranges, with the torque cuts valid over it (`jerkplan.bound.torque_cuts`): no
trajectory of the node that meets the limits does better. Where the programme's minimiser
breaks the torque limit or sits on a cut, the ranges of those samples are tightened over
the node's relaxation (`jerkplan.bound.tighten`) and the programme solved again.

Best-first (least bound, then the oldest node), a node is pruned when its bound is within
the tolerance of the incumbent (a feasible objective value, from the GA and the polish) or
its programme is infeasible. Otherwise it is split in two at the middle of the range of the
critical sample's variable (the sample the minimiser breaks worst) whose halving most
narrows that sample's torque model: spatial branching on ``u``, the few numbers the
nonlinearity depends on, instead of on all D knots; a knot coordinate is split (the one
that most widens the node's cuts) when no sample is critical. The proven bound is the least
bound of the open and pruned nodes; the search stops when it is within the relative
tolerance of the incumbent or after a number of nodes (a count, so the result does not
depend on the machine). The root box is first shrunk to the knots that can beat the
incumbent, a few rounds.

Limits the bound does not model (base force and moment, attitude, clearance, Cartesian
goals) are relaxed: the bound holds with them, only weaker; `Proof.relaxed` names them.
"""

from __future__ import annotations

import heapq
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from jerkplan.bound.program import ConvexProgram
from jerkplan.bound.tighten import Tightener
from jerkplan.bound.torque_cuts import CutRows, TorqueCuts
from jerkplan.problem.model import FloatArray, Problem

DEFAULT_TOLERANCE = 1e-3
"""Relative gap at which the search stops."""

DEFAULT_NODES = 4000
"""Nodes bounded at most."""

ROOT_ROUNDS = 2
"""Rounds of tightening of the root box (each with the torque cuts of the last box)."""

NODE_ROUNDS = 1
"""Rounds of tightening of the ranges of the samples a node's minimiser binds, per node."""

ACTIVE_SLACK = 1e-7
"""A torque cut whose scaled slack at a node's minimiser is at most this binds it."""

TIGHTENED_SAMPLES = 2
"""Binding samples whose ranges are tightened in one round (the tightest first)."""


@dataclass(frozen=True)
class Proof:
    """The outcome of one branch and bound.

    Attributes:
        bound: proven lower bound of every feasible trajectory's objective (rad/s^3).
        incumbent: the best feasible objective known (the gap's reference), rad/s^3.
        gap: ``(incumbent - bound) / incumbent``, >= 0.
        tolerance: the relative gap the search stopped at, or would have.
        nodes: boxes bounded.
        open: boxes left unexplored when the search stopped.
        proven: whether ``gap <= tolerance``.
        relaxed: the limit kinds set in the problem that the bound does not model.
    """

    bound: float
    incumbent: float
    gap: float
    tolerance: float
    nodes: int
    open: int
    proven: bool
    relaxed: tuple[str, ...]


def relaxed_limits(problem: Problem) -> tuple[str, ...]:
    """The problem's set limits that the node bound leaves out."""
    limits = problem.limits
    names = []
    if np.isfinite(limits.base_force):
        names.append("base_force")
    if np.isfinite(limits.base_moment):
        names.append("base_moment")
    if np.isfinite(limits.base_attitude):
        names.append("base_attitude")
    if limits.clearance is not None:
        names.append("clearance")
    # a Cartesian goal or via: the programme sees final positions anywhere in the search box
    for kind, tolerances in (
        ("end_effector_position", (limits.end_effector_position,)),
        ("end_effector_orientation", (limits.end_effector_orientation,)),
        ("via_end_effector_position", limits.via_position),
        ("via_end_effector_orientation", limits.via_orientation),
    ):
        if np.isfinite(tolerances).any():
            names.append(kind)
    return tuple(names)


Local = tuple[FloatArray, FloatArray]
"""Proven ranges of every grid sample's ``(q, v, a)`` over a node, two arrays (B, 3n)."""


Half = tuple[FloatArray, FloatArray, "Local | None", "Local | None"]
"""A child's box of knots, its ranges and its branched ranges."""


@dataclass
class _Node:
    """A box of knots, its bound and what its children inherit."""

    value: float
    lo: FloatArray
    hi: FloatArray
    local: Local | None
    rows: FloatArray | None
    points: NDArray[np.int64] | None
    enforced: Local | None = None
    critical: int | None = None


class BranchAndBound:
    """The tree of one problem (module docstring)."""

    def __init__(self, problem: Problem, program: ConvexProgram | None = None) -> None:
        if problem.objective not in ("segment-peak-sum", "peak"):
            raise ValueError(f"branch and bound needs an LP objective, not {problem.objective}")
        self.problem = problem
        self.program = ConvexProgram(problem) if program is None else program
        self.cuts = TorqueCuts(problem) if problem.limits.tau.is_set else None
        self.tightener = Tightener(self.program)
        self.root_width = np.ones(self.program.dimension)

    def _rows(
        self,
        lo: FloatArray,
        hi: FloatArray,
        local: Local | None = None,
        points: NDArray[np.int64] | None = None,
    ) -> CutRows | None:
        return None if self.cuts is None else self.cuts.rows(lo, hi, local, points)

    def _enforced_rows(self, enforced: Local | None) -> tuple[FloatArray, FloatArray]:
        """The branched ranges ``least <= P x + o <= greatest`` as rows ``A @ x <= b``."""
        D = self.program.dimension
        if enforced is None or self.cuts is None:
            return np.zeros((0, D)), np.zeros(0)
        P, o = self.cuts.enclosure.local_map
        upper = np.isfinite(enforced[1])
        lower = np.isfinite(enforced[0])
        A = np.concatenate([P[upper], -P[lower]])
        b = np.concatenate([enforced[1][upper] - o[upper], o[lower] - enforced[0][lower]])
        return A, b

    def _solve(
        self,
        lo: FloatArray,
        hi: FloatArray,
        local: Local | None,
        points: NDArray[np.int64] | None,
        enforced: Local | None = None,
    ) -> tuple[float, FloatArray | None, CutRows | None]:
        rows = self._rows(lo, hi, local, points)
        eA, eb = self._enforced_rows(enforced)
        if rows is not None:
            eA, eb = np.concatenate([rows.A, eA]), np.concatenate([rows.b, eb])
        if eA.shape[0] == 0:
            solution = self.program.solve(lower=lo, upper=hi)
        else:
            solution = self.program.solve(eA, eb, lower=lo, upper=hi)
        if solution.status == "infeasible":
            return np.inf, None, rows
        if solution.status == "unsupported" and solution.value is not None:
            # the cutting planes stopped where the LP's value and the exact objective of its
            # knots differ by more than 1e-9 (HiGHS's tolerances on the cut rows): the value
            # still bounds the node, its knots are no minimiser to tighten around
            return float(solution.value), None, rows
        if solution.status != "optimal" or solution.value is None:
            raise RuntimeError(f"a node's programme failed: {solution.message}")
        return float(solution.value), solution.x, rows

    def _bound(
        self,
        lo: FloatArray,
        hi: FloatArray,
        local: Local | None,
        points: NDArray[np.int64] | None,
        incumbent: float,
        enforced: Local | None = None,
    ) -> _Node:
        """The node's bound (inf when infeasible), its ranges and its cut rows.

        Where the minimiser of the node's programme sits on torque cuts, the ranges of
        those samples' ``(q, v, a)`` are tightened over the node's relaxation and the
        programme solved again with the narrower cuts, `NODE_ROUNDS` times at most.
        """
        value, x, rows = self._solve(lo, hi, local, points, enforced)
        critical: int | None = None
        for _ in range(NODE_ROUNDS):
            if x is None or rows is None or self.cuts is None:
                break
            active = self._critical(x, rows)
            if active.size == 0:
                break
            critical = int(active[0])
            P, o = self.cuts.enclosure.local_map
            forms = P[active].reshape(-1, P.shape[-1])
            eA, eb = self._enforced_rows(enforced)
            extra = (np.concatenate([rows.A, eA]), np.concatenate([rows.b, eb]))
            found = self.tightener.extremes(lo, hi, incumbent, forms, extra)
            if found is None:
                return _Node(np.inf, lo, hi, local, None, points, enforced)
            least, greatest = self.cuts.projection(lo, hi) if local is None else local
            least, greatest = least.copy(), greatest.copy()
            offsets = o[active].reshape(-1)
            shape = (active.size, P.shape[1])
            least[active] = np.maximum(least[active], (found[0] + offsets).reshape(shape))
            greatest[active] = np.minimum(greatest[active], (found[1] + offsets).reshape(shape))
            local = (least, greatest)
            value, x, rows = self._solve(lo, hi, local, points, enforced)
        if rows is None:
            return _Node(value, lo, hi, local, None, points, enforced, critical)
        return _Node(value, lo, hi, local, rows.A, rows.live, enforced, critical)

    def _critical(self, x: FloatArray, rows: CutRows) -> NDArray[np.int64]:
        """The samples whose ranges to tighten: where ``x`` breaks the torque limit by the
        models' affine parts (worst first), then where it sits on a cut (tightest first);
        `TIGHTENED_SAMPLES` at most."""
        assert self.cuts is not None
        tau = rows.slope @ x + rows.offset  # (L, n), the models' affine parts
        excess = np.maximum(tau - self.cuts.upper, self.cuts.lower - tau).max(axis=1)
        broken = np.flatnonzero(excess > 0.0)
        broken = rows.points[broken[np.argsort(-excess[broken], kind="stable")]]
        slack = rows.b - rows.A @ x
        binding = np.flatnonzero(slack <= ACTIVE_SLACK)
        binding = rows.point[binding[np.argsort(slack[binding], kind="stable")]]
        samples = np.concatenate([broken, binding]).astype(np.int64)
        _, first = np.unique(samples, return_index=True)
        return samples[np.sort(first)][:TIGHTENED_SAMPLES]

    def _children(self, node: _Node) -> list[Half]:
        """The two halves of a node: of the range of the critical sample's variable whose
        halving most narrows its torque model, or else of a knot coordinate (`_split`)."""
        if node.critical is not None and node.local is not None and self.cuts is not None:
            b = node.critical
            least, greatest = node.local[0][b], node.local[1][b]
            u0, rho = 0.5 * (least + greatest), 0.5 * (greatest - least)
            K = u0.size
            trial_rho = np.repeat(rho[None, :], K, axis=0)
            trial_rho[np.arange(K), np.arange(K)] *= 0.5
            trial_u0 = np.repeat(u0[None, :], K, axis=0)
            try:
                rem = self.cuts.enclosure.local_torque(trial_u0, trial_rho).rem.max(axis=1)
            except ValueError:
                rem = -rho
            k = int(np.argmin(rem))
            if rho[k] > 0.0:
                middle = u0[k]
                halves: list[Half] = []
                for side in (0, 1):
                    local = (node.local[0].copy(), node.local[1].copy())
                    if node.enforced is None:
                        full = np.full_like(node.local[0], np.inf)
                        enforced = (-full, full.copy())
                    else:
                        enforced = (node.enforced[0].copy(), node.enforced[1].copy())
                    bound_side = 1 if side == 0 else 0
                    local[bound_side][b, k] = middle
                    enforced[bound_side][b, k] = middle
                    halves.append((node.lo, node.hi, local, enforced))
                return halves
        d = self._split(node)
        middle = 0.5 * (node.lo[d] + node.hi[d])
        knot_halves: list[Half] = []
        for side in (0, 1):
            child_lo, child_hi = node.lo.copy(), node.hi.copy()
            if side == 0:
                child_hi[d] = middle
            else:
                child_lo[d] = middle
            knot_halves.append((child_lo, child_hi, node.local, node.enforced))
        return knot_halves

    def _split(self, node: _Node) -> int:
        """The coordinate to split (module docstring)."""
        width = node.hi - node.lo
        if node.rows is not None and node.rows.shape[0]:
            score = width * np.abs(node.rows).max(axis=0)
            if score.max() > 0.0:
                return int(np.argmax(score))
        return int(np.argmax(width / self.root_width))

    def run(
        self,
        incumbent: float,
        tolerance: float = DEFAULT_TOLERANCE,
        max_nodes: int = DEFAULT_NODES,
    ) -> Proof:
        """Prove a lower bound within ``tolerance`` of ``incumbent``, or stop at ``max_nodes``.

        Args:
            incumbent: the objective of a feasible trajectory (rad/s^3).
            tolerance: relative gap to stop at.
            max_nodes: boxes bounded at most.
        """
        tree = Tree(self, tolerance)
        tree.expand(incumbent, max_nodes)
        return tree.proof()

    def root(self, incumbent: float) -> _Node | None:
        """The root node: the search box shrunk to the knots that can beat ``incumbent``
        (`ROOT_ROUNDS`), bounded; None when no knots can."""
        lo = np.asarray(self.program.lower, dtype=np.float64)
        hi = np.asarray(self.program.upper, dtype=np.float64)
        self.root_width = np.maximum(hi - lo, 1e-300)
        for _ in range(ROOT_ROUNDS):
            rows = self._rows(lo, hi)
            box = self.tightener.box(lo, hi, incumbent, None if rows is None else (rows.A, rows.b))
            if box is None:
                return None
            lo, hi = box
        return self._bound(lo, hi, None, None, incumbent)

    @staticmethod
    def _proof(
        bound: float,
        incumbent: float,
        tolerance: float,
        nodes: int,
        open_nodes: int,
        relaxed: tuple[str, ...],
    ) -> Proof:
        gap = max(0.0, (incumbent - bound) / incumbent) if incumbent > 0 else 0.0
        return Proof(bound, incumbent, gap, tolerance, nodes, open_nodes, gap <= tolerance, relaxed)


class Tree:
    """A branch and bound that can be resumed: `expand` bounds more nodes against the best
    incumbent given so far (a lower incumbent prunes more; the bounds of nodes bounded
    against a higher one stay valid, their boxes holding every knot that beats it).

    Nodes pruned by the incumbent are parked, not dropped: when a lower incumbent lowers the
    pruning target below a parked node's bound, the node is open again.
    """

    def __init__(self, branch: BranchAndBound, tolerance: float = DEFAULT_TOLERANCE) -> None:
        self.branch = branch
        self.tolerance = tolerance
        self.incumbent = np.inf
        self.nodes = 0
        self.started = False
        self.heap: list[tuple[float, int, _Node]] = []
        self.parked: list[tuple[float, int, _Node]] = []
        self.counter = 0

    @property
    def target(self) -> float:
        """The bound at or above which a node is pruned: incumbent x (1 - tolerance)."""
        return self.incumbent * (1.0 - self.tolerance)

    def _keep(self, node: _Node) -> None:
        """Open ``node``, or park it when the incumbent prunes it (drop it when infeasible)."""
        self.counter += 1
        if node.value < self.target:
            heapq.heappush(self.heap, (node.value, self.counter, node))
        elif np.isfinite(node.value):
            heapq.heappush(self.parked, (node.value, self.counter, node))

    def expand(self, incumbent: float, until: int) -> None:
        """Bound nodes, least bound first, against ``incumbent`` (a feasible objective, or a
        higher one than before: the least is kept) until the gap is within the tolerance, no
        node is open or ``until`` nodes have been bounded in all (a pair of children may
        take it one past)."""
        self.incumbent = min(self.incumbent, incumbent)
        if not np.isfinite(self.incumbent):
            return
        if not self.started:
            self.started = True
            root = self.branch.root(self.incumbent)
            if root is None:
                return
            self.nodes = 1
            self._keep(root)
        target = self.target
        while self.parked and self.parked[0][0] < target:
            heapq.heappush(self.heap, heapq.heappop(self.parked))
        while self.heap and self.nodes < until:
            if self.heap[0][0] >= target:
                break
            value, _, node = heapq.heappop(self.heap)
            for child_lo, child_hi, local, enforced in self.branch._children(node):
                child = self.branch._bound(
                    child_lo, child_hi, local, node.points, self.incumbent, enforced
                )
                self.nodes += 1
                child.value = max(child.value, value)  # a child's box is inside its parent's
                self._keep(child)

    @property
    def bound(self) -> float:
        """The proven lower bound: the least bound of the open and parked nodes, at most the
        incumbent (no node left: none beats it)."""
        least = min(
            self.parked[0][0] if self.parked else np.inf,
            self.heap[0][0] if self.heap else np.inf,
            self.incumbent,
        )
        return float(least)

    @property
    def proven(self) -> bool:
        """Whether the gap to the incumbent is within the tolerance."""
        return self.started and self.proof().proven

    def proof(self, incumbent: float | None = None) -> Proof:
        """The proof against ``incumbent`` (default: the best given to `expand`; a lower
        feasible objective found since caps the bound)."""
        reference = self.incumbent if incumbent is None else min(incumbent, self.incumbent)
        bound = min(self.bound, reference)
        return BranchAndBound._proof(
            bound,
            reference,
            self.tolerance,
            self.nodes,
            len(self.heap),
            relaxed_limits(self.branch.problem),
        )
