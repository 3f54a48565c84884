"""Sections estimated from URDF links (issue 13, deliverable 4): ``legs: {estimate: ...}`` and
``--estimate-sections``.

Checks: the estimated tube against a hand calculation (thick tube matching a link's mass and
axial inertia), its mass and axial inertia recomputed from the section's own area and second
moments (legforce.sections.shapes, an independent formula), the two fallbacks (solid bar,
diameter capped at the length), the segment axis taken from the joint origins on an oblique
synthetic link, and the flexibility method on the minipod with estimated sections against the
stiffness method. Bad input: one line, exit 2.
"""

from __future__ import annotations

import math
import warnings
from pathlib import Path

import numpy as np
import pytest
from helpers import run_cli, shipped, write_yaml
from hypothesis import given, seed, settings
from hypothesis import strategies as st

from legforce import load_terrain, place, solve
from legforce.core.errors import DescriptionError, InputError, LegforceWarning
from legforce.core.library import data_dir
from legforce.robot.load import robot_from_dict
from legforce.sections.estimate import MAX_DIAMETER_TO_LENGTH, estimate_tube, link_axial_inertia
from legforce.sections.materials import material
from legforce.sections.shapes import section_from_shape

AL = material("aluminium-6061-t6")  # density 2700 kg/m^3
ESTIMATE = {"estimate": {"material": "aluminium-6061-t6"}}


