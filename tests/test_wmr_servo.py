"""The servo friction law (``legforce.wmr.servo_law``, ``march(..., law="servo")``): the law at
every pose, its stiff limit (the one-roller drive law), its gain's closed form, the verdict's
insensitivity to the gain, and the CLI. MuJoCo's comparison:
``tools/compare_wmr_tyre_mujoco.py`` (docs/wmr.md)."""

from __future__ import annotations

import functools

import numpy as np
import pytest
from helpers import run_cli, state1_contacts

from legforce.terrain.stair_profile import StairProfile
from legforce.wmr.climb import robust_cases
from legforce.wmr.design import load_wmr
from legforce.wmr.march import march
from legforce.wmr.servo_law import servo_gain_N, solve_servo_forces

ONE_STEP = StairProfile(0.15, 0.26, 1, 0.8, 0.005)


@functools.cache
def _design():
    return load_wmr("stair_wmr_optimized")


@functools.cache
def _climb(law: str, steps: int = 1, gain: float | None = None):
    profile = StairProfile(0.15, 0.26, steps, 0.8, 0.005)
    options = {"servo_gain_N": gain} if law == "servo" else {}
    return march(_design(), profile, 0.6, law=law, **options)


def test_the_gain_is_the_motors_velocity_loop_at_the_rim():
    """K = k_v v / R^2: 200 N m s/rad at 2 cm/s on a 50 mm wheel is 1600 N."""
    design = _design()
    assert servo_gain_N(design) == pytest.approx(200.0 * 0.02 / design.R**2, rel=1e-12)
    assert servo_gain_N(design, 50.0, 0.01) == pytest.approx(50.0 * 0.01 / design.R**2)


@pytest.mark.parametrize("steps", [1, 3])
def test_every_servo_pose_keeps_its_law(steps):
    """Each pose: inside every cone; a rolling rim carries K times its speed deficit, within
    mu N; a sliding one is at +-mu N on its status's side; several wheels roll somewhere."""
    climb = _climb("servo", steps)
    assert climb.cone_violations() == []
    mu, tol = climb.mu, 1e-8 * _design().half_weight
    most_rolling = 0
    for sample in climb.samples:
        f, state = sample.forces, sample.forces.tyre
        if state is None:  # a linkage hanging on two supports keeps the seed's forces
            assert sample.contact_set.size == 2
            continue
        assert f.law == "servo" and f.residual_N < tol and state.motion_per_rim > 0
        most_rolling = max(most_rolling, len(state.rolling))
        for j, status in enumerate(state.status):
            n, t = f.normal_N[j], f.friction_N[j]
            assert t == pytest.approx(state.gain_N * state.speed_deficit[j], abs=tol)
            if status == "roll":
                assert abs(t) <= mu * n + tol
            else:
                assert t == pytest.approx((1 if status == "push" else -1) * mu * n, abs=tol)
    assert most_rolling >= 2  # the drive law allows one


def test_one_rolling_wheel_is_the_drive_law_whatever_the_gain():
    """The solver at a drive-law pose in state 1: from K = 1e4 N up, the fastest wheel rolls and
    the others push at mu N, and then the forces are the drive law's (the roller's friction is
    set by equilibrium, not by K) to rounding (1e-9 of the weight; 1e9 N conditions worst)."""
    sample, wheels, normals = state1_contacts(_climb("drive"), ONE_STEP, _design().R)
    f = sample.forces
    errors = []
    for gain in (1e4, 1e6, 1e9):
        got = solve_servo_forces(
            _design(), sample.points, wheels, normals, False, 0.6, gain, f.speeds
        )
        assert got.tyre.status == ("roll", "push", "push")
        errors.append(
            np.max(np.abs(np.r_[got.normal_N - f.normal_N, got.friction_N - f.friction_N]))
        )
    assert max(errors) < 1e-9 * 2 * _design().half_weight


def test_the_single_steps_verdicts_hold_over_a_sixteenfold_gain():
    """Every third single step of the robust set: the same verdict at K / 4, K and 4 K."""
    design, K = _design(), servo_gain_N(_design())
    for case in robust_cases(design.R)[::3]:
        verdicts = {
            march(design, case.profile(), case.mu, law="servo", servo_gain_N=f * K).climbs
            for f in (0.25, 1.0, 4.0)
        }
        assert len(verdicts) == 1, case


def test_cli_climbs_by_the_servo_law(capsys):
    code, out, err = run_cli(
        capsys, "wmr", "climb", "stair_wmr_optimized", "--stair", "stairs", "--steps", "1",
        "--friction-law", "servo",
    )  # fmt: skip
    assert code == 0, err
    assert "assumes drive speed: speed-controlled motors of finite gain" in out
    assert "the design's own drive is torque" in out


def test_march_rejects_a_bad_gain():
    with pytest.raises(ValueError, match="servo gain"):
        march(_design(), ONE_STEP, 0.6, law="servo", servo_gain_N=0.0)
