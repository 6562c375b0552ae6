"""Branch and bound over the knot box: a lower bound that sees the torque limits.

A node is a box of knots. Its bound is the kinematic convex programme
(`jerkplan.bound.program`) restricted to the box, with the torque cuts valid over it
(`jerkplan.bound.torque_cuts`): no trajectory of the box that meets the limits does better.
Best-first (least bound, then the oldest node), a node is pruned when its bound is within
the tolerance of the incumbent (a feasible objective value, from the GA and the polish) or
its programme is infeasible, and otherwise split in two at the middle of the coordinate
that most widens its torque models (its half-width times the largest gradient of a torque
row over it; the widest coordinate relative to the root when no row binds). The proven
bound is the least bound of the open and pruned nodes; the search stops when it is within
the relative tolerance of the incumbent or after a number of nodes (a count, so the result
does not depend on the machine). The root box is first shrunk to the knots that can beat
the incumbent (`jerkplan.bound.tighten`), with the torque cuts, a few rounds.

Limits the bound does not model (base force and moment, attitude, clearance, Cartesian
goals) are relaxed: the bound holds with them, only weaker; `Proof.relaxed` names them.
"""

from __future__ import annotations

import heapq
from dataclasses import dataclass

import numpy as np

from jerkplan.bound.program import ConvexProgram
from jerkplan.bound.tighten import Tightener
from jerkplan.bound.torque_cuts import TorqueCuts
from jerkplan.problem.model import FloatArray, Problem

DEFAULT_TOLERANCE = 1e-3
"""Relative gap at which the search stops."""

DEFAULT_NODES = 4000
"""Nodes bounded at most."""

ROOT_ROUNDS = 4
"""Rounds of tightening of the root box (each with the torque cuts of the last box)."""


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
    return tuple(names)


class BranchAndBound:
    """The tree of one problem (module docstring)."""

    def __init__(self, problem: Problem, program: ConvexProgram | None = None) -> None:
        if problem.objective not in ("segment-peak-sum", "peak"):
            raise ValueError(f"branch and bound needs an LP objective, not {problem.objective}")
        self.problem = problem
        self.program = ConvexProgram(problem) if program is None else program
        self.cuts = TorqueCuts(problem) if problem.limits.tau.is_set else None
        self.tightener = Tightener(self.program)

    def _rows(self, lo: FloatArray, hi: FloatArray) -> tuple[FloatArray, FloatArray] | None:
        return None if self.cuts is None else self.cuts.rows(lo, hi)

    def _bound(
        self, lo: FloatArray, hi: FloatArray
    ) -> tuple[float, FloatArray | None, FloatArray | None]:
        """The node's bound (inf when infeasible), its minimiser and its cut rows."""
        rows = self._rows(lo, hi)
        if rows is None:
            solution = self.program.solve(lower=lo, upper=hi)
        else:
            solution = self.program.solve(rows[0], rows[1], lower=lo, upper=hi)
        if solution.status == "infeasible":
            return np.inf, None, None
        if solution.status != "optimal" or solution.value is None:
            raise RuntimeError(f"a node's programme failed: {solution.message}")
        return float(solution.value), solution.x, None if rows is None else rows[0]

    def _split(
        self, lo: FloatArray, hi: FloatArray, x: FloatArray | None, rows: FloatArray | None
    ) -> int:
        """The coordinate to split (module docstring)."""
        width = hi - lo
        if rows is not None and rows.shape[0] and x is not None:
            score = width * np.abs(rows).max(axis=0)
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
        lo = np.asarray(self.program.lower, dtype=np.float64)
        hi = np.asarray(self.program.upper, dtype=np.float64)
        self.root_width = np.maximum(hi - lo, 1e-300)
        relaxed = relaxed_limits(self.problem)
        target = incumbent * (1.0 - tolerance)
        pruned = np.inf
        for _ in range(ROOT_ROUNDS):
            box = self.tightener.box(lo, hi, incumbent, self._rows(lo, hi))
            if box is None:
                return self._proof(incumbent, incumbent, tolerance, 0, 0, relaxed)
            lo, hi = box
        heap: list[tuple[float, int, FloatArray, FloatArray, FloatArray | None]] = []
        value, x, rows = self._bound(lo, hi)
        nodes = 1
        counter = 0
        if value < target:
            heap.append((value, counter, lo, hi, x))
            split_rows = {counter: rows}
        else:
            pruned = min(pruned, value)
            split_rows = {}
        while heap and nodes < max_nodes:
            if heap[0][0] >= target:
                break
            value, key, lo, hi, x = heapq.heappop(heap)
            d = self._split(lo, hi, x, split_rows.pop(key))
            middle = 0.5 * (lo[d] + hi[d])
            for side in (0, 1):
                child_lo, child_hi = lo.copy(), hi.copy()
                if side == 0:
                    child_hi[d] = middle
                else:
                    child_lo[d] = middle
                child, child_x, child_rows = self._bound(child_lo, child_hi)
                nodes += 1
                child = max(child, value)  # a child's box is inside its parent's
                if child >= target:
                    pruned = min(pruned, child)
                    continue
                counter += 1
                split_rows[counter] = child_rows
                heapq.heappush(heap, (child, counter, child_lo, child_hi, child_x))
        bound = min(pruned, heap[0][0] if heap else np.inf, incumbent)
        return self._proof(bound, incumbent, tolerance, nodes, len(heap), relaxed)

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
