"""A proven lower bound of a whole problem: its incumbent, then the branch and bound.

`prove` takes the incumbent from a feasible solution (a solve's, or knots judged by every
limit), then runs `BranchAndBound` to the tolerance or the node budget. `proof_document`
is the ``proof`` block of ``bound --branch --json`` and of result.json.
"""

from __future__ import annotations

from typing import Any

from jerkplan.bound.branch import DEFAULT_NODES, DEFAULT_TOLERANCE, BranchAndBound, Proof
from jerkplan.problem.model import Problem


def prove(
    problem: Problem,
    incumbent: float,
    tolerance: float = DEFAULT_TOLERANCE,
    max_nodes: int = DEFAULT_NODES,
) -> Proof:
    """The branch and bound of ``problem`` against a feasible objective ``incumbent``."""
    return BranchAndBound(problem).run(incumbent, tolerance, max_nodes)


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
