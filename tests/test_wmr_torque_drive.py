"""``wmr simulate --drive torque``: MuJoCo with torque motors that follow the march's wheel
torques (issue 26, item 1): the torques' definition, the progress lookup, the model's
actuators, the command line, and the climb in MuJoCo (slow)."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import run_cli

from legforce.terrain.stair_profile import StairProfile
from legforce.wmr.design import load_wmr
from legforce.wmr.march import march
from legforce.wmr.mjcf import build_mjcf
from legforce.wmr.torque_drive import TorqueDrive, march_wheel_torques, torque_reference

ONE_STEP = StairProfile(0.15, 0.26, 1, 0.8, 0.005)


@pytest.fixture(scope="module")
def climb():
    return march(load_wmr("stair_wmr_optimized"), ONE_STEP, 0.7, law="seed")


def test_the_wheel_torques_are_R_times_the_frictions_on_each_wheel(climb):
    torques = march_wheel_torques(climb)
    R = climb.design.R
    for i in (0, len(climb.samples) // 3, len(climb.samples) // 2, -1):
        sample = climb.samples[i]
        for wheel in (1, 2, 3):
            frictions = [
                f
                for c, f in zip(sample.contact_set.contacts, sample.forces.friction_N, strict=True)
                if c.wheel == wheel
            ]
            assert torques[i, wheel - 1] == pytest.approx(R * sum(frictions), abs=1e-12)
    # the torques balance the climb: a pushing rear wheel (friction forward) drives forward
    assert np.any(torques[:, 2] > 0)


def test_the_lookup_follows_the_progress_monotonically(climb):
    progress = np.maximum.accumulate([s.points[7, 0] for s in climb.samples])
    drive = TorqueDrive(progress, march_wheel_torques(climb), 0.4)
    picks = [drive.index(x) for x in np.linspace(progress[0] - 0.1, progress[-1] + 0.1, 200)]
    assert picks == sorted(picks) and picks[0] == 0 and picks[-1] == len(progress) - 1


def test_the_reference_is_the_marchs_normals_where_the_faces_match(climb):
    reference = torque_reference(climb)
    sample = climb.samples[len(climb.samples) // 2]

    class Seen:  # a simulated sample at the march pose's progress, on the faces given
        def __init__(self, same_faces: bool) -> None:
            self.points = {"G": (float(sample.points[7, 0]), 0.0)}
            self.same = same_faces

        def faces(self, wheel):
            if not self.same:
                return ("riser 3",)
            return tuple(str(c.face) for c in sample.contact_set.contacts if c.wheel == wheel)

    expected = reference(Seen(True))
    assert expected is not None
    for wheel in (1, 2, 3):
        assert expected[wheel] == pytest.approx(sample.normal(wheel), rel=1e-12)
    assert reference(Seen(False)) is None


def test_the_model_has_a_motor_and_a_weak_speed_loop_per_wheel():
    xml = build_mjcf(load_wmr("stair_wmr_optimized"), ONE_STEP, actuator="motor", feedback_kv=2.0)
    assert xml.count("<motor ") == 3 and xml.count("<velocity ") == 3 and 'kv="2"' in xml
    assert build_mjcf(load_wmr("stair_wmr_optimized"), ONE_STEP).count("<motor ") == 0


def test_robust_and_the_torque_drive_are_refused_together(capsys, tmp_path):
    pytest.importorskip("mujoco")
    code, out, err = run_cli(
        capsys, "wmr", "simulate", "stair_wmr_optimized", "--stair", "stairs", "--steps", "1",
        "--drive", "torque", "--robust", "-o", str(tmp_path / "sim"),
    )  # fmt: skip
    assert code == 2 and out == "" and err.count("\n") == 1 and "--robust" in err


@pytest.mark.slow
def test_the_torque_drive_climbs_one_step_on_the_marchs_torques():
    """The march's distribution, commanded as torques, climbs the 150 / 260 mm step at mu 0.7
    (measured 2026-12-25 with the tyre's soft first touch: in 44.1 s, median normal-force error
    1.7-3.3 % per wheel, the speed loop a median 26 % of the torque)."""
    pytest.importorskip("mujoco")
    from legforce.terrain.load import load_terrain
    from legforce.wmr.sim_compare import compare
    from legforce.wmr.torque_drive import simulate_torque_drive

    design, profile = load_wmr("stair_wmr_optimized"), load_terrain("stairs").profile
    result, drive, climbed = simulate_torque_drive(design, profile, steps=1, mu=0.7)
    assert climbed.climbs and result.climbs, result.outcome
    comparison = compare(result, torque_reference(climbed))
    assert comparison["compared"] > 500
    assert all(w["median_rel_error"] < 0.05 for w in comparison["wheels"].values())
    assert drive.feedback_share[0] < 0.3
