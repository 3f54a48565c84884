"""The gravity-compensation cam (issue 12, deliverable 6; seed-math 2.8; legforce.leg.cam).

Independent checks: energy conservation along the solved profile, the energy equation solved
by root finding, Newton's laws against virtual work, finite differences of the gravity moment
from the masses' heights, a closed form (a zero-free-length spring gives a circular cam), the
seed's directrices written out literally, the offsets' distance to the centre curve, the
undercut against the active surface's tangent reversal, the integration's direction.
"""

from __future__ import annotations

import copy
import csv
import json
import math
from pathlib import Path

import numpy as np
import pytest
import yaml
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from scipy.optimize import brentq

from legforce.cli.common import Parser
from legforce.cli.leg_cam import add_cam_parser
from legforce.core.errors import DescriptionError
from legforce.leg.cam import (
    RESIDUAL_SHARE_MAX,
    SHIPPED_CAM_YAML,
    CamError,
    CamModel,
    drive_moment_by_forces,
    parse_cam,
    solve_cam,
)
from legforce.leg.cam_outputs import CAM_FILES, write_cam_outputs

SHIPPED = yaml.safe_load(SHIPPED_CAM_YAML)["cam"]


def cam(**changes):
    """The shipped cam block with ``changes`` (a nested dict replaces the whole key)."""
    block = copy.deepcopy(SHIPPED)
    block.update(changes)
    return parse_cam(block, "test.yaml")


@pytest.fixture(scope="module")
def shipped():
    spec = cam()
    return spec, solve_cam(spec)


def gravity_potential_from_heights(spec, phi, bd):
    """Gravity potential from each mass's height, written out point by point [J]."""
    m = spec.masses
    s = np.sin(phi)
    y_g3 = spec.BG3 * s
    y_g8 = (bd + spec.DG8) * s
    y_d = bd * s
    y_f = (bd + spec.DF) * s
    y_spring = 0.5 * (y_f + spec.H[1])
    heights = m.m3 * y_g3 + m.m8 * y_g8 + m.m9 * y_d + m.m4 * y_f + m.m7 * y_spring
    return spec.gravity * heights


# -- the balance ---------------------------------------------------------------------------


@pytest.mark.parametrize(
    "law",
    [None, {"kind": "constant", "force": 26.0}],
    ids=["linear spring", "constant force"],
)
def test_potential_energy_is_constant_along_the_cam(law):
    changes = (
        {} if law is None else {"force_law": law, "pressure_angle_max_deg": 60, "stroke": None}
    )
    spec = cam(**changes)
    profile = solve_cam(spec)
    model = CamModel.from_spec(spec)
    total = model.potential(profile.phi3_rad, profile.bd_m)
    gravity = gravity_potential_from_heights(spec, profile.phi3_rad, profile.bd_m)
    swing = np.ptp(gravity)  # what the spring stores and gives back
    assert swing > 0.1
    assert np.ptp(total) <= 1e-9 * swing
    assert profile.energy_drift_j <= 1e-9 * swing


def test_bd_equals_the_root_of_the_energy_equation(shipped):
    spec, profile = shipped
    model = CamModel.from_spec(spec)
    v0 = model.potential(profile.phi3_rad[0], spec.BD_initial)
    for i in range(0, spec.samples, 20):
        phi = profile.phi3_rad[i]
        root = brentq(
            lambda bd, phi=phi: model.potential(phi, bd) - v0,
            0.5 * profile.bd_m[i],
            1.5 * profile.bd_m[i],
            xtol=1e-15,
            rtol=1e-15,
        )
        assert root == pytest.approx(profile.bd_m[i], rel=1e-9)


