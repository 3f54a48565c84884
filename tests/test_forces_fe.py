"""The flexibility forces against an independent direct-stiffness FE analysis of the same frame.

The frame is rebuilt from the ``structure`` JSON that ``legforce solve --json`` writes; the FE
solver (tests/fe_frame.py) imports nothing from legforce.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from fe_frame import solve_stance
from helpers import run_cli

from legforce import ExternalLoad, load_robot, load_terrain, place, solve
from legforce.structure import build_structure


def fe_reactions(structure_json, solution):
    load = {
        "point": solution.load.reference.tolist(),
        "force": solution.load.force.tolist(),
        "moment": solution.load.moment.tolist(),
    }
    result = solve_stance(structure_json, load)
    return np.array([result["reactions"][f.name] for f in solution.feet])


@pytest.mark.parametrize(
    ("robot", "terrain", "at"),
    [
        ("hexapod", "flat", (0.0, 0.0)),
        ("hexapod", "slope-10deg", (0.0, 0.0)),
        ("hexapod", "wavy", (0.3, -0.2)),
        ("hexapod", "rubble", (0.0, 0.0)),
        ("hexapod", "stairs", (0.7, 0.0)),
        ("quadruped", "saddle", (0.2, 0.1)),
        ("minipod", "bowl", (0.5, 0.0)),
    ],
)
def test_flexibility_matches_fe_frame(robot, terrain, at):
    model = load_robot(robot)
    placement = place(model, load_terrain(terrain), at_xy=at)
    solution = solve(placement, "flexibility")
    structure = json.loads(json.dumps(build_structure(placement).to_dict()))
    forces = fe_reactions(structure, solution)
    np.testing.assert_allclose(
        solution.forces_world, forces, rtol=0, atol=1e-6 * solution.load.weight_N
    )


def test_fe_agrees_with_payload_and_subset(hexapod):
    placement = place(hexapod, load_terrain("slope-10deg"), support=["LF", "RF", "LM", "RH", "LH"])
    payload = ExternalLoad(np.array([8.0, -3.0, -25.0]), np.array([-0.2, 0.05, 0.25]))
    solution = solve(placement, "flexibility", load=payload)
    forces = fe_reactions(build_structure(placement).to_dict(), solution)
    np.testing.assert_allclose(
        solution.forces_world, forces, rtol=0, atol=1e-6 * solution.load.weight_N
    )


def test_cli_structure_json_rebuilds_the_frame(capsys):
    code, out, err = run_cli(capsys, "solve", "hexapod", "--terrain", "wavy", "--json")
    assert code == 0, err
    result = json.loads(out)
    load = {
        "point": result["com"],
        "force": result["applied_force"],
        "moment": result["applied_moment_about_com"],
    }
    fe = solve_stance(result["structure"], load)
    forces = np.array([foot["force"] for foot in result["feet"]])
    expected = np.array([fe["reactions"][foot["name"]] for foot in result["feet"]])
    np.testing.assert_allclose(forces, expected, rtol=0, atol=1e-6 * result["weight"])
