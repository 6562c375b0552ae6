"""CMA-ES as a stateful recombination (Hansen 2016), ranking the offspring by Deb's rules.

N. Hansen, "The CMA Evolution Strategy: A Tutorial", arXiv:1604.00772 (2016), Table 1 (the
default strategy parameters, with the negative weights of active CMA) and Fig. 6 / eqs.
(39)-(47) (the update). A stateful crossover (``crossover: cma``), one instance per run,
holding the search distribution N(m, sigma^2 C) over the unit box of the real encoding:

- every generation it samples the engine's n offspring as x_k = m + sigma B D z_k,
  z_k ~ N(0, I) (lambda = n; the parents the engine selected are not used);
- a sample outside the unit box is *repaired*, clipped to the box, and that repaired point
  is what the engine evaluates; its step y_k = (x_k - m) / sigma is recomputed from it and,
  as for injected solutions (Hansen, "Injecting external solutions into CMA-ES", 2011),
  shortened to Mahalanobis length ||C^(-1/2) y_k|| <= sqrt(L) + 2 L / (L + 2);
- after survival (``tell``) the evaluated offspring are ranked by the run's constraint
  handling, by default Deb's feasibility rules (feasible before infeasible, the objective
  among feasible ones, the total violation among infeasible ones), and the distribution
  is updated from that ranking (below). The engine's survival and elitism keep the best
  individual ever found; the strategy itself is the comma strategy (mu/mu_w, lambda).

Parameters (Table 1), with L the genome length and lambda the offspring per generation:
w'_i = ln((lambda + 1) / 2) - ln i, mu = floor(lambda / 2),
mu_eff = (sum_{i<=mu} w'_i)^2 / sum_{i<=mu} w'_i^2 (mu_eff^- the same over i > mu),
c_1 = 2 / ((L + 1.3)^2 + mu_eff),
c_mu = min(1 - c_1, 2 (mu_eff - 2 + 1/mu_eff) / ((L + 2)^2 + mu_eff)),
positive weights w'_i / sum of the positive w', negative ones w'_i min(1 + c_1/c_mu,
1 + 2 mu_eff^- / (mu_eff + 2), (1 - c_1 - c_mu) / (L c_mu)) / sum |negative w'|,
c_sigma = (mu_eff + 2) / (L + mu_eff + 5),
d_sigma = 1 + 2 max(0, sqrt((mu_eff - 1) / (L + 1)) - 1) + c_sigma,
c_c = (4 + mu_eff / L) / (L + 4 + 2 mu_eff / L), c_m = 1.

Update, y_{i:lambda} the steps best first, <y>_w = sum_{i<=mu} w_i y_{i:lambda}:
m += c_m sigma <y>_w;
p_sigma = (1 - c_sigma) p_sigma + sqrt(c_sigma (2 - c_sigma) mu_eff) C^(-1/2) <y>_w;
sigma *= exp(c_sigma / d_sigma (||p_sigma|| / E||N(0, I)|| - 1));
h_sigma = [||p_sigma|| / sqrt(1 - (1 - c_sigma)^(2 (g + 1))) < (1.4 + 2 / (L + 1)) E||N(0,I)||];
p_c = (1 - c_c) p_c + h_sigma sqrt(c_c (2 - c_c) mu_eff) <y>_w;
w°_i = w_i if w_i >= 0 else w_i L / ||C^(-1/2) y_{i:lambda}||^2;
C = (1 + c_1 delta(h_sigma) - c_1 - c_mu sum w_j) C + c_1 p_c p_c^T
    + c_mu sum_i w°_i y_{i:lambda} y_{i:lambda}^T,   delta(h_sigma) = (1 - h_sigma) c_c (2 - c_c).

The mean starts at the best member of the initial population (the run's ranking), sigma at
``sigma`` (of the unit box), C = I. C is decomposed every generation (L <= a few dozen here).
When the distribution has collapsed (sigma sqrt(max eig C) < ``tol_x``) or C's condition
number exceeds ``max_condition``, the strategy restarts: m = the best member of the current
population, sigma and C as at the start, paths zero (a local restart at the incumbent; the
engine's population size is fixed, so IPOP's doubling of lambda is not available).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from pydantic import Field

from jerkplan.ga import ranking
from jerkplan.ga.operators.base import (
    REAL_ENCODING,
    Context,
    CrossoverOperator,
    Floats,
    Genome,
    OperatorSettings,
    Outcome,
    RunInfo,
)


class CMASettings(OperatorSettings):
    """CMA-ES's settings; the strategy parameters follow from lambda and L (Table 1)."""

    sigma: float = Field(0.15, gt=0.0, le=1.0, description="initial step size (unit box)")
    tol_x: float = Field(
        1e-12, ge=0.0, le=1.0, description="restart when sigma sqrt(max eig C) falls below"
    )
    max_condition: float = Field(
        1e14, gt=1.0, description="restart when the condition number of C exceeds this"
    )


