"""Every `jerkplan solve` option on a one-objective and a two-objective problem, in the CLI and
in a sweep's `solve:` block: each takes effect (seen in result.json or the files) or is
refused with exit 2.

Each case runs the command once with small GA settings and reads what it wrote; the check is
what the option promises (docs/batch.md, "Options"), not what the run happened to print.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
from typer.testing import CliRunner

from jerkplan.cli.app import app
from tests.support.problem_files import ROOT

PROBLEMS = {
    "one-objective": ROOT / "configs" / "planar2dof.yaml",
    "front": ROOT / "configs" / "planar2dof-tradeoff.yaml",
}
SMALL = ["--population", "12", "--generations", "5"]
Check = Callable[[dict[str, Any], Path, Any], None]


def _polish(result: dict[str, Any]) -> bool:
    """Whether the solve polished: the one-objective polish block, a front's jerk end."""
    if "front" in result:
        return bool(result["front"]["polished_jerk_end"])
    return result.get("polish") is not None and result["source"] == "polish"


def _seeds(result: dict[str, Any]) -> list[str]:
    return list(result["front"]["seeded"]) if "front" in result else []


def _seed(result: dict[str, Any], folder: Path, out: Any) -> None:
    assert result["ga"]["seed"] == 5


def _budget(result: dict[str, Any], folder: Path, out: Any) -> None:
    assert result["ga"]["population"] == 12 and result["ga"]["generations"] == 5
    assert result["ga"]["generations_run"] <= 5


def _no_polish(result: dict[str, Any], folder: Path, out: Any) -> None:
    assert not _polish(result)


def _force_search(result: dict[str, Any], folder: Path, out: Any) -> None:
    # the LP optimum is neither returned (one objective) nor a seed (front)
    assert result["certified"] is False and result["source"] != "lp"
    assert not any("LP optimum" in s for s in _seeds(result))


def _max_evaluations(result: dict[str, Any], folder: Path, out: Any) -> None:
    assert result["evaluations"] <= 300
    stops = ("max-evaluations", "generations", "stall", "hypervolume-stall", "proven-gap")
    assert result["ga"]["stop_reason"] in stops


def _no_prove(result: dict[str, Any], folder: Path, out: Any) -> None:
    assert "proof" not in result and "proof_skipped" not in result
    assert result["ga"]["stop_reason"] != "proven-gap"


def _time_limit(result: dict[str, Any], folder: Path, out: Any) -> None:
    assert result["ga"]["stop_reason"] == "time-limit" or result["ga"]["generations_run"] == 0


def _knots(result: dict[str, Any], folder: Path, out: Any) -> None:
    if "front" in result:
        assert "knots" in _seeds(result)
    else:  # the paper's knots break limits: the solve starts by restoring them
        assert result["restoration"] is not None


def _set(result: dict[str, Any], folder: Path, out: Any) -> None:
    assert result["overrides"] == {"limits.base_force": 4.5}
    assert result["config"]["limits"]["base_force"] == 4.5


def _plots(result: dict[str, Any], folder: Path, out: Any) -> None:
    assert len(list(folder.glob("*.png"))) >= 3


def _json(result: dict[str, Any], folder: Path, out: Any) -> None:
    printed = json.loads(out.stdout)
    assert printed["status"] == result["status"]
    assert printed["objective"] == result["objective"]


def _quiet(result: dict[str, Any], folder: Path, out: Any) -> None:
    # no tables, no progress: only the line naming the files written (wrapped when long)
    assert "│" not in out.stdout and out.stdout.lstrip().startswith("wrote ")
    assert "generation " not in out.stderr


OPTIONS: dict[str, tuple[list[str], Check]] = {
    "--seed": (["--seed", "5"], _seed),
    "--generations/--population": ([], _budget),
    "--no-polish": (["--no-polish"], _no_polish),
    "--force-search": (["--force-search"], _force_search),
    "--no-prove": (["--no-prove"], _no_prove),
    "--max-evaluations": (["--max-evaluations", "300", "--generations", "600"], _max_evaluations),
    "--time-limit": (["--time-limit", "0.001", "--generations", "600"], _time_limit),
    "--knots": (["--knots", str(ROOT / "configs" / "paper-knots.yaml")], _knots),
    "--set": (["--set", "limits.base_force=4.5"], _set),
    "--plots": (["--plots"], _plots),
    "--json": (["--json"], _json),
    "--quiet": (["--quiet"], _quiet),
}


