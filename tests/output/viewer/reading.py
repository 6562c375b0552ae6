"""Reading a viewer page back: its scene document and the tags that could fetch anything."""

from __future__ import annotations

import json
from html.parser import HTMLParser
from pathlib import Path
from typing import Any


class _Page(HTMLParser):
    """Collects the text of ``<script id="scene">`` and every tag's attributes."""

    def __init__(self) -> None:
        super().__init__(convert_charrefs=False)
        self.scene_text: list[str] = []
        self.tags: list[tuple[str, dict[str, str | None]]] = []
        self._in_scene = False

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        self.tags.append((tag, dict(attrs)))
        self._in_scene = tag == "script" and dict(attrs).get("id") == "scene"

    def handle_endtag(self, tag: str) -> None:
        self._in_scene = False

    def handle_data(self, data: str) -> None:
        if self._in_scene:
            self.scene_text.append(data)


def parse_page(text: str) -> _Page:
    page = _Page()
    page.feed(text)
    page.close()
    return page


def scene_in(path: Path) -> dict[str, Any]:
    """The scene document a page holds, parsed as the browser's ``JSON.parse`` would."""
    page = parse_page(path.read_text(encoding="utf-8"))
    document: dict[str, Any] = json.loads("".join(page.scene_text))
    return document
