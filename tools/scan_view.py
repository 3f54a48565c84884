"""Scan ``legforce view`` over every shipped and library robot on every shipped terrain.

Writes one page per pair into a temporary folder (``--method qp``), parses each page's scene
strictly (a NaN or an infinity fails the parse) and prints its time, size, terrain triangles
and URDF meshes; the pairs that did not exit 0 are listed last. Library robots whose data
package is not installed are left out (said on the first line)::

    python tools/scan_view.py
"""

from __future__ import annotations

import contextlib
import io
import json
import re
import sys
import tempfile
import time
from pathlib import Path

from legforce.cli import main
from legforce.core.description import load_yaml
from legforce.core.library import data_dir, data_package_available, list_library, list_shipped

PATTERN = re.compile(r'id="legforce-scene">(.*?)</script>', re.S)


def _strict(text: str) -> dict:
    def refuse(name: str) -> None:
        raise ValueError(f"non-finite JSON number {name}")

    return json.loads(text.replace("<\\/", "</"), parse_constant=refuse)


def _kind(name: str) -> str:
    """The ``kind`` of a shipped robot description (legged: ``modular`` or ``urdf``)."""
    return str(load_yaml(data_dir("robots") / f"{name}.yaml").get("kind", ""))


def run() -> int:
    robots = [r for r in list_shipped("robots") if _kind(r) in ("modular", "urdf")]
    library = list_library() if data_package_available("example-robot-data") else []
    print(
        f"{len(robots)} shipped robots, {len(library)} library robots (installed: {bool(library)})"
    )
    failed = []
    with tempfile.TemporaryDirectory() as folder:
        for robot in robots + library:
            for terrain in list_shipped("terrain"):
                page = Path(folder) / f"{robot}_{terrain}.html"
                err = io.StringIO()
                start = time.perf_counter()
                with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
                    try:
                        code = main(
                            ["view", robot, "--terrain", terrain, "--method", "qp", "-o", str(page)]
                        )
                    except SystemExit as exc:
                        code = int(exc.code or 0)
                seconds = time.perf_counter() - start
                if code != 0:
                    failed.append((robot, terrain, code, err.getvalue().strip().splitlines()[-1:]))
                    continue
                text = page.read_text()
                scene = _strict(PATTERN.search(text).group(1))
                print(
                    f"{robot} {terrain} {seconds:.1f} s {len(text) / 1e6:.2f} MB "
                    f"terrain triangles {len(scene['terrain']['triangles'])} "
                    f"meshes {len(scene['meshes'])}",
                    flush=True,
                )
    print(f"failed: {len(failed)}", *failed, sep="\n")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(run())