@dataclass(frozen=True)
class Parameters:
    """The default strategy parameters for lambda offspring in dimension L (Table 1).

    weights: shape (lambda,), positive ones summing to 1, negative ones scaled as in the
    tutorial; mu: the number of positive weights; chi_n: E||N(0, I)||.
    """

    weights: Floats
    mu: int
    mu_eff: float
    c_sigma: float
    d_sigma: float
    c_c: float
    c_1: float
    c_mu: float
    c_m: float
    chi_n: float

    @staticmethod
    def default(lam: int, L: int) -> Parameters:
        """Hansen (2016) Table 1 for lambda = ``lam`` >= 2 and dimension L >= 1."""
        if lam < 2:
            raise ValueError(f"CMA-ES needs at least 2 offspring per generation, found {lam}")
        mu = lam // 2
        raw = math.log((lam + 1) / 2) - np.log(np.arange(1, lam + 1, dtype=np.float64))
        pos, neg = raw[:mu], raw[mu:]
        mu_eff = float(pos.sum() ** 2 / np.sum(pos**2))
        neg_nonzero = neg[neg != 0.0]
        mu_eff_neg = (
            float(neg_nonzero.sum() ** 2 / np.sum(neg_nonzero**2)) if neg_nonzero.size else 0.0
        )
        alpha_cov = 2.0
        c_1 = alpha_cov / ((L + 1.3) ** 2 + mu_eff)
        c_mu = min(
            1.0 - c_1,
            alpha_cov * (mu_eff - 2.0 + 1.0 / mu_eff) / ((L + 2.0) ** 2 + alpha_cov * mu_eff / 2),
        )
        weights = np.where(raw >= 0.0, raw / pos.sum(), 0.0)
        if neg_nonzero.size:
            alpha_mu = 1.0 + c_1 / c_mu if c_mu > 0.0 else math.inf
            alpha_mu_eff = 1.0 + 2.0 * mu_eff_neg / (mu_eff + 2.0)
            alpha_posdef = (1.0 - c_1 - c_mu) / (L * c_mu) if c_mu > 0.0 else math.inf
            scale = min(alpha_mu, alpha_mu_eff, alpha_posdef) / float(-neg.sum())
            weights = np.where(raw < 0.0, raw * scale, weights)
        c_sigma = (mu_eff + 2.0) / (L + mu_eff + 5.0)
        d_sigma = 1.0 + 2.0 * max(0.0, math.sqrt((mu_eff - 1.0) / (L + 1.0)) - 1.0) + c_sigma
        c_c = (4.0 + mu_eff / L) / (L + 4.0 + 2.0 * mu_eff / L)
        chi_n = math.sqrt(L) * (1.0 - 1.0 / (4.0 * L) + 1.0 / (21.0 * L * L))
        return Parameters(
            weights=weights,
            mu=mu,
            mu_eff=mu_eff,
            c_sigma=c_sigma,
            d_sigma=d_sigma,
            c_c=c_c,
            c_1=c_1,
            c_mu=c_mu,
            c_m=1.0,
            chi_n=chi_n,
        )


class Strategy:
    """The state of one CMA-ES: mean m (L,), step size sigma, covariance C = B diag(d^2) B^T
    (L, L), evolution paths p_sigma and p_c (L,), generation counter g."""

    def __init__(self, mean: Floats, sigma: float, params: Parameters) -> None:
        L = mean.shape[0]
        self.params = params
        self.mean: Floats = np.array(mean, dtype=np.float64)
        self.sigma = float(sigma)
        self.C: Floats = np.eye(L)
        self.B: Floats = np.eye(L)
        self.d: Floats = np.ones(L)
        self.p_sigma: Floats = np.zeros(L)
        self.p_c: Floats = np.zeros(L)
        self.g = 0

    def inv_sqrt(self, y: Floats) -> Floats:
        """C^(-1/2) y for steps y (k, L), shape (k, L)."""
        out: Floats = ((y @ self.B) / self.d) @ self.B.T
        return out

    def update(self, y: Floats) -> None:
        """One generation's update from the steps y (lambda, L), sorted best first."""
        p = self.params
        L = self.mean.shape[0]
        w = p.weights
        y_w = w[: p.mu] @ y[: p.mu]
        self.mean = self.mean + p.c_m * self.sigma * y_w
        self.p_sigma = (1.0 - p.c_sigma) * self.p_sigma + math.sqrt(
            p.c_sigma * (2.0 - p.c_sigma) * p.mu_eff
        ) * self.inv_sqrt(y_w[None, :])[0]
        norm = float(np.linalg.norm(self.p_sigma))
        self.sigma *= math.exp(p.c_sigma / p.d_sigma * (norm / p.chi_n - 1.0))
        threshold = (1.4 + 2.0 / (L + 1.0)) * p.chi_n
        h_sigma = norm / math.sqrt(1.0 - (1.0 - p.c_sigma) ** (2 * (self.g + 1))) < threshold
        self.p_c = (1.0 - p.c_c) * self.p_c + float(h_sigma) * math.sqrt(
            p.c_c * (2.0 - p.c_c) * p.mu_eff
        ) * y_w
        w_circ = w.copy()
        negative = w < 0.0
        if negative.any():
            mahalanobis = np.sum(self.inv_sqrt(y[negative]) ** 2, axis=1)
            w_circ[negative] = w[negative] * L / np.maximum(mahalanobis, 1e-300)
        delta_h = (1.0 - float(h_sigma)) * p.c_c * (2.0 - p.c_c)
        decay = 1.0 + p.c_1 * delta_h - p.c_1 - p.c_mu * float(w.sum())
        rank_mu = (y * w_circ[:, None]).T @ y
        C = decay * self.C + p.c_1 * np.outer(self.p_c, self.p_c) + p.c_mu * rank_mu
        self.C = 0.5 * (C + C.T)
        eig, self.B = np.linalg.eigh(self.C)
        self.d = np.sqrt(np.maximum(eig, 1e-300))
        self.g += 1

    def sample(self, rng: np.random.Generator, n: int) -> Floats:
        """n points m + sigma B D z, z ~ N(0, I), shape (n, L)."""
        z = rng.standard_normal((n, self.mean.shape[0]))
        out: Floats = self.mean + self.sigma * ((z * self.d) @ self.B.T)
        return out


