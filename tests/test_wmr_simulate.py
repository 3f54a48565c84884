"""legforce wmr simulate: the planar MuJoCo model of the stair WMR against the quasi-static one."""

from __future__ import annotations

import dataclasses
import json
import sys

import numpy as np
import pytest
from helpers import STATE_DRIVEN_WMR, WMR_2026_12_18, run_cli

mujoco = pytest.importorskip("mujoco", reason='the MuJoCo check needs pip install "legforce[sim]"')

from legforce.terrain.load import load_terrain  # noqa: E402
from legforce.terrain.stair_profile import StairProfile  # noqa: E402
from legforce.wmr.design import load_wmr  # noqa: E402
from legforce.wmr.mjcf import LINK_MASS_KG, PIN_LOWER_DEG, build_mjcf  # noqa: E402
from legforce.wmr.sim_compare import (  # noqa: E402
    compare,
    flat_reference,
    march_reference,
    state1_reference,
)
from legforce.wmr.simulate import _Goal, simulate  # noqa: E402


@pytest.fixture(scope="module")
def stair():
    return load_terrain("stairs").profile


@pytest.fixture(scope="module")
def optimized():
    return load_wmr(STATE_DRIVEN_WMR)


@pytest.fixture(scope="module")
def state1_run(optimized, stair):
    """The optimised design driven into the first riser: 4 s covers state 1 (wheel 1 climbing
    the riser, wheels 2 and 3 sliding on the floor)."""
    return simulate(optimized, stair, steps=1, duration_s=4.0)


def test_mjcf_loads_as_a_planar_model(optimized, stair):
    model = mujoco.MjModel.from_xml_string(build_mjcf(optimized, stair))
    # root slide x, slide z, pitch; pins P, Q, R; three wheels
    assert model.nq == model.nv == 9
    assert model.neq == 1 and model.nu == 3
    hinges = model.jnt_type == mujoco.mjtJoint.mjJNT_HINGE
    assert hinges.sum() == 7
    np.testing.assert_allclose(np.abs(model.jnt_axis[hinges]), [[0.0, 1.0, 0.0]] * 7)
    # masses of the quasi-static model: M_b / 2 at G, M_W1 twice, M_W2, and three light links
    expected = optimized.M_b / 2 + 2 * optimized.M_W1 + optimized.M_W2
    assert model.body_mass.sum() == pytest.approx(expected + 3 * LINK_MASS_KG, rel=1e-12)


def test_four_bar_closure_and_pin_range_hold(state1_run, optimized):
    closure = max(s.closure_m for s in state1_run.samples)
    assert closure < 1e-3 * optimized.L[11]  # below 0.4 mm on a 0.41 m wheelbase
    pins = np.degrees([s.pin for s in state1_run.samples])
    limit = np.degrees(optimized.theta_max)
    assert pins.max() <= limit + 0.2  # soft limit: 0.2 deg of overshoot at most
    assert pins.min() >= PIN_LOWER_DEG - 0.2
    assert pins.max() > 10.0  # the pin did move in state 1 (link 1 turns up the riser)


def test_state1_normal_forces_agree_with_state_forces(state1_run, optimized, stair):
    """Slow: inertial loads <= 1 % of the weight over +-0.1 s (see legforce.wmr.simulate)."""
    result = compare(state1_run, state1_reference(optimized, stair))
    assert result["compared"] >= 10, result
    assert result["worst_rel_error"] < 0.05, result["wheels"]
    assert set(result["wheels"]) == {"1", "2", "3"}
    for phase in result["phases"]:  # inside state 1's range of theta1 (0 .. 33 deg)
        assert 0.0 <= phase["theta1_deg"][0] <= phase["theta1_deg"][1] < 34.0


def test_state1_comparison_sees_the_riser_contact(state1_run):
    faces = {s.faces(1) for s in state1_run.samples}
    assert ("riser 0",) in faces  # wheel 1 alone against the first riser
    assert ("tread 0",) in faces  # and before, on the floor


def test_standing_robot_carries_the_static_forces(optimized, stair):
    """Wheels held, on the floor: the normal forces of the frictionless equilibrium, to 2 %."""
    standing = simulate(optimized, stair, steps=1, duration_s=1.5, drive=False)
    assert standing.outcome["result"] == "timeout"
    # settled: inertial loads below 0.1 % of the weight (the soft contacts, soft at first
    # touch, settle in ~0.7 s: 81 of the 150 samples)
    result = compare(standing, flat_reference(optimized, stair), slow_ratio=1e-3)
    assert result["compared"] >= 50
    assert result["worst_rel_error"] < 0.02, result["wheels"]
    # the floor carries the whole weight: the quasi-static model's and the three light links'
    carried = sum(standing.samples[-1].normal(w) for w in (1, 2, 3))
    links = 3 * LINK_MASS_KG * optimized.g
    assert carried == pytest.approx(optimized.half_weight + links, rel=1e-4)


def test_compare_takes_any_reference(state1_run):
    nothing = compare(state1_run, lambda sample: None)
    assert nothing["compared"] == 0 and nothing["worst_rel_error"] is None
    doubled = compare(state1_run, lambda s: {w: 2 * s.normal(w) for w in (1, 2, 3)})
    assert doubled["worst_rel_error"] == pytest.approx(0.5)


def test_goal_says_climbs_when_wheel_3_is_on_the_goal_tread(state1_run, optimized, stair):
    import dataclasses

    goal = _Goal(optimized, stair, 2)
    sample = state1_run.samples[-1]
    assert goal.check([sample], drive=True) is None
    on_top = dict(sample.points, C=(stair.riser_s(1) + 0.1, 2 * stair.riser_height_m + 0.05))
    verdict = goal.check([dataclasses.replace(sample, points=on_top)], drive=True)
    assert verdict["result"] == "climbs" and verdict["wheel"] == 3
    tipped = dataclasses.replace(sample, theta_b=np.radians(61.0))
    assert _Goal(optimized, stair, 2).check([tipped], drive=True)["result"] == "flips"


