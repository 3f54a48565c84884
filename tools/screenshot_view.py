"""Make the screenshots of the 3-D view: ``docs/view_hexapod_heightmap.png`` (the README's
showcase: a sane stance first, every foot well inside its cone) and
``docs/view_hexapod_rubble.png`` (the view page's: two feet past their cones).

Runs ``legforce view hexapod --terrain TERRAIN`` and photographs the page in headless Chromium
(Debian's ``chromium`` package), with the panel and labels, at 1000 x 700 pixels::

    python tools/screenshot_view.py [TERRAIN [OUT.png]]   # TERRAIN: heightmap (default), rubble
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

from legforce.cli import main
from legforce.view.browser import screenshot

ROOT = Path(__file__).resolve().parents[1]


def run(terrain: str, out: Path) -> None:
    with tempfile.TemporaryDirectory() as folder:
        page = Path(folder) / "scene.html"
        if main(["view", "hexapod", "--terrain", terrain, "-o", str(page)]) != 0:
            raise SystemExit("legforce view failed")
        screenshot(page, out)
    print(f"wrote {out}")


if __name__ == "__main__":
    terrain = sys.argv[1] if len(sys.argv) > 1 else "heightmap"
    run(
        terrain,
        Path(sys.argv[2]) if len(sys.argv) > 2 else ROOT / "docs" / f"view_hexapod_{terrain}.png",
    )
