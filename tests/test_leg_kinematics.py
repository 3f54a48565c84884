"""Leg mechanism kinematics (seed 001 eqs. (26)-(27)): rolling without slip, exact velocities
and accelerations against finite differences of the positions, the circular sole's
arc length = radius x rotation."""

from __future__ import annotations

import numpy as np
import pytest

from legforce.core.errors import DescriptionError, MechanismError
from legforce.leg.kinematics import solve_kinematics
from tests.leg_fixtures import SOLES, TERRAINS, ground, make_leg


def _central(leg, g, t, h):
    """Positions at t - h and t + h."""
    return solve_kinematics(leg, g, t - h), solve_kinematics(leg, g, t + h)


def _fd_check(leg, g):
    t = np.linspace(0.02, leg.duration - 0.02, 9)
    h = 1e-5
    k = solve_kinematics(leg, g, t)
    lo, hi = _central(leg, g, t, h)
    for name, d, dd in (("phi", "dphi", "ddphi"), ("lam", "dlam", "ddlam")):
        q_lo, q_hi = getattr(lo, name), getattr(hi, name)
        fd = (q_hi - q_lo) / (2 * h)
        exact = getattr(k, d)
        scale = np.max(np.abs(exact))
        assert np.max(np.abs(fd - exact)) <= 1e-7 * scale, name
        fd2 = (getattr(hi, d) - getattr(lo, d)) / (2 * h)
        exact2 = getattr(k, dd)
        assert np.max(np.abs(fd2 - exact2)) <= 1e-7 * np.max(np.abs(exact2)), dd
    # the contact's ground position moves by the time derivative of the rolling relation
    fd_s = (hi.s - lo.s) / (2 * h)
    ds = leg.sole.speed(k.lam) * k.dlam
    assert np.max(np.abs(fd_s - ds)) <= 1e-7 * np.max(np.abs(ds))
    return k


@pytest.mark.parametrize("terrain", TERRAINS)
def test_rates_match_finite_differences(terrain):
    _fd_check(make_leg(), ground(terrain))


@pytest.mark.parametrize("family", sorted(SOLES))
def test_rates_match_finite_differences_other_soles(family):
    _fd_check(make_leg(foot__sole=SOLES[family], foot__start=0.0), ground("flat"))


def test_loop_closes_and_sole_touches_tangentially():
    leg, g = make_leg(), ground("slope-10deg")
    k = solve_kinematics(leg, g, np.linspace(0, leg.duration, 41))
    assert np.allclose(np.hypot(*(k.B - k.A)), leg.AB, rtol=0, atol=1e-14)
    assert np.max(k.closure_residual) <= 1e-13
    S, d1, _, _ = leg.sole.curve(k.lam)
    c, s = np.cos(k.phi[2]), np.sin(k.phi[2])
    P = k.C + np.stack([c * S[0] - s * S[1], s * S[0] + c * S[1]])
    assert np.max(np.abs(P - k.P)) <= 1e-14
    tangent = np.stack([c * d1[0] - s * d1[1], s * d1[0] + c * d1[1]])
    cross = tangent[0] * k.tangent[1] - tangent[1] * k.tangent[0]
    assert np.max(np.abs(cross) / np.hypot(*tangent)) <= 1e-13
    slope = np.arctan2(k.tangent[1], k.tangent[0])
    assert np.allclose(slope, np.radians(10.0), atol=1e-14)


def test_contact_point_of_the_foot_does_not_slide():
    """Velocity of the foot's material point at P: v_C + phi3' J (P - C) = 0 (no slip)."""
    leg, g = make_leg(), ground("stairs")
    k = solve_kinematics(leg, g, np.linspace(0, leg.duration, 41))
    dB = k.dA + leg.AB * k.dphi[0] * np.stack([-np.sin(k.phi[0]), np.cos(k.phi[0])])
    dC = dB + leg.BC * k.dphi[1] * np.stack([-np.sin(k.phi[1]), np.cos(k.phi[1])])
    r = k.P - k.C
    vP = dC + k.dphi[2] * np.stack([-r[1], r[0]])
    assert np.max(np.hypot(*vP)) <= 1e-12 * np.max(np.hypot(*dC))


def test_circular_sole_rolls_radius_times_rotation():
    leg, g = make_leg(), ground("flat")
    k = solve_kinematics(leg, g, np.linspace(0, leg.duration, 21))
    radius = leg.spec.foot.sole.radius
    travelled = k.P[0] - k.P[0, 0]
    rotation = k.phi[2] - k.phi[2, 0]
    assert abs(rotation[-1]) > 0.3  # a real roll, not a trivial one
    assert np.allclose(travelled, -radius * rotation, rtol=0, atol=1e-14)
    assert np.allclose(k.s - k.s[0], travelled, atol=1e-14)


def test_speed_rescales_time_not_path():
    from legforce.leg.step import with_speed

    leg, g = make_leg(), ground("flat")
    fast = with_speed(leg, 0.6)  # twice the file's 0.3 m/s
    assert fast.duration == pytest.approx(0.5 * leg.duration)
    k1 = solve_kinematics(leg, g, np.linspace(0, leg.duration, 11))
    k2 = solve_kinematics(fast, g, np.linspace(0, fast.duration, 11))
    assert np.allclose(k1.phi, k2.phi, atol=1e-13)
    assert np.allclose(2 * k1.dphi, k2.dphi, atol=1e-12)
    assert np.allclose(4 * k1.ddphi, k2.ddphi, atol=1e-10)


def test_flat_sole_flat_on_flat_ground_locks_the_chain():
    sole = {
        "family": "flat_with_arcs",
        "flat_length": 0.06,
        "front_radius": 0.05,
        "rear_radius": 0.04,
        "pin_height": 0.05,
    }
    leg = make_leg(foot__sole=sole, foot__start=0.0)
    with pytest.raises((MechanismError, DescriptionError)):
        solve_kinematics(leg, ground("flat"), np.linspace(0, leg.duration, 11))


def test_flat_with_arcs_rolls_on_its_front_arc():
    sole = {
        "family": "flat_with_arcs",
        "flat_length": 0.02,
        "front_radius": 0.1,
        "rear_radius": 0.04,
        "pin_height": 0.05,
        "front_angle_deg": 80,
    }
    leg = make_leg(foot__sole=sole, foot__start=0.012)
    _fd_check(leg, ground("flat"))


def test_linkage_that_cannot_close_names_instant_and_gap():
    leg = make_leg(hip={"x": "0.3*t", "y": "0.30 + 0.5*t"})
    with pytest.raises(DescriptionError, match=r"cannot close at t = [0-9.]+ s .*gap [0-9.e-]+ m"):
        solve_kinematics(leg, ground("flat"), np.linspace(0, leg.duration, 51))


def test_drive_law_outside_joint_limits():
    leg = make_leg(drive__phi1="-1.22 - 0.9*t", drive__limits_deg=[-85, -30])
    with pytest.raises(DescriptionError, match="outside the joint limits"):
        solve_kinematics(leg, ground("flat"), np.linspace(0, leg.duration, 11))