@settings(max_examples=60, deadline=None)
@given(
    phi=st.floats(-1.5, 1.5),
    bd=st.floats(0.02, 0.2),
    dbd=st.floats(-0.1, 0.1),
    x_h=st.floats(-0.1, 0.1),
    y_h=st.floats(0.05, 0.2),
)
def test_newton_equals_virtual_work(phi, bd, dbd, x_h, y_h):
    """The drive moment of the force method (follower along the slide, link 3 about B) is
    V_phi + V_BD BD' for any state, and the cam force is |V_BD| / cos(alpha)."""
    spec = cam(H=[x_h, y_h])
    model = CamModel.from_spec(spec)
    arrays = [np.array([v]) for v in (phi, bd, dbd)]
    forces = drive_moment_by_forces(model, *arrays)
    work = model.v_phi(*arrays[:2]) + model.v_bd(*arrays[:2]) * arrays[2]
    scale = abs(model.gravity_moment(arrays[0], arrays[1])[0]) + abs(
        model.v_bd(*arrays[:2])[0] * bd
    )
    assert forces["moment"][0] == pytest.approx(work[0], abs=1e-12 * scale)
    cos_alpha = bd / math.hypot(bd, dbd)
    assert forces["cam_force"][0] == pytest.approx(
        abs(model.v_bd(*arrays[:2])[0]) / cos_alpha, rel=1e-12
    )
    assert forces["cam_force"][0] >= 0


@settings(max_examples=25, deadline=None)
@given(
    m3=st.floats(0.2, 3.0),
    m8=st.floats(0.05, 1.0),
    m9=st.floats(0.0, 0.2),
    x_h=st.floats(-0.05, 0.05),
    y_h=st.floats(0.06, 0.2),
    bd0=st.floats(0.03, 0.1),
    free_length=st.floats(0.0, 0.03),
    start=st.floats(-60.0, 0.0),
    span=st.floats(10.0, 80.0),
)
def test_any_solved_cam_conserves_energy(m3, m8, m9, x_h, y_h, bd0, free_length, start, span):
    """For random designs whose spring balances gravity at the start (preload from V_phi = 0
    there), every cam that can be made keeps V constant, and Newton's drive moment along the
    solved slopes vanishes."""
    block = copy.deepcopy(SHIPPED)
    block.update(
        masses=dict(SHIPPED["masses"], m3=m3, m8=m8, m9=m9),
        H=[x_h, y_h],
        BD_initial=bd0,
        phi3_range_deg=[start, start + span],
        stroke=None,
        pressure_angle_max_deg=89,
        samples=41,
    )
    probe = CamModel.from_spec(parse_cam(block, "random"))
    phi0 = math.radians(start)
    lever = (bd0 + probe.DF) * (y_h * math.cos(phi0) - x_h * math.sin(phi0)) / probe.L0
    assume(lever > 1e-3)
    preload = probe.gravity_moment(phi0, bd0) / lever
    block["force_law"] = {
        "kind": "linear",
        "stiffness": preload / (probe.L0 - free_length),
        "preload": preload,
    }
    spec = parse_cam(block, "random")
    try:
        profile = solve_cam(spec, check=False)
    except CamError:
        assume(False)
    model = CamModel.from_spec(spec)
    total = model.potential(profile.phi3_rad, profile.bd_m)
    swing = np.ptp(gravity_potential_from_heights(spec, profile.phi3_rad, profile.bd_m))
    assert np.ptp(total) <= 1e-8 * swing
    forces = drive_moment_by_forces(model, profile.phi3_rad, profile.bd_m, profile.dbd_m_per_rad)
    assert np.max(np.abs(forces["moment"])) <= 1e-10 * profile.moment_without_max_nm
    assert abs(profile.dbd_m_per_rad[0]) <= 1e-9 * bd0  # balanced at the start: BD' = 0


def test_gravity_moment_is_the_derivative_of_the_heights(shipped):
    spec, profile = shipped
    model = CamModel.from_spec(spec)
    phi, bd = profile.phi3_rad, profile.bd_m
    h = 1e-6
    fd = (
        gravity_potential_from_heights(spec, phi + h, bd)
        - gravity_potential_from_heights(spec, phi - h, bd)
    ) / (2 * h)
    assert np.allclose(profile.moment_without_nm, fd, rtol=0, atol=1e-8 * np.max(np.abs(fd)))
    assert np.allclose(model.gravity_moment(phi, bd), fd, rtol=0, atol=1e-8 * np.max(np.abs(fd)))


