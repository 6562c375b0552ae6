"""Reading a viewer page back: its scene document, its tags, the text of its elements."""

from __future__ import annotations

import json
from html.parser import HTMLParser
from pathlib import Path
from typing import Any


class Page(HTMLParser):
    """Every tag's attributes (``tags``) and the text of each element with an ``id``
    (``texts``; these elements hold no elements, as the page's script, pre and output)."""

    def __init__(self) -> None:
        super().__init__(convert_charrefs=True)
        self.tags: list[tuple[str, dict[str, str | None]]] = []
        self.texts: dict[str, str] = {}
        self._open: str | None = None

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        self.tags.append((tag, dict(attrs)))
        self._open = dict(attrs).get("id")
        if self._open is not None:
            self.texts.setdefault(self._open, "")

    def handle_endtag(self, tag: str) -> None:
        self._open = None

    def handle_data(self, data: str) -> None:
        if self._open is not None:
            self.texts[self._open] += data

    def attributes(self, tag: str, id: str) -> dict[str, str | None]:
        """The attributes of the one ``<tag id=id>``."""
        found = [a for t, a in self.tags if t == tag and a.get("id") == id]
        assert len(found) == 1, (tag, id, len(found))
        return found[0]


def parse_page(text: str) -> Page:
    page = Page()
    page.feed(text)
    page.close()
    return page


def scene_in(path: Path) -> dict[str, Any]:
    """The scene document a page holds, parsed as the browser's ``JSON.parse`` would."""
    page = parse_page(path.read_text(encoding="utf-8"))
    document: dict[str, Any] = json.loads(page.texts["scene"])
    return document
