"""The batched gait analysis against the one-instant-at-a-time path (the reference)."""

from __future__ import annotations

import dataclasses
import io
import os
import pty
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import legforce.gait.batch as gait_batch
from legforce import PlacementError, ReachError, load_terrain, place
from legforce.core.progress import terminal_progress
from legforce.gait import GaitParameters, GaitPlan, analyse_gait, analyse_plan, plan_gait
from legforce.stance.placement import level_rotation

#: agreement asked of the two paths: metres, radians, and relative for forces and torques
TOL = 1e-9


def assert_same_instants(batched, reference, weight_N):
    """Every field of every instant agrees: support, flags, forces, margins, torques, placement."""
    assert len(batched) == len(reference)
    for b, r in zip(batched, reference, strict=True):
        assert b.time == r.time and b.support == r.support
        assert b.flags == r.flags, (b.time, b.flags, r.flags)
        assert b.slip == r.slip and list(b.normal) == list(r.normal)
        for name, value in r.normal.items():
            assert b.normal[name] == pytest.approx(value, abs=TOL * weight_N)
        assert list(b.joint_torques) == list(r.joint_torques)
        torque_scale = max([1.0, *(abs(v) for v in r.joint_torques.values())])
        for name, value in r.joint_torques.items():
            assert b.joint_torques[name] == pytest.approx(value, abs=TOL * torque_scale)
        assert b.joint_loads.joints == r.joint_loads.joints  # and their loads (axial, ... [N])
        assert b.joint_loads.kinds == r.joint_loads.kinds
        np.testing.assert_allclose(b.joint_loads.parts, r.joint_loads.parts, rtol=0,
                                   atol=TOL * max(weight_N, torque_scale))  # fmt: skip
        for got, want, tol in (
            (b.ssm, r.ssm, TOL),
            (b.energy, r.energy, TOL * weight_N),
            (b.max_torque_ratio, r.max_torque_ratio, TOL),
        ):
            assert got == pytest.approx(want, abs=tol, nan_ok=True)
        assert np.isnan(b.residual) == np.isnan(r.residual)
        if not np.isnan(r.residual):
            assert b.residual <= 1e-12 and r.residual <= 1e-12
        assert (b.placement is None) == (r.placement is None)
        if r.placement is not None:
            assert_same_placement(b.placement, r.placement)
            # the batch's own centre of mass = Pinocchio's at the reference configuration
            np.testing.assert_allclose(
                b.to_row()["com"],
                r.placement.robot.center_of_mass(r.placement.q),
                rtol=0,
                atol=TOL,
            )


def assert_same_placement(b, r):
    np.testing.assert_allclose(b.q, r.q, rtol=0, atol=TOL)
    assert b.support == r.support and b.mode == r.mode
    assert b.residual_m == pytest.approx(r.residual_m, abs=TOL)
    for fb, fr in zip(b.feet, r.feet, strict=True):
        assert (fb.name, fb.support, fb.mu) == (fr.name, fr.support, fr.mu)
        np.testing.assert_allclose(fb.position, fr.position, rtol=0, atol=TOL)
        np.testing.assert_allclose(fb.contact.rotation, fr.contact.rotation, rtol=0, atol=TOL)
        np.testing.assert_allclose(fb.contact.point, fr.contact.point, rtol=0, atol=TOL)
        assert fb.contact.mu == fr.contact.mu
        assert fb.contact.signed_distance == pytest.approx(fr.contact.signed_distance, abs=TOL)


@pytest.fixture
def one_at_a_time(monkeypatch):
    """Counts the instants the batched path hands to the one-instant analysis."""
    calls = []
    original = gait_batch.analyse_instant

    def counted(*args, **kwargs):
        calls.append(args[3])
        return original(*args, **kwargs)

    monkeypatch.setattr(gait_batch, "analyse_instant", counted)
    return calls


def weight(robot, surface):
    return robot.mass * float(np.linalg.norm(surface.gravity))