def test_drive_moment_with_the_cam_by_finite_differences(shipped):
    """dV/dphi3 along the profile written in the CSV (a cubic spline through it) by central
    differences: at most 1 % (in fact far less) of the gravity moment without the cam."""
    from scipy.interpolate import CubicSpline

    spec, profile = shipped
    model = CamModel.from_spec(spec)
    spline = CubicSpline(profile.phi3_rad, profile.bd_m)
    phi = profile.phi3_rad[2:-2]
    h = 1e-5

    def energy(p):
        return model.potential(p, spline(p))

    moment = (energy(phi + h) - energy(phi - h)) / (2 * h)
    without = np.max(np.abs(profile.moment_without_nm))
    assert np.max(np.abs(moment)) <= 1e-4 * without
    assert np.max(np.abs(moment)) <= RESIDUAL_SHARE_MAX * without


def test_residual_moment_within_one_percent_and_converging(shipped):
    _spec, profile = shipped
    assert profile.moment_without_max_nm > 1.0  # the drive would hold about 1.8 N m
    assert profile.residual_share <= RESIDUAL_SHARE_MAX
    coarse = solve_cam(cam(samples=36))
    # the written cam (a cubic spline) leaves a moment of its slope error, O(h^3): 4x the
    # points (3.9x smaller intervals) give about 60x less
    assert coarse.residual_moment_max_nm > 30 * profile.residual_moment_max_nm


def test_zero_free_length_spring_gives_a_circular_cam():
    """F_s7 = k FH with H above B: V_phi = cos(phi3) [g S(BD) - k (BD + DF) Y_H], zero for
    every phi3 at the BD where k (BD + DF) Y_H = g S(BD): BD stays constant, the cam is a
    circle about B of radius BD - rho."""
    base = cam()
    model = CamModel.from_spec(base)
    bd0, y_h = base.BD_initial, 0.1
    k = model.g * model.first_moment(bd0) / ((bd0 + base.DF) * y_h)
    length0 = model.spring_length(math.radians(base.phi3_range_deg[0]), bd0)
    spec = cam(H=[0.0, y_h], force_law={"kind": "linear", "stiffness": k, "preload": k * length0})
    profile = solve_cam(spec)
    assert np.allclose(profile.bd_m, bd0, rtol=1e-10)
    assert np.allclose(profile.curvature_per_m, 1 / bd0, rtol=1e-7)
    radius = np.hypot(*profile.surface_m)
    assert np.allclose(radius, bd0 - spec.roller_radius, rtol=1e-9)
    assert profile.side == 1  # the spring pulls the follower in: the cam is inside


def test_seed_terms_of_eq23():
    """With H above B the spring's moment about B is the seed's Y_H (BD + DF) cos(phi3) F_s7/FH;
    without roller and spring masses the gravity moment is the seed's
    g [m3 BG3 + m4 (BD + DF) + m8 (BD + DG8)] cos(phi3)."""
    masses = dict(SHIPPED["masses"], m7=0.0, m9=0.0)
    spec = cam(H=[0.0, 0.12], masses=masses)
    model = CamModel.from_spec(spec)
    phi = np.radians(np.linspace(-30, 40, 15))
    bd = np.linspace(0.05, 0.07, 15)
    forces = drive_moment_by_forces(model, phi, bd, np.zeros_like(phi))
    length = model.spring_length(phi, bd)
    seed_spring = 0.12 * (bd + spec.DF) * np.cos(phi) * model.spring_force(length) / length
    assert np.allclose(forces["spring_moment"], seed_spring, rtol=1e-13)
    m = spec.masses
    seed_gravity = (
        spec.gravity
        * (m.m3 * spec.BG3 + m.m4 * (bd + spec.DF) + m.m8 * (bd + spec.DG8))
        * np.cos(phi)
    )
    assert np.allclose(-forces["gravity_moment"], seed_gravity, rtol=1e-13)


def test_decreasing_range_gives_the_same_cam(shipped):
    spec, profile = shipped
    start, end = spec.phi3_range_deg
    # the same spring: its preload is the tension at the new start (the old end)
    law = dict(SHIPPED["force_law"], preload=float(profile.spring_force_n[-1]))
    back = solve_cam(
        cam(phi3_range_deg=[end, start], BD_initial=float(profile.bd_m[-1]), force_law=law)
    )
    assert np.allclose(back.bd_m[::-1], profile.bd_m, rtol=1e-9)
    assert np.allclose(back.surface_m[:, ::-1], profile.surface_m, rtol=0, atol=1e-10)
    assert back.side == profile.side


