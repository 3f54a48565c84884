"""Checks of what legforce wrote where names are hostile (tests/hostile_fixtures.py): every
HTML, Markdown, CSV and JSON output parsed strictly, and the texts each holds, to find the
names in."""

from __future__ import annotations

import csv
import html
import io
import json
import re
from dataclasses import dataclass, field
from pathlib import Path

from legforce.core.text import FORMULA_PREFIXES, csv_cell, markdown_text
from legforce.view.html import page_html

#: The page's script element of data.
SCENE_DATA = re.compile(r'<script type="application/json" id="legforce-scene">(.*?)</script>', re.S)
#: What would start markup in a page or in Markdown: a tag, a comment, a declaration.
MARKUP_OPENERS = ("<script", "<img", "<svg", "<!--", "</script", "<iframe", "<style")


def _refuse_constant(text: str) -> float:
    raise ValueError(f"non-standard JSON number {text}")


def _unique_keys(pairs: list[tuple[str, object]]) -> dict:
    keys = [k for k, _ in pairs]
    duplicated = sorted({k for k in keys if keys.count(k) > 1})
    assert not duplicated, f"JSON object with a key twice: {duplicated}"
    return dict(pairs)


def strict_json(text: str) -> object:
    """``text`` parsed as strict JSON: no NaN or Infinity, no key twice in one object."""
    return json.loads(text, parse_constant=_refuse_constant, object_pairs_hook=_unique_keys)


def strings_of(value: object, out: set[str] | None = None) -> set[str]:
    """Every string of a parsed JSON value, keys and values."""
    out = set() if out is None else out
    if isinstance(value, dict):
        for k, v in value.items():
            out.add(k)
            strings_of(v, out)
    elif isinstance(value, list):
        for v in value:
            strings_of(v, out)
    elif isinstance(value, str):
        out.add(value)
    return out


def csv_rows(text: str) -> list[list[str]]:
    """The rows of CSV ``text``; every row as long as the header, every text cell that starts
    like a formula guarded (a number or ``'`` first)."""
    rows = list(csv.reader(io.StringIO(text, newline="")))
    assert rows, "an empty CSV"
    widths = {len(r) for r in rows}
    assert widths == {len(rows[0])}, f"rows of {sorted(widths)} cells, header {len(rows[0])}"
    for row in rows:
        for cell in row:
            if cell.startswith(FORMULA_PREFIXES):
                float(cell)  # a number (-0.25) is the only unguarded cell starting so
    return rows


def _pipes(line: str) -> int:
    return len(re.findall(r"(?<!\\)\|", line))


def check_markdown(text: str, files: set[str]) -> None:
    """No markup opener, every table row as many cells as its header, every link and image
    to a file written beside it."""
    lowered = text.lower()
    for opener in MARKUP_OPENERS:
        assert opener not in lowered, f"{opener!r} in Markdown"
    assert not re.search(r"<[A-Za-z!/?]", text), "an HTML tag in Markdown"
    header = None
    for line in text.splitlines():
        if line.startswith("|"):
            header = _pipes(line) if header is None else header
            assert _pipes(line) == header, f"a table row of another width: {line[:80]}"
        else:
            header = None
    for target in re.findall(r"(?<!\\)\[[^\]]*\]\(([^)]*)\)", text):
        assert target in files, f"a link to {target!r}"
    assert not re.search(r"(?<!\\)\$", text), "an unescaped $ (math in GitHub Markdown)"


def scene_of_page(text: str) -> dict:
    """The scene of a page, checked: its data holds no ``<``, ``>`` or ``&`` (nothing can end
    the element or open a comment), its markup outside the data is the page's own (as many
    script, image, svg and comment openers as a page of an empty scene), its title escaped."""
    match = SCENE_DATA.search(text)
    assert match, "no scene data element"
    data = match.group(1)
    assert not set("<>&\u2028\u2029") & set(data), "markup characters in the scene data"
    scene = strict_json(data)
    assert isinstance(scene, dict)
    reference = page_html({"title": "t"})
    outside = text.replace(data, "")
    for opener in MARKUP_OPENERS:
        assert outside.lower().count(opener) == reference.lower().count(opener), opener
    title = re.search(r"<title>(.*?)</title>", text, re.S)
    assert title and "<" not in title.group(1)
    assert html.unescape(title.group(1)) == scene["title"]
    return scene


@dataclass
class Written:
    """What one command wrote, parsed: the texts of its JSON (and the scene data of its
    pages), its CSV cells, its Markdown."""

    json_strings: set[str] = field(default_factory=set)
    csv_cells: set[str] = field(default_factory=set)
    markdown: str = ""
    kinds: set[str] = field(default_factory=set)

    def holds(self, name: str) -> bool:
        """Whether ``name`` is written as itself: a JSON string, a CSV cell (or part of a header
        cell, ``N_<foot>``) guarded like :func:`legforce.core.text.csv_cell`, or escaped
        Markdown."""
        cell = str(csv_cell(name))
        return (
            name in self.json_strings
            or any(cell == c or name in c for c in self.csv_cells)
            or markdown_text(name) in self.markdown
        )


def read_outputs(paths: list[Path], stdout: str = "") -> Written:
    """Parse and check every HTML, Markdown, CSV and JSON file of ``paths`` (folders are
    walked) and JSON on ``stdout``."""
    out = Written()
    files = [p for path in paths for p in ([path] if path.is_file() else sorted(path.rglob("*")))]
    if stdout.strip():
        out.json_strings |= strings_of(strict_json(stdout))
        out.kinds.add("stdout")
    for path in files:
        if path.suffix not in (".html", ".md", ".csv", ".json"):
            continue
        text = path.read_text(encoding="utf-8")
        out.kinds.add(path.suffix)
        if path.suffix == ".html":
            out.json_strings |= strings_of(scene_of_page(text))
        elif path.suffix == ".md":
            check_markdown(text, {p.name for p in path.parent.iterdir()})
            out.markdown += text
        elif path.suffix == ".csv":
            out.csv_cells |= {c for row in csv_rows(text) for c in row}
        else:
            out.json_strings |= strings_of(strict_json(text))
    return out
