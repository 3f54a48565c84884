"""State 3-1: the pin at its limit with three contacts (seed 000, eq. 24).

With the pin at its stop and wheels 1, 2 and 3 on the first tread, the riser and the floor, the
linkage has no freedom: 3-1 is the one configuration where state 3's free-pin family (3-2) meets
the limit. Its kinetics take the stop at release (no moment): F_W1 = mu N_W1, F_W2 = mu N_W2, F_W3
unknown.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from helpers import STATE_DRIVEN_WMR, run_cli

from legforce.wmr.design import load_wmr
from legforce.wmr.kinematics import (
    STATES,
    contact_gap,
    solve_configuration,
    solve_point_state,
)
from legforce.wmr.kinetics import state_forces

STATE = STATES["3-1"]


@pytest.fixture(scope="module")
def optimized():
    return load_wmr(STATE_DRIVEN_WMR)


@pytest.fixture(scope="module")
def pose31(optimized, stair_profile):
    return solve_point_state(optimized, stair_profile, STATE)


def test_pose_closes_touches_and_sits_at_the_limit(optimized, stair_profile, pose31):
    assert np.max(np.abs(pose31.closure_residual)) <= 1e-10
    for contact in STATE.contacts:
        assert abs(contact_gap(pose31, contact, stair_profile, optimized.R)) <= 1e-10
    assert pose31.theta1 - pose31.theta_b == pytest.approx(optimized.theta_max, abs=1e-10)


def test_pose_ends_the_free_pin_family(optimized, stair_profile, pose31):
    """At 3-1's theta1, state 3-2 (same contacts, pin free) has the same configuration."""
    free = solve_configuration(optimized, stair_profile, STATES["3-2"], pose31.theta1)
    for name in ("A", "B", "C", "P", "Q", "R", "S"):
        np.testing.assert_allclose(getattr(free, name), getattr(pose31, name), atol=1e-9)


def test_forces_obey_the_state_laws_and_balance(optimized, pose31):
    result = state_forces(optimized, pose31, STATE)
    for wheel in (1, 2):  # driven wheels at the Coulomb limit (eq. 24)
        friction, normal = result.contact[wheel]
        assert friction == pytest.approx(optimized.mu * normal, rel=1e-12)
    friction3, normal3 = result.contact[3]
    assert result.margin == pytest.approx(optimized.mu * normal3 - friction3, abs=1e-12)
    assert "P.M" not in result.solution.values  # the stop carries no moment at release
    scale = optimized.half_weight
    assert np.max(np.abs(result.solution.system_residual)) <= 1e-12 * scale
    # whole robot: the treads carry N_W1 + N_W3 and the riser's friction F_W2 lifts
    assert result.contact[1][1] + normal3 + result.contact[2][0] == pytest.approx(
        optimized.half_weight, rel=1e-12
    )


@pytest.mark.parametrize("mu", [0.6, 0.64, 0.65, 0.7])
def test_margins_of_3_1_and_3_2_change_sign_together(optimized, stair_profile, mu):
    """In the shared configuration the two law sets differ only in which wheel's friction is
    free; when one margin is zero all three wheels are at the Coulomb limit, so the other is zero
    too: the two margins have the same sign (why OF2 includes 3-1). The friction coefficients
    straddle the sign change (between 0.64 and 0.65 for this design)."""
    design = optimized.replace(mu=mu)
    pose = solve_point_state(design, stair_profile, STATE)
    m31 = state_forces(design, pose, STATE).margin
    m32 = state_forces(design, pose, STATES["3-2"]).margin
    assert np.sign(m31) == np.sign(m32) and abs(m31) > 1e-9
    assert (m31 > 0) == (mu >= 0.65)


def test_cli_gives_one_row(capsys):
    code, out, err = run_cli(
        capsys, "wmr", "forces", STATE_DRIVEN_WMR, "--stair", "stairs", "--state", "3-1",
        "--json",
    )  # fmt: skip
    assert code == 0, err
    (row,) = json.loads(out)
    assert row["state"] == "3-1" and row["residual"] <= 1e-12
    assert row["F_W1"] == pytest.approx(0.7 * row["N_W1"], rel=1e-12)


@pytest.mark.parametrize("mu", [0.6, 0.7])
def test_stop_moment_range_ends_where_a_check_becomes_active(optimized, stair_profile, mu):
    """The state holds (margin and normal forces >= 0) for the stop moments of the range, each
    end has one of them at zero, a moment just outside fails; re-solved at each moment rather
    than from the affine map. mu 0.7: the releasing stop (0) is inside; mu 0.6: it is not, but a
    clockwise stop moment would hold the state."""
    from legforce.wmr.kinetics import stop_moment_range

    design = optimized.replace(mu=mu)
    pose = solve_point_state(design, stair_profile, STATE)
    low, high = stop_moment_range(design, pose, STATE)
    assert low < high <= 0.0

    def checks(moment):
        result = state_forces(design, pose, STATE, moment)
        return np.array([result.margin, *(n for _, n in result.contact.values())])

    for moment in np.linspace(low, high, 5):
        assert np.all(checks(moment) >= -1e-9)
    assert np.min(checks(low)) == pytest.approx(0.0, abs=1e-9)
    assert np.min(checks(low - 1e-3)) < 0
    if high < 0:
        assert np.min(checks(high)) == pytest.approx(0.0, abs=1e-9)
        assert np.min(checks(high + 1e-3)) < 0
    released = state_forces(design, pose, STATE)
    assert (released.margin >= 0) == (high == 0.0)
    assert released.stop_moment_range == (low, high)
