"""``wmr simulate --robust``: the dynamic verdict over the contact range (issue 26, item 3): the
chatter measure on synthetic force histories, the grid and its verdict on a fake simulation,
the command's line, and one real run in MuJoCo (slow)."""

from __future__ import annotations

import json
from dataclasses import dataclass

import numpy as np
import pytest
from helpers import run_cli

from legforce.wmr.design import load_wmr
from legforce.wmr.mjcf import SOFT_TYRE, ContactSettings
from legforce.wmr.robust_sim import (
    CHATTER_MAX_PER_S,
    CHATTER_STEP_FRACTION,
    ROBUST_IMPRATIOS,
    ROBUST_TIME_CONSTANTS_S,
    RobustRun,
    RobustSimulation,
    chatter_per_s,
    side_weight_N,
    simulate_robust,
)

WEIGHT_N = 50.0


@dataclass
class FakeSample:
    t_s: float
    forces: tuple[float, float, float]

    def normal(self, wheel: int) -> float:
        return self.forces[wheel - 1]


@dataclass
class FakeResult:
    samples: list
    outcome: dict


def history(frequency_hz: float, amplitude_N: float, seconds: float = 10.0) -> FakeResult:
    """Wheel 2's normal force oscillating about 20 N (wheels 1 and 3 steady), sampled every
    10 ms as the simulation samples."""
    times = np.arange(0.0, seconds, 0.01)
    wave = 20.0 + amplitude_N * np.sin(2 * np.pi * frequency_hz * times + 0.3)
    samples = [
        FakeSample(float(t), (15.0, float(n), 18.0)) for t, n in zip(times, wave, strict=True)
    ]
    return FakeResult(samples, {"result": "climbs", "detail": "", "t_s": seconds})


def test_a_steady_or_slowly_varying_contact_does_not_chatter():
    assert chatter_per_s(history(0.0, 0.0), WEIGHT_N) == 0.0
    assert chatter_per_s(history(0.3, 5.0), WEIGHT_N) == 0.0  # a slow swing: small steps


def test_a_contact_oscillating_at_20_hz_chatters_at_its_rate():
    """Each period reverses the trend twice: about 40 a second above the step threshold."""
    rate = chatter_per_s(history(20.0, 5.0), WEIGHT_N)
    assert 30.0 < rate <= 41.0 and rate > CHATTER_MAX_PER_S


def test_the_threshold_scales_with_the_weight():
    """A 20 Hz ripple that chatters on this robot is quiet against a ten times heavier one."""
    ripple = history(20.0, 2 * CHATTER_STEP_FRACTION * WEIGHT_N)  # steps of about 2.3 N
    assert chatter_per_s(ripple, WEIGHT_N) > CHATTER_MAX_PER_S
    assert chatter_per_s(ripple, 10 * WEIGHT_N) == 0.0


def test_the_side_weight_is_the_simulated_masses():
    design = load_wmr("stair_wmr_optimized")
    expected = (2 * design.M_W1 + design.M_W2 + 0.5 * design.M_b) * design.g
    assert side_weight_N(design) == pytest.approx(expected, rel=1e-12)


def test_the_grid_reuses_the_commands_run_and_climbs_only_if_every_setting_does(monkeypatch):
    import legforce.wmr.simulate as simulate_module

    seen: list[ContactSettings] = []

    def simulate(design, profile, steps=None, mu=None, contact=SOFT_TYRE, **_):
        seen.append(contact)
        stalls = contact.time_constant_s == 0.02 and contact.impratio == 10.0
        result = history(0.0, 0.0)
        if stalls:
            result.outcome = {"result": "stalls", "detail": "no progress", "t_s": 31.0}
        return result

    monkeypatch.setattr(simulate_module, "simulate", simulate)
    design = load_wmr("stair_wmr_optimized")
    mine = history(0.0, 0.0)
    robust = simulate_robust(design, None, 1, 0.6, done={SOFT_TYRE: mine})
    grid = {(r.contact.time_constant_s, r.contact.impratio) for r in robust.runs}
    assert grid == {(t, i) for t in ROBUST_TIME_CONSTANTS_S for i in ROBUST_IMPRATIOS}
    assert SOFT_TYRE not in seen and len(seen) == len(grid) - 1  # the command's run reused
    assert not robust.climbs
    assert robust.range_text() == "time constants 0.02-0.1 s, impratio 1-10"
    doc = json.loads(json.dumps(robust.to_dict()))
    assert doc["climbs"] is False
    assert doc["not_covered"] == (
        "the timestep, the solver, the wheel-speed tolerance, a torque limit (the motors unlimited)"
    )


def test_the_commands_line_names_failures_and_chatter():
    from legforce.cli.wmr_simulate import _robust_line

    runs = (
        RobustRun(ContactSettings(0.02), "stalls", "no progress", 31.0, 18.5),
        RobustRun(ContactSettings(0.1), "climbs", "", 40.0, 0.5),
    )
    line = _robust_line(RobustSimulation(runs))
    assert line.startswith("robust (time constants 0.02-0.1 s, impratio 1-1): climbs at 1 of 2")
    assert "stalls at 0.02 s / impratio 1 (t = 31.0 s)" in line
    assert "chatter at 1 settings (worst 18.5 normal-force reversals/s at 0.02 s" in line