def shorten(y: Floats, mahalanobis: Floats, L: int) -> Floats:
    """Steps y (k, L) scaled to Mahalanobis length at most sqrt(L) + 2 L / (L + 2), (k, L).

    mahalanobis: ||C^(-1/2) y|| of each step, shape (k,) (Hansen 2011, eq. 3).
    """
    cap = math.sqrt(L) + 2.0 * L / (L + 2.0)
    factor = np.minimum(1.0, cap / np.maximum(mahalanobis, 1e-300))
    out: Floats = y * factor[:, None]
    return out


class CMA:
    """One run's CMA-ES (see the module docstring); the strategy starts at generation 1."""

    name = "cma"

    def __init__(self, run: RunInfo, settings: CMASettings) -> None:
        self.settings = settings
        self.L = run.length
        self.params = Parameters.default(run.offspring, run.length)
        self.strategy: Strategy | None = None
        self.sampled: Floats = np.empty((0, run.length))  # the last sample, before repair
        self.restarts = 0

    def _start(self, mean: Floats) -> Strategy:
        return Strategy(mean, self.settings.sigma, self.params)

    def __call__(self, rng: np.random.Generator, parents: Genome, context: Context) -> Genome:
        """The engine's n offspring, parents (1, n, L) -> children (1, n, L) in the box."""
        n = parents.shape[1]
        if n != self.params.weights.shape[0]:
            raise ValueError(
                f"cma was set up for {self.params.weights.shape[0]} offspring, asked for {n}"
            )
        best = context.population[int(np.argmin(context.ranks))]
        if self.strategy is None:
            self.strategy = self._start(best)
        elif self._collapsed(self.strategy):
            self.strategy = self._start(best)
            self.restarts += 1
        self.sampled = self.strategy.sample(rng, n)
        out: Genome = np.clip(self.sampled, 0.0, 1.0)[None, :, :]
        return out

    def _collapsed(self, s: Strategy) -> bool:
        spread = s.sigma * float(s.d.max())
        condition = float((s.d.max() / s.d.min()) ** 2)
        return spread < self.settings.tol_x or condition > self.settings.max_condition

    def tell(self, rng: np.random.Generator, outcome: Outcome) -> None:
        """Rank the evaluated offspring (Deb's rules by default) and update the strategy."""
        s = self.strategy
        if s is None:
            return
        children = np.asarray(outcome.children, dtype=np.float64)
        y = (children - s.mean) / s.sigma
        repaired = np.any(children != self.sampled[: children.shape[0]], axis=1)
        if repaired.any():
            lengths = np.linalg.norm(s.inv_sqrt(y[repaired]), axis=1)
            y[repaired] = shorten(y[repaired], lengths, self.L)
        order = ranking.order(
            outcome.child_objective,
            outcome.child_violation,
            outcome.constraint_handling,
            outcome.penalty_weight,
        )
        s.update(y[order])


OPERATORS = (
    CrossoverOperator(
        name="cma",
        settings_model=CMASettings,
        encodings=REAL_ENCODING,
        factory=CMA,
        n_parents=1,
        n_children=1,
        description="CMA-ES (Hansen 2016) sampling the offspring, ranked by Deb's rules",
    ),
)

__all__ = ["CMA", "OPERATORS", "CMASettings", "Parameters", "Strategy", "shorten"]