def _estimated(data: dict, source: str = "estimated.yaml", folder: Path | None = None):
    """Load with the estimate warning captured (the suite turns LegforceWarnings into errors)."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", LegforceWarning)
        robot = robot_from_dict(data, source, folder or data_dir("robots"))
    messages = [str(w.message) for w in caught if issubclass(w.category, LegforceWarning)]
    return robot, messages


def _tube_mass_and_axial_inertia(shape: dict, length_m: float) -> tuple[float, float]:
    """rho A L and rho L (I_y + I_z) of a section built by legforce.sections.shapes."""
    section = section_from_shape(shape)
    rho = AL.density_kg_m3
    return rho * section.A_m2 * length_m, rho * length_m * (section.I_y_m4 + section.I_z_m4)


def test_tube_reproduces_a_hand_calculation():
    # m = 0.3 kg, L = 0.2 m, I_a = 6e-5 kg m^2, rho = 2700 kg/m^3, by hand:
    # A = 0.3 / (2700 * 0.2) = 5.5556e-4 m^2; g^2 = 6e-5 / 0.3 = 2e-4 m^2;
    # A / (2 pi) = 8.8419e-5 m^2; R^2 = 2.88419e-4 -> R = 16.983 mm; R_i^2 = 1.11581e-4 ->
    # R_i = 10.563 mm; D = 33.966 mm, wall = 6.420 mm.
    tube = estimate_tube(0.3, 0.2, 6e-5, AL)
    assert tube.rule == "tube"
    assert tube.outer_diameter_m == pytest.approx(33.966e-3, rel=1e-4)
    assert tube.wall_m == pytest.approx(6.420e-3, rel=1e-3)
    mass, axial = _tube_mass_and_axial_inertia(tube.shape(), 0.2)
    assert mass == pytest.approx(0.3, rel=1e-12)
    assert axial == pytest.approx(6e-5, rel=1e-12)


def test_compact_link_is_a_solid_bar_of_the_same_mass():
    # g^2 = 1e-7 / 0.3 is far below A / (2 pi): no hollow tube has this mass and axial inertia
    tube = estimate_tube(0.3, 0.2, 1e-7, AL)
    area = 0.3 / (2700 * 0.2)
    assert tube.rule == "solid" and tube.solid
    assert tube.outer_diameter_m == pytest.approx(2 * math.sqrt(area / math.pi), rel=1e-12)
    assert tube.shape()["shape"] == "round"
    assert _tube_mass_and_axial_inertia(tube.shape(), 0.2)[0] == pytest.approx(0.3, rel=1e-12)


def test_short_wide_link_is_capped_at_its_length():
    # a 4 cm link of 0.1 kg with a motor's axial inertia (g = 30 mm): D = 2 sqrt(g^2 + ...) >
    # L, so D = L and the inner radius keeps the mass
    tube = estimate_tube(0.1, 0.04, 0.1 * 0.03**2, AL)
    assert tube.rule == "capped"
    assert tube.outer_diameter_m == pytest.approx(MAX_DIAMETER_TO_LENGTH * 0.04, rel=1e-12)
    assert _tube_mass_and_axial_inertia(tube.shape(), 0.04)[0] == pytest.approx(0.1, rel=1e-12)


@seed(13)
@settings(max_examples=200, deadline=None)
@given(
    mass=st.floats(0.01, 20.0),
    length=st.floats(0.02, 1.0),
    g_over_length=st.floats(0.0, 1.0),
)
def test_mass_always_kept_and_inertia_whenever_a_tube_fits(mass, length, g_over_length):
    axial = mass * (g_over_length * length) ** 2
    tube = estimate_tube(mass, length, axial, AL)
    got_mass, got_axial = _tube_mass_and_axial_inertia(tube.shape(), length)
    assert got_mass == pytest.approx(mass, rel=1e-9)
    if tube.rule == "tube":
        assert got_axial == pytest.approx(axial, rel=1e-9, abs=1e-18)
        assert tube.outer_diameter_m <= MAX_DIAMETER_TO_LENGTH * length * (1 + 1e-12)
    elif tube.rule == "capped":
        assert tube.outer_diameter_m == pytest.approx(MAX_DIAMETER_TO_LENGTH * length)


def test_bad_mass_or_length_is_refused():
    with pytest.raises(ValueError, match="no mass"):
        estimate_tube(0.0, 0.1, 1e-6, AL)
    with pytest.raises(ValueError, match="length"):
        estimate_tube(0.1, 0.0, 1e-6, AL)


# -- a synthetic URDF: the segment axis from the joint origins, the inertia along it ------------
THIGH = {"mass": 0.3, "I_axial": 4e-5, "I_transverse": 5e-4}
KNEE_XYZ = np.array([0.1, 0.0, -0.1])  # an oblique thigh: L = 0.1 sqrt(2)


def _inertia_about(axis: np.ndarray, axial: float, transverse: float) -> np.ndarray:
    u = axis / np.linalg.norm(axis)
    return transverse * (np.eye(3) - np.outer(u, u)) + axial * np.outer(u, u)


def _synthetic_robot(
    tmp_path: Path, transverse: float, mass: float = THIGH["mass"], axial: float = THIGH["I_axial"]
) -> dict:
    inertia = _inertia_about(KNEE_XYZ, axial, transverse)
    i = {
        k: inertia[a, b]
        for k, (a, b) in zip(
            ("ixx", "iyy", "izz", "ixy", "ixz", "iyz"),
            ((0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2)),
            strict=True,
        )
    }
    thigh_inertia = " ".join(f'{k}="{float(v)!r}"' for k, v in i.items())
    com = " ".join(repr(float(c)) for c in KNEE_XYZ / 2)
    urdf = f"""<?xml version="1.0"?>
<robot name="one_leg">
  <link name="base"><inertial><mass value="1.0"/>
    <inertia ixx="1e-3" iyy="1e-3" izz="1e-3" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="thigh"><inertial><origin xyz="{com}"/><mass value="{mass!r}"/>
    <inertia {thigh_inertia}/></inertial></link>
  <joint name="hip" type="revolute"><parent link="base"/><child link="thigh"/>
    <origin xyz="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="10" velocity="10"/></joint>
  <link name="shank"><inertial><origin xyz="0 0 -0.075"/><mass value="0.1"/>
    <inertia ixx="2e-4" iyy="2e-4" izz="1e-5" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="knee" type="revolute"><parent link="thigh"/><child link="shank"/>
    <origin xyz="{" ".join(repr(float(c)) for c in KNEE_XYZ)}"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="10" velocity="10"/></joint>
  <link name="foot"/>
  <joint name="foot_fixed" type="fixed"><parent link="shank"/><child link="foot"/>
    <origin xyz="0 0 -0.15"/></joint>
