"""docs/formats.md documents every CSV column group and every result.json key."""

from __future__ import annotations

from jerkplan.output.columns import COLUMN_GROUPS
from jerkplan.output.result_schema import SCHEMA_VERSION, ResultFile
from tests.support.plot_data import ROOT

FORMATS = ROOT / "docs" / "formats.md"


def test_every_column_group_is_documented_with_its_unit() -> None:
    text = FORMATS.read_text()
    rows = [line for line in text.splitlines() if line.startswith("| `")]
    for group in COLUMN_GROUPS:
        names = ", ".join(f"`{p}`" for p in group.patterns)
        row = next((r for r in rows if r.startswith(f"| {names} |")), None)
        assert row is not None, group.patterns
        assert f"| {group.unit or '-'} |" in row, (group.key, row)


def test_every_result_key_is_documented() -> None:
    text = FORMATS.read_text()
    for name in ResultFile.model_fields:
        assert f"| `{name}" in text, name
    assert f"version of this format, {SCHEMA_VERSION} today" in text
