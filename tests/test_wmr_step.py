"""``wmr max-step --dynamic``: the largest riser MuJoCo climbs beside the march's (issue 26,
item 5), its scan and bisection (on a fake simulation, fast), the command line (options that
need ``--dynamic``, a missing mujoco, both limits printed and in the JSON), and one real scan
in MuJoCo (slow)."""

from __future__ import annotations

import json
import math
from dataclasses import replace

import pytest
from helpers import run_cli

from legforce.cli import wmr_step
from legforce.terrain.load import load_terrain
from legforce.wmr.climb import drive_assumed
from legforce.wmr.design import load_wmr
from legforce.wmr.mjcf import SOFT_TYRE, ContactSettings

#: the fake robot climbs every riser below this [m]
FAKE_LIMIT_M = 0.1234


class FakeResult:
    def __init__(self, height_m: float) -> None:
        self.climbs = height_m < FAKE_LIMIT_M
        self.outcome = {"result": "flips", "detail": "body pitch 61 deg", "wheel": 1,
                        "face": "riser 0", "t_s": 12.5}  # fmt: skip


@pytest.fixture
def fake_simulate(monkeypatch):
    """``simulate`` replaced by a riser test, recording the contact settings it is given."""
    import legforce.wmr.simulate as simulate_module

    seen: list[ContactSettings] = []

    def simulate(design, profile, mu=None, contact=SOFT_TYRE, **_):
        seen.append(contact)
        return FakeResult(profile.riser_height_m)

    monkeypatch.setattr(simulate_module, "simulate", simulate)
    return seen


def test_the_dynamic_limit_is_scanned_then_bisected_to_a_millimetre(fake_simulate):
    from legforce.wmr.dynamic_step import DYNAMIC_SCAN_STEP_M, DYNAMIC_TOLERANCE_M, dynamic_max_step

    design, profile = load_wmr("stair_wmr"), load_terrain("stairs").profile
    found = dynamic_max_step(design, profile, 0.7, ContactSettings(0.05, impratio=2.0))
    limit = found.limit
    assert limit.height_m < FAKE_LIMIT_M <= limit.first_failure_m
    assert limit.first_failure_m - limit.height_m < DYNAMIC_TOLERANCE_M
    steps = [b - a for a, b in zip(limit.scanned_m, limit.scanned_m[1:], strict=False)]
    assert steps and all(math.isclose(s, DYNAMIC_SCAN_STEP_M, rel_tol=1e-9) for s in steps)
    assert limit.scanned_m[-1] <= 5 * design.R + 1e-12
    assert limit.first_failure == "flips: body pitch 61 deg (wheel 1 on riser 0, t = 12.5 s)"
    assert set(fake_simulate) == {ContactSettings(0.05, impratio=2.0)}
    doc = found.to_dict()
    assert doc["contact"] == {"time_constant_s": 0.05, "damping_ratio": 1.0, "impratio": 2.0}


def test_the_help_states_the_simulations_default_tyre():
    assert SOFT_TYRE.time_constant_s == wmr_step.SOFT_TYRE_S


@pytest.mark.parametrize("option", [["--impratio", "2"], ["--time-constants", "0.02"]])
def test_the_contact_options_need_dynamic(capsys, option):
    code, out, err = run_cli(
        capsys, "wmr", "max-step", "stair_wmr", "--stair", "stairs", "--steps", "1", *option
    )
    assert code == 2 and out == "" and err.count("\n") == 1
    assert f"{option[0]}: only with --dynamic" in err


def test_a_missing_mujoco_is_one_line_before_any_work(capsys, monkeypatch):
    import legforce.wmr.simulate as sim
    from legforce.core.errors import InputError

    def missing():
        raise InputError('mujoco is not installed: pip install "legforce[sim]"')

    monkeypatch.setattr(sim, "import_mujoco", missing)
    code, out, err = run_cli(
        capsys, "wmr", "max-step", "stair_wmr", "--stair", "stairs", "--steps", "1", "--dynamic"
    )
    assert code == 2 and out == "" and err.count("\n") == 1 and "mujoco" in err


@pytest.fixture
def fake_march(monkeypatch):
    import legforce.wmr.climb as climb_module

    class Result:
        def __init__(self, climbs: bool) -> None:
            self.climbs, self.failure = climbs, None

    monkeypatch.setattr(
        climb_module, "march", lambda d, p, mu=None: Result(p.riser_height_m < 2.5 * d.R)
    )


def test_both_limits_are_printed_and_in_the_json(capsys, monkeypatch, fake_march, fake_simulate):
    import legforce.wmr.simulate as sim

    monkeypatch.setattr(sim, "import_mujoco", lambda: None)
    argv = ["wmr", "max-step", "stair_wmr", "--stair", "stairs", "--steps", "1", "--dynamic",
            "--time-constants", "0.02,0.1", "--impratio", "3"]  # fmt: skip
    code, out, err = run_cli(capsys, *argv)
    assert code == 0, err
    lines = out.splitlines()
    assert lines[1].startswith("  march (quasi-static, every 2.5 mm, to 0.1 mm): climbs every")
    assert lines[2] == "    assumes " + drive_assumed(
        load_wmr("stair_wmr")
    )  # what the march assumes
    assert lines[3].startswith("  MuJoCo drives the wheels at one rim speed")
    assert lines[4].startswith("  MuJoCo (contact time constant 0.02 s, impratio 3; every 10 mm")
    assert lines[5].startswith("  MuJoCo (contact time constant 0.1 s, impratio 3;")
    assert lines[6].startswith("  MuJoCo over the 2 settings: every riser up to ")
    least_mm = float(lines[6].split()[-2])
    assert 1e3 * FAKE_LIMIT_M - 1.0 < least_mm < 1e3 * FAKE_LIMIT_M
    code, out, err = run_cli(capsys, *argv, "--json")
    doc = json.loads(out, parse_constant=lambda name: pytest.fail(f"non-finite {name}"))
    assert [d["contact"]["time_constant_s"] for d in doc["dynamic"]] == [0.02, 0.1]
    assert doc["dynamic_max_riser_m"] == min(d["max_riser_m"] for d in doc["dynamic"])
    assert doc["dynamic_max_riser_m"] < FAKE_LIMIT_M <= doc["dynamic"][0]["first_failure_riser_m"]
    assert abs(doc["max_riser_m"] - 2.5 * load_wmr("stair_wmr").R) <= 1e-4  # the march's


@pytest.mark.slow
def test_the_shipped_design_in_mujoco_climbs_the_steps_the_march_climbs():
    """A coarse real scan (every 50 mm, to 5 mm): MuJoCo climbs the shipped design's single
    steps up to at least the 150 mm test stair, as the march does at mu 0.7 (docs/wmr.md)."""
    pytest.importorskip("mujoco")
    from legforce.wmr.dynamic_step import dynamic_max_step

    design = load_wmr("stair_wmr_optimized")
    profile = replace(load_terrain("stairs").profile, steps=1)
    found = dynamic_max_step(design, profile, 0.7, step_m=0.05, tolerance_m=0.005, top_R=4.2)
    assert found.limit.height_m >= 0.15, found.limit
    assert found.limit.first_failure is None or found.limit.first_failure.split(":")[0] in (
        "stalls",
        "flips",
        "folds",
        "timeout",
    )