</robot>
"""
    (tmp_path / "one_leg.urdf").write_text(urdf)
    return {
        "kind": "urdf",
        "name": "one_leg",
        "urdf": "one_leg.urdf",
        "feet": [{"name": "F", "frame": "foot"}],
        "legs": ESTIMATE,
    }


@pytest.mark.parametrize("transverse", [THIGH["I_transverse"], 2 * THIGH["I_transverse"]])
def test_oblique_link_uses_the_inertia_along_its_segment(tmp_path, transverse):
    robot, messages = _estimated(_synthetic_robot(tmp_path, transverse), folder=tmp_path)
    length = float(np.linalg.norm(KNEE_XYZ))
    # by hand, independent of legforce.sections.estimate: A = m / (rho L), g^2 = I_a / m
    area = THIGH["mass"] / (2700.0 * length)
    g2 = THIGH["I_axial"] / THIGH["mass"]
    outer = 2 * math.sqrt(g2 + area / (2 * math.pi))
    wall = outer / 2 - math.sqrt(g2 - area / (2 * math.pi))
    thigh = robot.feet[0].sections[0].beam_section()
    assert thigh.dimensions["outer_diameter"] == pytest.approx(outer, rel=1e-12)
    assert thigh.dimensions["wall"] == pytest.approx(wall, rel=1e-12)
    # the shank runs along -z: its Izz (1e-5) is the axial inertia
    shank = robot.feet[0].sections[1].beam_section()
    expected = estimate_tube(0.1, 0.15, 1e-5, AL)
    assert shank.dimensions == {k: v for k, v in expected.shape().items() if k != "shape"}
    assert len(messages) == 1 and "estimates" in messages[0] and "2 segments" in messages[0]


def test_massless_link_is_refused_in_one_line(tmp_path, capsys):
    data = _synthetic_robot(tmp_path, 0.0, mass=0.0, axial=0.0)
    path = write_yaml(tmp_path / "one_leg.yaml", data)
    err = _cli_error(capsys, "solve", str(path), "--terrain", "flat")
    assert "legs.estimate: leg F, segment of joint hip" in err and "no mass" in err


def test_link_axial_inertia_is_the_quadratic_form():
    inertia = _inertia_about(KNEE_XYZ, 4e-5, 5e-4)
    assert link_axial_inertia(inertia, KNEE_XYZ) == pytest.approx(4e-5, rel=1e-12)
    assert link_axial_inertia(inertia, np.array([0.0, 1.0, 0.0])) == pytest.approx(5e-4)


# -- the minipod: flexibility runs out of the box ------------------------------------------------
def _minipod_estimated():
    data = shipped("robots", "minipod")
    data["legs"] = ESTIMATE
    return _estimated(data, "minipod-estimated")


def test_minipod_without_sections_needs_the_estimate():
    data = shipped("robots", "minipod")
    data.pop("legs")
    bare = robot_from_dict(data, "minipod-without-sections", data_dir("robots"))
    with pytest.raises(InputError):
        solve(place(bare, load_terrain("flat")), method="flexibility")


@pytest.mark.parametrize("terrain", ["flat", "slope-10deg", "wavy"])
def test_minipod_estimated_flexibility_equals_stiffness(terrain):
    robot, messages = _minipod_estimated()
    assert len(messages) == 1 and "12 segments" in messages[0]
    assert all(len(f.sections) == 3 for f in robot.feet)
    stance = place(robot, load_terrain(terrain))
    flexibility = solve(stance, method="flexibility")
    stiffness = solve(stance, method="stiffness")
    weight = flexibility.load.weight_N
    np.testing.assert_allclose(
        flexibility.forces_world, stiffness.forces_world, rtol=0, atol=1e-9 * weight
    )
    for solution in (flexibility, stiffness):
        assert solution.residual.force_N <= 1e-9 * weight
        assert solution.residual.relative <= 1e-9


# -- bad input ---------------------------------------------------------------------------------
def test_unknown_material_lists_the_shipped_ones(tmp_path):
    data = shipped("robots", "minipod")
    data["legs"] = {"estimate": {"material": "al6061"}}
    data["urdf"] = str(data_dir("robots") / "minipod.urdf")
    with pytest.raises(DescriptionError, match=r"legs\.estimate\.material: unknown material"):
        robot_from_dict(data, "x.yaml", tmp_path)


def _cli_error(capsys, *argv: str) -> str:
    code, out, err = run_cli(capsys, *argv)
    assert code == 2 and out == ""
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    return err


def test_sidecar_unknown_material_is_one_line(tmp_path, capsys):
    data = shipped("robots", "minipod")
    data["legs"] = {"estimate": {"material": "al6061"}}
    data["urdf"] = str(data_dir("robots") / "minipod.urdf")
    path = write_yaml(tmp_path / "robot.yaml", data)
    err = _cli_error(capsys, "solve", str(path), "--terrain", "flat")
    assert "legs.estimate.material: unknown material 'al6061'" in err
    assert "aluminium-6061-t6" in err and "steel-s355" in err


def test_sidecar_estimate_with_explicit_sections_is_one_line(tmp_path, capsys):
    data = shipped("robots", "minipod")
    data["legs"] = {**ESTIMATE, "FL": data["legs"][0]}
    data["urdf"] = str(data_dir("robots") / "minipod.urdf")
    path = write_yaml(tmp_path / "robot.yaml", data)
    err = _cli_error(capsys, "solve", str(path), "--terrain", "flat")
    assert "estimated sections replace explicit ones" in err and "FL" in err


def test_flag_unknown_material_is_one_line(capsys):
    err = _cli_error(capsys, "solve", "minipod", "--terrain", "flat", "--estimate-sections", "x")
    assert "--estimate-sections: unknown material 'x'" in err and "cfrp-tube" in err


def test_flag_on_a_modular_robot_is_one_line(capsys):
    err = _cli_error(
        capsys, "solve", "hexapod", "--terrain", "flat", "--estimate-sections", "steel-s355"
    )
    assert "not a URDF robot" in err


@pytest.mark.filterwarnings("always::legforce.core.errors.LegforceWarning")
def test_flag_solves_by_flexibility_with_one_warning_line(capsys):
    argv = ("solve", "minipod", "--terrain", "flat", "--estimate-sections", "aluminium-6061-t6")
    code, out, err = run_cli(capsys, *argv, "--method", "flexibility")
    assert code == 0 and "equilibrium residual" in out
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "warning:" in lines[0] and "estimates" in lines[0]


def test_schema_accepts_the_estimate_and_refuses_extra_keys():
    import jsonschema

    from legforce.schema import robot_schema

    schema = robot_schema()
    data = shipped("robots", "minipod")
    data["legs"] = ESTIMATE
    jsonschema.validate(data, schema)
    data["legs"] = {**ESTIMATE, "FL": {}}
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(data, schema)


@pytest.mark.filterwarnings("always::legforce.core.errors.LegforceWarning")
def test_gait_takes_the_estimate_and_walks_every_instant(tmp_path, capsys):
    """`gait --estimate-sections`: the minipod without hand-written sections walks its wave gait
    with the flexibility method at every instant, in equilibrium, with one warning line."""
    import json

    data = shipped("robots", "minipod")
    data.pop("legs", None)
    data["urdf"] = str(Path(__file__).resolve().parents[1] / "robots" / "minipod.urdf")
    robot = write_yaml(tmp_path / "bare.yaml", data)
    out_dir = tmp_path / "gait"
    code, _, err = run_cli(
        capsys,
        "gait",
        str(robot),
        "--terrain",
        "flat",
        "--gait",
        "wave",
        "--estimate-sections",
        "aluminium-6061-t6",
        "-o",
        str(out_dir),
    )
    assert code == 0, err
    assert err.count("sections estimated") == 1 and len(err.strip().splitlines()) == 1
    instants = json.loads((out_dir / "gait.json").read_text())["instants"]
    assert instants and all(i["status"] != "failed" for i in instants)
    assert max(i["equilibrium_residual"] for i in instants) < 1e-9