@pytest.mark.parametrize(
    ("robot_name", "terrain", "gait", "instants"),
    [
        ("hexapod", "flat", "tripod", 48),
        ("hexapod", "wavy", "tripod", 48),
        ("hexapod", "slope-10deg", "wave", 24),  # five feet: three in a row on one side
        ("quadruped", "flat", "wave", 32),
        ("quadruped", "wavy", "wave", 32),
    ],
)
def test_batched_equals_one_instant_at_a_time(
    request, one_at_a_time, robot_name, terrain, gait, instants
):
    robot, surface = request.getfixturevalue(robot_name), load_terrain(terrain)
    plan = plan_gait(robot, surface, gait, GaitParameters(instants=instants, cycles=2))
    batched = analyse_plan(robot, surface, plan)
    assert one_at_a_time == []  # every instant went through the batch
    reference = analyse_plan(robot, surface, plan, batched=False)
    assert_same_instants(batched, reference, weight(robot, surface))
    # the flags compared are not all empty: feet slip in the wave gaits, none in the tripod's
    assert any(i.flags for i in reference) == (gait == "wave")


def test_a_tilting_body_is_followed_instant_by_instant(hexapod, one_at_a_time):
    """``base_rotation`` is per instant: roll and pitch the body along the cycle."""
    surface = load_terrain("flat")
    plan = plan_gait(hexapod, surface, "tripod", GaitParameters(instants=24))
    phase = 2 * np.pi * np.arange(24) / 24
    tilt = np.array(
        [_rotation([1.0, 0, 0], 0.05 * np.sin(a)) @ _rotation([0, 1.0, 0], 0.04 * np.cos(a))
         for a in phase]
    )  # fmt: skip
    plan = dataclasses.replace(plan, base_rotation=plan.base_rotation @ tilt)
    batched = analyse_plan(hexapod, surface, plan)
    assert one_at_a_time == []
    assert_same_instants(
        batched, analyse_plan(hexapod, surface, plan, batched=False), weight(hexapod, surface)
    )


def _rotation(axis, angle):
    import pinocchio as pin

    return pin.AngleAxis(angle, np.asarray(axis, dtype=float)).toRotationMatrix()


def test_urdf_legs_with_x_and_y_joint_axes(minipod, one_at_a_time):
    """The URDF quadruped (abduction about x, hip and knee about y) on a hand-made plan."""
    surface = load_terrain("wavy")
    stance = place(minipod, surface)
    feet = np.array([f.position for f in stance.feet])
    n = 12
    shift = 0.03 * np.sin(2 * np.pi * np.arange(n) / n)
    support = np.ones((n, 4), dtype=bool)
    support[np.arange(n), np.arange(n) % 4] = False  # one foot lifted in turn
    targets = np.repeat(feet[None], n, axis=0)
    targets[~support] += [0.0, 0.0, 0.03]
    plan = GaitPlan(
        gait="hand-made",
        foot_names=minipod.foot_names,
        times_s=np.arange(n) * 0.1,
        support=support,
        targets_world_m=targets,
        base_world_m=stance.base_position + np.column_stack([shift, 0 * shift, 0 * shift]),
        base_rotation=np.repeat(level_rotation(surface.gravity)[None], n, axis=0),
    )
    batched = analyse_plan(minipod, surface, plan)
    assert one_at_a_time == []
    reference = analyse_plan(minipod, surface, plan, batched=False)
    assert_same_instants(batched, reference, weight(minipod, surface))


@pytest.mark.parametrize(
    "params",
    [
        GaitParameters(body_height=0.5, instants=6),  # no foot reaches
        GaitParameters(step_length=1.2, instants=8),  # a hip beyond its limit at some instants
    ],
)
def test_reach_failures_are_those_of_the_one_instant_path(hexapod, params):
    surface = load_terrain("flat")
    errors = []
    for batched in (True, False):
        with pytest.raises((ReachError, PlacementError)) as info:
            analyse_gait(hexapod, surface, "tripod", params, batched=batched)
        errors.append((type(info.value), str(info.value)))
    assert errors[0] == errors[1]
    flagged = [
        analyse_gait(hexapod, surface, "tripod", params, strict_reach=False, batched=batched)
        for batched in (True, False)
    ]
    assert_same_instants(*flagged, weight(hexapod, surface))
    assert any(i.placement is None for i in flagged[0])


