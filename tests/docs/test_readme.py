"""The README is a short user's page, and the demo's status and objective it quotes are real.

The quoted blocks are rendered by docs/render.py (``make docs``); these tests re-run the demo's
solve as that script does and compare the rows a reader looks at, status and objective
(timings are never quoted), so a README left behind by a change of the solver fails here.
"""

from __future__ import annotations

import importlib.util
import json
import sys
from pathlib import Path
from types import ModuleType
from typing import Any

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[2]
README = ROOT / "README.md"
RENDER = ROOT / "docs" / "render.py"
DEMO = "jerkplan solve configs/planar2dof.yaml -o out/planar2dof.csv"
CHECKED = ("status", "objective")
MAX_LINES = 260
PROBLEM = ROOT / "configs" / "planar2dof.yaml"


def _load_render() -> ModuleType:
    """docs/render.py as a module (docs/ is not a package)."""
    spec = importlib.util.spec_from_file_location("jerkplan_docs_render", RENDER)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses look their module up while being built
    spec.loader.exec_module(module)
    return module


render = _load_render()


def table_rows(body: str) -> dict[str, str]:
    """The two-column rows of a rich table in ``body``: first cell -> second cell."""
    rows: dict[str, str] = {}
    for line in body.splitlines():
        if line.startswith("│"):
            cells = [cell.strip() for cell in line.split("│")[1:-1]]
            if len(cells) >= 2 and cells[0]:
                rows.setdefault(cells[0], cells[1])
    return rows


def mismatches(quoted: str, printed: str) -> list[str]:
    """Each checked row whose quoted value differs from the printed one (or is missing)."""
    want, got = table_rows(quoted), table_rows(printed)
    return [
        f"{key}: README quotes {want.get(key)!r}, the tool prints {got.get(key)!r}"
        for key in CHECKED
        if key not in want or want.get(key) != got.get(key)
    ]


def demo_block() -> Any:
    """The README's marked block of the demo's solve."""
    blocks = [b for b in render.find_blocks(README.read_text()) if b.spec.command == DEMO]
    assert len(blocks) == 1, f"README.md needs one '<!-- docs:run {DEMO} ... -->' block"
    return blocks[0]


def test_readme_is_short_and_starts_with_the_two_commands() -> None:
    lines = README.read_text().splitlines()
    assert len(lines) <= MAX_LINES, f"README.md has {len(lines)} lines; at most {MAX_LINES}"
    assert lines[0].startswith("# ")
    fence = next(i for i, line in enumerate(lines) if line.startswith("```"))
    assert fence <= 4, "the two commands come right after the title and at most a sentence"
    assert lines[fence] == "```sh"
    assert lines[fence + 1].startswith("make demo ")
    assert lines[fence + 2].startswith("make test ")
    assert lines[fence + 3] == "```"


def test_every_quoted_block_is_marked_and_shows_its_command() -> None:
    blocks = render.find_blocks(README.read_text())
    assert len(blocks) >= 2
    for block in blocks:
        assert block.body.startswith(f"$ {block.spec.command}\n"), block.spec.command
        assert str(ROOT) not in block.body


def test_the_problem_file_shown_is_configs_planar2dof() -> None:
    text = README.read_text()
    shown = text.split("```yaml\n", 1)[1].split("```\n", 1)[0]
    assert yaml.safe_load(shown) == yaml.safe_load(PROBLEM.read_text())


def test_the_comparison_catches_a_wrong_objective() -> None:
    quoted = demo_block().body
    assert table_rows(quoted).keys() >= set(CHECKED)
    objective = table_rows(quoted)["objective"]
    wrong = quoted.replace(objective, objective.replace("2.5", "2.6", 1), 1)
    assert wrong != quoted
    assert mismatches(wrong, quoted) == [
        f"objective: README quotes {table_rows(wrong)['objective']!r}, "
        f"the tool prints {objective!r}"
    ]
    assert mismatches(quoted.replace("feasible", "infeasible", 1), quoted)


@pytest.mark.slow
def test_the_demo_status_and_objective_are_what_solve_prints(tmp_path: Path) -> None:
    block = demo_block()
    printed = render.run(block.spec, tmp_path)
    assert mismatches(block.body, printed) == []
    result = json.loads((tmp_path / "planar2dof.json").read_text())
    quoted = table_rows(block.body)
    assert quoted["status"] == result["status"]
    value, _unit, kind = quoted["objective"].split()
    assert float(value) == pytest.approx(result["objective"]["value"], rel=1e-5)
    assert kind == f"({result['objective']['kind']})"
