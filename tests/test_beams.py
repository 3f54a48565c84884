"""Sections from shapes, materials, and the legs' internal forces and stresses (issue 11).

Closed forms (the tube's textbook properties, Saint-Venant's rectangle, Bredt's thin-walled
tube, a cantilever with a tip load) and an independent check: the internal forces against the
member end forces of the FE frame of tests/fe_frame.py (which imports nothing from legforce).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from fe_frame import solve_stance
from helpers import run_cli, sectioned_hexapod_file

from legforce import load_robot, load_terrain, place, solve
from legforce.beams.internal import internal_forces, segment_forces
from legforce.beams.structure import LegStructure, Segment, build_structure
from legforce.core.errors import InputError
from legforce.sections.materials import MATERIALS, material
from legforce.sections.shapes import rect, rect_tube, round_bar, section_from_shape, tube

ROOT = Path(__file__).resolve().parents[1]

#: the shipped hexapod with every segment given by shape (aluminium tubes): the middle and lower
#: tubes are the ones whose properties robots/hexapod.yaml lists by hand (20 x 2 mm and
#: 16 x 1.5 mm, E 70 GPa there); the upper one is legforce's choice for this test
SECTIONS = {
    "upper": {
        "section": {"shape": "tube", "outer_diameter": 0.025, "wall": 0.002},
        "material": "aluminium-7075-t6",
    },
    "middle": {
        "section": {"shape": "tube", "outer_diameter": 0.020, "wall": 0.002},
        "material": "aluminium-6061-t6",
    },
    "lower": {
        "section": {"shape": "tube", "outer_diameter": 0.016, "wall": 0.0015},
        "material": "steel-s355",
    },
}


@pytest.fixture(scope="module")
def sectioned_hexapod(tmp_path_factory):
    return sectioned_hexapod_file(tmp_path_factory.mktemp("robots"), SECTIONS)


# -- sections ------------------------------------------------------------------------------------
def test_tube_properties_against_the_textbook():
    """A = pi/4 (D^2 - d^2), I = pi/64 (D^4 - d^4), J = 2 I, W_t = J / (D/2): the numbers
    robots/hexapod.yaml gives by hand for its 16 x 1.5 and 20 x 2 mm tubes (4 digits)."""
    for (D, t), (area, second) in {
        (0.016, 0.0015): (6.833e-5, 1.815e-9),
        (0.020, 0.002): (1.131e-4, 4.637e-9),
    }.items():
        s = tube(D, t)
        assert s.A_m2 == pytest.approx(area, rel=5e-4)
        assert s.I_y_m4 == s.I_z_m4 == pytest.approx(second, rel=5e-4)
        assert s.J_m4 == pytest.approx(2 * second, rel=5e-4)
        assert s.W_t_m3 == pytest.approx(s.J_m4 / (D / 2), rel=1e-12)
        assert s.c_y_m == s.c_z_m == D / 2
    thin = tube(0.1, 1e-5)  # the thin-walled limit: I -> pi r^3 t, J -> 2 pi r^3 t
    r = (0.1 - 1e-5) / 2
    assert thin.I_y_m4 == pytest.approx(math.pi * r**3 * 1e-5, rel=1e-8)
    bar = round_bar(0.01)
    assert bar.I_y_m4 == pytest.approx(math.pi * 0.01**4 / 64, rel=1e-12)


@pytest.mark.parametrize(
    ("ratio", "beta", "alpha"),
    # Timoshenko and Goodier, Theory of Elasticity, table of the rectangle's torsion:
    # J = beta a b^3, tau_max = T / (alpha a b^2), a the long side
    [(1.0, 0.141, 0.208), (2.0, 0.229, 0.246), (4.0, 0.281, 0.282), (10.0, 0.312, 0.312)],
)
def test_solid_rectangle_torsion_against_saint_venant(ratio, beta, alpha):
    b = 0.01
    s = rect(ratio * b, b)
    assert s.J_m4 == pytest.approx(beta * ratio * b * b**3, rel=5e-3)
    assert s.W_t_m3 == pytest.approx(alpha * ratio * b * b**2, rel=5e-3)
    assert s.I_y_m4 == pytest.approx(ratio * b * b**3 / 12, rel=1e-12)  # b along y, h along z
    assert s.I_z_m4 == pytest.approx(b * (ratio * b) ** 3 / 12, rel=1e-12)


def test_rect_tube_is_the_rectangle_less_its_hole_with_bredts_torsion():
    b, h, t = 0.04, 0.06, 0.002
    s = rect_tube(b, h, t)
    assert s.A_m2 == pytest.approx(b * h - (b - 2 * t) * (h - 2 * t), rel=1e-12)
    assert s.I_y_m4 == pytest.approx((b * h**3 - (b - 2 * t) * (h - 2 * t) ** 3) / 12, rel=1e-12)
    mid = (b - t) * (h - t)
    assert s.J_m4 == pytest.approx(4 * mid**2 * t / (2 * (b - t) + 2 * (h - t)), rel=1e-12)
    assert s.W_t_m3 == pytest.approx(2 * mid * t, rel=1e-12)
    # a thin square tube against the round tube of the same wall length (both Bredt): J alike
    square = rect_tube(0.05, 0.05, 1e-4)
    assert square.J_m4 == pytest.approx((0.05 - 1e-4) ** 3 * 1e-4, rel=1e-12)


def test_direct_section_takes_fibre_distances_or_moduli():
    by_c = section_from_shape(
        {
            "shape": "direct",
            "A": 1e-4,
            "I_y": 2e-9,
            "I_z": 3e-9,
            "J": 4e-9,
            "c_y": 0.01,
            "c_z": 0.02,
        }
    )
    by_w = section_from_shape(
        {
            "shape": "direct",
            "A": 1e-4,
            "I_y": 2e-9,
            "I_z": 3e-9,
            "J": 4e-9,
            "W_y": 1e-7,
            "W_z": 3e-7,
        }
    )
    assert (by_w.c_z_m, by_w.c_y_m) == pytest.approx((by_c.c_z_m, by_c.c_y_m))


@pytest.mark.parametrize(
    ("spec", "needle"),
    [
        ({"shape": "tube", "outer_diameter": 0.02, "wall": 0.01}, "less than the outer radius"),
        ({"shape": "tube", "outer_diameter": 0.0, "wall": 0.001}, "positive length"),
        ({"shape": "rect", "b": -0.01, "h": 0.02}, "positive length"),
        ({"shape": "rect_tube", "b": 0.02, "h": 0.03, "wall": 0.01}, "half the shorter side"),
        ({"shape": "tube", "d": 0.02}, "give exactly outer_diameter, wall"),
        ({"shape": "hexagon", "d": 0.02}, "not one of"),
        ({"shape": "direct", "A": 1e-4, "I_y": 1e-9, "I_z": 1e-9, "J": 2e-9}, "c_y, c_z"),
    ],
)
def test_bad_sections_say_what_is_wrong(spec, needle):
    with pytest.raises(InputError, match=needle):
        section_from_shape(spec)


def test_materials_carry_their_sources_and_unknown_names_list_the_shipped():
    assert {
        "aluminium-6061-t6",
        "aluminium-7075-t6",
        "steel-s355",
        "cfrp-tube",
        "pa12-printed",
    } <= (set(MATERIALS))
    for m in MATERIALS.values():
        assert m.source and 0 < m.allowable_Pa < m.E_Pa and 0 < m.G_Pa < m.E_Pa
    with pytest.raises(InputError, match="shipped: aluminium-6061-t6, aluminium-7075-t6"):
        material("titanium")


# -- internal forces -----------------------------------------------------------------------------
def test_cantilever_with_a_tip_load():
    """A segment along x clamped at its start, a force -F z at its tip: M_y = F (L - s), V_z =
    -F, no axial force or torsion; the tip deflection F L^3 / (3 EI) (the structure's Mohr
    integral); on a tube the stress at the root M c / I."""
    L, F = 0.2, 30.0
    sec, mat = tube(0.016, 0.0015), material("aluminium-6061-t6")
    segment = Segment(
        "upper", np.zeros(3), np.array([L, 0.0, 0.0]), np.array([0.0, 1.0, 0.0]),
        EI_y=mat.E_Pa * sec.I_y_m4, EI_z=mat.E_Pa * sec.I_z_m4, GI_x=mat.G_Pa * sec.J_m4, EA=None,
        section=sec, material=mat,
    )  # fmt: skip
    forces = segment_forces("LF", segment, segment.end, np.array([0.0, 0.0, -F]))
    np.testing.assert_allclose(forces.s_m, np.linspace(0, L, 5))
    np.testing.assert_allclose(forces.resultants[:, 4], F * (L - forces.s_m), atol=1e-12)
    np.testing.assert_allclose(forces.resultants[:, 2], -F)
    np.testing.assert_allclose(forces.resultants[:, [0, 1, 3, 5]], 0.0, atol=1e-12)
    leg = LegStructure("LF", (segment,), segment.end, np.eye(3))
    tip = leg.compliance()[2, 2] * F  # the closed-form Mohr integral of the tip
    assert tip == pytest.approx(F * L**3 / (3 * segment.EI_y), rel=1e-12)
    assert forces.sigma_vm_Pa[0] == pytest.approx(F * L * sec.c_y_m / sec.I_y_m4, rel=1e-12)
    assert forces.safety[0] == pytest.approx(mat.allowable_Pa / forces.sigma_vm_Pa[0])
    assert forces.sigma_vm_Pa[-1] == 0 and math.isinf(forces.safety[-1])


def test_a_torque_and_an_axial_pull_on_a_tube():
    """Torsion T r / J and tension N / A combine by von Mises: sqrt(sigma^2 + 3 tau^2)."""
    sec = tube(0.02, 0.002)
    resultants = np.array([[500.0, 0, 0, 2.0, 0, 0]])
    from legforce.beams.internal import von_mises

    sigma, tau = 500.0 / sec.A_m2, 2.0 * 0.01 / sec.J_m4
    assert von_mises(sec, resultants)[0] == pytest.approx(math.sqrt(sigma**2 + 3 * tau**2))


@pytest.mark.parametrize(("terrain", "at"), [("flat", (0.0, 0.0)), ("stairs", (0.7, 0.0))])
def test_internal_forces_match_the_fe_frames_member_end_forces(sectioned_hexapod, terrain, at):
    """Each segment's resultants at both ends equal the forces the FE frame's nodes exert on
    its element (the proximal node's with the sign turned: the distal part's action on the
    proximal), with the FE frame's own foot reactions, to 1e-9 of the weight (forces) and of
    the weight times a metre (moments); the flexibility forces are the FE frame's to 1e-6."""
    placement = place(load_robot(sectioned_hexapod), load_terrain(terrain), at_xy=at)
    solution = solve(placement, "flexibility")
    structure = build_structure(placement)
    data = json.loads(json.dumps(structure.to_dict()))
    fe = solve_stance(
        data,
        {
            "point": solution.load.reference.tolist(),
            "force": solution.load.force.tolist(),
            "moment": solution.load.moment.tolist(),
        },
    )
    weight = solution.load.weight_N
    reactions = {foot: np.array(r) for foot, r in fe["reactions"].items()}
    ours = internal_forces(structure, reactions)
    compared = 0
    for leg in structure.legs:
        mine = [s for s in ours.segments if s.foot == leg.foot]
        for segment, result, end_forces in zip(
            leg.segments, mine, fe["member_end_forces"][leg.foot], strict=True
        ):
            axes = segment.axes
            e = np.asarray(end_forces)
            start = -np.r_[axes @ e[0:3], axes @ e[3:6]]
            end = np.r_[axes @ e[6:9], axes @ e[9:12]]
            scale = np.r_[np.full(3, weight), np.full(3, weight * 1.0)]
            assert np.all(np.abs(result.resultants[0] - start) <= 1e-9 * scale)
            assert np.all(np.abs(result.resultants[-1] - end) <= 1e-9 * scale)
            compared += 1
        assert np.abs(reactions[leg.foot] - solution.forces_world[
            solution.contacts.names.index(leg.foot)]).max() <= 1e-6 * weight  # fmt: skip
    assert compared == 3 * len(structure.legs)


