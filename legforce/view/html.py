"""One self-contained HTML page of a scene: three.js, the viewer and the scene's data inline.

The page loads nothing from anywhere: three.js (MIT licence, bundled once by
``tools/three_bundle``) and ``viewer.js`` are inlined as classic scripts and the scene as a JSON
script element, so it opens offline, from ``file://``, in any browser with WebGL.
"""

from __future__ import annotations

import html
import json
import re
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from legforce.core.io import write_atomic
from legforce.core.reads import read_input_text
from legforce.view.scene import DIGITS

__all__ = ["THREE_VERSION", "page_html", "scene_json", "script_json", "write_scene_html"]

#: three.js release bundled in ``assets/vendor/three.bundle.min.js``
#: (tools/three_bundle/package.json).
THREE_VERSION = "0.187.0"


def _plain(value: Any) -> Any:
    """``value`` with numpy arrays and scalars as lists and floats rounded to :data:`DIGITS`
    significant digits (the page's size, not the solver's precision); NaN or infinity: None."""
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, np.ndarray):
        return _plain(value.tolist())
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        return float(f"{float(value):.{DIGITS}g}") if np.isfinite(value) else None
    return value


def scene_json(scene: dict[str, object]) -> str:
    """The scene as compact JSON (finite numbers only: a NaN or infinity becomes ``null``)."""
    return json.dumps(_plain(scene), separators=(",", ":"), allow_nan=False)


#: Characters written as JSON escapes inside the page's script element: no text of the data
#: can end the element (``</script>``), open an HTML comment (``<!--``, which would hide the
#: rest of the page) or a character reference, or end a line of script (U+2028, U+2029).
_SCRIPT_ESCAPES = {c: f"\\u{ord(c):04x}" for c in "<>&\u2028\u2029"}
_SCRIPT_UNSAFE = re.compile("[<>&\u2028\u2029]")


def script_json(text: str) -> str:
    """JSON text ``text`` made safe inside an HTML ``<script>`` element: ``<``, ``>``, ``&``,
    U+2028 and U+2029 as ``\\u003c``-style escapes (they occur only inside JSON strings, so
    the text still parses to the same value)."""
    return _SCRIPT_UNSAFE.sub(lambda m: _SCRIPT_ESCAPES[m.group()], text)


def _asset(*parts: str) -> str:
    asset = resources.files("legforce.view").joinpath("assets", *parts)
    if isinstance(asset, Path):  # installed as files (not in a zip): noted as read by the run
        return read_input_text(asset, "a page asset of legforce")
    return asset.read_text(encoding="utf-8")


def _inline_script(text: str) -> str:
    """Script text safe inside ``<script>``: no ``</script`` can end it early."""
    return text.replace("</script", "<\\/script").replace("<!--", "<\\!--")


def page_html(scene: dict[str, object]) -> str:
    """The whole page of ``scene``: the title HTML-escaped, the data as :func:`script_json`
    (the page's script writes every text of it with ``textContent``, never as markup)."""
    title = html.escape(str(scene.get("title", "legforce scene")))
    data = script_json(scene_json(scene))
    return f"""<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<meta name="generator" content="legforce view (three.js {THREE_VERSION})">
<title>{title}</title>
<style>{_asset("viewer.css")}</style>
</head>
<body>
<div id="legforce-view"></div>
<div id="panel"></div>
<div id="player"></div>
<script type="application/json" id="legforce-scene">{data}</script>
<script>{_inline_script(_asset("vendor", "three.bundle.min.js"))}</script>
<script>{_inline_script(_asset("viewer.js"))}</script>
</body>
</html>
"""


def write_scene_html(scene: dict[str, object], path: Path | str) -> Path:
    """Write the page of ``scene`` to ``path`` atomically; returns the path."""
    target = Path(path)
    write_atomic(target, page_html(scene))
    return target
