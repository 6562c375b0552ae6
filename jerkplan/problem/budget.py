"""The memory a run will need, estimated from the problem's sizes before anything is allocated.

The GA judges a whole population at once, the polish judges 2D + 1 perturbed knot sets at
once (its finite-difference Jacobian) and the bound builds an LP with a row per sample and
limit; each holds every sample of every candidate in memory. The peaks, measured with
tracemalloc on the bundled robots (planar 2-DOF, UR5, Panda; see `BYTES_PER_VALUE`), are

- GA:     ``P * S * n * 800`` bytes     (P individuals, S samples, n joints)
- polish: ``(2 D + 1) * S * n * 850``   (D knot parameters)
- bound:  ``S * D * 2200``

A run whose largest step is over the budget is refused before it starts, with a message
that says which sizes to lower. The budget is `DEFAULT_BUDGET_BYTES` (4 GB, or half the
machine's memory if that is less) unless ``JERKPLAN_MAX_MEMORY`` or ``--max-memory`` (for
``solve``) sets another (``512MB``, ``8GB``, ``1.5e9``).
"""

from __future__ import annotations

import math
import os
import re
from dataclasses import dataclass

from jerkplan.errors import InputError
from jerkplan.problem.model import Problem

BYTES_PER_VALUE = {"ga": 800, "polish": 850, "bound": 2200}
"""Peak bytes per sample value of each step (measured, rounded up ~10 %)."""
ENVIRONMENT_VARIABLE = "JERKPLAN_MAX_MEMORY"
_UNITS = {"": 1, "B": 1, "KB": 10**3, "MB": 10**6, "GB": 10**9, "TB": 10**12}
_UNITS.update({"KIB": 2**10, "MIB": 2**20, "GIB": 2**30, "TIB": 2**40})
_SIZE = re.compile(r"\s*([0-9]*\.?[0-9]+(?:[eE][+-]?[0-9]+)?)\s*([A-Za-z]*)\s*")


def _physical_memory() -> int | None:
    try:
        return int(os.sysconf("SC_PAGE_SIZE")) * int(os.sysconf("SC_PHYS_PAGES"))
    except (ValueError, OSError, AttributeError):
        return None


def default_budget() -> int:
    """4 GB, or half the machine's physical memory if that is less."""
    physical = _physical_memory()
    four_gb = 4 * 10**9
    return four_gb if physical is None else min(four_gb, physical // 2)


DEFAULT_BUDGET_BYTES = default_budget()


def parse_size(text: str, *, where: str) -> int:
    """``"512MB"`` -> 512e6 bytes; ``where`` names the option or variable in an error."""
    match = _SIZE.fullmatch(text)
    unit = match.group(2).upper() if match else ""
    if match is None or unit not in _UNITS:
        raise InputError(
            f"expected a memory size such as 512MB or 8GB, found {text!r}", field=where
        )
    value = float(match.group(1)) * _UNITS[unit]
    if not math.isfinite(value) or value < 10**6:
        raise InputError(f"expected a memory size of at least 1MB, found {text!r}", field=where)
    return int(min(value, 2**62))


def budget_from(option: str | None) -> int:
    """The budget in bytes: ``option``, else the environment variable, else the default."""
    if option is not None:
        return parse_size(option, where="--max-memory")
    variable = os.environ.get(ENVIRONMENT_VARIABLE)
    if variable:
        return parse_size(variable, where=ENVIRONMENT_VARIABLE)
    return DEFAULT_BUDGET_BYTES


@dataclass(frozen=True)
class MemoryEstimate:
    """Peak bytes of each step of a run (0 for a step the run does not take)."""

    ga: int
    polish: int
    bound: int

    @property
    def peak(self) -> int:
        return max(self.ga, self.polish, self.bound)

    @property
    def largest(self) -> str:
        steps = {"ga": self.ga, "polish": self.polish, "bound": self.bound}
        return max(steps, key=lambda name: steps[name])


def _samples(problem: Problem) -> int:
    """S: sample points of the grid, every segment's ends included."""
    return problem.spline.n_segments * problem.spline.samples_per_segment


def estimate_memory(
    problem: Problem, *, population: int, polish: bool, bound: bool = True
) -> MemoryEstimate:
    """The peak memory of a run of ``problem`` with ``population`` individuals (0 = no GA)."""
    spline = problem.spline
    samples = _samples(problem)
    n = spline.n_joints
    dimension = spline.dimension
    return MemoryEstimate(
        ga=BYTES_PER_VALUE["ga"] * population * samples * n,
        polish=BYTES_PER_VALUE["polish"] * (2 * dimension + 1) * samples * n if polish else 0,
        bound=BYTES_PER_VALUE["bound"] * samples * dimension if bound else 0,
    )


def _size(size: int) -> str:
    return f"{size / 1e9:.3g} GB" if size >= 10**9 else f"{size / 1e6:.3g} MB"


_STEP_NAMES = {"ga": "GA", "polish": "polish", "bound": "lower bound"}
_HINTS = {
    "ga": "lower ga.population (or --population), sampling.per_segment or task.knots",
    "polish": "lower task.knots or sampling.per_segment, or pass --no-polish",
    "bound": "lower sampling.per_segment or task.knots",
}


def check_memory(
    problem: Problem, budget: int, *, population: int, polish: bool, bound: bool = True
) -> MemoryEstimate:
    """Refuse a run whose estimated peak is over ``budget`` bytes.

    Raises:
        InputError: naming the step, the estimate, the budget and what to lower.
    """
    estimate = estimate_memory(problem, population=population, polish=polish, bound=bound)
    if estimate.peak > budget:
        step = estimate.largest
        spline = problem.spline
        raise InputError(
            f"the {_STEP_NAMES[step]} would need about {_size(estimate.peak)} of memory "
            f"({_samples(problem)} samples x {spline.n_joints} joints"
            + (f" x {population} individuals" if step == "ga" else "")
            + f"), over the budget of {_size(budget)}: {_HINTS[step]}, or raise the "
            f"budget with --max-memory or {ENVIRONMENT_VARIABLE}",
            file=problem.path,
        )
    return estimate
