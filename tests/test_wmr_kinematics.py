"""Stair-WMR configurations against the seed's closed forms (20), (21), (23), (29)."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import STATE_DRIVEN_WMR

from legforce.wmr.kinematics import STATES, contact_gap, solve_configuration, sweep


def theta2_closed_form(wmr_design, K):
    """Eq. (20)/(29): theta2 from (L3 - R) cos theta2 + L4 sin theta2 = K."""
    L, R = wmr_design.L, wmr_design.R
    a, b = L[3] - R, L[4]
    root = np.sqrt(a * a + b * b - K * K)
    return np.arctan2(b * K - a * root, a * K + b * root)


def closure_closed_forms(wmr_design, theta1, theta2):
    """Eq. (21): theta_b and theta3 by the half-angle solutions of seed-math 1.7."""
    L, R = wmr_design.L, wmr_design.R
    Mx = (
        (L[3] + L[5] - R) * np.sin(theta1)
        - (L[4] + L[6] - L[11]) * np.cos(theta1)
        + (L[4] - L[8]) * np.cos(theta2)
        + (L[7] - L[3]) * np.sin(theta2)
    )
    My = (
        -(L[3] + L[5] - R) * np.cos(theta1)
        - (L[4] + L[6] - L[11]) * np.sin(theta1)
        + (L[4] - L[8]) * np.sin(theta2)
        - (L[7] - L[3]) * np.cos(theta2)
    )
    Dx, Dy = L[11] - L[6] - L[10], L[9] - L[5]
    B1, B2 = np.hypot(Dx, Dy), np.hypot(Mx, My)
    length = wmr_design.link3_length
    a, b, c = Mx * Dx + My * Dy, My * Dx - Mx * Dy, (B1**2 + B2**2 - length**2) / 2
    theta_b = 2 * np.arctan((b + np.sqrt(a * a + b * b - c * c)) / (a + c))
    k = (B2**2 + length**2 - B1**2) / (2 * length)
    theta3 = 2 * np.arctan((-Mx + np.sqrt(B2**2 - k * k)) / (My - k))
    return theta_b, theta3


def test_state1_matches_eqs_20_and_21(wmr_design, stair_profile):
    L, R = wmr_design.L, wmr_design.R
    thetas = np.radians(np.arange(0.0, 30.5, 1.0))
    for pose in sweep(wmr_design, stair_profile, STATES["1"], thetas):
        K1 = (L[3] - R) * np.cos(pose.theta1) + (L[4] - L[11] + L[12]) * np.sin(pose.theta1)
        assert pose.theta2 == pytest.approx(theta2_closed_form(wmr_design, K1), abs=1e-10)
        theta_b, theta3 = closure_closed_forms(wmr_design, pose.theta1, pose.theta2)
        assert pose.theta_b == pytest.approx(theta_b, abs=1e-10)
        assert pose.theta3 == pytest.approx(theta3, abs=1e-10)
        for contact in STATES["1"].contacts:
            assert abs(contact_gap(pose, contact, stair_profile, R)) < 1e-12
        np.testing.assert_allclose(pose.closure_residual, 0.0, atol=1e-12)


def test_state3_matches_eq_29(wmr_design, stair_profile):
    """Wheel 1 on the first tread: y_A - y_C = H_s, so theta2 follows (29) with K2."""
    L, R, H = wmr_design.L, wmr_design.R, stair_profile.riser_height_m
    thetas = np.radians(np.arange(22.0, 40.0, 2.0))
    for pose in sweep(wmr_design, stair_profile, STATES["3-2"], thetas):
        K2 = (L[3] - R) * np.cos(pose.theta1) + (L[4] - L[11]) * np.sin(pose.theta1) + H
        assert pose.theta2 == pytest.approx(theta2_closed_form(wmr_design, K2), abs=1e-10)
        assert pose.A[1] - pose.C[1] == pytest.approx(H, abs=1e-12)


def test_eq_23_link_angle_at_the_step_edge(wmr_design, stair_profile):
    """theta_max of eq. (23): at theta1_max = asin((H - R) / L12) the solved state-1 pose has
    wheel 1's axle at the step-edge height H (wheels 2 and 3 on the floor), and theta_max is
    theta1_max minus that pose's theta_b."""
    from dataclasses import replace

    from legforce.wmr.evaluate import theta_max_eq23

    design = wmr_design.replace(L3=0.095)
    for height in (0.12, 0.15, 3 * design.R):
        profile = replace(stair_profile, riser_height_m=height)
        theta1_max = float(np.arcsin((height - design.R) / design.L[12]))
        pose = solve_configuration(design, profile, STATES["1"], theta1_max, check_domain=False)
        assert pose.A[1] == pytest.approx(height, abs=1e-10)
        assert pose.B[1] == pytest.approx(design.R, abs=1e-10)
        assert pose.C[1] == pytest.approx(design.R, abs=1e-10)
        assert theta_max_eq23(design, profile) == pytest.approx(
            theta1_max - pose.theta_b, abs=1e-12
        )


def test_no_configuration_on_the_other_assembly_branch(stair_profile):
    """Newton can land on the four-bar's other branch (R across the line QS), which the linkage
    cannot reach without passing through a dead centre; every pose the climb's march keeps is on
    the rest pose's branch."""
    from dataclasses import replace

    from legforce.wmr.design import load_wmr
    from legforce.wmr.kinematics import _branch, _pose, rest_guess
    from legforce.wmr.linkage import Linkage
    from legforce.wmr.march import march

    design = load_wmr(STATE_DRIVEN_WMR).replace(theta_max=np.radians(40.0))
    linkage = Linkage(design)
    rest = _branch(_pose(rest_guess(design, stair_profile), design))
    kept = 0
    for height in (0.10, 0.15, 0.21):
        profile = replace(stair_profile, riser_height_m=height, steps=1)
        for sample in march(design, profile, 0.7).samples:
            assert _branch(linkage.pose(sample.q)) == rest
            kept += 1
    assert kept > 20
