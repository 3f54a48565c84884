"""User text in outputs: text, never markup.

Names (robot, module, leg, joint, foot, frame, terrain), descriptions and messages that carry
them come from a user's file. Every writer puts them into its output through one function of
this module, so no name can turn into Markdown or HTML markup, shift a CSV column, or run as a
spreadsheet formula:

* :func:`markdown_text`: Markdown (``report.md``, ``sizing.md``): the characters that make
  markup escaped (HTML's ``<``, ``>``, ``&`` as entities, the rest with a backslash), line
  breaks as spaces. Ordinary names (``LF``, ``hip_1``, ``M1.leg``) come out unchanged.
* :func:`file_stem`: a file name made from a name (``size`` writes ``<robot>_sized.yaml``):
  only letters, digits, ``_``, ``-`` and ``.``, so no name can reach another folder.
* :func:`csv_cell`: a CSV cell (every CSV is written by :func:`csv_text`, the ``csv`` module
  quoting commas, quotes and line breaks): a text that starts like a spreadsheet formula
  (``=``, ``+``, ``-``, ``@``, tab or carriage return) and is not a number gets a leading
  apostrophe ``'`` (OWASP's advice against CSV injection): ``=HYPERLINK(...)`` is written
  ``'=HYPERLINK(...)``; numbers (``-0.25``) are written as they are.

The HTML page (:mod:`legforce.view.html`) embeds its data as JSON with ``<``, ``>`` and ``&``
escaped and its script writes every text with ``textContent``; JSON holds names as strings;
plots have matplotlib's mathtext off (:func:`legforce.core.plotting.pyplot`), so a ``$`` is a dollar
sign. This module imports nothing of legforce, so every layer can use it.
"""

from __future__ import annotations

import csv
import io
import re
from collections.abc import Iterable

__all__ = [
    "FORMULA_PREFIXES",
    "csv_cell",
    "csv_text",
    "did_you_mean",
    "file_stem",
    "is_number",
    "markdown_text",
]

#: First characters that make a spreadsheet read a cell as a formula.
FORMULA_PREFIXES = ("=", "+", "-", "@", "\t", "\r")

#: HTML's special characters, as the entities Markdown renders as the characters themselves.
_ENTITIES = {"&": "&amp;", "<": "&lt;", ">": "&gt;"}
#: Characters that make Markdown (CommonMark and GitHub's tables, strikethrough, ``$`` math)
#: markup anywhere in a line: escaped with a backslash.
_BACKSLASHED = frozenset("\\`*[]|~$")
#: Markup at the start of a text (a list item, a heading, a heading underline, ``1.``).
_LEADING_MARK = re.compile(r"^[-+=#]")
_LEADING_NUMBER = re.compile(r"^(\d+)([.)])")
_LINE_BREAKS = re.compile(r"\r\n|[\r\n\u2028\u2029\x0b\x0c\x85]")


def _underscore(text: str, k: int) -> str:
    """``_`` at ``text[k]`` as is between two letters or digits (``hip_1``: no emphasis can
    start or end there), else escaped."""
    inside = 0 < k < len(text) - 1 and text[k - 1].isalnum() and text[k + 1].isalnum()
    return "_" if inside else "\\_"


def markdown_text(text: object) -> str:
    """``text`` as literal Markdown text: it renders as itself, never as markup.

    Parameters
    ----------
    text
        Any value (``str()`` of it is written): a name, a description, a message.

    Returns
    -------
    str
        One line: ``&``, ``<``, ``>`` as entities; a backtick, ``*``, ``[``, ``]``, ``|``,
        ``~``, ``$``, ``\\`` and a ``_`` outside a word backslash-escaped; a leading ``-``, ``+``,
        ``=``, ``#`` or list number (``1.``) escaped; line breaks as spaces.

    Examples
    --------
    >>> markdown_text("hip_1")
    'hip_1'
    >>> markdown_text("a|b <img src=x>")
    'a\\\\|b &lt;img src=x&gt;'
    """
    value = _LINE_BREAKS.sub(" ", str(text))
    out = []
    for k, char in enumerate(value):
        if char in _ENTITIES:
            out.append(_ENTITIES[char])
        elif char in _BACKSLASHED:
            out.append("\\" + char)
        elif char == "_":
            out.append(_underscore(value, k))
        else:
            out.append(char)
    escaped = _LEADING_MARK.sub(lambda m: "\\" + m.group(), "".join(out))
    return _LEADING_NUMBER.sub(lambda m: m.group(1) + "\\" + m.group(2), escaped)


def is_number(text: str) -> bool:
    """Whether ``text`` reads as a number (Python's ``float``: ``-0.25``, ``1e3``, ``nan``)."""
    try:
        float(text)
    except ValueError:
        return False
    return True


def csv_cell(value: object) -> object:
    """``value`` as a CSV cell: a text that a spreadsheet would read as a formula (it starts
    with one of :data:`FORMULA_PREFIXES` and is not a number) with a leading ``'``; anything
    else (numbers, other texts) unchanged."""
    if isinstance(value, str) and value.startswith(FORMULA_PREFIXES) and not is_number(value):
        return "'" + value
    return value


def csv_text(rows: Iterable[Iterable[object]]) -> str:
    """CSV text of ``rows`` (the first is the header): the ``csv`` module's quoting (a comma,
    quote or line break in a cell cannot shift a column), ``\\n`` line ends, every cell through
    :func:`csv_cell`."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    for row in rows:
        writer.writerow([csv_cell(cell) for cell in row])
    return buffer.getvalue()


_NOT_IN_FILE_NAMES = re.compile(r"[^A-Za-z0-9_.-]")


def file_stem(name: str) -> str:
    """``name`` as the stem of a file name in an output folder: every character other than an
    ASCII letter, digit, ``_``, ``-`` or ``.`` as ``_``, no leading ``.`` (``hexapod`` stays
    ``hexapod``; ``../x`` becomes ``_._x``: no separator, no hidden file, never another
    folder)."""
    stem = _NOT_IN_FILE_NAMES.sub("_", name)
    return "_" + stem[1:] if stem.startswith(".") else stem or "_"


def did_you_mean(word: object, names: Iterable[str]) -> str:
    """``"; did you mean 'LF'?"`` (or ``'LF' or 'RF'``) for the ``names`` close to ``word``
    (difflib's ratio at least 0.6, at most three, closest first); ``""`` when none is close
    (messages: an unknown robot, terrain, foot or joint name)."""
    import difflib

    close = difflib.get_close_matches(str(word), list(names), n=3, cutoff=0.6)
    if not close:
        return ""
    return "; did you mean " + " or ".join(repr(name) for name in close) + "?"