def test_solve_json_carries_the_internal_forces(sectioned_hexapod, capsys):
    code, out, err = run_cli(capsys, "solve", str(sectioned_hexapod), "--terrain", "flat", "--json")
    assert code == 0, err
    internal = json.loads(out)["internal"]
    assert internal["units"]["sigma_vm"] == "Pa" and internal["units"]["My"] == "N m"
    assert set(internal["legs"]) == {"LF", "RF", "LM", "RM", "LH", "RH"}
    safeties = []
    for segments in internal["legs"].values():
        assert [s["segment"] for s in segments] == ["upper", "middle", "lower"]
        for seg in segments:
            assert len(seg["stations"]) == 5
            for station in seg["stations"]:
                values = [v for k, v in station.items() if v is not None]
                assert all(math.isfinite(v) for v in values)
                if station["safety"] is not None:
                    safeties.append(station["safety"])
    critical = internal["critical"]
    assert critical["safety"] == pytest.approx(min(safeties))
    assert critical["sigma_vm"] > 0


def test_a_robot_without_shaped_sections_has_forces_but_no_stresses(capsys):
    """The minipod gives only stiffnesses (no section, no material): resultants, no stresses;
    the hexapod's coxa (EI given directly) likewise beside its sectioned femur and tibia."""
    code, out, err = run_cli(capsys, "solve", "minipod", "--terrain", "flat", "--json")
    assert code == 0, err
    internal = json.loads(out)["internal"]
    legs = internal["legs"]
    station = next(iter(legs.values()))[0]["stations"][0]
    assert "sigma_vm" not in station and "critical" not in internal
    assert math.isfinite(station["Mz"])
    code, out, err = run_cli(capsys, "solve", "hexapod", "--terrain", "flat", "--json")
    assert code == 0, err
    internal = json.loads(out)["internal"]
    upper, middle = internal["legs"]["LF"][0], internal["legs"]["LF"][1]
    assert "sigma_vm" not in upper["stations"][0] and "sigma_vm" in middle["stations"][0]
    assert internal["critical"]["segment"] in ("middle", "lower")


