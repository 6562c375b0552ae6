"""The polish's settings and outcome, as typed objects."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

from jerkplan.local.restore import DEFAULT_RESTORE, RestoreResult, RestoreSettings
from jerkplan.problem.model import FloatArray

PolishStop = Literal[
    "infeasible-start",
    "kinematic-optimum",
    "at-kinematic-optimum",
    "trust-region",
    "no-progress",
    "iterations",
    "budget",
]
"""Why the polish stopped: its start breaks a limit and no feasible point was found near it
(the least-violating one found is returned); without dynamic limits, the kinematic optimum
was taken or the start is it already; the trust region fell below ``min_radius``; three
steps gained nothing; ``max_iterations`` programmes were solved; the time or evaluation
budget ran out."""

_STOP_TEXT: dict[PolishStop, str] = {
    "infeasible-start": "x0 violates a limit and no feasible point was found near it",
    "kinematic-optimum": "kinematic optimum (exact)",
    "at-kinematic-optimum": "x0 is already the kinematic optimum",
    "trust-region": "trust region below its minimum",
    "no-progress": "no further progress",
    "iterations": "stopped at the iteration limit",
    "budget": "stopped when the time or evaluation budget ran out",
}


@dataclass(frozen=True)
class PolishSettings:
    """Settings of `jerkplan.local.polish`; decision units are rad and rad/s.

    Attributes:
        max_iterations: SLP programmes solved at most.
        radius: initial trust-region half-width.
        min_radius: the SLP stops once the region is smaller.
        max_radius: the region never grows beyond this (the linearisation's reach).
        step: finite-difference step h of the dynamic Jacobian.
        sqp_iterations: SLSQP iterations per solve of the final local phase; 0 skips it.
        max_hops: vertex hops (limits at the samples) or SLSQP restarts (at every instant)
            of the final local phase at most.
        hop_reach: each SLSQP solve keeps x within this of its start.
        restore: settings of the feasibility restoration of an infeasible start.
    """

    max_iterations: int = 60
    radius: float = 0.1
    min_radius: float = 1e-7
    max_radius: float = 1.0
    step: float = 1e-5
    sqp_iterations: int = 100
    max_hops: int = 20
    hop_reach: float = 0.1
    restore: RestoreSettings = field(default_factory=lambda: DEFAULT_RESTORE)


@dataclass(frozen=True)
class PolishResult:
    """Outcome of `jerkplan.local.polish`.

    Attributes:
        x: the polished decision vector, shape (D,); its start itself when nothing improved.
        objective_before, objective_after: exact objectives of the start and of ``x``
            (objective unit); ``objective_after <= objective_before`` always. The start is
            ``x0``, or its restoration when ``x0`` broke a limit.
        iterations: SLP programmes solved.
        accepted: steps accepted (SLP steps, SQP improvement and hops).
        stop: why the SLP stopped.
        sqp_improved: whether the final SQP phase improved on the SLP's point.
        hops: hops to a better neighbouring vertex of the sample grid (limits held at the
            samples only).
        restarts: SLSQP restarts from its own result after a solve its reach stopped
            (limits held at every instant, `jerkplan.local.sqp`), each an improvement.
        evaluations: trajectories whose motion (and dynamics) the polish computed, the
            restoration's included.
        restoration: the feasibility restoration of an ``x0`` that broke a limit, else None.
    """

    x: FloatArray
    objective_before: float
    objective_after: float
    iterations: int
    accepted: int
    stop: PolishStop
    sqp_improved: bool = False
    hops: int = 0
    evaluations: int = 0
    restoration: RestoreResult | None = None
    restarts: int = 0

    @property
    def feasible(self) -> bool:
        """Whether ``x`` meets every limit (False only when a restoration failed)."""
        return self.stop != "infeasible-start"

    @property
    def improved(self) -> bool:
        return self.objective_after < self.objective_before

    @property
    def message(self) -> str:
        """What happened, in words."""
        text = _STOP_TEXT[self.stop]
        if self.restoration is not None and self.restoration.feasible:
            text = f"restored to feasibility, then {text}"
        if self.sqp_improved:
            text += "; SQP phase improved it"
        if self.hops:
            text += f" ({self.hops} hop(s) to a better neighbouring vertex)"
        if self.restarts:
            text += f" ({self.restarts} restart(s) beyond its reach)"
        return text
