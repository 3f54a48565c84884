"""Every failure mode over a gait (`gait --modes`, issue 22 part 3)."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest
from helpers import run_cli

from legforce import load_robot, load_terrain
from legforce.beams.frame_buckling import frame_buckling, load_point
from legforce.beams.structure import build_structure
from legforce.forces import stance_load
from legforce.gait import GaitParameters, analyse_gait
from legforce.gait.modes import gait_modes


def test_each_instants_frame_factor_and_the_least_over_the_gait():
    instants = analyse_gait(load_robot("hexapod"), load_terrain("flat"), "tripod",
                            GaitParameters(instants=8))  # fmt: skip
    document = gait_modes(instants)
    json.dumps(document, allow_nan=False)
    factors = []
    for instant, row in zip(instants, document["instants"], strict=True):
        structure = build_structure(instant.placement)
        forces = np.array([instant.forces_world_N[leg.foot] for leg in structure.legs])
        factor = frame_buckling(structure, forces, load_point(stance_load(instant.placement)))
        assert row["frame_buckling_factor"] == pytest.approx(factor.factor, rel=1e-9)
        factors.append((factor.factor, instant.time))
        assert row["governing"]["safety"] <= factor.factor * (1 + 1e-12)
    least = min(factors)
    assert document["least_frame_buckling"] == {"factor": pytest.approx(least[0]),
                                                "time": least[1]}  # fmt: skip
    safeties = [r["governing"]["safety"] for r in document["instants"]]
    assert document["least_safety"]["safety"] == pytest.approx(min(safeties))


def test_gait_modes_is_opt_in(capsys, tmp_path):
    code, out, err = run_cli(capsys, "gait", "hexapod", "--terrain", "flat", "--gait", "tripod",
                             "--instants", "4", "--modes", "-o", str(tmp_path / "m"))  # fmt: skip
    assert code == 0, err
    assert "least frame buckling factor" in out
    document = json.loads((tmp_path / "m" / "gait.json").read_text())
    modes = {row["time"]: row for row in document["failure_modes"]["instants"]}
    with (tmp_path / "m" / "gait.csv").open(newline="") as handle:
        rows = list(csv.DictReader(handle))
    assert len(rows) == 4
    for row in rows:  # gait.csv's four mode columns are gait.json's, rounded to 6 digits
        found = modes[float(row["time"])]
        worst = found["governing"]
        assert float(row["frame_buckling_factor"]) == pytest.approx(
            found["frame_buckling_factor"], rel=1e-5)  # fmt: skip
        assert float(row["least_safety"]) == pytest.approx(worst["safety"], rel=1e-5)
        assert row["governing_segment"] == f"{worst['foot']}.{worst['segment']}"
        assert row["governing_mode"] == worst["governing_mode"]
    code, out, err = run_cli(capsys, "gait", "hexapod", "--terrain", "flat", "--gait", "tripod",
                             "--instants", "4", "-o", str(tmp_path / "plain"))  # fmt: skip
    assert code == 0, err
    assert "failure_modes" not in json.loads((tmp_path / "plain" / "gait.json").read_text())
    header = (tmp_path / "plain" / "gait.csv").read_text().splitlines()[0]
    assert "frame_buckling_factor" not in header
