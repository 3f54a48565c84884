"""The force table explains itself (issue 25, item 1): its legend under it, and a note for each
surprising answer (a pulling foot, a foot that carries almost nothing, a high friction use on
gentle ground), in the CLI's table, the JSON and the Markdown report."""

from __future__ import annotations

import dataclasses
import json

import pytest
from helpers import run_cli

from legforce import load_robot, load_terrain, place, solve
from legforce.report.notes import (
    FORCE_LEGEND,
    GENTLE_SLOPE_DEG,
    HIGH_FRICTION_USE,
    LIGHT_SHARE,
    STABILITY_LEGEND,
    force_notes,
)


@pytest.fixture(scope="module")
def slope_stance():
    return place(load_robot("hexapod"), load_terrain("slope-10deg"))


def _with_foot(solution, index: int, **changes):
    """``solution`` with foot ``index``'s fields changed (the notes read only the feet)."""
    feet = list(solution.feet)
    feet[index] = dataclasses.replace(feet[index], **changes)
    return dataclasses.replace(solution, feet=tuple(feet))


def test_high_friction_use_on_a_gentle_slope_is_explained(slope_stance):
    solution = solve(slope_stance, "flexibility")
    notes = force_notes(solution)
    assert len(notes) == 1
    top = max(solution.feet, key=lambda f: f.friction_use)
    assert top.friction_use > HIGH_FRICTION_USE
    assert f"T/muN reaches {top.friction_use:.3f} at {top.name}" in notes[0]
    assert "tilted only 10.0 deg" in notes[0]
    assert "--method qp --objective min-friction" in notes[0]


def test_the_answer_of_a_qp_or_of_the_unilateral_method_gets_no_note(slope_stance):
    for method in ("qp", "elastic-friction"):
        assert force_notes(solve(slope_stance, method)) == []


def test_steep_ground_needs_its_friction_without_a_note(slope_stance):
    solution = solve(slope_stance, "flexibility")
    k = max(range(len(solution.feet)), key=lambda i: solution.feet[i].friction_use)
    steep = [0.0, -0.5, 0.866]  # 30 degrees from the vertical
    assert GENTLE_SLOPE_DEG < 30.0 < 90.0  # the steep normal is past the threshold
    notes = force_notes(_with_foot(solution, k, normal=steep))
    mirror = "RF" if solution.feet[k].name == "LF" else "LF"  # the slope's other front foot
    assert len(notes) == 1 and f"at {mirror} on ground tilted only 10.0 deg" in notes[0]


def test_a_pulling_foot_and_a_foot_that_carries_nothing_are_named(slope_stance):
    solution = solve(slope_stance, "flexibility")
    even = solution.load.weight_N / len(solution.feet)
    pulled = _with_foot(solution, 2, N=-3.0, lift_off=True, friction_use=0.1)
    light = _with_foot(pulled, 4, N=0.5 * LIGHT_SHARE * even, friction_use=0.1)
    notes = force_notes(light)
    assert notes[0].startswith(f"note: {solution.feet[2].name} pulls the ground (N = -3 N)")
    assert notes[1].startswith(f"note: {solution.feet[4].name} carries almost nothing")
    assert "0.5 % of an even share W/6" in notes[1]
    heavier = _with_foot(pulled, 4, N=2.0 * LIGHT_SHARE * even, friction_use=0.1)
    assert not any("carries almost nothing" in n for n in force_notes(heavier))


def test_the_cli_table_has_its_legend_and_its_note_within_100_columns(capsys):
    code, out, _ = run_cli(capsys, "solve", "hexapod", "--terrain", "slope-10deg")
    assert code == 0
    assert all(len(line) <= 100 for line in out.splitlines())
    joined = " ".join(out.split())
    assert " ".join(FORCE_LEGEND.split()) in joined
    assert "note: T/muN reaches 0.988 at LF (and 1 more) on ground tilted only 10.0 deg" in joined
    table_end = out.index("RH ")
    assert out.index("Fx Fy Fz:") > table_end and out.index("note:") > out.index("Fx Fy Fz:")


def test_the_json_and_the_report_carry_the_notes(capsys, tmp_path):
    code, out, _ = run_cli(capsys, "solve", "hexapod", "--terrain", "slope-10deg", "--json")
    assert code == 0
    notes = json.loads(out)["notes"]
    assert len(notes) == 1 and notes[0].startswith("note: T/muN reaches 0.988 at LF")
    code, _, _ = run_cli(
        capsys, "report", "hexapod", "--terrain", "slope-10deg", "-o", str(tmp_path / "r")
    )
    assert code == 0
    (page,) = (tmp_path / "r").glob("*.md")
    text = page.read_text()
    assert FORCE_LEGEND in text and "* note: T/muN reaches 0.988 at LF" in text


@pytest.mark.parametrize(
    ("argv", "inner"),
    [
        (["hexapod", "--terrain", "slope-10deg"], "LM, RM"),  # middle feet on the side edges
        (["quadruped", "--terrain", "flat"], None),  # every foot a corner
    ],
)
def test_the_stability_table_has_its_legend_and_names_the_feet_inside(capsys, argv, inner):
    code, out, err = run_cli(capsys, "stability", *argv)
    assert code == 0, err
    lines = out.splitlines()
    polygon = next(line for line in lines if line.startswith("support polygon: "))
    if inner is None:
        assert "inside or on its edges" not in polygon
    else:
        assert polygon.endswith(f"(inside or on its edges: {inner})")
    text = " ".join(out.split())
    assert " ".join(STABILITY_LEGEND.split()) in text
    assert all(len(line) <= 100 for line in lines)
    # every margin the table prints is named in the legend
    margins = [line.split()[0] for line in lines if line.startswith("  ")]
    assert margins and all(f"{m}:" in STABILITY_LEGEND for m in margins)
