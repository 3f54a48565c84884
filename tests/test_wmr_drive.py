"""The stair WMR's drive as a property of the design (issue 26, item 1): ``drive: torque``
(the march's seed law with its redistribution, what a force-distribution controller allows) or
``drive: speed`` (the drive law); every verdict says which it assumes."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import yaml
from helpers import run_cli

from legforce.terrain.stair_profile import StairProfile
from legforce.wmr.climb import drive_assumed
from legforce.wmr.design import load_wmr
from legforce.wmr.march import DRIVE_LAWS, march

ONE_STEP = StairProfile(0.15, 0.26, 1, 0.8, 0.005)


def test_the_shipped_designs_are_torque_driven_and_march_by_the_seed_law():
    for name in ("stair_wmr", "stair_wmr_optimized"):
        design = load_wmr(name)
        assert design.drive == "torque"
        assert march(design, ONE_STEP, 0.7).law == DRIVE_LAWS["torque"] == "seed"


def test_a_speed_driven_design_marches_by_the_drive_law():
    design = load_wmr("stair_wmr_optimized").replace(drive="speed")
    by_drive = march(design, ONE_STEP, 0.6)
    by_law = march(design.replace(drive="torque"), ONE_STEP, 0.6, law="drive")
    assert by_drive.law == "drive"
    assert [(e.kind, e.progress_m) for e in by_drive.events] == [
        (e.kind, e.progress_m) for e in by_law.events
    ]
    assert "drive speed" in drive_assumed(design) and "own drive" not in drive_assumed(design)
    assert drive_assumed(design, "seed").endswith("the design's own drive is speed")


def _design_file(tmp_path, drive):
    data = yaml.safe_load(Path(load_wmr_path("stair_wmr_optimized")).read_text())
    data["name"], data["drive"] = "speedy", drive
    path = tmp_path / "speedy.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def load_wmr_path(name: str):
    from legforce.core.library import resolve

    return resolve(name, "robots")


def test_every_verdict_says_what_it_assumes(tmp_path, capsys):
    path = _design_file(tmp_path, "speed")
    stair = ["--stair", "stairs", "--steps", "1"]
    code, out, err = run_cli(capsys, "wmr", "climb", str(path), *stair)
    assert code in (0, 1), err
    assert out.splitlines()[1] == f"  assumes {drive_assumed(load_wmr(path))}"
    code, out, _ = run_cli(capsys, "wmr", "climb", str(path), *stair, "--json")
    doc = json.loads(out)
    assert (doc["drive"], doc["law"]) == ("speed", "drive")
    assert doc["verdict_assumes"].startswith("drive speed")
    code, out, _ = run_cli(
        capsys, "wmr", "robust", "stair_wmr_optimized", "--risers", "2", "--treads", "0.26",
        "--mus", "0.7", "--flight-steps", "1",
    )  # fmt: skip
    assert out.splitlines()[1].startswith("  assumes drive torque: a controller sets")


def test_a_drive_other_than_torque_or_speed_is_one_line(tmp_path, capsys):
    path = _design_file(tmp_path, "pedal")
    code, out, err = run_cli(capsys, "wmr", "climb", str(path), "--stair", "stairs")
    assert code == 2 and out == "" and err.count("\n") == 1
    assert "drive" in err and "torque" in err and "speed" in err


@pytest.mark.parametrize("drive", ["torque", "speed"])
def test_the_optimisers_compromise_keeps_the_drive(drive):
    from legforce.wmr.evaluate import design_from

    base = load_wmr("stair_wmr_optimized").replace(drive=drive)
    x = {f"L{k}": base.L[k] for k in range(1, 13)} | {"theta_max": 80.0}  # [deg]
    assert design_from(x, base).drive == drive
