"""The climb (the quasi-static march) as users reach it: objectives, the largest riser, the CLI."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from helpers import run_cli

from legforce.terrain.stair_profile import StairProfile
from legforce.wmr.climb import OBJECTIVE_STATES, climb, climb_to_dict, max_step, objectives
from legforce.wmr.design import load_wmr

ROBOTS = Path(__file__).resolve().parents[1] / "robots"

#: a design found by a seeded random search of the march (2026-12-18, /work search seed 21)
#: that climbs single 150/260 mm steps at mu 0.6 to 0.8; a test fixture, not a shipped design
CLIMBER = {
    "L1": 0.04493423970234403,
    "L2": 0.18371587216254193,
    "L3": 0.08827823857730842,
    "L4": 0.401550644373686,
    "L5": 0.0447142719229371,
    "L6": 0.11285191080014798,
    "L7": 0.1459811858206903,
    "L8": 0.24905722445923834,
    "L9": 0.002299346975651456,
    "L10": 0.13792529812957777,
    "L11": 0.40669577228411324,
    "L12": 0.2318838590652159,
    "theta_max": 1.1309183790946808,
}


@pytest.fixture(scope="module")
def climber():
    return load_wmr("stair_wmr_optimized").replace(**CLIMBER)


@pytest.fixture(scope="module")
def one_step(stair_profile):
    return replace(stair_profile, steps=1)


def test_baseline_slips_at_the_riser_as_the_seed_predicts(wmr_design, one_step):
    """The baseline's state-1 margin (OF1, eq. 50) is negative at mu 0.6: wheel 1 slips at the
    first riser, and the failure names the wheel and the face."""
    result = climb(wmr_design, one_step, 0.6)
    failure = result.failure
    assert not result.climbs and failure is not None
    assert (failure.kind, failure.wheel, str(failure.face)) == ("slip", 1, "riser 0")
    assert objectives(result)["OF1"] < 0


def test_a_climbing_design_passes_every_dominant_state(climber, one_step):
    result = climb(climber, one_step, 0.7)
    assert result.climbs and result.failure is None
    labels = {s.label for s in result.samples}
    assert {"1", "3-2", "10"} <= labels
    of = objectives(result)
    for name, (states, _) in OBJECTIVE_STATES.items():
        margins = [s.forces.margin_N for s in result.samples if s.label in states and s.climber]
        assert of[name] == (min(margins) if margins else np.inf)
    assert all(v >= 0 for v in of.values())


def test_a_flight_on_long_treads_repeats_from_the_first_step(climber):
    """Treads longer than the wheelbase: the robot meets each riser in the same pose."""
    result = climb(climber, StairProfile(0.15, 0.7, 3, 0.8, 0.005), 0.7)
    assert result.climbs and result.periodic_from_step == 0


def test_max_step_scans_then_bisects_and_reports_a_gap(wmr_design, one_step, monkeypatch):
    """Against a fake climb that succeeds below 0.123 m and again in 0.15-0.16 m."""
    import legforce.wmr.climb as climb_module

    class Fake:
        def __init__(self, height):
            self.climbs = height < 0.123 or 0.15 < height < 0.16
            self.failure = None

    monkeypatch.setattr(climb_module, "march", lambda d, p, mu=None: Fake(p.riser_height_m))
    found = max_step(wmr_design, one_step)
    assert found.height_m == pytest.approx(0.123, abs=1e-4)
    assert found.first_failure_m is not None and found.first_failure_m > found.height_m
    assert found.climbs_again_m and all(0.15 < h < 0.16 for h in found.climbs_again_m)


def test_climb_json_carries_what_an_independent_check_needs(climber, one_step):
    doc = json.loads(json.dumps(climb_to_dict(climb(climber, one_step, 0.7))))
    assert doc["climbs"] and doc["failure"] is None
    assert doc["units"]["angles"] == "rad" and "theta_max_rad" in doc
    sample = doc["samples"][len(doc["samples"]) // 2]
    assert {"G_m", "P_m", "x_C_m", "theta1_rad", "stop_moment_Nm", "pins_N"} <= set(sample)
    for contact in sample["contacts"]:
        assert {"wheel", "face", "face_index", "friction_law", "normal_N", "friction_N"} <= set(
            contact
        )
    assert set(doc["objectives_N"]) == {"OF1", "OF2", "OF3", "OF4"}
    assert doc["objective_wheels"] == {"OF1": 1, "OF2": 2, "OF3": 3, "OF4": 3}


def test_cli_climb_exit_codes_table_units_and_json(capsys):
    code, out, err = run_cli(
        capsys, "wmr", "climb", "stair_wmr", "--stair", "stairs", "--steps", "1"
    )
    assert code == 1 and "FAILS (slip)" in out and "[m]" in out, err
    assert "mu 0.6" in out  # the stair file's mu
    code, out, err = run_cli(
        capsys, "wmr", "climb", "stair_wmr", "--stair", "stairs", "--steps", "1", "--json"
    )
    doc = json.loads(out)
    assert code == 1 and doc["climbs"] is False and doc["mu"] == 0.6
    assert doc["objectives_N"]["OF2"] is None  # a state not reached is null, never -inf


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--steps", "0"], "--steps"),
        (["--mu", "-1"], "--mu"),
    ],
)
def test_cli_climb_bad_input_is_one_line(capsys, argv, message):
    code, _, err = run_cli(capsys, "wmr", "climb", "stair_wmr", "--stair", "stairs", *argv)
    assert code == 2 and message in err and len(err.strip().splitlines()) == 1
    assert "Traceback" not in err


def test_cli_climb_refuses_a_stair_the_wheels_cannot_meet(capsys, tmp_path):
    low = tmp_path / "low.yaml"
    low.write_text(
        "kind: stairs\nriser_height: 0.04\ntread_length: 0.26\nsteps: 2\nstart: 0.8\n"
        "nosing_radius: 0.005\n"
    )
    code, _, err = run_cli(capsys, "wmr", "climb", "stair_wmr", "--stair", str(low))
    assert code == 2 and "not higher than the wheel radius" in err
    assert len(err.strip().splitlines()) == 1


def test_a_failed_flight_still_writes_finite_json(climber, stair_profile):
    """A jammed 5-step climb: every number finite (no inf clearance, no -inf objective)."""
    from legforce.core.io import to_json

    result = climb(climber, stair_profile, 0.6)
    assert not result.climbs
    json.loads(to_json(climb_to_dict(result)))


def test_cli_refuses_a_design_whose_wheels_overlap(capsys, tmp_path):
    """L12 below the wheel diameter: wheels 1 and 2 would overlap. (A design whose four-bar
    does not close cannot be written: link 3's length is that of the rest pose, eq. 10.)"""
    import yaml

    spec = yaml.safe_load((ROBOTS / "stair_wmr.yaml").read_text())
    spec["L12"] = 0.06
    path = tmp_path / "overlap.yaml"
    path.write_text(yaml.safe_dump(spec))
    code, _, err = run_cli(capsys, "wmr", "climb", str(path), "--stair", "stairs")
    assert code == 2 and "wheels 1 and 2 would overlap" in err and str(path) in err
    assert len(err.strip().splitlines()) == 1