@pytest.mark.slow
@pytest.mark.parametrize("kind", sorted(PROBLEMS))
@pytest.mark.parametrize("option", sorted(OPTIONS))
def test_every_solve_option_takes_effect(kind: str, option: str, tmp_path: Path) -> None:
    args, check = OPTIONS[option]
    out = CliRunner().invoke(
        app, ["solve", str(PROBLEMS[kind]), "-o", str(tmp_path / "r.csv"), *SMALL, *args]
    )
    assert out.exit_code in (0, 3), out.output  # 3: no feasible trajectory in this budget
    check(json.loads((tmp_path / "r.json").read_text()), tmp_path, out)


REFUSED = {
    "--max-memory": (["--max-memory", "1KB"], "memory"),
    "--time-limit": (["--time-limit", "-1"], "--time-limit"),
    "--max-evaluations": (["--max-evaluations", "0"], "--max-evaluations"),
    "--frames without --animate": (["--frames", "5"], "--frames"),
    "ga.target on a front": (["--set", "ga.target=1.0"], "target"),
}


@pytest.mark.parametrize("kind", sorted(PROBLEMS))
@pytest.mark.parametrize("case", sorted(REFUSED))
def test_an_option_that_cannot_take_effect_is_refused(kind: str, case: str, tmp_path: Path) -> None:
    args, named = REFUSED[case]
    out = CliRunner().invoke(
        app, ["solve", str(PROBLEMS[kind]), "-o", str(tmp_path / "r.csv"), *SMALL, *args]
    )
    if case == "ga.target on a front" and kind == "one-objective":
        assert out.exit_code in (0, 3), out.output  # a target is one objective's rule
        return
    assert out.exit_code == 2, out.output
    assert named in out.stderr and "Traceback" not in out.output
    assert not (tmp_path / "r.csv").exists()


SWEEP_OPTIONS: dict[str, tuple[dict[str, Any], Check]] = {
    "polish": ({"polish": False}, _no_polish),
    "force_search": ({"force_search": True}, _force_search),
    "prove": ({"prove": False}, _no_prove),
    "max_evaluations": ({"max_evaluations": 300}, _max_evaluations),
    "time_limit": ({"time_limit": 0.001}, _time_limit),
    "knots": ({"knots": str(ROOT / "configs" / "paper-knots.yaml")}, _knots),
}


@pytest.mark.slow
@pytest.mark.parametrize("kind", sorted(PROBLEMS))
def test_a_sweeps_solve_block_takes_every_option(kind: str, tmp_path: Path) -> None:
    import yaml

    for name, (options, check) in SWEEP_OPTIONS.items():
        spec = {
            "problem": str(PROBLEMS[kind]),
            "set": {"ga.population": 12, "ga.generations": 5 if name != "max_evaluations" else 600},
            "grid": {"ga.seed": [1]},
            "solve": options,
        }
        sweep = tmp_path / f"{name}.yaml"
        sweep.write_text(yaml.safe_dump(spec))
        folder = tmp_path / name
        out = CliRunner().invoke(app, ["sweep", str(sweep), "-o", str(folder), "--quiet"])
        assert out.exit_code in (0, 3), (name, out.output)
        (result,) = folder.glob("*/result.json")
        check(json.loads(result.read_text()), result.parent, out)


API_OPTIONS: dict[str, tuple[dict[str, Any], Check]] = {
    "seed": ({"seed": 5}, _seed),
    "generations/population": ({}, _budget),
    "polish": ({"polish": False}, _no_polish),
    "force_search": ({"force_search": True}, _force_search),
    "prove": ({"prove": False}, _no_prove),
    "max_evaluations": ({"max_evaluations": 300, "generations": 600}, _max_evaluations),
    "time_limit": ({"time_limit": 0.001, "generations": 600}, _time_limit),
    "knots": ({"knots": ROOT / "configs" / "paper-knots.yaml"}, _knots),
}


@pytest.mark.slow
@pytest.mark.parametrize("kind", sorted(PROBLEMS))
@pytest.mark.parametrize("option", sorted(API_OPTIONS))
def test_every_keyword_of_the_api_solve_takes_effect(
    kind: str, option: str, tmp_path: Path
) -> None:
    from jerkplan.api import load_problem, solve

    keywords, check = API_OPTIONS[option]
    given = {"population": 12, "generations": 5, **keywords}
    solution = solve(load_problem(PROBLEMS[kind]), **given)
    written = solution.write(tmp_path / "r.csv")
    assert (written.front_csv is not None) == (kind == "front")
    check(json.loads(written.json_path.read_text()), tmp_path, None)
