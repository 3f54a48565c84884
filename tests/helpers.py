"""Test helpers: mutated copies of shipped descriptions, running the CLI in-process, and the
finite-difference check of a terrain's normals."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np

from legforce.cli import main
from legforce.core.description import load_yaml
from legforce.core.library import data_dir

ROOT = Path(__file__).resolve().parent.parent


def shipped(kind: str, name: str) -> dict:
    """A shipped description as plain data (YAML aliases expanded into independent copies)."""
    data = load_yaml(data_dir(kind) / f"{name}.yaml")  # legforce's loader: YAML 1.2 floats
    return json.loads(json.dumps(data))  # breaks YAML aliases: every copy independent


def write_yaml(path: Path, data: dict) -> Path:
    path.write_text(json.dumps(data, indent=1))  # JSON is YAML
    return path


def run_cli(capsys, *argv: str) -> tuple[int, str, str]:
    """Run ``legforce argv`` in this process; returns (exit code, stdout, stderr)."""
    try:
        code = main(list(argv))
    except SystemExit as exc:  # argparse usage errors
        code = int(exc.code or 0)
    out, err = capsys.readouterr()
    return code, out, err


def run_installed(*argv: str, stdin: str | None = None) -> subprocess.CompletedProcess:
    """Run the CLI in a fresh interpreter (``python -m legforce``), as a user would."""
    return subprocess.run(
        [sys.executable, "-m", "legforce", *argv],
        capture_output=True,
        text=True,
        input=stdin,
        timeout=120,
    )


#: central-difference step of :func:`fd_normal` [m]
FD_STEP_M = 1e-6
#: a terrain's normal agrees with :func:`fd_normal` to this
NORMAL_FD_TOL = 1e-6
#: largest |signed distance| of a point the terrain returns as on itself [m]
ON_SURFACE_TOL_M = 1e-9


def fd_normal(surface, p: np.ndarray) -> np.ndarray:
    """The normalised central-difference gradient of ``surface``'s signed distance at ``p``."""
    grad = np.array(
        [
            surface.signed_distance(p + FD_STEP_M * e) - surface.signed_distance(p - FD_STEP_M * e)
            for e in np.eye(3)
        ]
    ) / (2 * FD_STEP_M)
    return grad / np.linalg.norm(grad)


def load_terrain_tool():
    """The data generator ``tools/make_terrain_data.py`` as a module (it is not a package)."""
    import importlib.util

    spec = importlib.util.spec_from_file_location(
        "make_terrain_data", ROOT / "tools" / "make_terrain_data.py"
    )
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


#: the stair-WMR design shipped as robots/stair_wmr_optimized.yaml until 2026-12-18 (a test
#: fixture: its presupposed states are known)
STATE_DRIVEN_WMR = str(ROOT / "tests" / "data" / "stair_wmr_state_driven.yaml")
#: the design shipped as robots/stair_wmr_optimized.yaml from 2026-12-18 to 2026-12-20 (its
#: file header gives its provenance): the drive law's agreement with MuJoCo was measured on it
WMR_2026_12_18 = str(ROOT / "tests" / "data" / "stair_wmr_2026_12_18.yaml")
