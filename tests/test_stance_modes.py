"""Every failure mode in `solve --json` and the report (issue 22, part 3)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from helpers import run_cli

from legforce import load_robot, load_terrain, place, solve
from legforce.beams.frame_buckling import frame_buckling, load_point
from legforce.beams.modes import MODES
from legforce.beams.structure import build_structure

ROBOTS = Path(__file__).resolve().parents[1] / "robots"


def test_solve_json_carries_the_frame_and_every_segments_modes(capsys):
    code, out, err = run_cli(capsys, "solve", "hexapod", "--terrain", "slope-10deg", "--json")
    assert code == 0, err
    document = json.loads(out)
    json.dumps(document, allow_nan=False)  # every number finite
    modes = document["failure_modes"]
    placement = place(load_robot("hexapod"), load_terrain("slope-10deg"))
    solution = solve(placement, "flexibility")
    structure = build_structure(placement)
    forces = np.array([solution.forces_world_by_foot[leg.foot] for leg in structure.legs])
    factor = frame_buckling(structure, forces, load_point(solution.load)).factor
    assert modes["frame_buckling"]["factor"] == pytest.approx(factor, rel=1e-9)
    assert modes["modes"] == list(MODES)
    assert len(modes["segments"]) == 18
    assert sorted(modes["unchecked"]) == sorted(f"{leg}.upper" for leg in
                                                ("LF", "RF", "LM", "RM", "LH", "RH"))  # fmt: skip
    checked = [s for s in modes["segments"] if s["checked"]]
    assert all(s["unchecked_modes"] == ["local_wall"] for s in checked)  # direct sections
    worst = min(checked, key=lambda s: s["safety"])
    assert modes["governing"] == worst
    for seg in checked:  # the governing mode is the least of the checked ones
        values = [v for k, v in seg["modes"].items() if v is not None]
        assert seg["safety"] == pytest.approx(min(values))
        assert seg["safety"] <= seg["modes"]["yield"]


@pytest.mark.parametrize("flag", ["--modes", "--internal"])
def test_solve_modes_prints_the_json_safety_factors(capsys, flag):
    """``solve --modes`` (alias ``--internal``): one row per segment whose cells are the JSON's
    safety factors, rounded as printed; the unchecked coxae and the unchecked modes named."""
    code, out, err = run_cli(capsys, "solve", "hexapod", "--terrain", "rubble", flag)
    assert code == 0, err
    code, js, err = run_cli(capsys, "solve", "hexapod", "--terrain", "rubble", "--json")
    assert code == 0, err
    modes = json.loads(js)["failure_modes"]
    rows = {line.split()[0]: line.split() for line in out.splitlines() if "." in line[:10]}
    frame = modes["frame_buckling"]["factor"]
    assert f"leg frame buckling factor {frame:.4g} [-]" in out
    for seg in modes["segments"]:
        row = rows[f"{seg['foot']}.{seg['segment']}"]
        if not seg["checked"]:
            assert row[1:] == ["-"] * len(modes["modes"]) + ["no", "section:", "unchecked"]
            continue
        for k, mode in enumerate(modes["modes"], start=1):
            value = seg["modes"][mode]
            if mode in seg["unchecked_modes"]:
                assert row[k] == "n/a"
            elif value is None:
                assert row[k] == "inf"
            else:
                assert float(row[k]) == pytest.approx(value, abs=0.006)
        assert row[-1] == seg["governing_mode"]
    assert "not checked: fatigue" in out


def test_the_report_shows_every_mode_and_what_is_unchecked(capsys, tmp_path):
    code, _, err = run_cli(capsys, "report", "hexapod", "--terrain", "flat", "-o", str(tmp_path))
    assert code == 0, err
    text = (tmp_path / "report.md").read_text()
    assert "## Leg segments: every failure mode (safety factors [-])" in text
    assert "Leg frame buckling factor" in text
    assert "no section: unchecked" in text and "Not checked: fatigue" in text
    document = json.loads((tmp_path / "report.json").read_text())
    assert document["failure_modes"]["frame_buckling"]["factor"] > 1


def test_a_sized_robot_solves_to_its_sizing_safety(capsys, tmp_path):
    """`size`'s verdict and `solve`'s modes agree: the sized robot's least safety over every
    mode is the sizing's safety factor, within its band."""
    code, _, err = run_cli(
        capsys, "size", "hexapod", "--terrain", "flat", "--material", "aluminium-6061-t6",
        "--shape", "tube", "--safety", "2", "-o", str(tmp_path),
    )  # fmt: skip
    assert code == 0, err
    sized = str(tmp_path / "hexapod_sized.yaml")
    code, out, err = run_cli(capsys, "solve", sized, "--terrain", "flat", "--json")
    assert code == 0, err
    governing = json.loads(out)["failure_modes"]["governing"]
    assert 2.0 * (1 - 1e-9) <= governing["safety"] <= 2.0 * 1.01
    report = json.loads((tmp_path / "sizing.json").read_text())
    by_key = {s["key"]: s for s in report["segments"]}
    assert governing["governing_mode"] == by_key[governing["segment"]]["governing_mode"]


def test_one_bisection_for_the_stance_equals_each_segment_on_its_own(tmp_path):
    """`stance_modes` checks every segment's stations in one batch of mixed sections (the
    hexapod's direct middle segments beside tube lower segments, with walls); each segment's
    modes equal `mode_safeties` on that segment alone."""
    from legforce.beams.internal import segment_forces
    from legforce.beams.modes import mode_safeties
    from legforce.beams.stance_modes import stance_modes

    text = (ROBOTS / "hexapod.yaml").read_text()
    direct = """section: {shape: direct, A: 6.833e-5, I_y: 1.815e-9, I_z: 1.815e-9, J: 3.630e-9,
                   c_y: 0.008, c_z: 0.008}"""
    assert direct in text
    mixed = tmp_path / "hexapod_tubes.yaml"
    mixed.write_text(
        text.replace(direct, "section: {shape: tube, outer_diameter: 0.016, wall: 0.0015}")
    )
    placement = place(load_robot(str(mixed)), load_terrain("slope-10deg"))
    solution = solve(placement, "flexibility")
    structure = build_structure(placement)
    found = stance_modes(structure, solution.forces_world_by_foot, load_point(solution.load))
    shapes = set()
    by_name = {(s.foot, s.segment): s for s in found.segments}
    for leg in structure.legs:
        force = solution.forces_world_by_foot[leg.foot]
        for seg in leg.segments:
            if seg.section is None:
                assert by_name[leg.foot, seg.name].modes is None
                continue
            shapes.add(seg.section.shape)
            rows = segment_forces(leg.foot, seg, leg.foot_point, force).resultants
            alone = mode_safeties(seg.section, seg.material, rows, found.frame.factor)
            batched = by_name[leg.foot, seg.name]
            assert batched.modes.keys() == alone.by_mode.keys()
            for mode, value in alone.by_mode.items():
                assert batched.modes[mode] == (
                    None if value is None else pytest.approx(value, rel=1e-12)
                ), (leg.foot, seg.name, mode)
    assert len(shapes) >= 2  # the batch mixed sections