# -- the active surface --------------------------------------------------------------------


def test_surface_is_the_seed_directrix(shipped):
    """R_x2 = X_D -/+ rho (dBD sin + X_D)/Q, R_y2 = Y_D +/- rho (dBD cos - Y_D)/Q as printed."""
    spec, profile = shipped
    phi, bd, dbd = profile.phi3_rad, profile.bd_m, profile.dbd_m_per_rad
    x_d, y_d = bd * np.cos(phi), bd * np.sin(phi)
    q = np.sqrt(dbd**2 + bd**2)
    rho = spec.roller_radius
    plus = np.stack(
        [x_d + rho * (dbd * np.sin(phi) + x_d) / q, y_d - rho * (dbd * np.cos(phi) - y_d) / q]
    )
    minus = np.stack(
        [x_d - rho * (dbd * np.sin(phi) + x_d) / q, y_d + rho * (dbd * np.cos(phi) - y_d) / q]
    )
    inner, outer = (minus, plus) if profile.side > 0 else (plus, minus)
    assert np.allclose(profile.surface_m, inner, rtol=0, atol=1e-15)
    assert np.allclose(profile.other_flank_m, outer, rtol=0, atol=1e-15)
    assert np.all(np.hypot(*profile.surface_m) < np.hypot(*profile.centre_m))  # inner flank


def test_offsets_lie_at_the_roller_radius_from_the_centre_curve(shipped):
    """The nearest point of the (densely resampled) centre curve to every surface point is at
    rho: the offset is along the true normal."""
    from scipy.interpolate import CubicSpline

    spec, profile = shipped
    spline = CubicSpline(profile.phi3_rad, profile.bd_m)
    dense = np.linspace(profile.phi3_rad[0], profile.phi3_rad[-1], 40 * spec.samples)
    curve = spline(dense) * np.stack([np.cos(dense), np.sin(dense)])
    rho = spec.roller_radius
    for flank in (profile.surface_m, profile.other_flank_m):
        inside = slice(5, -5)  # away from the ends, where the nearest point is interior
        gaps = np.hypot(
            flank[0, inside, None] - curve[0, None, :], flank[1, inside, None] - curve[1, None, :]
        ).min(axis=1)
        assert np.allclose(gaps, rho, rtol=1e-6)


def test_curvature_by_finite_differences(shipped):
    _spec, profile = shipped
    x, y = profile.centre_m
    t = profile.phi3_rad
    dx, dy = np.gradient(x, t, edge_order=2), np.gradient(y, t, edge_order=2)
    ddx, ddy = np.gradient(dx, t, edge_order=2), np.gradient(dy, t, edge_order=2)
    kappa = (dx * ddy - dy * ddx) / (dx**2 + dy**2) ** 1.5
    inside = slice(3, -3)
    assert np.allclose(profile.curvature_per_m[inside], kappa[inside], rtol=1e-3)


def test_too_large_roller_is_an_undercut_naming_the_angle(shipped):
    spec, profile = shipped
    smallest = 1 / np.max(profile.surface_curvature_per_m)
    rho = 1.05 * smallest
    with pytest.raises(CamError, match=r"undercut at phi3 = -?[0-9.]+ deg") as caught:
        solve_cam(cam(roller_radius=rho))
    # independently: past the undercut the active surface runs backwards (d surface/d phi3
    # against the centre curve's tangent)
    loose = solve_cam(cam(roller_radius=rho), check=False)
    ds = np.gradient(loose.surface_m, loose.phi3_rad, axis=1)
    dc = np.gradient(loose.centre_m, loose.phi3_rad, axis=1)
    backwards = np.nonzero(np.sum(ds * dc, axis=0) < 0)[0]
    assert len(backwards)
    first = math.degrees(loose.phi3_rad[backwards[0]])
    step = abs(np.diff(spec.phi3_range_deg)[0]) / (spec.samples - 1)
    assert abs(caught.value.phi3_deg - first) <= 2 * step
    assert f"{caught.value.phi3_deg:.4g} deg" in str(caught.value)
    solve_cam(cam(roller_radius=0.95 * smallest))  # just below: no undercut


