"""A screenshot of a scene page in headless Chromium (Debian's ``chromium`` package), for the
README's picture (``tools/screenshot_view.py``) and the browser tests. Not used by the
commands: a page needs no browser to be written."""

from __future__ import annotations

import shutil
import subprocess
import tempfile
from pathlib import Path

__all__ = ["chromium", "screenshot"]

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
    executable = chromium()
    if executable is None:
        raise FileNotFoundError("no chromium on PATH (apt-get install chromium)")
    uri = Path(page).resolve().as_uri() + (f"#{fragment}" if fragment else "")
    out = Path(out)
    out.unlink(missing_ok=True)
    with tempfile.TemporaryDirectory() as profile:
        done = subprocess.run(
            [
                executable,
                *CHROMIUM_OPTIONS,
                f"--user-data-dir={profile}",
                f"--window-size={size[0]},{size[1]}",
                "--virtual-time-budget=4000",
                f"--screenshot={out}",
                uri,
            ],
            capture_output=True,
            text=True,
            timeout=120,
            check=False,
        )
    if not out.is_file():
        last = (done.stderr.strip().splitlines() or ["no output"])[-1]
        raise RuntimeError(f"chromium wrote no screenshot of {page}: {last}")
    return out
