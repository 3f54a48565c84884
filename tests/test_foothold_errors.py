"""Imposed foothold displacements (foothold errors, settlement) and the normal-force sensitivity
dN_i/dh_j (issue 11, deliverable 4): the force method against the displacement method and both
against the FE frame's enforced support displacements (tests/fe_frame.py, which imports nothing
from legforce), a hand calculation, Maxwell-Betti reciprocity and equilibrium, and bad input."""

from __future__ import annotations

import json

import numpy as np
import pytest
from fe_frame import solve_stance
from helpers import run_cli

from legforce import load_robot, load_terrain, place, solve
from legforce.beams.structure import (
    LegStructure,
    Segment,
    StanceStructure,
    TerrainCompliance,
    build_structure,
)
from legforce.forces.flexibility import solve_flexibility
from legforce.forces.stiffness import solve_stiffness
from legforce.stance.contacts import ContactSet
from legforce.stance.load import StanceLoad


@pytest.mark.parametrize(
    ("terrain", "at", "errors"),
    [
        ("flat", (0.0, 0.0), {"LF": (0.0, 0.0, -0.002)}),
        ("stairs", (0.7, 0.0), {"RM": (0.001, -0.0005, 0.0015), "LH": (0.0, 0.0, -0.001)}),
        ("wavy", (0.3, -0.2), {"RF": (0.0, 0.0, -0.003)}),
    ],
)
def test_flexibility_equals_stiffness_under_foothold_errors(hexapod, terrain, at, errors):
    placement = place(hexapod, load_terrain(terrain), at_xy=at)
    flexibility = solve(placement, "flexibility", foothold_errors=errors)
    stiffness = solve(placement, "stiffness", foothold_errors=errors)
    weight = flexibility.load.weight_N
    np.testing.assert_allclose(
        flexibility.forces_world, stiffness.forces_world, rtol=0, atol=1e-9 * weight
    )
    plain = solve(placement, "flexibility")
    assert np.abs(flexibility.forces_world - plain.forces_world).max() > 1.0  # it matters
    assert flexibility.residual.relative < 1e-12  # settlements are self-equilibrated


#: LF 2 mm low and RM 1 mm sideways (t2), and a third foot displaced along all three axes
_TWO = {"LF": (0.0, 0.0, -0.002), "RM": (0.0, 0.001, 0.0)}
_THREE = {**_TWO, "RH": (0.0005, -0.0005, 0.001)}
_SPRINGS = TerrainCompliance(k_n=2.0e5, k_t=1.0e5)


@pytest.mark.parametrize(
    ("robot", "terrain", "errors", "springs"),
    [
        ("hexapod", "flat", {"LF": (0.0, 0.0, -0.002)}, None),
        ("hexapod", "flat", _TWO, None),
        ("hexapod", "slope-10deg", _TWO, None),
        ("hexapod", "slope-10deg", _THREE, None),
        ("hexapod", "flat", _TWO, _SPRINGS),
        ("hexapod", "slope-10deg", _THREE, _SPRINGS),
        ("hexapod_compliant", "flat", _TWO, None),
        ("hexapod_compliant", "slope-10deg", _TWO, _SPRINGS),
    ],
)
def test_foothold_errors_are_the_fe_frames_enforced_displacements(robot, terrain, errors, springs):
    """The FE frame with each foothold displaced by ``R d`` (its fixed DOFs prescribed exactly,
    or the ground end of its terrain springs) has the support reactions of the flexibility and
    the stiffness method to 1e-6 of the weight (measured: 1e-11 or better), and the two
    methods agree to 1e-9 (measured: 2e-14 or better)."""
    placement = place(load_robot(robot), load_terrain(terrain))
    flexibility = solve(
        placement, "flexibility", terrain_compliance=springs, foothold_errors=errors
    )
    stiffness = solve(placement, "stiffness", terrain_compliance=springs, foothold_errors=errors)
    applied = flexibility.load
    load = {
        "point": applied.reference.tolist(),
        "force": applied.force.tolist(),
        "moment": applied.moment.tolist(),
    }
    if applied.parts:  # compliant inter-module joints: the load split by module
        load["parts"] = [part.to_dict() for part in applied.parts]
    structure = json.loads(json.dumps(build_structure(placement, springs).to_dict()))
    contacts = flexibility.contacts
    frames = dict(zip(contacts.names, contacts.rotations, strict=True))
    fe = solve_stance(structure, load, contact_frames=frames, foothold_errors=errors)
    reactions = np.array([fe["reactions"][name] for name in contacts.names])
    weight = applied.weight_N
    atol = 1e-6 * weight
    np.testing.assert_allclose(flexibility.forces_world, reactions, rtol=0, atol=atol)
    np.testing.assert_allclose(stiffness.forces_world, reactions, rtol=0, atol=atol)
    np.testing.assert_allclose(
        flexibility.forces_world, stiffness.forces_world, rtol=0, atol=1e-9 * weight
    )
    assert fe["residual"] < 1e-9 * weight
    # the errors matter (tens of newtons), and the FE's feet moved as prescribed: by R d, less
    # the terrain springs' compression C_t f
    plain = solve(placement, "flexibility", terrain_compliance=springs)
    assert np.abs(plain.forces_world - reactions).max() > 0.05 * weight
    for k, name in enumerate(contacts.names):
        R = contacts.rotations[k]
        moved = R @ np.asarray(errors.get(name, (0.0, 0.0, 0.0)))
        if springs is not None:
            compliance = np.diag([1 / springs.k_t, 1 / springs.k_t, 1 / springs.k_n])
            moved = moved - R @ compliance @ R.T @ reactions[k]
        np.testing.assert_allclose(fe["foot_displacements"][name], moved, rtol=0, atol=1e-12)


