"""The flexibility forces against an independent direct-stiffness FE analysis of the same frame.

The frame is rebuilt from the ``structure`` JSON that ``legforce solve --json`` writes; the FE
solver (tests/fe_frame.py) imports nothing from legforce.
"""

from __future__ import annotations

import json
import warnings

import numpy as np
import pytest
from fe_frame import solve_stance
from helpers import run_cli

from legforce import ExternalLoad, LegforceWarning, load_robot, load_terrain, place, solve
from legforce.beams.structure import build_structure


def fe_result(structure_json, solution):
    load = {
        "point": solution.load.reference.tolist(),
        "force": solution.load.force.tolist(),
        "moment": solution.load.moment.tolist(),
    }
    if solution.load.parts:  # compliant inter-module joints: the load split by module
        load["parts"] = [part.to_dict() for part in solution.load.parts]
    return solve_stance(structure_json, load)


def fe_reactions(structure_json, solution):
    result = fe_result(structure_json, solution)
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


@pytest.mark.parametrize(
    ("argv", "parts"),
    [
        (("hexapod", "--terrain", "wavy"), False),
        (("hexapod_compliant", "--terrain", "stairs", "--at", "0.7,0"), True),
    ],
    ids=["rigid", "compliant"],
)
def test_cli_structure_json_rebuilds_the_frame(capsys, argv, parts):
    """The FE frame rebuilt from ``solve --json``'s structure (and, with compliant joints, its
    module loads) gives the printed foot forces."""
    code, out, err = run_cli(capsys, "solve", *argv, "--json")
    assert code == 0, err
    result = json.loads(out)
    load = {
        "point": result["com"],
        "force": result["applied_force"],
        "moment": result["applied_moment_about_com"],
    }
    if parts:
        load["parts"] = result["module_loads"]
    fe = solve_stance(result["structure"], load)
    forces = np.array([foot["force"] for foot in result["feet"]])
    expected = np.array([fe["reactions"][foot["name"]] for foot in result["feet"]])
    np.testing.assert_allclose(forces, expected, rtol=0, atol=1e-6 * result["weight"])


@pytest.mark.parametrize(
    ("terrain", "at", "payload"),
    [
        ("flat", (0.0, 0.0), True),
        ("wavy", (0.3, -0.2), False),
        ("rubble", (0.0, 0.0), True),
        ("stairs", (0.7, 0.0), True),
    ],
)
def test_compliant_joints_match_fe_frame(terrain, at, payload):
    """Rotational springs between rigid modules: hinges between the FE's module master nodes."""
    placement = place(load_robot("hexapod_compliant"), load_terrain(terrain), at_xy=at)
    centre = placement.robot.center_of_mass(placement.q)
    load = ExternalLoad(np.array([5.0, -3.0, -20.0]), centre + np.array([-0.3, 0.08, 0.1]))
    solution = solve(placement, "flexibility", load=load if payload else None)
    structure = json.loads(json.dumps(build_structure(placement).to_dict()))
    assert len(structure["springs"]) == 6 and {leg["module"] for leg in structure["legs"]} == {
        "M1",
        "M2",
        "M3",
    }
    result = fe_result(structure, solution)
    forces = np.array([result["reactions"][f.name] for f in solution.feet])
    weight = solution.load.weight_N
    np.testing.assert_allclose(solution.forces_world, forces, rtol=0, atol=1e-6 * weight)
    assert result["residual"] < 1e-9 * weight
    rotations = solution.diagnostics["joint_rotations_rad"]
    for name, k in placement.robot.joint_stiffness.items():
        assert k * result["spring_rotations"][name] == pytest.approx(
            k * rotations[name], abs=1e-6 * weight
        )
    # the springs matter here: the rigid-platform FE of the same legs gives other forces
    rigid = {k: v for k, v in structure.items() if k not in ("modules", "springs")}
    rigid["legs"] = [{k: v for k, v in leg.items() if k != "module"} for leg in structure["legs"]]
    rigid_forces = fe_reactions(
        rigid,
        solve(
            place(load_robot("hexapod"), load_terrain(terrain), at_xy=at),
            load=load if payload else None,
        ),
    )
    assert np.abs(rigid_forces - forces).max() > 1e-3 * weight


@pytest.mark.parametrize("support", [["RF", "LM", "RH"], ["LF", "RF", "LM", "RH", "LH"]])
def test_compliant_joints_match_fe_frame_on_support_subsets(support):
    placement = place(load_robot("hexapod_compliant"), load_terrain("rubble"), support=support)
    with warnings.catch_warnings():  # the tripod's springs turn beyond 0.05 rad: solve warns
        warnings.simplefilter("ignore", LegforceWarning)
        solution = solve(placement, "flexibility")
    forces = fe_reactions(json.loads(json.dumps(build_structure(placement).to_dict())), solution)
    np.testing.assert_allclose(
        solution.forces_world, forces, rtol=0, atol=1e-6 * solution.load.weight_N
    )
