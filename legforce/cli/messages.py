"""The CLI's messages on stderr: ``legforce CMD: warning: ...`` lines, one line per kind of
warning (issue 25, item 4: a gait's per-instant warnings collapsed with a count), info lines
(``-v``) as they come."""

from __future__ import annotations

import logging
import re
import sys
from collections.abc import Callable
from typing import TextIO

from legforce.core.errors import LegforceWarning

__all__ = ["WarningLines", "configure_logging", "one_line", "one_line_warning"]

#: a number in a message (what differs between two warnings of one kind)
_NUMBER = re.compile(r"[-+]?\d+(\.\d+)?([eE][-+]?\d+)?")


def one_line(text: object) -> str:
    """``str(text)`` on one line: a multi-line message (a warning, a log record, an error of
    another package) joined with '; '."""
    return "; ".join(part.strip() for part in str(text).splitlines() if part.strip())


class WarningLines:
    """The command's warnings, one stderr line per kind, written when the command ends
    (:meth:`flush`): the first warning of each kind, with how many came where there were
    more. A kind is a log record's message template (``swing foot %s is %.3g m inside the
    terrain``), or a warning's text with its numbers left out."""

    def __init__(self, command: str) -> None:
        self.command = command
        self.first: dict[tuple[str, str], str] = {}
        self.count: dict[tuple[str, str], int] = {}

    def add(self, level: str, kind: str, text: str) -> None:
        key = (level, kind)
        self.first.setdefault(key, text)
        self.count[key] = self.count.get(key, 0) + 1

    def flush(self) -> None:
        for key, text in self.first.items():
            level, n = key[0], self.count[key]
            more = f" ({n} times; the first shown)" if n > 1 else ""
            sys.stderr.write(f"legforce {self.command}: {level}: {text}{more}\n")
        self.first.clear()
        self.count.clear()


class _Handler(logging.Handler):
    """Warning records to :class:`WarningLines`; info records (``-v``) straight to stderr."""

    def __init__(self, lines: WarningLines) -> None:
        super().__init__()
        self.lines = lines

    def emit(self, record: logging.LogRecord) -> None:
        text = one_line(record.getMessage())
        level = record.levelname.lower()
        if record.levelno >= logging.WARNING:
            kind = str(record.msg) if record.args else _NUMBER.sub("#", text)
            self.lines.add(level, kind, text)
        else:
            sys.stderr.write(f"legforce {self.lines.command}: {level}: {text}\n")


def configure_logging(verbose: bool, lines: WarningLines) -> None:
    """legforce's log records through ``lines`` (info too with ``verbose``)."""
    root = logging.getLogger("legforce")
    root.handlers[:] = [_Handler(lines)]
    root.setLevel(logging.INFO if verbose else logging.WARNING)
    root.propagate = False


def one_line_warning(lines: WarningLines) -> Callable[..., None]:
    """``warnings.showwarning`` putting every warning through ``lines``, one line, no source
    (a warning from another package names its category)."""

    def show(
        message: Warning | str,
        category: type[Warning],
        filename: str,
        lineno: int,
        file: TextIO | None = None,
        line: str | None = None,
    ) -> None:
        text = one_line(str(message))
        if not issubclass(category, LegforceWarning):
            text += f" ({category.__name__})"
        lines.add("warning", _NUMBER.sub("#", text), text)

    return show