def test_the_issues_independent_frame_model_of_lf_2_mm_low(hexapod):
    """The issue's independent frame model: the hexapod on flat ground with LF placed 2 mm
    low gives LF a normal force of -140 N (the pinned foot would pull the ground)."""
    placement = place(hexapod, load_terrain("flat"))
    solution = solve(placement, "flexibility", foothold_errors={"LF": (0.0, 0.0, -0.002)})
    lf = solution.feet[solution.contacts.names.index("LF")]
    assert pytest.approx(-140.0, abs=1.0) == lf.N


def _vertical_legs(EA: float, half_side: float, height: float):
    """Four identical straight vertical legs under a square platform, feet pinned on flat
    ground, and a load of 100 N down at the square's centre."""
    names = ("LF", "RF", "LH", "RH")
    corners = np.array([[1, 1], [1, -1], [-1, 1], [-1, -1]], dtype=float) * half_side
    legs = []
    for name, (x, y) in zip(names, corners, strict=True):
        hip, foot = np.array([x, y, height]), np.array([x, y, 0.0])
        segment = Segment(
            "upper", hip, foot, np.array([0.0, 1.0, 0.0]),
            EI_y=50.0, EI_z=50.0, GI_x=40.0, EA=EA,
        )  # fmt: skip
        legs.append(LegStructure(name, (segment,), foot, np.eye(3)))
    contacts = ContactSet(
        names,
        np.column_stack([corners, np.zeros(4)]),
        np.repeat(np.eye(3)[None], 4, axis=0),
        np.full(4, 0.6),
    )
    load = StanceLoad(
        weight_N=100.0,
        com=np.array([0.0, 0.0, height]),
        gravity=np.array([0.0, 0.0, -9.81]),
        force=np.array([0.0, 0.0, -100.0]),
        moment=np.zeros(3),
        reference=np.array([0.0, 0.0, height]),
    )
    return contacts, load, StanceStructure(tuple(legs))


@pytest.mark.parametrize("method", [solve_flexibility, solve_stiffness])
def test_a_symmetric_four_foot_stance_with_one_foot_1_mm_low(method):
    """Hand calculation: four vertical legs of axial stiffness k = EA / L at the corners of a
    square. A rigid platform moves in z and tilts, so only the imposed displacement's twist
    part (-1, +1, +1, -1) / 4 deforms the legs: LF 1 mm low changes the normal forces by
    k delta / 4 times (-1, +1, +1, -1) (LF and the diagonal RH lose, RF and LH gain), with no
    tangential force; the weight stays shared equally (25 N each)."""
    EA, L, delta = 2.0e5, 0.2, 1e-3
    contacts, load, structure = _vertical_legs(EA, 0.15, L)
    imposed = np.zeros((4, 3))
    imposed[0, 2] = -delta
    forces, _ = method(contacts, load, structure, imposed=imposed)
    k = EA / L
    expected = 25.0 + k * delta / 4 * np.array([-1.0, 1.0, 1.0, -1.0])
    np.testing.assert_allclose(forces[:, 2], expected, rtol=1e-9)
    np.testing.assert_allclose(forces[:, :2], 0.0, atol=1e-9 * 100.0)


