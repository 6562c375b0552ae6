"""Layering: planning is below output. No module outside ``jerkplan.output`` and
``jerkplan.cli`` imports ``jerkplan.output`` (it may import them all)."""

from __future__ import annotations

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "jerkplan"
ABOVE_OUTPUT = {"output", "cli"}


def _imports(path: Path) -> set[str]:
    names: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(), filename=str(path))):
        if isinstance(node, ast.Import):
            names |= {alias.name for alias in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names.add(node.module)
            names |= {f"{node.module}.{alias.name}" for alias in node.names}
    return names


def test_nothing_below_output_imports_it() -> None:
    offenders = []
    for path in sorted(PACKAGE.rglob("*.py")):
        parts = path.relative_to(PACKAGE).parts
        if parts[0] in ABOVE_OUTPUT or parts[0] in ("__main__.py",):
            continue
        bad = sorted(n for n in _imports(path) if n.startswith("jerkplan.output"))
        if bad:
            offenders.append(f"{path.relative_to(PACKAGE)}: {', '.join(bad)}")
    assert offenders == []


def test_the_pipeline_module_has_moved_to_output() -> None:
    assert not (PACKAGE / "planning" / "pipeline.py").exists()
    assert "write_trajectory" in (PACKAGE / "output" / "writer.py").read_text()
