"""Progress reporting for the CLI: a bar on a terminal, a periodic line elsewhere (the library
only calls the callback; it never prints)."""

from __future__ import annotations

import sys
import time
from collections.abc import Callable
from typing import TextIO

__all__ = [
    "PROGRESS_INTERVAL_S",
    "Progress",
    "cli_progress",
    "line_progress",
    "no_progress",
    "terminal_progress",
]

#: ``progress(done, total)``: called after each batch of work.
Progress = Callable[[int, int], None]

#: Seconds between two progress lines when stderr is not a terminal (a log file, a CI job): often
#: enough to show a long run is alive, rare enough to keep a log readable (a 14 min optimisation
#: writes about 100 lines).
PROGRESS_INTERVAL_S = 10.0


def _is_tty(stream: TextIO) -> bool:
    return bool(hasattr(stream, "isatty") and stream.isatty())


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
    if not _is_tty(out):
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


def line_progress(
    label: str,
    unit: str,
    stream: TextIO | None = None,
    interval_s: float = PROGRESS_INTERVAL_S,
    clock: Callable[[], float] = time.monotonic,
) -> Progress:
    """A ``(done, total)`` callback writing ``LABEL: done/total UNIT, ELAPSED s`` lines.

    A line is written when ``interval_s`` has passed since the start or the previous line, and
    a last one when the work completes (``done >= total``) if any line was written before, so
    that short runs stay silent.

    Parameters
    ----------
    label
        Start of each line, e.g. ``legforce wmr optimize``.
    unit
        What is counted, e.g. ``designs``.
    stream
        Where to write; default ``sys.stderr`` (looked up when the callback is made).
    interval_s
        Seconds between lines.
    clock
        Monotonic clock [s] (a fake one in tests).
    """
    out = sys.stderr if stream is None else stream
    start = clock()
    state = {"last": start, "written": False, "finished": False}

    def report(done: int, total: int) -> None:
        now = clock()
        finished = done >= total
        due = now - state["last"] >= interval_s
        if state["finished"] or not (due or (finished and state["written"])):
            return
        out.write(f"{label}: {done}/{total} {unit}, {now - start:.0f} s\n")
        out.flush()
        state.update(last=now, written=True, finished=finished)

    return report


def cli_progress(label: str, unit: str, stream: TextIO | None = None) -> Progress:
    """The CLI's progress: :func:`terminal_progress` on a terminal, :func:`line_progress`
    (one line every :data:`PROGRESS_INTERVAL_S` seconds) otherwise."""
    out = sys.stderr if stream is None else stream
    if _is_tty(out):
        return terminal_progress(out)
    return line_progress(label, unit, out, interval_s=PROGRESS_INTERVAL_S)


def no_progress(done: int, total: int) -> None:
    """Progress callback that does nothing."""
