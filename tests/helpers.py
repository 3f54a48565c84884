"""Test helpers: mutated copies of shipped descriptions, running the CLI in-process, the
finite-difference check of a terrain's normals, and random stances on planes."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import yaml

from legforce.beams.structure import build_structure
from legforce.cli import main
from legforce.core.description import load_yaml
from legforce.core.library import data_dir
from legforce.forces import ExternalLoad, contact_set, stance_load
from legforce.stance import place
from legforce.terrain.plane import Plane, normal_from_slope
from legforce.terrain.surface import FrictionMap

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


#: the keys of a segment that describe its section (replaced by :func:`sectioned_hexapod_file`)
SECTION_KEYS = ("section", "material", "E", "G", "I_y", "I_z", "J", "A", "EI_y", "EI_z", "GI_x")


def sectioned_hexapod_file(folder: Path, sections: dict[str, dict]) -> Path:
    """robots/hexapod.yaml written into ``folder`` with each segment's section keys replaced by
    ``sections[segment name]``."""
    data = yaml.safe_load((ROOT / "robots" / "hexapod.yaml").read_text())
    for leg in data["legs"]:
        leg["segments"] = [
            {**{k: v for k, v in seg.items() if k not in SECTION_KEYS}, **sections[seg["name"]]}
            for seg in leg["segments"]
        ]
    path = folder / "hexapod_sections.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def plane_stances(robot, count, seed, *, mu=0.7, support=None, terrain=None, payload=False):
    """``count`` stances ``(contacts, load, structure)`` of ``robot`` on planes of random slope
    (0 to 12 deg) and heading at random yaw; ``payload``: a random external force at the base
    too; ``terrain``: the structures' terrain compliance."""
    rng = np.random.default_rng(seed)
    items = []
    for _ in range(count):
        surface = Plane(
            name="plane",
            friction=FrictionMap(mu),
            point=np.zeros(3),
            unit_normal=normal_from_slope(rng.uniform(0, 12), rng.uniform(-180, 180)),
        )
        placement = place(robot, surface, support=support, yaw_rad=rng.uniform(-np.pi, np.pi))
        load = ExternalLoad(rng.normal(0, 10, 3), placement.base_position) if payload else None
        items.append(
            (
                contact_set(placement),
                stance_load(placement, load),
                build_structure(placement, terrain),
            )
        )
    return items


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


def state1_contacts(climb, profile, R: float):
    """A state-1 pose of a march ``climb`` (the first after three poses) with its contacts'
    wheels and outward normals, for solving one pose's forces by another law."""
    from legforce.wmr.faces import StairFaces

    sample = next(s for s in climb.samples[3:] if s.label == "1")
    faces = StairFaces(profile, R)
    axle = {1: 0, 2: 1, 3: 2}  # wheels 1-3 on the axles A, B, C (the first points)
    contacts = sample.contact_set.contacts
    wheels = tuple(c.wheel for c in contacts)
    normals = np.array([faces.normal(c.face, sample.points[axle[c.wheel]]) for c in contacts])
    return sample, wheels, normals
