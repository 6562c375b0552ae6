"""The proof a solve runs beside its search: when the tree runs, and how it is interleaved.

`skip_reason` is the documented rule (docs/method.md, "Proof during the search"): the tree
runs on a one-objective problem minimising a jerk objective the LP bounds, with fixed
durations and a joint goal, of at most `MAX_DIMENSION` knot parameters and `MAX_JOINTS`
joints (`jerkplan.bound.proof.branchable`). Limits the node bound does not model (base
force and moment, attitude, clearance) are relaxed: the bound stays valid, only weaker, and
the result names them.

`InterleavedProof` resumes one `Tree` every `EVERY` generations of the GA by `NODES` nodes
(a count: the bytes do not depend on the machine), against the best feasible objective known
then (the polished start's or the GA's best), and says when its gap is within the
tolerance: the GA then stops with ``proven-gap``.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np

from jerkplan.bound.branch import DEFAULT_NODES, DEFAULT_TOLERANCE, BranchAndBound, Proof, Tree
from jerkplan.bound.proof import MAX_DIMENSION, MAX_JOINTS
from jerkplan.ga.termination import Progress
from jerkplan.problem.model import Problem

EVERY = 5
"""Generations of the GA between two resumptions of the tree."""

NODES = 40
"""Nodes bounded at most at one resumption."""

LP_OBJECTIVES = ("segment-peak-sum", "peak")
"""The objectives whose LP bound the tree refines."""


def skip_reason(problem: Problem) -> str | None:
    """Why a solve of ``problem`` runs no tree, or None when it runs one (module doc)."""
    spline = problem.spline
    if problem.has_front:
        return "a front has no one optimum to prove"
    if problem.minimised not in LP_OBJECTIVES:
        return f"the tree bounds segment-peak-sum and peak, not {problem.minimised}"
    if problem.free_durations is not None:
        return "free durations: the tree bounds fixed ones"
    if problem.goal_pose is not None or problem.via_poses:
        return "a Cartesian goal or via: its relaxation leaves the final positions free"
    if spline.dimension > MAX_DIMENSION:
        return f"D = {spline.dimension} knot parameters, above the tree's {MAX_DIMENSION}"
    if spline.n_joints > MAX_JOINTS:
        return f"{spline.n_joints} joints, above the tree's {MAX_JOINTS}"
    return None


class InterleavedProof:
    """One tree, resumed by the GA's stop rule (`jerkplan.ga.termination.ProvenGap`).

    ``known``: the best feasible objective found outside the GA so far (the polished start's),
    or None; asked at every resumption.
    """

    def __init__(
        self,
        problem: Problem,
        known: Callable[[], float | None],
        tolerance: float = DEFAULT_TOLERANCE,
        max_nodes: int = DEFAULT_NODES,
        nodes: int = NODES,
    ) -> None:
        self.tree = Tree(BranchAndBound(problem), tolerance)
        self.known = known
        self.max_nodes = max_nodes
        self.nodes = nodes
        self.proven_at: float | None = None
        """``time.perf_counter()`` when the gap was first proven (not reproducible)."""

    def incumbent(self, progress: Progress | None = None) -> float:
        """The least feasible objective known: the GA's best (``progress``) or ``known``."""
        values = [self.known(), None if progress is None else progress.best_objective]
        return min((v for v in values if v is not None), default=np.inf)

    def advance(self, progress: Progress | None = None) -> bool:
        """Bound up to `nodes` more nodes against the incumbent; whether the gap is proven."""
        incumbent = self.incumbent(progress)
        if not np.isfinite(incumbent):
            return False
        until = min(self.tree.nodes + self.nodes, self.max_nodes)
        self.tree.expand(incumbent, until)
        proven = self.tree.proven
        if proven and self.proven_at is None:
            self.proven_at = time.perf_counter()
        return proven

    def proof(self, objective: float) -> Proof | None:
        """The proof against the answer's feasible ``objective``; None if the tree never ran."""
        if not self.tree.started:
            return None
        return self.tree.proof(objective)
