"""Make the README's screenshot of the 3-D view: ``docs/view_hexapod_rubble.png``.

Runs ``legforce view hexapod --terrain rubble`` and photographs the page in headless Chromium
(Debian's ``chromium`` package), with the panel and labels, at 1000 x 700 pixels::

    python tools/screenshot_view.py [OUT.png]
"""

from __future__ import annotations

import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from legforce.cli import main

ROOT = Path(__file__).resolve().parents[1]


def screenshot(page: Path, out: Path, size: tuple[int, int] = (1000, 700)) -> None:
    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    if chromium is None:
        raise SystemExit("no chromium on PATH (apt-get install chromium)")
    with tempfile.TemporaryDirectory() as profile:
        subprocess.run(
            [
                chromium,
                "--headless",
                "--no-sandbox",
                "--disable-gpu",
                "--enable-unsafe-swiftshader",
                "--disable-background-networking",
                "--disable-component-update",
                "--disable-sync",
                "--no-first-run",
                "--hide-scrollbars",
                f"--user-data-dir={profile}",
                f"--window-size={size[0]},{size[1]}",
                "--virtual-time-budget=4000",
                f"--screenshot={out}",
                page.resolve().as_uri(),
            ],
            capture_output=True,
            timeout=120,
            check=True,
        )


def run(out: Path) -> None:
    with tempfile.TemporaryDirectory() as folder:
        page = Path(folder) / "scene.html"
        if main(["view", "hexapod", "--terrain", "rubble", "-o", str(page)]) != 0:
            raise SystemExit("legforce view failed")
        screenshot(page, out)
    print(f"wrote {out}")


if __name__ == "__main__":
    run(Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "docs" / "view_hexapod_rubble.png")