def test_instants_left_out_of_the_batch_start_from_the_last_placed_one(hexapod, monkeypatch):
    """Where the batch cannot vouch for an instant, the one-instant analysis takes it over from
    the configuration of the instant before, as the reference path would."""
    surface = load_terrain("wavy")
    plan = plan_gait(hexapod, surface, "tripod", GaitParameters(instants=16))
    chunk = gait_batch._analyse_chunk

    def every_other(model, surface, plan, index):
        return {k: v for k, v in chunk(model, surface, plan, index).items() if k % 2}

    monkeypatch.setattr(gait_batch, "_analyse_chunk", every_other)
    assert_same_instants(
        analyse_plan(hexapod, surface, plan),
        analyse_plan(hexapod, surface, plan, batched=False),
        weight(hexapod, surface),
    )


@settings(max_examples=8)
@given(
    step_length=st.floats(0.02, 0.2),
    step_height=st.floats(0.005, 0.08),
    duty=st.floats(0.5, 0.75),
    body_offset=st.floats(-0.03, 0.03),
    terrain=st.sampled_from(["flat", "wavy", "slope-10deg"]),
)
def test_property_batched_equals_reference(
    hexapod, step_length, step_height, duty, body_offset, terrain
):
    surface = load_terrain(terrain)
    nominal = GaitParameters()
    base = plan_gait(hexapod, surface, "tripod", GaitParameters(instants=8))
    height = float(base.base_world_m[0, 2] - base.targets_world_m[0, base.support[0], 2].mean())
    params = GaitParameters(
        step_length=step_length, step_height=step_height, duty=duty,
        body_height=height + body_offset, instants=8, speed=nominal.speed,
    )  # fmt: skip
    runs = [
        analyse_gait(hexapod, surface, "tripod", params, strict_reach=False, batched=batched)
        for batched in (True, False)
    ]
    assert_same_instants(*runs, weight(hexapod, surface))


def test_methods_the_batch_does_not_cover_take_the_one_instant_path(hexapod, one_at_a_time):
    surface = load_terrain("flat")
    plan = plan_gait(hexapod, surface, "tripod", GaitParameters(instants=4))
    least_norm = analyse_plan(hexapod, surface, plan, "least-norm")
    assert one_at_a_time == []  # not through the batch module at all
    flexibility = analyse_plan(hexapod, surface, plan)
    assert [i.normal for i in least_norm] != [i.normal for i in flexibility]


@pytest.mark.parametrize("batched", [True, False])
def test_progress_reaches_the_total(hexapod, batched, monkeypatch):
    monkeypatch.setattr(gait_batch, "CHUNK", 5)  # several chunks: progress more than once
    calls = []
    instants = analyse_gait(
        hexapod, load_terrain("flat"), "tripod", GaitParameters(instants=12),
        progress=lambda done, total: calls.append((done, total)), batched=batched,
    )  # fmt: skip
    assert calls[-1] == (len(instants), len(instants))
    done = [d for d, _ in calls]
    assert len(done) >= 3 and done == sorted(done) and len(set(done)) == len(done)


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_progress_bar_draws_on_a_terminal_only(hexapod):
    terminal, pipe = _Terminal(), io.StringIO()
    for stream in (terminal, pipe):
        analyse_gait(
            hexapod, load_terrain("flat"), "tripod", GaitParameters(instants=8),
            progress=terminal_progress(stream), batched=False,
        )  # fmt: skip
    assert terminal.getvalue().startswith("\r[") and terminal.getvalue().endswith("8/8 100.0%\n")
    assert pipe.getvalue() == ""


def test_cli_gait_draws_a_progress_bar_on_a_terminal_only(tmp_path):
    argv = [sys.executable, "-m", "legforce", "gait", "hexapod", "--terrain", "flat",
            "--gait", "tripod", "--instants", "8"]  # fmt: skip
    master, slave = pty.openpty()
    try:
        done = subprocess.run([*argv, "-o", str(tmp_path / "tty")], stderr=slave,
                              stdout=subprocess.PIPE, timeout=120, check=True)  # fmt: skip
        drawn = os.read(master, 65536).decode()
    finally:
        os.close(slave)
        os.close(master)
    assert done.stdout.startswith(b"8 instants, 0 flagged")
    assert drawn.startswith("\r[") and drawn.rstrip().endswith("8/8 100.0%")
    piped = subprocess.run([*argv, "-o", str(tmp_path / "pipe")], capture_output=True,
                           timeout=120, check=True)  # fmt: skip
    assert piped.stderr == b""
