"""The example plug-in package (plugins/jerkplan-example-operators), installed by ``make``.

Its operators come in through the real ``jerkplan.operators`` entry points: the examples, a
stateless crossover (``arithmetic``) and a stateful mutation (``one-fifth``), used through
``run_ga`` and through the ``jerkplan solve`` command, and the textbook operators that were
built in up to jerkplan 0.2 (their contracts: tests/ga/test_plugin_operators.py). Without the
plug-in, a problem file naming one of those is refused with where it went.
"""

from __future__ import annotations

import importlib.metadata
import json
from pathlib import Path

import numpy as np
import pytest
from numpy.typing import NDArray

from jerkplan.ga import Evaluation, GASettings, registry, run_ga
from tests.support.hostile_helpers import invoke
from tests.support.problem_files import paper_task
from tests.support.solve_runs import run_solve

PLUGIN_GA = (
    "  population: 10\n"
    "  generations: 5\n"
    "  crossover: arithmetic\n"
    "  mutation: {name: one-fifth, sigma: 0.05}\n"
    "  replacement: plus\n"
)


def sphere(X: NDArray[np.float64]) -> Evaluation:
    return Evaluation(np.sum((X - 0.3) ** 2, axis=1), np.maximum(0.5 - X[:, :1], 0.0))


def plugin_settings() -> GASettings:
    return GASettings.model_validate(
        {
            "population": 10,
            "generations": 5,
            "crossover": "arithmetic",
            "mutation": {"name": "one-fifth", "sigma": 0.05},
            "replacement": "plus",
        }
    )


def test_plugin_is_installed_with_its_entry_points() -> None:
    eps = {
        ep.name: ep
        for ep in importlib.metadata.entry_points(group=registry.ENTRY_POINT_GROUP)
        if ep.value.startswith("jerkplan_example_operators")
    }
    moved = {name for (_, name), where in registry.RETIRED.items() if "plug-in" in where}
    assert moved == {"ranking", "one-point", "two-point", "blend", "gaussian"}
    assert set(eps) == {"arithmetic", "one-fifth", *moved}, (
        "install plugins/jerkplan-example-operators (make install does)"
    )
    for kind, name in registry.RETIRED:
        if name in moved:  # each moved name is the plug-in's operator of its old kind
            assert registry.get(kind, name) is eps[name].load()
    assert registry.get("crossover", "arithmetic") is eps["arithmetic"].load()
    assert registry.get("mutation", "one-fifth") is eps["one-fifth"].load()
    assert not registry.crossover_op("arithmetic").stateful
    assert registry.mutation_op("one-fifth").stateful


def test_plugin_operators_through_run_ga() -> None:
    s = plugin_settings()
    a = run_ga(sphere, -np.ones(4), 2.0 * np.ones(4), s, seed=3)
    b = run_ga(sphere, -np.ones(4), 2.0 * np.ones(4), s, seed=3)
    assert a.generations_run == 5 and a.evaluations == s.budget
    np.testing.assert_array_equal(a.best_x, b.best_x)
    np.testing.assert_array_equal(a.history.mean_objective, b.history.mean_objective)
    assert s.resolved()["mutation"] == {
        "name": "one-fifth",
        "sigma": 0.05,
        "factor": 0.85,
        "probability": None,
        "sigma_min": 1e-9,
        "sigma_max": 0.5,
    }


@pytest.mark.slow
def test_cli_solve_with_plugin_operators(tmp_path: Path) -> None:
    problem = tmp_path / "plugin.yaml"
    problem.write_text(
        paper_task(
            '  q: {lower: "-2*pi", upper: "2*pi"}\n  v: 1.2\n  a: 1.0\n  tau: 1000.0\n',
            ga=PLUGIN_GA,
        )
    )
    out = tmp_path / "out" / "result.csv"
    # the LP optimum is certified: the GA runs only when asked
    process = run_solve(problem, out, "--force-search")
    assert process.returncode == 0, process.stderr
    ga = json.loads(out.with_suffix(".json").read_text())["ga"]
    assert ga["settings"]["crossover"] == {"name": "arithmetic", "probability": 0.9}
    assert ga["settings"]["mutation"]["name"] == "one-fifth"
    assert ga["settings"]["mutation"]["sigma"] == 0.05
    assert ga["settings"]["replacement"] == "plus"
    assert ga["generations_run"] == 5


@pytest.mark.parametrize("how", ["file", "--set"])
def test_without_the_plugin_a_moved_operator_exits_2_naming_the_package(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, how: str
) -> None:
    ga = "  population: 10\n  generations: 3\n"
    ga += "  mutation: {name: gaussian, sigma: 0.2}\n" if how == "file" else ""
    problem = tmp_path / "moved.yaml"
    problem.write_text(paper_task("  v: 1.2\n", ga=ga))
    extra = [] if how == "file" else ["--set", "ga.mutation=gaussian"]
    monkeypatch.setattr(importlib.metadata, "entry_points", lambda *, group: [])
    registry._reset_plugins()
    try:
        outcome = invoke(["validate", problem, *extra])
    finally:
        registry._reset_plugins()
    assert outcome.code == 2, outcome.stdout
    (line,) = outcome.stderr.strip().splitlines()
    assert "ga.mutation" in line and "mutation operator 'gaussian' is no longer built in" in line
    assert "plug-in package jerkplan-example-operators" in line
    assert "pip install plugins/jerkplan-example-operators" in line
    assert "Traceback" not in outcome.stderr and "found a mapping" not in line
