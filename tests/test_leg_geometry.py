"""Leg geometry: the sole curves' derivatives and arc lengths, the ground profiles, tipping."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import quad

from legforce.core.errors import TerrainInputError
from legforce.leg.ground import ground_of_terrain
from legforce.leg.sole import build_sole
from legforce.leg.spec import (
    CircularSoleSpec,
    ExpressionSoleSpec,
    FlatWithArcsSoleSpec,
    PolynomialSoleSpec,
)
from legforce.leg.step import analyse_step
from legforce.terrain.load import terrain_from_dict
from tests.leg_fixtures import SOLES, ground, make_leg

_SOLES = {
    "circular": CircularSoleSpec(
        family="circular", radius=0.12, pin_height=0.05, heel=0.05, toe=0.1
    ),
    "flat_with_arcs": FlatWithArcsSoleSpec(
        family="flat_with_arcs",
        flat_length=0.04,
        front_radius=0.06,
        rear_radius=0.03,
        pin_height=0.05,
    ),
    "polynomial": PolynomialSoleSpec(**SOLES["polynomial"]),
    "expression": ExpressionSoleSpec(**SOLES["expression"]),
}


@pytest.mark.parametrize("family", sorted(_SOLES))
def test_sole_derivatives_match_finite_differences(family):
    sole = build_sole(_SOLES[family], "<test>")
    lo, hi = sole.lam_range
    lam = np.linspace(lo, hi, 23)[1:-1] + 1.234e-4  # off the flat's joints
    h = 1e-6
    _, d1, d2, d3 = sole.curve(lam)
    lo_, hi_ = sole.curve(lam - h), sole.curve(lam + h)
    for k, exact in enumerate((d1, d2, d3)):
        fd = (hi_[k] - lo_[k]) / (2 * h)
        assert np.max(np.abs(fd - exact)) <= 1e-6 * max(np.max(np.abs(exact)), 1.0), k


@pytest.mark.parametrize("family", sorted(_SOLES))
def test_sole_arc_length_against_adaptive_quadrature(family):
    sole = build_sole(_SOLES[family], "<test>")
    lo, hi = sole.lam_range
    for lam in np.linspace(lo, hi, 7):
        ref = quad(
            lambda x: float(sole.speed(np.array([x]))[0]),
            lo,
            lam,
            epsabs=1e-14,
            limit=200,
            points=None,
        )[0]
        assert float(sole.arc_length(np.array([lam]))[0]) == pytest.approx(ref, abs=1e-12)


def test_expression_circle_arc_length_is_radius_times_angle():
    spec = ExpressionSoleSpec(
        family="expression", x="0.1*sin(lam)", y="-0.05 + 0.1*(1 - cos(lam))", range=[-0.5, 0.8]
    )
    sole = build_sole(spec, "<test>")
    lam = np.linspace(-0.5, 0.8, 11)
    assert np.allclose(sole.arc_length(lam), 0.1 * (lam + 0.5), rtol=0, atol=1e-14)


def test_stairs_ground_is_riser_nosing_arc_tread():
    g = ground("stairs")  # riser 0.15 m at x = 0.8 m, nosing radius 5 mm
    r, h, x0 = 0.005, 0.15, 0.8
    G, tau, kappa = g.evaluate(np.array([0.0, 0.5 * np.pi * r, 0.5 * np.pi * r + 0.1, -0.05]))
    assert np.allclose(G[:, 0], [x0, h - r], atol=1e-15)
    assert np.allclose(tau[:, 0], [0.0, 1.0], atol=1e-15)
    assert np.allclose(G[:, 1], [x0 + r, h], atol=1e-15)
    assert np.allclose(G[:, 2], [x0 + r + 0.1, h], atol=1e-15)
    assert np.allclose(G[:, 3], [x0, h - r - 0.05], atol=1e-15)
    assert kappa[0] == pytest.approx(-1.0 / r) and kappa[2] == 0.0
    # arc-length parametrisation, continuous tangent across the pieces
    s = np.linspace(-0.02, 0.03, 501)
    G, tau, _ = g.evaluate(s)
    fd = np.gradient(G, s, axis=1)
    assert np.max(np.abs(fd[:, 1:-1] - tau[:, 1:-1])) <= 2e-2  # kinks would give O(1)
    assert np.allclose(np.hypot(*tau), 1.0, atol=1e-15)


def test_slope_ground_line():
    g = ground("slope-10deg")
    _, tau, kappa = g.evaluate(np.array([-1.0, 2.0]))
    assert np.allclose(np.arctan2(tau[1], tau[0]), np.radians(10.0), atol=1e-15)
    assert np.all(kappa == 0.0)
    assert g.base[1] == pytest.approx(np.tan(np.radians(10.0)), rel=1e-15)


def test_stairs_across_the_leg_plane_are_refused():
    data = {
        "kind": "stairs",
        "riser_height": 0.15,
        "tread_length": 0.26,
        "steps": 3,
        "uphill_azimuth_deg": 90,
    }
    with pytest.raises(TerrainInputError, match="must climb along"):
        ground_of_terrain(terrain_from_dict(data))


def test_short_toe_tips():
    leg = make_leg(
        foot__sole={
            "family": "circular",
            "radius": 0.12,
            "pin_height": 0.05,
            "heel": 0.05,
            "toe": 0.05,
        }
    )
    r = analyse_step(leg, ground("flat"), instants=41)
    assert r.summary()["tips"]
    beyond = r.kinematics.lam > leg.sole.lam_range[1]
    assert np.any(beyond)
    assert np.array_equal(r.tips, beyond | (r.tipping_margin == 0.0))
    assert np.allclose(r.tipping_margin[beyond], 0.05 - r.kinematics.lam[beyond] + 0.0, atol=1e-15)
