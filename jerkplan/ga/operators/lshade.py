"""L-SHADE's parameter adaptation for DE (Tanabe and Fukunaga 2014), on a fixed population.

R. Tanabe and A. S. Fukunaga, "Improving the search performance of SHADE using linear
population size reduction", IEEE CEC 2014, pp. 1658-1665 (Algorithm 1 there). A stateful
crossover (``crossover: lshade``), one instance per run, for ``selection: permutation``
(every individual is a target once per generation) and ``replacement: parent`` (a trial
replaces its target unless worse); that is the default preset's recombination.

It is L-SHADE's Algorithm 1 without line 35, the linear population size reduction: the
engine's population has a fixed size (``population``), and at the sizes our problem files
give (100 individuals for 30,000 evaluations) a population shrinking from 100 to 4 did no
better in a prototype than the fixed one (docs/operators.md, "L-SHADE"). What differs from
SHADE 2013 (``crossover: shade``) is the paper's section III (its "SHADE 1.1"):

- a small memory, H = 6 slots, all starting at M_F = M_CR = 0.5;
- M_CR is the *weighted Lehmer* mean of the successful CR (SHADE 2013: the weighted
  arithmetic mean), and a slot gets the *terminal value* (here NaN) when its M_CR is
  already terminal or every successful CR was 0; a target whose slot is terminal draws
  CR = 0 (only its forced gene j_rand mutates);
- p fixed at 0.11 (SHADE 2013: p_i uniform in [2/P, 0.2]); the archive holds up to
  round(2.6 P) replaced targets (SHADE 2013: P).

Per target x_i (all vectors in the unit box): r_i uniform in {0..H-1};
CR_i = 0 if M_CR[r_i] is terminal, else Normal(M_CR[r_i], 0.1) clipped to [0, 1];
F_i ~ Cauchy(M_F[r_i], 0.1), drawn again while F_i <= 0, set to 1 if F_i > 1;
x_pbest uniform among the best max(2, round(p P)) (the run's ranking);
v = x_i + F_i (x_pbest - x_i) + F_i (x_r1 - x_r2), r1 from the population, r2 from the
population joined with the archive, r1, r2, i distinct (current-to-pbest/1); a gene pushed
below 0 (above 1) is set halfway between x_i and that bound; binomial crossover at CR_i with
one forced gene j_rand.

After survival (``tell``) a trial is *successful* when it survived and is strictly better
than its target under the run's constraint handling, with the improvement |delta f| of
:func:`jerkplan.ga.operators.shade.improvement` (objective decrease, or the violation
decrease when Deb's rules decide on violation). The targets of successful trials join the
archive (random members dropped past its capacity). If any trial succeeded, slot k becomes

    M_F[k]  = sum w_j F_j^2 / sum w_j F_j,
    M_CR[k] = terminal if M_CR[k] is terminal or max CR_j = 0,
              else sum w_j CR_j^2 / sum w_j CR_j,          w_j = |delta f_j| / sum |delta f|,

and k moves to the next slot, cycling through the H slots.
"""

from __future__ import annotations

import numpy as np
from pydantic import Field

from jerkplan.ga.operators.base import (
    REAL_ENCODING,
    Context,
    CrossoverOperator,
    Floats,
    Genome,
    OperatorSettings,
    RunInfo,
)
from jerkplan.ga.operators.shade import SHADE, SHADESettings, draw_cr, draw_f, pbest_trials


class LSHADESettings(OperatorSettings):
    """L-SHADE's parameters (the paper's values by default)."""

    memory: int = Field(6, ge=1, le=100_000, description="H, historical memory size")
    initial_f: float = Field(0.5, gt=0.0, le=1.0, description="initial M_F")
    initial_cr: float = Field(0.5, ge=0.0, le=1.0, description="initial M_CR")
    p: float = Field(0.11, gt=0.0, le=1.0, description="fraction of the best used as pbest")
    archive: float = Field(
        2.6, ge=0.0, le=10.0, description="archive size as a multiple of the population"
    )


def lehmer_mean(values: Floats, weights: Floats) -> float:
    """Weighted Lehmer mean sum w v^2 / sum w v of values (s,) with weights (s,) summing to 1."""
    return float(np.sum(weights * values * values) / np.sum(weights * values))


def weights(delta: Floats) -> Floats:
    """w_j = |delta f_j| / sum |delta f|, shape (s,); infinite improvements share all weight."""
    inf = np.isinf(delta)
    w = inf.astype(np.float64) if inf.any() else np.asarray(delta, dtype=np.float64)
    total = float(w.sum())
    out: Floats = w / total if total > 0.0 else np.full(w.shape[0], 1.0 / w.shape[0])
    return out


def memory_update(f: Floats, cr: Floats, delta: Floats, old_cr: float) -> tuple[float, float]:
    """New (M_CR, M_F) of a slot from the successful trials' F, CR, |delta f| (each (s,)).

    M_CR is NaN (terminal) if ``old_cr`` is NaN or every successful CR is 0.
    """
    w = weights(delta)
    terminal = bool(np.isnan(old_cr)) or float(np.max(cr)) == 0.0
    return (float("nan") if terminal else lehmer_mean(cr, w)), lehmer_mean(f, w)


class LSHADE(SHADE):
    """One run's L-SHADE: SHADE's state (memories ``m_f``, ``m_cr`` (H,; NaN = terminal),
    slot ``k``, ``archive`` (a, L)) with L-SHADE's sampling and memory update."""

    name = "lshade"

    def __init__(self, run: RunInfo, settings: LSHADESettings) -> None:
        super().__init__(
            run,
            SHADESettings(
                memory=settings.memory,
                initial_f=settings.initial_f,
                initial_cr=settings.initial_cr,
                archive=settings.archive,
            ),
        )
        self.p = settings.p

    def __call__(self, rng: np.random.Generator, parents: Genome, context: Context) -> Genome:
        """One trial per target, parents (1, n, L) -> trials (1, n, L)."""
        x = self.targets(parents, context)
        n = x.shape[0]
        P = context.population.shape[0]
        r = rng.integers(0, self.size, size=n)
        m_cr = self.m_cr[r]
        terminal = np.isnan(m_cr)
        cr = np.where(terminal, 0.0, draw_cr(rng, np.where(terminal, 0.0, m_cr)))
        f = draw_f(rng, self.m_f[r])
        n_best = np.full(n, min(max(2, round(self.p * P)), P), dtype=np.intp)
        self.f, self.cr = f, cr
        return pbest_trials(rng, x, context, self.archive, f, cr, n_best)

    def slot_update(self, f: Floats, cr: Floats, delta: Floats) -> tuple[float, float]:
        """L-SHADE's update of slot k: Lehmer means, terminal CR (see :func:`memory_update`)."""
        return memory_update(f, cr, delta, float(self.m_cr[self.k]))


OPERATORS = (
    CrossoverOperator(
        name="lshade",
        settings_model=LSHADESettings,
        encodings=REAL_ENCODING,
        factory=LSHADE,
        n_parents=1,
        n_children=1,
        description="L-SHADE's adaptation (fixed population): DE current-to-pbest/1/bin",
    ),
)

__all__ = ["LSHADE", "OPERATORS", "LSHADESettings", "lehmer_mean", "memory_update", "weights"]
