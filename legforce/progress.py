"""Progress reporting that draws only on a terminal (the library never prints otherwise)."""

from __future__ import annotations

import sys
from collections.abc import Callable
from typing import TextIO

__all__ = ["Progress", "no_progress", "terminal_progress"]

#: ``progress(done, total)``: called after each batch of work.
Progress = Callable[[int, int], None]


def terminal_progress(stream: TextIO | None = None, width: int = 30) -> Progress:
    """A ``(done, total)`` callback drawing a one-line progress bar, only on a terminal.

    Parameters
    ----------
    stream
        Where to draw; default ``sys.stderr`` (looked up at call time).
    width
        Bar width [characters].

    Returns
    -------
    callable
        Draws ``[#####-----]  done/total  pct%`` with a carriage return, and ends the line when
        ``done >= total``. Does nothing when the stream is not a TTY.
    """
    out = sys.stderr if stream is None else stream
    if not (hasattr(out, "isatty") and out.isatty()):
        return no_progress

    def draw(done: int, total: int) -> None:
        frac = min(1.0, done / total) if total > 0 else 1.0
        filled = round(frac * width)
        bar = "#" * filled + "-" * (width - filled)
        out.write(f"\r[{bar}] {done}/{total} {100 * frac:5.1f}%")
        if done >= total:
            out.write("\n")
        out.flush()

    return draw


def no_progress(done: int, total: int) -> None:
    """Progress callback that does nothing."""