@pytest.mark.parametrize(
    ("replacement", "needle"),
    [
        ("section: {shape: tube, outer_diameter: 0.016, wall: 0.009}, material: steel-s355}",
         "legs[0].segments[0]: section tube: wall 0.009 m must be less than the outer radius"),
        ("section: {shape: tube, outer_diameter: -0.016, wall: 0.001}, material: steel-s355}",
         "outer_diameter must be a positive length"),
        ("section: {shape: tube, outer_diameter: 0.016, wall: 0.001}, material: titanium}",
         "unknown material 'titanium'; shipped: aluminium-6061-t6"),
        ("section: {shape: tube, outer_diameter: 0.016, wall: 0.001}, material: {E: 7.0e10, "
         "G: 2.6e10, density: 2700, allowable: 0}}", "allowable_Pa must be positive"),
        ("section: {shape: tube, outer_diameter: 0.016, wall: 0.001}}",
         "section and material go together"),
    ],
)  # fmt: skip
def test_bad_sections_in_a_description_exit_2_with_one_line(tmp_path, capsys, replacement, needle):
    text = (ROOT / "robots" / "hexapod.yaml").read_text()
    path = tmp_path / "bad.yaml"
    path.write_text(text.replace("EI_y: 800, EI_z: 800, GI_x: 600}", replacement))
    before = path.read_text()
    code, out, err = run_cli(capsys, "solve", str(path), "--terrain", "flat")
    assert code == 2 and out == ""
    assert len(err.strip().splitlines()) == 1 and needle in err, err
    assert "Traceback" not in err and path.read_text() == before


def test_segment_beams_fields_are_the_segments_after_its_geometry():
    """build_structure passes a SegmentBeam positionally after a segment's name and geometry:
    their fields must stay in the same order."""
    import dataclasses

    from legforce.beams.structure import Segment
    from legforce.robot.foot import SegmentBeam

    fields = [f.name for f in dataclasses.fields(Segment)]
    assert fields[:4] == ["name", "start", "end", "y_axis"]
    assert tuple(fields[4:]) == SegmentBeam._fields