def test_goal_says_stalls_after_six_seconds_without_progress(state1_run, optimized, stair):
    import dataclasses

    goal, sample = _Goal(optimized, stair, 1), state1_run.samples[-1]
    still = [dataclasses.replace(sample, t_s=t) for t in np.round(np.arange(0.0, 6.65, 0.1), 6)]
    verdicts = [goal.check(still[: k + 1], drive=True) for k in range(len(still))]
    assert all(v is None for v in verdicts[:-1])  # more than 6 s after the drive starts (0.5 s)
    assert verdicts[-1]["result"] == "stalls" and verdicts[-1]["wheel"] == 1


def test_cli_writes_its_files(tmp_path, capsys):
    folder = tmp_path / "sim"
    code, out, err = run_cli(
        capsys,
        "wmr",
        "simulate",
        STATE_DRIVEN_WMR,
        "--stair",
        "stairs",
        "--steps",
        "1",
        "--duration",
        "2.5",
        "--no-animation",
        "-o",
        str(folder),
    )
    assert code == 1, err  # 2.5 s is too short to climb: "does not climb" is exit 1
    assert out.count("\n") == 1 and "does not climb: timeout" in out
    doc = json.loads((folder / "simulate.json").read_text())
    assert doc["outcome"]["result"] == "timeout" and doc["climbs"] is False
    assert doc["rim_speed_m_s"] == pytest.approx(0.02)
    assert "units" in doc and doc["timestep_s"] > 0
    assert {p.name for p in folder.iterdir()} == {
        "simulate.json",
        "contacts.csv",
        "contacts.png",
        "poses.png",
    }
    header = (folder / "contacts.csv").read_text().splitlines()[0]
    assert "N_W1_riser_N" in header


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (("--stair", "flat"), "not a stair"),
        (("--stair", "stairs", "--steps", "9"), "--steps 9"),
        (("--stair", "stairs", "--duration", "-1"), "--duration"),
        (("--stair", "stairs", "--mu", "0"), "--mu"),
    ],
)
def test_cli_bad_input_exits_2(tmp_path, capsys, args, needle):
    code, out, err = run_cli(
        capsys, "wmr", "simulate", "stair_wmr", *args, "-o", str(tmp_path / "x")
    )
    assert code == 2 and out == ""
    assert needle in err and err.count("\n") == 1 and "Traceback" not in err
    assert not (tmp_path / "x").exists()


def test_cli_without_mujoco_names_the_extra(tmp_path, capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "mujoco", None)  # import mujoco raises ImportError
    code, _, err = run_cli(
        capsys, "wmr", "simulate", "stair_wmr", "--stair", "stairs", "-o", str(tmp_path / "x")
    )
    assert code == 2
    assert 'pip install "legforce[sim]"' in err and err.count("\n") == 1


@pytest.fixture(scope="module")
def shipped_step_run(stair):
    """The design shipped until 2026-12-20 (tests/data/stair_wmr_2026_12_18.yaml) over one
    150 / 260 mm step at mu 0.6 (MuJoCo climbs it in ~39 s; so does the drive-law march, which
    the present design's drops on the first tread: see the README)."""
    design = load_wmr(WMR_2026_12_18)
    one = dataclasses.replace(stair, steps=1)
    return design, one, simulate(design.replace(mu=0.6), one, steps=1)


def test_drive_law_march_matches_mujoco_over_the_whole_step(shipped_step_run):
    """The issue's 5 %: MuJoCo's normal forces against the quasi-static march with the drive
    law (the simulation's own friction: wheels at one speed) wherever the motion is slow and the
    laws agree, over the whole step: state 1, wheel 1 over the nosing (where the seed's law is
    60 % off), wheel 2 up the riser and over its nosing, wheel 3 likewise."""
    from legforce.wmr.sim_compare import march_reference

    design, one, result = shipped_step_run
    assert result.climbs
    drive = compare(result, march_reference(design, one, 0.6, law="drive"))
    assert drive["compared"] >= 500
    assert drive["worst_rel_error"] < 0.05, drive["wheels"]
    # the compared phases do include wheel 1 rolling over the first nosing
    over_nosing = [
        sample.t_s
        for sample in result.samples
        if sample.faces(1) == ("nosing 0",) and sample.faces(3) == ("tread 0",)
    ]
    assert over_nosing
    assert any(
        phase["t_from_s"] <= t <= phase["t_to_s"] for phase in drive["phases"] for t in over_nosing
    )
    seed = compare(result, march_reference(design, one, 0.6))
    assert seed["worst_rel_error"] > 0.2  # the seed's law: the rear thrust it assumes is wrong


def test_the_shipped_design_climbs_in_mujoco_and_the_drive_law_matches_it():
    """robots/stair_wmr_optimized.yaml over one 150 / 260 mm step at mu 0.6: MuJoCo climbs it,
    and its normal forces agree with the drive-law march within 5 % over the compared slow
    samples (the drive-law march ends on the first tread, where wheel 2 lifts off: the samples
    up to there, state 1 and wheel 1 over the nosing included)."""
    design = load_wmr("stair_wmr_optimized")
    one = StairProfile(0.15, 0.26, 1, 0.8, 0.005)
    result = simulate(design.replace(mu=0.6), one, steps=1)
    assert result.climbs
    drive = compare(result, march_reference(design, one, 0.6, law="drive"))
    assert drive["compared"] >= 400
    assert drive["worst_rel_error"] < 0.05, drive["wheels"]
