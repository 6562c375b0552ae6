"""A proven lower bound of a whole problem: its incumbent, then the branch and bound.

`prove` takes the incumbent from a feasible solution (a solve's, or knots judged by every
limit), then runs `BranchAndBound` to the tolerance or the node budget, where the problem is
small enough and its goal is joint positions (`branchable`: D <= 12, at most 3 joints, no
end-effector goal or Cartesian via: their relaxation lets the final positions go anywhere in
the box, which no split of the inter-knots tightens); otherwise the proof is the
kinematic bound, never worse than before, with its gap. `proof_document`
is the ``proof`` block of ``bound --branch --json`` and of result.json.
"""

from __future__ import annotations

from typing import Any

from jerkplan.bound.branch import (
    DEFAULT_NODES,
    DEFAULT_TOLERANCE,
    BranchAndBound,
    Proof,
    relaxed_limits,
)
from jerkplan.bound.lp import kinematic_bound
from jerkplan.problem.model import Problem

MAX_DIMENSION = 12
"""The tree runs on problems of at most this many knot parameters (D = 2 m n) ..."""

MAX_JOINTS = 3
"""... and at most this many joints: the torque models hold 5^n Fourier terms at every grid
sample (a UR5's 15,625 would take gigabytes at the 150 samples of a grid)."""


def branchable(problem: Problem) -> bool:
    """Whether `prove` runs the tree on ``problem`` (`MAX_DIMENSION`, `MAX_JOINTS`, a joint
    goal and no Cartesian via); else the proof is the kinematic bound's, with its gap."""
    small = problem.spline.dimension <= MAX_DIMENSION and problem.spline.n_joints <= MAX_JOINTS
    return small and problem.goal_pose is None and not problem.via_poses


def prove(
    problem: Problem,
    incumbent: float,
    tolerance: float = DEFAULT_TOLERANCE,
    max_nodes: int = DEFAULT_NODES,
) -> Proof:
    """The branch and bound of ``problem`` against a feasible objective ``incumbent``; out of
    reach (`branchable`), the kinematic bound as a proof of no nodes, its gap reported."""
    if branchable(problem):
        return BranchAndBound(problem).run(incumbent, tolerance, max_nodes)
    bound = kinematic_bound(problem)
    # the jerk objectives are >= 0: zero is a bound when the programme gives none
    value = 0.0 if bound.value is None else min(float(bound.value), incumbent)
    gap = (incumbent - value) / incumbent if incumbent > 0 else 0.0
    return Proof(
        value, incumbent, max(0.0, gap), tolerance, 0, 0, gap <= tolerance, relaxed_limits(problem)
    )


def proof_document(proof: Proof) -> dict[str, Any]:
    """``{bound, gap, tolerance, nodes, ...}``, JSON-ready."""
    return {
        "bound": proof.bound,
        "gap": proof.gap,
        "tolerance": proof.tolerance,
        "nodes": proof.nodes,
        "open": proof.open,
        "proven": proof.proven,
        "incumbent": proof.incumbent,
        "relaxed": list(proof.relaxed),
    }