@pytest.mark.parametrize(
    ("changes", "match"),
    [
        ({"stroke": [0.05, 0.065]}, r"no profile beyond phi3 = [0-9.]+ deg: BD exceeds the stroke"),
        ({"pressure_angle_max_deg": 15}, r"pressure angle [0-9.]+ deg at phi3 = [0-9.]+ deg"),
        (
            {"force_law": {"kind": "linear", "stiffness": 2000.0, "preload": 5.0}},
            r"no profile beyond phi3 = -30 deg: .* the spring cannot balance gravity",
        ),
    ],
    ids=["stroke", "pressure angle", "spring too weak"],
)
def test_cam_failures_name_the_angle(changes, match):
    with pytest.raises(CamError, match=match):
        solve_cam(cam(**changes))


def test_slack_spring_names_the_angle(shipped):
    """The shipped spring never goes slack; a profile whose spring does (forced here) fails at
    the first such angle."""
    from dataclasses import replace

    from legforce.leg.cam import _check

    spec, profile = shipped
    assert np.min(profile.spring_force_n) > 0
    force = profile.spring_force_n.copy()
    force[37:] = -1.0
    with pytest.raises(CamError, match="slack") as caught:
        _check(spec, replace(profile, spring_force_n=force))
    assert caught.value.phi3_deg == pytest.approx(math.degrees(profile.phi3_rad[37]))


# -- input ---------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("changes", "key", "problem"),
    [
        ({"roller_radius": -0.01}, "cam.roller_radius", "greater than 0"),
        ({"roller": 0.01}, "cam.roller", "unknown key"),
        ({"masses": {"m3": 1.0}}, "cam.masses.m8", "missing"),
        ({"phi3_range_deg": [10, 10]}, "cam.phi3_range_deg", "0 < |end - start| < 180"),
        (
            {"force_law": {"kind": "gas", "force": 3}},
            "cam.force_law.kind",
            "must be 'linear' or 'constant', got 'gas'",
        ),
        ({"force_law": {"force": 3}}, "cam.force_law.kind", "missing required key"),
        ({"force_law": {"kind": "linear", "stiffness": 1}}, "cam.force_law.preload", "missing"),
        ({"force_law": {"kind": "constant", "force": 0}}, "cam.force_law.force", "greater than"),
        ({"BD_initial": 0.2}, "cam", "outside the stroke"),
        ({"stroke": [0.09, 0.03]}, "cam.stroke", "min < max"),
        ({"samples": 3}, "cam.samples", "greater than or equal to 11"),
        ({"BG3": "long"}, "cam.BG3", "number"),
    ],
)
def test_bad_cam_block_is_one_line_with_key_path(changes, key, problem):
    block = copy.deepcopy(SHIPPED)
    block.update(changes)
    with pytest.raises(DescriptionError) as caught:
        parse_cam(block, "leg.yaml")
    text = str(caught.value)
    assert "\n" not in text
    assert caught.value.key_path == key
    assert text.startswith(f"leg.yaml: {key}: ")
    assert problem in text


def test_cam_block_not_a_mapping():
    with pytest.raises(DescriptionError, match=r"^leg.yaml: cam: expected a mapping"):
        parse_cam([1, 2], "leg.yaml")


# -- outputs and the command ---------------------------------------------------------------


def test_outputs_csv_json_png(tmp_path, shipped):
    spec, profile = shipped
    summary = write_cam_outputs(spec, tmp_path / "out")
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == sorted(CAM_FILES)
    rows = list(csv.DictReader((tmp_path / "out" / "cam_profile.csv").open()))
    assert len(rows) == spec.samples
    assert all(name.endswith(("_deg", "_m", "_N", "_Nm", "_per_m", "_rad")) for name in rows[0])
    for row in rows[::10]:
        gap = math.hypot(
            float(row["surface_x_m"]) - float(row["centre_x_m"]),
            float(row["surface_y_m"]) - float(row["centre_y_m"]),
        )
        assert gap == pytest.approx(spec.roller_radius, rel=1e-9)
        phi = math.radians(float(row["phi3_deg"]))
        bd = float(row["BD_m"])
        assert float(row["centre_x_m"]) == pytest.approx(bd * math.cos(phi), abs=1e-12)
        assert float(row["curvature_radius_m"]) > spec.roller_radius
    stored = json.loads((tmp_path / "out" / "cam.json").read_text())
    assert stored == json.loads(json.dumps(summary))
    assert stored["compensated"] is True
    assert stored["residual_share"] == pytest.approx(profile.residual_share, rel=1e-12)
    assert (tmp_path / "out" / "cam.png").read_bytes()[:4] == b"\x89PNG"