@pytest.mark.slow
def test_one_step_climbs_over_the_range_in_mujoco(tmp_path, capsys):
    """The shipped design's 150 / 260 mm step at mu 0.6 climbs at every setting of the range,
    quietly at every one, the stiff 0.02 s included (the tyre's soft first touch; with the
    contact hard from the first touch it chattered at 20-23 reversals/s at 0.02 s)."""
    pytest.importorskip("mujoco")
    out = tmp_path / "sim"
    code, stdout, err = run_cli(
        capsys, "wmr", "simulate", "stair_wmr_optimized", "--stair", "stairs", "--steps", "1",
        "--robust", "--no-animation", "-o", str(out),
    )  # fmt: skip
    assert code == 0, err
    assert "climbs at 6 of 6 settings" in stdout
    doc = json.loads((out / "robust.json").read_text())
    quiet = {r["contact"]["time_constant_s"]: r["quiet"] for r in doc["runs"]}
    assert quiet[0.1] and quiet[0.05] and quiet[0.02]  # the stiff contact is quiet too
    line = next(x for x in stdout.splitlines() if x.startswith("robust ("))
    assert "climbs at 6 of 6 settings" in line and "chatter" not in line


def test_the_corners_of_the_robust_set():
    from legforce.wmr.climb import robust_cases
    from legforce.wmr.robust_sim import corner_cases

    R = load_wmr("stair_wmr_optimized").R
    corners = corner_cases(robust_cases(R, (2, 2.5, 3), (0.22, 0.26, 0.30), (0.6, 0.7, 0.8), 3))
    got = [(round(c.riser_m / R, 9), c.tread_m, c.mu, c.steps) for c in corners]
    assert got == [
        (2, 0.22, 0.6, 3),
        (2, 0.30, 0.6, 3),
        (3, 0.22, 0.6, 3),
        (3, 0.30, 0.6, 3),
        (3, 0.22, 0.8, 3),
    ]
    one = corner_cases(robust_cases(R, (2,), (0.26,), (0.7,), 1))
    assert len(one) == 1  # a set of one stair has one corner


@pytest.mark.parametrize("stall_at", [None, 0.05])
def test_robust_confirm_runs_the_corners_over_the_range(capsys, monkeypatch, stall_at):
    """A fake simulation (climbing, or stalling at one time constant): the quasi-static table,
    then one line per corner flight, and exit 1 unless every setting climbs."""
    import legforce.wmr.simulate as simulate_module

    def simulate(design, profile, steps=None, mu=None, contact=SOFT_TYRE, **_):
        result = history(0.0, 0.0)
        if contact.time_constant_s == stall_at:
            result.outcome = {"result": "stalls", "detail": "no progress", "t_s": 20.0}
        return result

    monkeypatch.setattr(simulate_module, "simulate", simulate)
    monkeypatch.setattr(simulate_module, "import_mujoco", lambda: None)
    argv = ["wmr", "robust", "stair_wmr_optimized", "--risers", "2", "--treads", "0.26",
            "--mus", "0.7", "--flight-steps", "1", "--confirm"]  # fmt: skip
    code, out, err = run_cli(capsys, *argv)
    lines = out.splitlines()
    assert lines[0] == "design stair_wmr_optimized: climbs 1 of 1 stairs", err
    at = next(i for i, line in enumerate(lines) if "corner flights over the contact range" in line)
    assert lines[at + 1].startswith("  100.0/260 mm, mu 0.7: robust (time constants 0.02-0.1 s")
    if stall_at is None:
        assert code == 0 and "climbs at 6 of 6 settings" in lines[at + 1]
    else:
        assert code == 1 and "climbs at 4 of 6 settings; stalls at 0.05 s / impratio 1" in out
    code, out, _ = run_cli(capsys, *argv, "--json")
    doc = json.loads(out)
    assert len(doc["dynamic"]) == 1 and doc["dynamic"][0]["climbs"] is (stall_at is None)


def test_the_grid_takes_rim_speeds_and_a_torque_limit(monkeypatch, capsys, tmp_path):
    import legforce.wmr.simulate as simulate_module

    seen = []

    def simulate(design, profile, steps=None, mu=None, contact=SOFT_TYRE, **options):
        seen.append((contact, options["wheel_speed_rad_s"] * design.R, options["torque_limit_Nm"]))
        return history(0.0, 0.0)

    monkeypatch.setattr(simulate_module, "simulate", simulate)
    design = load_wmr("stair_wmr_optimized")
    robust = simulate_robust(
        design, None, 1, 0.6, rim_speeds_m_s=(0.01, 0.03), torque_limits_Nm=(None, 1.5)
    )
    assert len(robust.runs) == len(seen) == 3 * 2 * 2 * 2
    assert {(round(s, 12), t) for _, s, t in seen} == {(0.01, None), (0.01, 1.5), (0.03, None),
                                                      (0.03, 1.5)}  # fmt: skip
    assert robust.range_text() == (
        "time constants 0.02-0.1 s, impratio 1-10, rim speeds 1-3 cm/s, torque limits 1.5 N m"
    )
    assert robust.to_dict()["not_covered"] == "the timestep, the solver"
    code, out, err = run_cli(
        capsys, "wmr", "simulate", "stair_wmr_optimized", "--stair", "stairs", "--steps", "1",
        "--torque-limit", "2", "-o", str(tmp_path / "sim"),
    )  # fmt: skip
    assert code == 2 and out == "" and err.count("\n") == 1
    assert "--torque-limit: only with --robust" in err
    assert not (tmp_path / "sim").exists()  # refused before anything is written