def test_the_sensitivity_is_reciprocal_self_equilibrated_and_linear(hexapod):
    """dN_i/dh_j [N/mm]: symmetric (Maxwell-Betti), each column sums to zero on flat ground
    (a settlement adds no load), and a column is the normal forces' change when that foot
    stands 1 mm low (the model is linear)."""
    placement = place(hexapod, load_terrain("flat"))
    plain = solve(placement, "flexibility")
    S = np.array(plain.diagnostics["sensitivity_N_per_mm"])
    weight = plain.load.weight_N
    assert S.shape == (6, 6)
    np.testing.assert_allclose(S, S.T, rtol=0, atol=1e-9 * weight)
    np.testing.assert_allclose(S.sum(axis=0), 0.0, atol=1e-9 * weight)
    normals = np.array([f.N for f in plain.feet])
    for j, foot in enumerate(plain.contacts.names):
        low = solve(placement, "flexibility", foothold_errors={foot: (0.0, 0.0, -1e-3)})
        change = np.array([f.N for f in low.feet]) - normals
        np.testing.assert_allclose(change, S[:, j], rtol=0, atol=1e-9 * weight)
    assert np.all(np.diag(S) < 0)  # a foot standing low unloads itself


def test_solve_reports_the_errors_and_the_largest_sensitivity(capsys):
    code, out, err = run_cli(
        capsys, "solve", "hexapod", "--terrain", "flat", "--foothold-error", "LF=0,0,-0.002"
    )
    assert code == 0, err
    assert "foothold errors (t1, t2, n) [m]: LF (0, 0, -0.002)" in out
    assert "largest normal-force sensitivity:" in out and "N per mm" in out
    code, out, err = run_cli(
        capsys, "solve", "hexapod", "--terrain", "flat", "--method", "stiffness",
        "--foothold-error", "LF=0,0,-0.002",
    )  # fmt: skip
    assert code == 0, err
    assert "foothold errors (t1, t2, n) [m]: LF (0, 0, -0.002)" in out
    code, out, err = run_cli(
        capsys, "solve", "hexapod", "--terrain", "flat", "--json",
        "--foothold-error", "LF=0,0,-0.002", "--foothold-error", "RH=0,0,0.001",
    )  # fmt: skip
    assert code == 0, err
    doc = json.loads(out)
    assert doc["diagnostics"]["foothold_errors_m"] == {
        "LF": [0.0, 0.0, -0.002],
        "RH": [0.0, 0.0, 0.001],
    }
    assert len(doc["diagnostics"]["sensitivity_N_per_mm"]) == 6


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["--foothold-error", "XX=0,0,-0.002"], "foothold error on foot XX, which is not in"),
        (["--method", "qp", "--foothold-error", "LF=0,0,-0.002"], "need an elastic method"),
        (["--foothold-error", "LF=0,0"], "expected 3 comma-separated numbers"),
        (["--foothold-error", "0,0,-0.002"], "expected FOOT=T1,T2,N"),
        (["--foothold-error", "LF=0,0,-1"], "the linear model takes at most"),
        (["--support", "LF,RF,LM,RM,LH", "--foothold-error", "RH=0,0,-0.001"], "not in support"),
    ],
)
def test_bad_foothold_errors_exit_2_with_one_line(capsys, args, needle):
    code, out, err = run_cli(capsys, "solve", "hexapod", "--terrain", "flat", *args)
    assert code == 2 and out == ""
    assert len(err.strip().splitlines()) == 1 and needle in err, err


def test_flexibility_equals_stiffness_on_the_quadruped():
    """Four feet (3 n - 6 = 6 redundants): the two methods agree under a foothold error too."""
    robot = load_robot("quadruped")
    placement = place(robot, load_terrain("flat"))
    a = solve(placement, "flexibility", foothold_errors={"LF": (0.0, 0.0, -0.001)})
    b = solve(placement, "stiffness", foothold_errors={"LF": (0.0, 0.0, -0.001)})
    np.testing.assert_allclose(a.forces_world, b.forces_world, rtol=0, atol=1e-9 * a.load.weight_N)
