"""The shortest kinematically feasible duration: both ends of its bracket proved independently.

At ``lower`` a Farkas certificate is computed here and checked with plain arithmetic (no
solver's word taken): multipliers y >= 0 of the grid rows A x <= b and w of the search box
with A^T y + w = 0 up to a residual r, and b^T y + (the box's support of -w) + |r| max|x| < 0,
which no x in the box can satisfy. At ``upper`` the problem is reloaded through the problem
file (``--set task.durations``), not through the bisection's shortcut, and its LP knots are
judged at every instant. Monotonicity is checked on seeded totals either side.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import linprog

from jerkplan.api import load_problem, lower_bound, shortest_duration
from jerkplan.bound.program import ConvexProgram
from jerkplan.limits import Certify, LimitSet
from jerkplan.problem.model import Problem
from tests.support.problem_files import ROOT

KINEMATIC_ONLY = ["limits.tau=null", "limits.base_force=null", "limits.base_moment=null"]
CONFIGS = ["configs/planar2dof.yaml", "configs/ur5-spacecraft.yaml"]


def _at(config: str, total: float, fractions: np.ndarray) -> Problem:
    durations = "[" + ", ".join(repr(float(total * f)) for f in fractions) + "]"
    return load_problem(ROOT / config, [*KINEMATIC_ONLY, f"task.durations={durations}"])


def _farkas_proves_infeasible(problem: Problem) -> bool:
    """Whether a Farkas ray of the grid programme, checked by hand, proves it infeasible."""
    program = ConvexProgram(problem)
    A, b, lo, hi = program.limit_A, program.limit_b, program.lower, program.upper
    R, D = A.shape
    # variables (y (R), wl (D), wu (D)) in [0, 1]: A^T y - wl + wu = 0, min b y - lo wl + hi wu
    cost = np.concatenate([b, -lo, hi])
    equal = np.hstack([A.T, -np.eye(D), np.eye(D)])
    found = linprog(cost, A_eq=equal, b_eq=np.zeros(D), bounds=(0.0, 1.0), method="highs")
    assert found.status == 0, found.message
    y, wl, wu = found.x[:R], found.x[R : R + D], found.x[R + D :]
    y, wl, wu = np.maximum(y, 0.0), np.maximum(wl, 0.0), np.maximum(wu, 0.0)
    residual = A.T @ y - wl + wu
    reach = float(np.max(np.abs(np.concatenate([lo, hi]))))
    # any box point x has y A x <= y b and y A x = (wl - wu + residual) x >= lo wl - hi wu - ...
    return float(b @ y - lo @ wl + hi @ wu + np.abs(residual).sum() * reach) < 0.0


def _feasible_at_every_instant(problem: Problem) -> bool:
    bound = lower_bound(problem)
    if bound.status != "optimal" or bound.x is None:
        return False
    rule = LimitSet(problem, Certify())
    return bool(rule.feasible(rule.motion(bound.x[None, :], rule.create_data()))[0])


@pytest.mark.parametrize("config", CONFIGS)
def test_the_bracket_is_proved_at_both_ends_and_monotone_around_it(config: str) -> None:
    problem = load_problem(ROOT / config)
    found = shortest_duration(problem)
    assert found.certified and found.upper is not None
    assert found.upper - found.lower <= 1e-3 * found.upper
    assert _farkas_proves_infeasible(_at(config, found.lower, found.fractions))
    assert _feasible_at_every_instant(_at(config, found.upper, found.fractions))
    assert not _farkas_proves_infeasible(_at(config, found.upper, found.fractions))  # no ray
    rng = np.random.default_rng(11)
    for total in found.upper * (1.0 + rng.uniform(0.0, 1.0, 3)):  # longer: still feasible
        assert _feasible_at_every_instant(_at(config, float(total), found.fractions))
    for total in found.lower * rng.uniform(0.3, 1.0, 3):  # shorter: infeasible
        assert lower_bound(_at(config, float(total), found.fractions)).status == "infeasible"


def test_a_moving_start_is_bracketed_but_not_certified() -> None:
    problem = load_problem(ROOT / CONFIGS[0], ["task.start.v=[0.1, 0.0]"])
    found = shortest_duration(problem)
    assert not found.certified
    assert found.upper is not None and found.lower < found.upper


def test_a_kinematically_infeasible_solve_names_the_shortest_duration(tmp_path: object) -> None:
    from pathlib import Path

    from typer.testing import CliRunner

    from jerkplan.cli.app import app

    out = Path(str(tmp_path)) / "r.csv"
    args = ["solve", str(ROOT / CONFIGS[0]), "--set", "task.durations=[1, 1, 1]", "-o", str(out)]
    run = CliRunner().invoke(app, [*args, "--quiet"])
    assert run.exit_code == 3, run.output
    upper = shortest_duration(load_problem(ROOT / CONFIGS[0])).upper
    assert upper is not None and f"from a total of {upper:.6g} s" in run.stderr
