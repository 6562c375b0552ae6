"""Comparison of individuals: Deb's feasibility rules or a static penalty.

Deb's rules: a feasible individual (total violation 0) beats an infeasible one; of two
infeasible ones the smaller total normalised violation wins; of two feasible ones the smaller
objective wins. Penalty: the smaller ``objective + weight * total violation`` wins.
NaN objectives and violations count as +inf (worst).
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from numpy.typing import NDArray

ConstraintHandling = Literal["deb", "penalty"]


def clean(
    objective: NDArray[np.float64], violation: NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """(objective (P,), violation (P, K), total violation (P,)) with NaN -> inf, violation >= 0."""
    obj = np.where(np.isnan(objective), np.inf, objective).astype(np.float64)
    viol = np.where(np.isnan(violation), np.inf, np.maximum(violation, 0.0)).astype(np.float64)
    return obj, viol, viol.sum(axis=1)


def order(
    objective: NDArray[np.float64],
    total_violation: NDArray[np.float64],
    handling: ConstraintHandling = "deb",
    weight: float = 1000.0,
) -> NDArray[np.intp]:
    """Indices best first, shape (P,); ties keep index order (stable, deterministic)."""
    if handling == "penalty":
        with np.errstate(invalid="ignore", over="ignore"):
            score = objective + weight * total_violation
        return np.argsort(np.where(np.isnan(score), np.inf, score), kind="stable").astype(np.intp)
    # lexsort sorts by the last key first: violation, then objective.
    return np.lexsort((objective, total_violation)).astype(np.intp)


def ranks(
    objective: NDArray[np.float64],
    total_violation: NDArray[np.float64],
    handling: ConstraintHandling = "deb",
    weight: float = 1000.0,
) -> NDArray[np.intp]:
    """Rank of each individual, shape (P,): 0 = best, a permutation of 0..P-1."""
    idx = order(objective, total_violation, handling, weight)
    r = np.empty_like(idx)
    r[idx] = np.arange(idx.shape[0], dtype=np.intp)
    return r


def is_better(
    obj_a: float,
    cv_a: float,
    obj_b: float,
    cv_b: float,
    handling: ConstraintHandling,
    weight: float,
) -> bool:
    """Whether individual a is strictly better than b."""
    if handling == "penalty":
        return bool(obj_a + weight * cv_a < obj_b + weight * cv_b)
    if cv_a != cv_b:
        return bool(cv_a < cv_b)
    return bool(obj_a < obj_b)


def better(
    obj_a: NDArray[np.float64],
    cv_a: NDArray[np.float64],
    obj_b: NDArray[np.float64],
    cv_b: NDArray[np.float64],
    handling: ConstraintHandling = "deb",
    weight: float = 1000.0,
) -> NDArray[np.bool_]:
    """Element-wise :func:`is_better`: a strictly better than b, all arrays of one shape."""
    if handling == "penalty":
        with np.errstate(invalid="ignore", over="ignore"):
            out: NDArray[np.bool_] = obj_a + weight * cv_a < obj_b + weight * cv_b
        return out
    res: NDArray[np.bool_] = (cv_a < cv_b) | ((cv_a == cv_b) & (obj_a < obj_b))
    return res


def not_worse(
    obj_a: NDArray[np.float64],
    cv_a: NDArray[np.float64],
    obj_b: NDArray[np.float64],
    cv_b: NDArray[np.float64],
    handling: ConstraintHandling = "deb",
    weight: float = 1000.0,
) -> NDArray[np.bool_]:
    """Element-wise: a is at least as good as b (ties count), all arrays of one shape."""
    if handling == "penalty":
        with np.errstate(invalid="ignore", over="ignore"):
            out: NDArray[np.bool_] = obj_a + weight * cv_a <= obj_b + weight * cv_b
        return out
    res: NDArray[np.bool_] = (cv_a < cv_b) | ((cv_a == cv_b) & (obj_a <= obj_b))
    return res
