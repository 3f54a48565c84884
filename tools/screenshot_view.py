"""Make the README's screenshot of the 3-D view: ``docs/view_hexapod_rubble.png``.

Runs ``legforce view hexapod --terrain rubble`` and photographs the page in headless Chromium
(Debian's ``chromium`` package), with the panel and labels, at 1000 x 700 pixels::

    python tools/screenshot_view.py [OUT.png]
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

from legforce.cli import main
from legforce.view.browser import screenshot

ROOT = Path(__file__).resolve().parents[1]


def run(out: Path) -> None:
    with tempfile.TemporaryDirectory() as folder:
        page = Path(folder) / "scene.html"
        if main(["view", "hexapod", "--terrain", "rubble", "-o", str(page)]) != 0:
            raise SystemExit("legforce view failed")
        screenshot(page, out)
    print(f"wrote {out}")


if __name__ == "__main__":
    run(Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "docs" / "view_hexapod_rubble.png")
