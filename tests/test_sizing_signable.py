"""Issue 22's bar for `size`: every section it returns for the shipped hexapod (flat,
slope-10deg, stairs at 0.7,0, the tripod gait) stands in a leg frame whose buckling factor,
by an independent eigenvalue analysis with PyNite's matrices, is at least the safety factor;
meets yield with second-order moments and the least wall.

The issue's report: `size hexapod --terrain flat --material aluminium-6061-t6 --shape tube
--safety 2` returned a 2 x 0.2 mm tibia whose frame buckled at 0.087 times the weight.
"""

from __future__ import annotations

import numpy as np
import pytest
from helpers import run_cli

from legforce import load_robot, load_terrain, place, solve
from legforce.beams.frame_buckling import frame_buckling, load_point
from legforce.beams.internal import segment_forces
from legforce.beams.modes import MIN_WALL_M, mode_safeties
from legforce.beams.structure import build_structure

SAFETY = 2.0
CASES = {
    "flat": ("flat", {}, []),
    "slope": ("slope-10deg", {}, []),
    "stairs": ("stairs", {"at_xy": (0.7, 0.0)}, ["--at", "0.7,0"]),
}


def _size(capsys, tmp_path, terrain: str, *extra: str):
    code, _, err = run_cli(
        capsys, "size", "hexapod", "--terrain", terrain, "--material", "aluminium-6061-t6",
        "--shape", "tube", "--safety", str(SAFETY), "-o", str(tmp_path), *extra,
    )  # fmt: skip
    assert code == 0, err
    return load_robot(tmp_path / "hexapod_sized.yaml")


def _check_stances(robot, placements, independent: int) -> None:
    """Every stance's frame factor and every sized segment's modes at least S; the
    ``independent`` stances of least factor re-checked with PyNite."""
    from pynite_frame import pynite_buckling

    found = []
    for placement in placements:
        solution = solve(placement, "flexibility")
        structure = build_structure(placement)
        forces = np.array([solution.forces_world_by_foot[leg.foot] for leg in structure.legs])
        frame = frame_buckling(structure, forces, load_point(solution.load))
        assert frame.factor >= SAFETY
        found.append((frame.factor, structure, solution, forces))
        for leg, force in zip(structure.legs, forces, strict=True):
            for seg in leg.segments:
                if seg.section is None:
                    continue  # the coxa: no section by shape (in the frame only)
                rows = segment_forces(leg.foot, seg, leg.foot_point, force).resultants
                modes = mode_safeties(seg.section, seg.material, rows, frame.factor)
                assert modes.governing[1] >= SAFETY * (1 - 1e-9), (leg.foot, seg.name, modes)
                assert modes.wall_m >= MIN_WALL_M
    for factor, structure, solution, _ in sorted(found, key=lambda f: f[0])[:independent]:
        reference = pynite_buckling(
            structure.to_dict(), solution.load.reference, solution.load.wrench
        )["factor"]
        assert reference >= SAFETY
        # PyNite's platform, a star of stiff members, carries the rigid platform's own
        # second-order term only through its members' axial forces: within 1 % on three feet
        assert factor == pytest.approx(reference, rel=1e-2)


@pytest.mark.parametrize("case", sorted(CASES))
def test_sized_legs_stand_on_every_shipped_terrain(capsys, tmp_path, case):
    pytest.importorskip("Pynite", reason="PyNiteFEA (a test extra) is not installed")
    terrain, where, options = CASES[case]
    robot = _size(capsys, tmp_path, terrain, *options)
    tibia = robot.spec.legs[0].segments[2].section
    assert tibia["wall"] >= MIN_WALL_M
    _check_stances(robot, [place(robot, load_terrain(terrain), **where)], independent=1)


def test_sized_legs_stand_over_the_tripod_gait(capsys, tmp_path):
    pytest.importorskip("Pynite", reason="PyNiteFEA (a test extra) is not installed")
    from legforce.gait import GaitParameters, analyse_gait

    robot = _size(capsys, tmp_path, "flat", "--gait", "tripod", "--instants", "8")
    instants = analyse_gait(robot, load_terrain("flat"), "tripod", GaitParameters(instants=8),
                            batched=False)  # fmt: skip
    placements = [i.placement for i in instants if i.placement is not None]
    assert len(placements) == 8
    _check_stances(robot, placements, independent=2)


def test_sizing_over_an_envelope_meets_every_case(capsys, tmp_path):
    """`size --envelope`: every case (here a tripod's 2^3 foothold vertices at factor 1.5),
    re-solved on its own with the sized robot, meets the safety factor in every mode; the tubes
    are at least those of the nominal stance's sizing."""
    from legforce.beams.frame_buckling import load_point

    nominal = _size(capsys, tmp_path / "nominal", "flat", "--support", "LF,RM,LH")
    robot = _size(capsys, tmp_path / "envelope", "flat", "--support", "LF,RM,LH", "--envelope",
                  "--foothold-tolerance", "0,0,0.00005", "--dynamic-factor", "1.5")  # fmt: skip
    placement = place(robot, load_terrain("flat"), support=["LF", "RM", "LH"])
    least = np.inf
    for signs in np.array(np.meshgrid(*[[-1.0, 1.0]] * 3)).T.reshape(-1, 3):
        errors = {f: (0.0, 0.0, s * 5e-5 / 1.5) for f, s in zip(placement.support, signs,
                                                                 strict=True)}  # fmt: skip
        solution = solve(placement, "flexibility", foothold_errors=errors)
        structure = build_structure(placement)
        forces = 1.5 * np.array([solution.forces_world_by_foot[leg.foot] for leg in structure.legs])
        frame = frame_buckling(structure, forces, load_point(solution.load))
        assert frame.factor >= SAFETY
        for leg, force in zip(structure.legs, forces, strict=True):
            for seg in leg.segments:
                if seg.section is not None:
                    rows = segment_forces(leg.foot, seg, leg.foot_point, force).resultants
                    safety = mode_safeties(seg.section, seg.material, rows, frame.factor)
                    least = min(least, safety.governing[1])
    assert SAFETY * (1 - 1e-9) <= least <= SAFETY * 1.01
    for k in (1, 2):
        before = nominal.spec.legs[0].segments[k].section["outer_diameter"]
        assert robot.spec.legs[0].segments[k].section["outer_diameter"] >= before * (1 - 1e-6)
