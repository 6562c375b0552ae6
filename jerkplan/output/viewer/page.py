"""The viewer's HTML page: one self-contained file, the motion's JSON and three.js inside.

The page is ``page.html`` with three slots filled: the title, the import map (three.js and
its OrbitControls as ``data:`` URLs of the vendored files, see ``vendor/README.md``) and the
scene document (:mod:`jerkplan.output.viewer.scene`) in a ``<script type="application/json">``;
``viewer.js`` is the page's module script. A Content-Security-Policy lets the page load
nothing but what it holds, so it works offline, opened from disk, and makes no network
request.
"""

from __future__ import annotations

import base64
import html
import json
from functools import cache
from importlib import resources
from typing import Any

THREE_VERSION = "0.170.0"
"""The vendored three.js release (npm package ``three``)."""

_HERE = resources.files("jerkplan.output.viewer")


def _text(*parts: str) -> str:
    return _HERE.joinpath(*parts).read_text(encoding="utf-8")


def _module_url(*parts: str) -> str:
    """A vendored ES module as a ``data:`` URL (base64)."""
    body = base64.b64encode(_HERE.joinpath(*parts).read_bytes()).decode("ascii")
    return f"data:text/javascript;base64,{body}"


@cache
def import_map() -> str:
    """The page's import map: ``three`` and its OrbitControls, inlined."""
    return json.dumps(
        {
            "imports": {
                "three": _module_url("vendor", "three.module.min.js"),
                "three/addons/controls/OrbitControls.js": _module_url("vendor", "OrbitControls.js"),
            }
        }
    )


def script_json(document: Any) -> str:
    """``document`` as JSON that is safe inside a ``<script>`` element: every ``<``, ``>``
    and ``&`` escaped as ``\\u003c`` etc. (a robot named ``</script>`` cannot end it), no
    NaN or infinity (not JSON)."""
    text = json.dumps(document, separators=(",", ":"), allow_nan=False, ensure_ascii=False)
    return text.replace("<", "\\u003c").replace(">", "\\u003e").replace("&", "\\u0026")


def render_page(scene: dict[str, Any]) -> str:
    """The HTML page that plays ``scene`` (the document of
    :func:`~jerkplan.output.viewer.scene.scene_of`)."""
    values = {
        "{{TITLE}}": html.escape(f"jerkplan: {scene['robot']} motion"),
        "{{IMPORT_MAP}}": import_map(),
        "{{SCENE}}": script_json(scene),
        "{{VIEWER_JS}}": _text("viewer.js"),
    }
    template = _text("page.html")
    pieces = template.split("{{")
    out = [pieces[0]]
    for piece in pieces[1:]:  # one pass: a slot's value is never searched for slots
        name, _, rest = piece.partition("}}")
        out.append(values["{{" + name + "}}"] + rest)
    return "".join(out)
