"""Overturning about the support line (seed 001, eqs. 10-13, with gravity counted once)."""

from __future__ import annotations

import json

import numpy as np
import pytest
from helpers import run_cli

from legforce import AnalysisError, load_terrain, place
from legforce.stability.overturning import overturn, tilt_history

LIFTED = {"LH_hip": np.radians(35.0), "RH_hip": np.radians(-35.0)}


@pytest.fixture(scope="module")
def unstable(quadruped):
    """Quadruped with LF lifted and the hind feet turned back: G outside the support triangle."""
    return place(quadruped, load_terrain("flat"), support=["RF", "LH", "RH"], joint_angles=LIFTED)


def test_energy_is_conserved_and_tilt_grows(unstable):
    result = overturn(unstable, 0.2, 3.63, 0.174533)
    assert result.energy_drift <= 1e-8
    _, alpha, rate = tilt_history(result.mass, result.inertia, result.AG, result.alpha0, 9.81, 0.5)
    tilt = result.alpha0 - alpha
    assert np.all(np.diff(tilt) > 0)  # monotone once the centre of mass is outside
    assert np.all(rate[1:] < 0)
    J = result.inertia + result.mass * result.AG**2
    energy = 0.5 * J * rate**2 + result.mass * 9.81 * result.AG * np.sin(alpha)
    assert np.max(np.abs(energy - energy[0])) <= 1e-8 * abs(energy[0])


def test_start_follows_the_closed_form_and_not_the_printed_double_count(unstable):
    """From rest, alpha(t) = alpha0 - (m g AG cos(alpha0) / J) t^2 / 2 + O(t^4): single gravity
    count. The printed eq. (13) would double the curvature."""
    r = overturn(unstable, 0.2, 3.63, 0.174533)
    J = r.inertia + r.mass * r.AG**2
    t = 1e-4
    _, alpha, _ = tilt_history(r.mass, r.inertia, r.AG, r.alpha0, 9.81, t)
    expected = r.alpha0 - 0.5 * (r.mass * 9.81 * r.AG * np.cos(r.alpha0) / J) * t**2
    assert alpha[-1] == pytest.approx(expected, abs=1e-11)
    doubled = r.alpha0 - (r.mass * 9.81 * r.AG * np.cos(r.alpha0) / J) * t**2
    assert abs(alpha[-1] - doubled) > 1e-9


def test_speed_and_tilt_limit_are_consistent(unstable):
    r = overturn(unstable, 0.2, 3.63, 0.174533)
    assert r.axis_feet == ("RF", "LH")
    assert r.swing_time == pytest.approx(0.2 / 3.63)
    assert r.tilt_at_swing_end < r.tilt_limit  # 3.63 m/s crosses in time (the seed's example)
    slower = overturn(unstable, 0.2, 0.99 * r.min_speed, 0.174533)
    assert slower.tilt_at_swing_end > r.tilt_limit
    faster = overturn(unstable, 0.2, 1.01 * r.min_speed, 0.174533)
    assert faster.tilt_at_swing_end < r.tilt_limit


def test_stable_stance_does_not_overturn(quadruped):
    with pytest.raises(AnalysisError, match="statically stable"):
        overturn(place(quadruped, load_terrain("flat")), 0.2, 3.63, 0.174533)


def test_cli_overturn_json(capsys):
    code, out, err = run_cli(
        capsys, "overturn", "quadruped", "--terrain", "flat", "--support", "RF,LH,RH",
        "--joints", "LH_hip=35,RH_hip=-35", "--json",
    )  # fmt: skip
    assert code == 0, err
    doc = json.loads(out)
    assert doc["axis_feet"] == ["RF", "LH"] and doc["min_speed"] > 0 and doc["energy_drift"] <= 1e-8


def test_axis_inertia_is_the_sum_of_the_bodies_about_the_centre_of_mass(quadruped):
    """Pinocchio's centroidal inertia about an axis through G equals the bodies' inertias moved
    there by the parallel-axis theorem, summed (written out here), with a turned base."""
    import dataclasses

    import pinocchio as pin

    from legforce import load_terrain, place
    from legforce.stability.overturning import _axis_inertia

    placement = place(quadruped, load_terrain("flat"))
    q = placement.q.copy()
    q[3:7] = pin.Quaternion(pin.exp3(np.array([0.3, -0.5, 0.9]))).coeffs()
    turned = dataclasses.replace(placement, q=q)
    model, data = quadruped.model, quadruped.model.createData()
    pin.forwardKinematics(model, data, q)
    com = quadruped.center_of_mass(q)
    total = np.zeros((3, 3))
    for j in range(1, model.njoints):
        body = model.inertias[j]
        R, p = data.oMi[j].rotation, data.oMi[j].translation
        c = p + R @ body.lever - com
        total += R @ body.inertia @ R.T + body.mass * (c @ c * np.eye(3) - np.outer(c, c))
    axis = np.array([0.3, 0.8, 0.1]) / np.linalg.norm([0.3, 0.8, 0.1])
    assert _axis_inertia(turned, axis) == pytest.approx(axis @ total @ axis, rel=1e-12)


def test_the_tilt_limit_is_found_whatever_the_horizon(unstable):
    # the robot swings about the support line (tilt 0 .. 5.5 rad, period about 70 s here): at
    # a horizon of 10 swings = 70 s it is back near its start, where the tilt at the horizon's
    # end is below the limit although the limit was passed long before
    short = overturn(unstable, 0.2, 3.63, 0.174533)
    long = overturn(unstable, 0.7, 0.1, 0.174533)  # a 7 s swing: horizon 70 s
    _, alpha, _ = tilt_history(long.mass, long.inertia, long.AG, long.alpha0, 9.81, 70.0)
    assert long.alpha0 - alpha[-1] < 0.174533  # the case the end sample alone misses
    assert long.time_to_limit == pytest.approx(short.time_to_limit, rel=1e-9)


@pytest.mark.parametrize(("step", "speed"), [("0.2", "0.001"), ("10", "0.5"), ("1e-3", "1e-6")])
def test_a_swing_longer_than_its_bound_is_refused_before_any_work(capsys, step, speed):
    from legforce.core.errors import InputError
    from legforce.core.limits import OVERTURN_SWING_MAX_S

    argv = ["overturn", "no-such-robot", "--terrain", "flat", "--step", step, "--speed", speed]
    code, out, err = run_cli(capsys, *argv)
    assert (code, out) == (2, "") and len(err.splitlines()) == 1, err
    assert f"--step {float(step):g} m / --speed {float(speed):g} m/s" in err
    assert f"at most {OVERTURN_SWING_MAX_S:g} s" in err
    with pytest.raises(InputError, match="a swing of"):
        overturn(None, float(step), float(speed), 0.1)  # the library refuses it too
