"""State 4 (seed 000, group G2: "kinetically analogous to state 1"): wheel 1 against the second
riser, wheels 2 and 3 on the treads under them (legforce's reading [I])."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from helpers import STATE_DRIVEN_WMR

from legforce.wmr.design import load_wmr
from legforce.wmr.kinematics import STATES, solve_configuration
from legforce.wmr.kinetics import state_forces


def test_on_a_long_tread_state_4_is_state_1_one_step_up(stair_profile):
    """When the whole robot fits on one tread, state 4 is state 1 translated by one tread and one
    riser: the same angles and the same forces."""
    design = load_wmr("stair_wmr").replace(L3=0.095)
    long_tread = replace(stair_profile, tread_length_m=1.2)
    for theta1 in np.radians([0.0, 10.0, 20.0]):
        one = solve_configuration(design, long_tread, STATES["1"], float(theta1))
        four = solve_configuration(design, long_tread, STATES["4"], float(theta1))
        shift = np.array([long_tread.tread_length_m, long_tread.riser_height_m])
        for name in ("A", "B", "C", "P", "Q", "R", "S", "G"):
            np.testing.assert_allclose(getattr(four, name), getattr(one, name) + shift, atol=1e-9)
        f1 = state_forces(design, one, STATES["1"])
        f4 = state_forces(design, four, STATES["4"])
        for wheel in (1, 2, 3):
            np.testing.assert_allclose(f4.contact[wheel], f1.contact[wheel], rtol=1e-9, atol=1e-9)
        assert f4.margin == pytest.approx(f1.margin, rel=1e-9)


def test_long_robot_straddles_the_first_riser(stair_profile):
    """The optimised design is longer than a tread: in state 4 wheel 3 is still on the floor,
    wheel 2 on the first tread, and the equilibrium holds to 1e-12; wheel 3's normal force is
    negative there (it would lift off), which is why state 4 is not in the climb sequence."""
    design = load_wmr(STATE_DRIVEN_WMR)
    pose = solve_configuration(design, stair_profile, STATES["4"], 0.0)
    assert pose.C[1] == pytest.approx(design.R, abs=1e-10)
    assert pose.B[1] == pytest.approx(stair_profile.riser_height_m + design.R, abs=1e-10)
    result = state_forces(design, pose, STATES["4"])
    assert np.max(np.abs(result.solution.system_residual)) <= 1e-12 * design.half_weight
    assert result.contact[3][1] < 0
