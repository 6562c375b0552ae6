"""Branch and bound on a D = 4 task (one inter-knot) where the torque limit binds.

Independent references: the solve's polished optimum (a feasible point found by the GA and
the SQP, checked by every limit at every instant) and a dense grid of the knot box judged
by every limit at the grid samples (the limits as the bound's rows see them).
"""

from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np
import pytest

from jerkplan import api
from jerkplan.bound.branch import BranchAndBound
from jerkplan.limits import Grid, LimitSet
from jerkplan.problem.model import Problem
from jerkplan.trajectory.objectives import objective_values
from tests.support.planar_tasks import CONFIG, CONTINUOUS_OPTIMUM, URDF

GRID_OPTIMUM = 2.5083415
"""configs/planar2dof.yaml with the limits held at the grid samples only: the polish's
optimum under that rule (tests/support/planar_tasks.py)."""

TASK = f"""robot:
  urdf: {URDF}
  base: free-flyer
  end_effector: end_effector
task:
  start: {{q: ["pi/18", "pi/25"]}}
  goal:  {{q: ["4*pi/3", "6*pi/5"]}}
  knots: 1
  durations: [3, 3]
limits:
  q: {{lower: "-2*pi", upper: "2*pi"}}
  v: 1.2
  a: 1.0
  tau: 3.0
objective: segment-peak-sum
ga: {{seed: 1, population: 60, generations: 150}}
sampling:
  per_segment: 50
"""


@pytest.fixture(scope="module")
def problem(tmp_path_factory: pytest.TempPathFactory) -> Problem:
    path: Path = tmp_path_factory.mktemp("d4") / "d4.yaml"
    path.write_text(TASK)
    return api.load_problem(path)


@pytest.mark.slow
def test_proof_closes_below_every_feasible_point(problem: Problem) -> None:
    """Gap <= 1e-3 against the polished optimum; the bound is above the kinematic one (the
    torque limit binds) and below the polished optimum and every feasible grid point."""
    incumbent = api.solve(problem)
    assert incumbent.status == "feasible"
    kinematic = api.lower_bound(problem).value
    assert kinematic is not None
    tree = BranchAndBound(problem)
    proof = tree.run(incumbent.objective, tolerance=1e-3, max_nodes=2000)
    assert proof.proven and proof.gap <= 1e-3
    assert proof.bound >= (1.0 - 1e-3) * incumbent.objective
    assert proof.bound <= incumbent.objective
    assert proof.bound > kinematic * (1.0 + 1e-2)  # the torque limit costs 2 % here
    # a dense grid of the box the tree started from (tightened against the incumbent)
    lo, hi = np.asarray(problem.search_lower), np.asarray(problem.search_upper)
    box = tree.tightener.box(lo, hi, incumbent.objective * 1.01)
    assert box is not None
    axes = [np.linspace(a, b, 13) for a, b in zip(box[0], box[1], strict=True)]
    X = np.array(list(itertools.product(*axes)))
    limit_set = LimitSet(problem, Grid())
    feasible = limit_set.feasible(limit_set.motion(X))
    assert feasible.any()
    values = objective_values(problem.spline, X[feasible], problem.objective)
    assert proof.bound <= values.min()


def test_node_budget_stops_the_tree_with_a_valid_bound(problem: Problem) -> None:
    """Three nodes: not proven, the bound at least the kinematic one and at most the
    incumbent given; the same bytes twice (a count, no clock)."""
    kinematic = api.lower_bound(problem).value
    assert kinematic is not None
    incumbent = 2.5784575017205  # the polished optimum of this task, seed 1
    first = BranchAndBound(problem).run(incumbent, max_nodes=3)
    second = BranchAndBound(problem).run(incumbent, max_nodes=3)
    assert first == second
    assert not first.proven and first.nodes == 3
    assert kinematic - 1e-9 <= first.bound <= incumbent
    assert first.relaxed == ()


@pytest.mark.slow
def test_paper_task_is_proven_within_a_tenth_of_a_percent() -> None:
    """configs/planar2dof.yaml (D = 8, the torque limit of joint 1 binding): the bound closes
    to 0.1 % of the polished optimum, stays below it and below the grid optimum (a feasible
    point of the limits on the grid, the bound's own rows), and above the kinematic bound."""
    problem = api.load_problem(CONFIG)
    proof = BranchAndBound(problem).run(CONTINUOUS_OPTIMUM, tolerance=1e-3, max_nodes=1000)
    assert proof.proven
    assert proof.bound >= (1.0 - 1e-3) * CONTINUOUS_OPTIMUM  # 2.50653
    assert proof.bound <= GRID_OPTIMUM
    assert proof.relaxed == ("base_force", "base_moment")


@pytest.mark.slow
def test_out_of_reach_the_proof_is_the_kinematic_bound() -> None:
    """The UR5 task (D = 24, 6 joints) is beyond the rule (`branchable`): no tree, the
    kinematic bound with its gap, never worse than before."""
    from jerkplan.bound.proof import branchable, prove
    from tests.support.planar_tasks import REPO

    problem = api.load_problem(REPO / "bench" / "tasks" / "ur5-light.yaml")
    assert not branchable(problem)
    kinematic = api.lower_bound(problem).value
    assert kinematic is not None
    proof = prove(problem, 1.1 * kinematic)
    assert proof.nodes == 0 and not proof.proven
    assert proof.bound == kinematic
    assert abs(proof.gap - 0.1 / 1.1) <= 1e-12
    assert proof.relaxed == ("base_force", "base_moment", "base_attitude")
