"""SHADE (Tanabe and Fukunaga 2013): sampling, donors, and the memory and archive updates."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from numpy.typing import NDArray

from jerkplan.ga import Evaluation, GASettings, registry, run_ga
from jerkplan.ga.operators.base import Context, Outcome, RunInfo
from jerkplan.ga.operators.shade import (
    SHADE,
    SHADESettings,
    donors,
    draw_cr,
    draw_f,
    improvement,
)

POP = np.array([[0.1, 0.1], [0.2, 0.2], [0.3, 0.3], [0.4, 0.4]])
KIDS = np.array([[0.15, 0.1], [0.25, 0.2], [0.35, 0.3], [0.45, 0.4]])


def real_run(length: int = 2, population: int = 4) -> RunInfo:
    """A real-coded run of ``population`` members, as many offspring, ``length`` genes."""
    return RunInfo(
        seed=0,
        population=population,
        offspring=population,
        generations=10,
        encoding="real",
        length=length,
        dims=length,
    )


def shade(memory: int = 2) -> SHADE:
    return SHADE(real_run(), SHADESettings(memory=memory))


def outcome(
    obj: list[float],
    cv: list[float],
    child_obj: list[float],
    child_cv: list[float],
    survivors: list[int],
    kids: NDArray[np.float64] = KIDS,
) -> Outcome:
    return Outcome(
        generation=2,
        population=POP,
        objective=np.array(obj),
        violation=np.array(cv),
        parents=np.arange(4, dtype=np.intp)[None, :],
        lineage=np.arange(4, dtype=np.intp),
        children=kids,
        child_objective=np.array(child_obj),
        child_violation=np.array(child_cv),
        survivors=np.array(survivors, dtype=np.intp),
    )


def test_memory_update_by_hand_feasible_trials() -> None:
    s = shade()
    s.f, s.cr = np.array([0.5, 0.8, 0.3, 0.9]), np.array([0.1, 0.9, 0.5, 0.7])
    # trials 0 and 1 improve by 3 and 1; trial 2 is worse; trial 3 ties (replaces its
    # target under parent survival, but is no success)
    s.tell(
        np.random.default_rng(0), outcome([10] * 4, [0] * 4, [7, 9, 12, 10], [0] * 4, [4, 5, 2, 7])
    )
    # w = (3/4, 1/4): M_CR = 0.75 * 0.1 + 0.25 * 0.9; M_F = sum w F^2 / sum w F
    assert s.m_cr[0] == pytest.approx(0.3, abs=1e-15)
    assert s.m_f[0] == pytest.approx((0.75 * 0.25 + 0.25 * 0.64) / (0.75 * 0.5 + 0.25 * 0.8))
    assert s.m_f[0] == pytest.approx(0.6043478260869565)
    assert s.m_cr[1] == 0.5 and s.m_f[1] == 0.5 and s.k == 1
    np.testing.assert_array_equal(s.archive, POP[[0, 1]])  # the targets replaced by successes


def test_memory_update_by_hand_with_a_win_on_violation_and_slot_cycling() -> None:
    s = shade()
    s.k = 1
    s.f, s.cr = np.array([0.6, 0.2, 0.9, 0.9]), np.array([1.0, 0.0, 0.5, 0.5])
    # trial 0 wins on violation (0.5 -> 0.2) despite a worse objective: |delta f| = 0.3;
    # trial 1 feasible, objective 1 -> 0.5: 0.5; trial 2 worse; trial 3 equal: no success
    out = outcome([1] * 4, [0.5, 0, 0, 0.2], [5, 0.5, 2, 1], [0.2, 0, 0, 0.2], [4, 5, 2, 7])
    np.testing.assert_allclose(improvement(out)[:2], [0.3, 0.5])
    s.tell(np.random.default_rng(0), out)
    w = np.array([0.3, 0.5]) / 0.8
    assert s.m_cr[1] == pytest.approx(w[0] * 1.0 + w[1] * 0.0)
    assert s.m_f[1] == pytest.approx((w[0] * 0.36 + w[1] * 0.04) / (w[0] * 0.6 + w[1] * 0.2))
    assert s.m_f[1] == pytest.approx(0.16 / 0.35)
    assert s.k == 0  # H = 2: the slot index wraps
    assert s.m_f[0] == 0.5 and s.m_cr[0] == 0.5


def test_no_success_leaves_memory_and_slot_alone() -> None:
    s = shade()
    s.f, s.cr = np.full(4, 0.7), np.full(4, 0.7)
    s.tell(np.random.default_rng(0), outcome([1] * 4, [0] * 4, [2] * 4, [0] * 4, [0, 1, 2, 3]))
    assert s.k == 0 and np.all(s.m_f == 0.5) and np.all(s.m_cr == 0.5)
    assert s.archive.shape == (0, 2)


def test_penalty_improvement_is_the_penalised_decrease() -> None:
    base = outcome([1] * 4, [0.1] * 4, [0.5] * 4, [0] * 4, [4, 5, 6, 7])
    out = dataclasses.replace(base, constraint_handling="penalty", penalty_weight=10.0)
    np.testing.assert_allclose(improvement(out), 1.5)  # (1 + 10 * 0.1) - 0.5


def test_archive_is_cut_back_to_the_population_at_random() -> None:
    s = shade()
    s.f, s.cr = np.full(4, 0.5), np.full(4, 0.5)
    rng = np.random.default_rng(1)
    s.tell(rng, outcome([10] * 4, [0] * 4, [1, 2, 3, 4], [0] * 4, [4, 5, 6, 7]))
    assert s.archive.shape == (4, 2)
    s.tell(rng, outcome([10] * 4, [0] * 4, [1, 2, 30, 40], [0] * 4, [4, 5, 2, 3]))
    assert s.archive.shape == (4, 2)  # 6 replaced targets, capacity 1.0 * P = 4
    assert all(any(np.array_equal(row, p) for p in POP) for row in s.archive)


def test_f_is_positive_truncated_cauchy_and_cr_a_clipped_normal() -> None:
    rng = np.random.default_rng(2)
    n = 40000
    f = draw_f(rng, np.full(n, 0.5))
    assert np.all((f > 0.0) & (f <= 1.0))
    # P(F = 1) = P(C > 5 | C > -5) for a standard Cauchy C (location 0.5, scale 0.1)
    p1 = (0.5 - np.arctan(5.0) / np.pi) / (0.5 + np.arctan(5.0) / np.pi)
    k = int(np.sum(f == 1.0))
    assert abs(k - n * p1) <= 5 * np.sqrt(n * p1 * (1 - p1))
    # its median: the conditional CDF of C > -5 at one half
    q = (1.0 + 0.5 - np.arctan(5.0) / np.pi) / 2.0
    assert np.median(f) == pytest.approx(0.5 + 0.1 * np.tan(np.pi * (q - 0.5)), abs=0.004)
    cr = draw_cr(rng, np.full(n, 0.5))
    assert np.all((cr >= 0.0) & (cr <= 1.0))
    assert np.mean(cr) == pytest.approx(0.5, abs=0.003) and np.std(cr) == pytest.approx(
        0.1, rel=0.03
    )
    assert np.all(draw_cr(rng, np.full(100, 0.98)) <= 1.0)


def test_donors_are_distinct_from_each_other_and_the_target() -> None:
    rng = np.random.default_rng(3)
    n, P, union = 60000, 7, 10
    t = rng.integers(0, P, size=n).astype(np.intp)
    r1, r2 = donors(rng, t, P, union)
    assert np.all((r1 >= 0) & (r1 < P) & (r2 >= 0) & (r2 < union))
    assert np.all((r1 != t) & (r2 != t) & (r2 != r1))
    # uniform over what is allowed: for target 0, r1 on 1..6 and r2 on the other 8 values
    counts = np.bincount(r1[t == 0], minlength=P)[1:]
    m = (t == 0).sum()
    assert np.all(np.abs(counts - m / 6) <= 5 * np.sqrt(m / 6))
    c2 = np.bincount(r2[(t == 0) & (r1 == 1)], minlength=union)
    assert c2[0] == c2[1] == 0 and np.ptp(c2[2:]) <= 5 * np.sqrt(c2[2:].mean())


def test_trials_stay_in_the_box_and_remember_f_and_cr() -> None:
    s = shade(memory=4)
    rng = np.random.default_rng(4)
    pop = rng.random((4, 2))
    ctx = Context(pop, np.arange(4, dtype=np.intp), 0.0, "real", parents=np.arange(4)[None, :])
    trial = s(rng, pop[None], ctx)
    assert trial.shape == (1, 4, 2) and np.all((trial >= 0) & (trial <= 1))
    assert s.f.shape == s.cr.shape == (4,)
    assert np.all(np.sum(trial[0] != pop, axis=1) >= 1)  # j_rand forces one mutant gene
    with pytest.raises(ValueError, match="shade needs the targets"):
        s(rng, pop[None], Context(pop, np.arange(4, dtype=np.intp), 0.0, "real"))


def sphere(X: NDArray[np.float64]) -> Evaluation:
    return Evaluation(np.sum((X - 0.3) ** 2, axis=1), np.maximum(0.5 - X[:, :1], 0.0))


def test_shade_solves_the_constrained_sphere_and_repeats_exactly() -> None:
    s = GASettings.model_validate(
        {
            "population": 30,
            "generations": 200,
            "selection": "permutation",
            "crossover": "shade",
            "replacement": "parent",
        }
    )
    assert registry.crossover_op("shade").stateful
    a = run_ga(sphere, -np.ones(5), 2.0 * np.ones(5), s, seed=1)
    b = run_ga(sphere, -np.ones(5), 2.0 * np.ones(5), s, seed=1)
    assert a.feasible and a.best_objective == pytest.approx(0.04, abs=1e-6)
    np.testing.assert_array_equal(a.history.mean_objective, b.history.mean_objective)
    assert s.resolved()["crossover"] == {
        "name": "shade",
        "memory": None,
        "initial_f": 0.5,
        "initial_cr": 0.5,
        "p_max": 0.2,
        "archive": 1.0,
    }
