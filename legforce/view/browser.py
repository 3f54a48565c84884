"""A screenshot of a scene page in headless Chromium (Debian's ``chromium`` package), for the
README's picture (``tools/screenshot_view.py``) and the browser tests. Not used by the
commands: a page needs no browser to be written."""

from __future__ import annotations

import shutil
import subprocess
import tempfile
from pathlib import Path

__all__ = ["chromium", "dump_dom", "screenshot"]

#: Chromium's options for a headless, offline, software-WebGL render (the machine has no GPU
#: and no network: the background-networking options stop it from trying).
CHROMIUM_OPTIONS = (
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--enable-unsafe-swiftshader",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--hide-scrollbars",
)


def chromium() -> str | None:
    """Path of the Chromium executable, or ``None`` where none is installed."""
    return shutil.which("chromium") or shutil.which("chromium-browser")


def _run(
    page: Path, fragment: str, size: tuple[int, int], *options: str
) -> subprocess.CompletedProcess[str]:
    """Chromium on ``page`` (``#fragment`` appended) with ``options``, after its scripts ran
    (4 s of virtual time); the finished process."""
    executable = chromium()
    if executable is None:
        raise FileNotFoundError("no chromium on PATH (apt-get install chromium)")
    uri = Path(page).resolve().as_uri() + (f"#{fragment}" if fragment else "")
    with tempfile.TemporaryDirectory() as profile:
        return subprocess.run(
            [
                executable,
                *CHROMIUM_OPTIONS,
                f"--user-data-dir={profile}",
                f"--window-size={size[0]},{size[1]}",
                "--virtual-time-budget=4000",
                *options,
                uri,
            ],
            capture_output=True,
            text=True,
            timeout=120,
            check=False,
        )


def dump_dom(page: Path, size: tuple[int, int] = (1000, 700), fragment: str = "") -> str:
    """The page's document as HTML after its scripts ran (Chromium's ``--dump-dom``): what the
    viewer built (the panel, the labels) and any attribute a script set.

    Raises
    ------
    FileNotFoundError
        No Chromium on ``PATH``.
    RuntimeError
        Chromium printed no document (its last stderr line says why).
    """
    done = _run(page, fragment, size, "--dump-dom")
    if "<html" not in done.stdout:
        last = (done.stderr.strip().splitlines() or ["no output"])[-1]
        raise RuntimeError(f"chromium printed no document of {page}: {last}")
    return done.stdout


def screenshot(
    page: Path, out: Path, size: tuple[int, int] = (1000, 700), fragment: str = ""
) -> Path:
    """Render ``page`` (``#fragment`` appended: ``clean``, ``frame=K``) at ``size`` pixels and
    write the PNG ``out``.

    Raises
    ------
    FileNotFoundError
        No Chromium on ``PATH``.
    RuntimeError
        Chromium wrote no screenshot (its last stderr line says why).
    """
    out = Path(out)
    out.unlink(missing_ok=True)
    done = _run(page, fragment, size, f"--screenshot={out}")
    if not out.is_file():
        last = (done.stderr.strip().splitlines() or ["no output"])[-1]
        raise RuntimeError(f"chromium wrote no screenshot of {page}: {last}")
    return out
