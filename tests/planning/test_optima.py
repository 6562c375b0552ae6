"""Optima that hold across library versions and CPUs (docs/formats.md, Reproducibility).

A GA's points differ between environments (numpy's SIMD kernels differ by an ulp, and a GA
amplifies an ulp); the optimum a solve converges to does not. The certified optima (the LP
optimum meets every limit) and the paper's polished optimum are stated to 1e-6 relative
across library versions and CPUs. The values were recorded on requirements/lock.txt and
are the same to the bit on requirements/oldest.txt (make test-oldest), numpy 2.2 to 2.4.
"""

from __future__ import annotations

import pytest

from jerkplan import load_problem, solve
from tests.support.problem_files import ROOT

RECORDED_OPTIMA = {
    # file: (certified, objective); seed and everything else from the file
    "configs/planar2dof.yaml": (False, 2.509037387575974),  # torque binds: GA + polish
    "bench/tasks/paper-kinematic.yaml": (True, 2.448651944869005),
    "bench/tasks/binding-va.yaml": (True, 2.9533391422629975),
    "configs/ur5-spacecraft.yaml": (True, 0.1617993878031435),
}

RELATIVE = 1e-6
"""The determinism statement's tolerance across environments (the LP and the polish stop
at 1e-9 relative; the rest is margin for another HiGHS or SLSQP path to the same optimum)."""


@pytest.mark.slow
@pytest.mark.parametrize("path", sorted(RECORDED_OPTIMA))
def test_the_optimum_is_the_recorded_one_within_1e_6(path: str) -> None:
    certified, recorded = RECORDED_OPTIMA[path]
    solution = solve(load_problem(ROOT / path))
    assert solution.status == "feasible"
    assert solution.certified == certified
    assert solution.objective == pytest.approx(recorded, rel=RELATIVE)
    if certified:
        assert solution.bound is not None and solution.bound.value is not None
        assert solution.bound.value == pytest.approx(recorded, rel=RELATIVE)
