"""The whole climb, its checks and objectives, and the largest climbable riser."""

from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pytest
from helpers import run_cli

from legforce.wmr.climb import CLIMB_SEQUENCE, climb, max_step, scan_state
from legforce.wmr.design import load_wmr
from legforce.wmr.kinematics import STATES


def test_objective_of1_is_the_state1_margin_at_theta1_0(wmr_design, stair_profile):
    result = climb(wmr_design, stair_profile)
    first = scan_state(wmr_design, stair_profile, STATES["1"], np.array([0.0])).forces[0]
    assert result.objectives[0] == pytest.approx(
        wmr_design.mu * first.contact[1][1] - first.contact[1][0], abs=1e-12
    )
    assert [s.state for s in result.scans] == list(CLIMB_SEQUENCE)


def test_baseline_fails_where_its_margin_is_negative(wmr_design, stair_profile):
    """The baseline's state-1 margin at theta1 = 0 is slightly negative (as seed-math 1.9 finds
    for its own numbers): the climb must report exactly that failure first."""
    result = climb(wmr_design, stair_profile)
    assert not result.climbs
    assert result.objectives[0] < 0
    assert result.first_failure.startswith("state 1 at theta1 = 0.00 deg: friction margin")


def test_lower_pin_q_passes_state_1(wmr_design, stair_profile):
    """Moving Q down (L3 0.12 -> 0.095 m) makes OF1 positive: state 1 then holds throughout."""
    better = wmr_design.replace(L3=0.095)
    scan = scan_state(better, stair_profile, STATES["1"], np.arange(0.0, 40.0, 2.0))
    assert scan.reached and not scan.failures
    assert scan.forces[0].margin > 0


def test_pin_limit_is_checked(wmr_design, stair_profile):
    tight = replace(wmr_design, theta_max=np.radians(5.0))
    scan = scan_state(
        tight.replace(L3=0.095), stair_profile, STATES["1"], np.arange(0.0, 40.0, 2.0)
    )
    assert any("exceeds theta_max = 5.00 deg (sticking)" in f for f in scan.failures)
    assert len(scan.failure_kinds) == len(scan.failures) and "sticking" in scan.failure_kinds


def test_max_step_bisection_finds_the_limit(wmr_design, stair_profile, monkeypatch):
    """The bisection against a climb that succeeds below a known riser height (0.123 m)."""
    import legforce.wmr.climb as climb_module

    class Fake:
        def __init__(self, height):
            self.climbs = height < 0.123

    monkeypatch.setattr(climb_module, "climb", lambda d, p: Fake(p.riser_height_m))
    height, result = max_step(wmr_design, stair_profile, tol_m=1e-4)
    assert height == pytest.approx(0.123, abs=1e-4) and result.climbs
    monkeypatch.setattr(climb_module, "climb", lambda d, p: Fake(10.0))
    assert max_step(wmr_design, stair_profile) == (0.0, None)


def test_max_step_of_the_baseline_is_zero(wmr_design, stair_profile):
    """The baseline slides back in state 1 at any riser: it climbs nothing (honest result)."""
    assert max_step(wmr_design, stair_profile, tol_m=1e-2) == (0.0, None)


def test_cli_climb_json_and_exit_code(capsys):
    code, out, err = run_cli(capsys, "wmr", "climb", "stair_wmr", "--stair", "stairs", "--json")
    doc = json.loads(out)
    assert code == (0 if doc["climbs"] else 1), err
    assert doc["riser_over_R"] == pytest.approx(3.0)
    assert set(doc["objectives"]) == {"OF1", "OF2", "OF3", "OF4"}
    assert [s["state"] for s in doc["states"]] == list(CLIMB_SEQUENCE)


@pytest.mark.parametrize(
    ("design_name", "state"),
    [("stair_wmr", s) for s in ("1", "3-1", "3-2", "7", "10")]
    + [("stair_wmr_optimized", s) for s in ("1", "3-1", "3-2", "4", "7", "10")],
)  # the baseline is too short to straddle the first riser in state 4
def test_every_state_is_in_whole_robot_equilibrium(stair_profile, design_name, state):
    """Sum of all external forces and moments (pins cancel) vanishes in every configuration, and
    every body is in equilibrium; a state either occurs or says why not (3-1 of the baseline)."""
    design = load_wmr(design_name)
    scan = scan_state(design, stair_profile, STATES[state])
    if state == "3-1" and design_name == "stair_wmr":
        assert not scan.reached and "never reaches its limit" in scan.skipped
        return
    assert scan.reached
    for result in scan.forces:
        scale = max(design.half_weight, max(abs(v) for v in result.solution.values.values()))
        assert np.max(np.abs(result.solution.system_residual)) <= 1e-12 * scale
        bodies = np.concatenate(list(result.solution.body_residuals.values()))
        assert np.max(np.abs(bodies)) <= 1e-12 * scale


def test_optimized_design_climbs_three_wheel_radii(stair_profile):
    """The shipped optimised wmr_design: the whole climb of the 150 mm riser (3 R) succeeds, every
    margin is positive, and max-step reaches at least 3 R (the paper's prototype result)."""
    optimized = load_wmr("stair_wmr_optimized")
    result = climb(optimized, stair_profile)
    assert result.climbs, result.first_failure
    scans = {scan.state: scan for scan in result.scans}
    assert scans["3-1"].reached and scans["3-1"].min_margin > 0  # the pin-limit pose holds
    assert stair_profile.riser_height_m / optimized.R == pytest.approx(3.0)
    assert min(result.objectives) > 0
    # the figures quoted in robots/stair_wmr_optimized.yaml and the README
    assert result.objectives == pytest.approx((9.932, 2.332, 16.274, 41.823), abs=5e-3)
    height, best = max_step(optimized, stair_profile, tol_m=2e-3)
    assert height / optimized.R >= 3.0 - 1e-9 and best.climbs


def test_optimized_verdict_holds_on_a_finer_scan_grid(stair_profile):
    """The climb samples each state every 2 degrees; on a 0.5-degree grid every state of the
    optimised design still holds (no negative margin or normal force between the samples), with
    smallest margins within a few newtons of the 2-degree ones."""
    optimized = load_wmr("stair_wmr_optimized")
    coarse = {s.state: s for s in climb(optimized, stair_profile).scans}
    for state in ("1", "3-2", "7", "10"):
        grid = np.arange(0.0 if state == "1" else -60.0, 90.0001, 0.5)
        fine = scan_state(optimized, stair_profile, STATES[state], grid)
        assert fine.reached and not fine.failures, fine.failures
        assert len(fine.forces) >= len(coarse[state].forces)
        assert fine.min_margin <= coarse[state].min_margin + 1e-9
        assert fine.min_margin == pytest.approx(coarse[state].min_margin, abs=3.0)