def _parser():
    parser = Parser(prog="legforce leg")
    add_cam_parser(parser.add_subparsers(dest="leg_command"))
    return parser


SHIPPED_LEG = Path(__file__).resolve().parents[1] / "robots" / "leg_mechanism.yaml"


def _leg_text(cam: str | None) -> str:
    """The shipped leg description with its ``cam:`` block replaced by ``cam`` (None: none)."""
    text = SHIPPED_LEG.read_text()
    head = text[: text.index("\ncam:\n") + 1]
    return head if cam is None else head + cam


def test_cam_command_on_a_leg_description(tmp_path, capsys):
    path = tmp_path / "leg.yaml"
    path.write_text(_leg_text(SHIPPED_CAM_YAML))
    args = _parser().parse_args(["cam", str(path), "-o", str(tmp_path / "cam")])
    assert args.func(args) == 0
    out = capsys.readouterr().out
    assert "compensated" in out and "NOT" not in out
    summary = json.loads((tmp_path / "cam" / "cam.json").read_text())
    assert f"{100 * summary['residual_share']:.3g} %" in out


def test_the_shipped_leg_carries_the_shipped_cam():
    from legforce.leg import load_leg

    assert load_leg("leg_mechanism").cam == parse_cam(
        yaml.safe_load(SHIPPED_CAM_YAML)["cam"], "shipped"
    )


@pytest.mark.parametrize(
    ("cam", "match"),
    [
        (None, r"leg.yaml: cam: missing required key"),
        (
            SHIPPED_CAM_YAML.replace("roller_radius: 0.008", "roller_radius: -1"),
            r"leg.yaml: cam.roller_radius: ",
        ),
        ("cam: [1]\n", r"leg.yaml: cam: "),
    ],
)
def test_cam_command_bad_input(tmp_path, cam, match):
    path = tmp_path / "leg.yaml"
    path.write_text(_leg_text(cam))
    args = _parser().parse_args(["cam", str(path), "-o", str(tmp_path / "cam")])
    with pytest.raises(DescriptionError, match=match):
        args.func(args)
    assert not (tmp_path / "cam").exists()


def test_groove_checks_the_other_flank(shipped):
    """Where the centre curve bends away from the cam, only a groove's other flank can be
    undercut: with ``groove`` that angle fails, without it the single-flank cam is fine."""
    from dataclasses import replace

    from legforce.leg.cam import _check

    spec, profile = shipped
    bend = profile.surface_curvature_per_m.copy()
    bend[50] = -1.5 / spec.roller_radius  # bends away from the cam, radius 2/3 of the roller's
    forced = replace(profile, surface_curvature_per_m=bend)
    _check(spec, forced)
    with pytest.raises(
        CamError, match=r"undercut at phi3 = [-0-9.]+ deg \(other flank\)"
    ) as caught:
        _check(cam(groove=True), forced)
    assert caught.value.phi3_deg == pytest.approx(math.degrees(profile.phi3_rad[50]))


def test_spring_only_moment_by_finite_differences(shipped):
    """With the follower locked at BD_initial the drive holds dV/dphi3 at constant BD: the
    spring alone leaves a moment the cam removes."""
    spec, profile = shipped
    model = CamModel.from_spec(spec)
    phi = profile.phi3_rad
    bd0 = np.full_like(phi, spec.BD_initial)
    h = 1e-6
    fd = (model.potential(phi + h, bd0) - model.potential(phi - h, bd0)) / (2 * h)
    scale = profile.moment_without_max_nm
    assert np.allclose(profile.moment_spring_only_nm, fd, rtol=0, atol=1e-8 * scale)
    assert np.max(np.abs(profile.moment_spring_only_nm)) > 100 * profile.residual_moment_max_nm
