"""Gait-cycle analysis: support sequence, equilibrium, margins, bad input."""

from __future__ import annotations

import json

import numpy as np
import pytest
from helpers import run_cli, run_installed

from legforce import load_terrain
from legforce.core.errors import InputError, UnknownNameError
from legforce.gait import GaitParameters, analyse_gait, analyse_plan, plan_gait


def test_tripod_on_flat_ground_keeps_a_positive_margin(hexapod):
    instants = analyse_gait(
        hexapod, load_terrain("flat"), "tripod", GaitParameters(instants=24, cycles=2)
    )
    assert len(instants) == 48
    supports = {i.support for i in instants}
    assert {frozenset(s) for s in supports} == {
        frozenset({"LF", "RM", "LH"}),
        frozenset({"RF", "LM", "RH"}),
    }  # exactly the two alternating tripods
    for instant in instants:
        assert not instant.flags, instant.flags
        assert instant.ssm > 0
        assert instant.residual <= 1e-9  # every force solution in equilibrium
        # support feet on the ground, swing feet above it
        for foot in instant.placement.feet:
            if foot.support:
                assert abs(foot.contact.signed_distance) <= 1e-9
            else:
                assert foot.contact.signed_distance >= -1e-9


def test_support_feet_stay_on_their_footholds(hexapod):
    instants = analyse_gait(hexapod, load_terrain("wavy"), "tripod", GaitParameters(instants=24))
    previous = {}
    for instant in instants:
        here = {f.name: f.position for f in instant.placement.feet if f.support}
        for name, point in here.items():
            if name in previous:
                np.testing.assert_allclose(point, previous[name], atol=1e-9)
        previous = here
        assert instant.residual <= 1e-9


def test_wave_gait_flags_match_the_conditions(quadruped):
    """Wave gait of the quadruped: at least three feet support at every instant; a margin flag
    appears exactly when the recomputed margin is negative, a slip flag exactly when a foot's
    friction use exceeds 1 by the same force method."""
    from legforce import solve
    from legforce.stability.margins import stance_stability

    instants = analyse_gait(quadruped, load_terrain("flat"), "wave", GaitParameters(instants=16))
    for instant in instants:
        assert len(instant.support) >= 3
        margin = stance_stability(instant.placement).margins["ssm"].value
        assert instant.ssm == pytest.approx(margin, abs=1e-12)
        assert any("outside the support polygon" in f for f in instant.flags) == (margin < 0)
        slipping = {f.name for f in solve(instant.placement, "flexibility").feet if f.slip}
        assert {f.split()[1] for f in instant.flags if f.endswith("slips")} == slipping


def test_unknown_gait_and_step_too_long(hexapod):
    with pytest.raises(UnknownNameError, match=r"unknown gait 'trot' .*tripod, wave"):
        analyse_gait(hexapod, load_terrain("flat"), "trot")
    result = run_installed(
        "gait",
        "hexapod",
        "--terrain",
        "flat",
        "--gait",
        "tripod",
        "--step-length",
        "1.2",
        "-o",
        "unused",
    )
    assert result.returncode == 2 and result.stderr.count("\n") == 1
    assert (
        "gait: foot LF cannot reach its foothold within the joint limits"
        ": joint LF_hip would need 53.66 deg, beyond its limit 45 deg" in result.stderr
    )
    assert "step too long" not in result.stderr  # the cause is the limit, named


def test_cli_gait_writes_series_and_plots(tmp_path, capsys):
    folder = tmp_path / "gait"
    code, _, err = run_cli(capsys, "gait", "hexapod", "--terrain", "flat", "--gait", "tripod",
                             "--instants", "12", "-o", str(folder))  # fmt: skip
    assert code == 0, err
    names = {p.name for p in folder.iterdir()}
    assert names == {"gait.json", "gait.csv", "gait_time_series.png", "gait_top_view.png",
                     "gait_joint_torques.png"}  # fmt: skip
    rows = json.loads((folder / "gait.json").read_text())["instants"]
    assert len(rows) == 12 and all(r["ssm"] > 0 for r in rows)
    assert (folder / "gait.csv").read_text().splitlines()[0].startswith("time,support,ssm_m")


def test_body_too_high_names_the_foot_and_the_gap(hexapod):
    from legforce import ReachError

    with pytest.raises(ReachError) as info:
        analyse_gait(hexapod, load_terrain("flat"), "tripod", GaitParameters(body_height=0.5))
    assert info.value.foot in hexapod.foot_names and info.value.gap_m > 0.1
    flagged = analyse_gait(
        hexapod, load_terrain("flat"), "tripod", GaitParameters(body_height=0.5, instants=4),
        strict_reach=False,
    )  # fmt: skip
    assert all(any("cannot reach" in f for f in i.flags) for i in flagged)


# -- the waved gait: body shift (seed 001, section 5) ---------------------------------------------
def _lifted(instant, feet):
    return [f for f in feet if f not in instant.support]


def test_body_shift_keeps_the_quadruped_wave_gait_stable(quadruped, flat):
    """Without the shift the centre of mass grazes the diagonal of every support triangle; with
    it the measured margin stays near the planned one (the legs' own motion, which the plan
    ignores, costs a little), at every instant, with every force solution in equilibrium."""
    level = analyse_gait(quadruped, flat, "wave", GaitParameters(body_shift=False, instants=24))
    params = GaitParameters(instants=24)  # the body shift is the quadruped wave gait's default
    shifted = analyse_gait(quadruped, flat, "wave", params)
    wider = analyse_gait(quadruped, flat, "wave", GaitParameters(instants=24, shift_margin_m=0.04))
    low, high, higher = (min(i.ssm for i in run) for run in (level, shifted, wider))
    assert low < 0.25 * params.shift_margin_m
    assert 0.75 * params.shift_margin_m < high < params.shift_margin_m + 0.005
    assert higher > high + 0.015
    for instant in shifted:
        assert instant.ssm > 0
        assert not any("outside the support polygon" in f for f in instant.flags)
        assert instant.residual <= 1e-9


def test_waved_gait_centre_of_mass_zig_zags(quadruped, flat):
    """While a left leg swings the centre of mass is right of the heading, while a right leg
    swings left of it; the base moves sideways only while every foot supports."""
    params = GaitParameters(instants=24, cycles=2)
    plan = plan_gait(quadruped, flat, "wave", params)
    instants = analyse_plan(quadruped, flat, plan)
    level = analyse_gait(quadruped, flat, "wave", GaitParameters(instants=24, body_shift=False))
    assert max(abs(quadruped.center_of_mass(i.placement.q)[1]) for i in level) < 1e-3
    sides = []
    for k, instant in enumerate(instants):
        lifted = _lifted(instant, quadruped.foot_names)
        if not lifted:
            continue
        (foot,) = lifted
        y = quadruped.center_of_mass(instant.placement.q)[1]
        assert np.sign(y) == (-1 if foot.startswith("L") else 1), (instant.time, foot, y)
        assert abs(y) > 0.5 * params.shift_margin_m
        sides.append(np.sign(y))
        if k and not plan.support[k - 1].all():  # same swing as the previous instant
            assert plan.base_world_m[k, 1] == pytest.approx(plan.base_world_m[k - 1, 1], abs=1e-15)
    changes = np.count_nonzero(np.diff(sides))
    assert changes == 2 * params.cycles - 1  # right, right, left, left, right, ...


def test_body_shift_is_zero_where_the_margin_is_already_there(quadruped, hexapod, flat):
    """The shift is the smallest one: none when the unshifted path already has the margin (the
    quadruped with a zero margin; the hexapod wave gait, whose pentagons are wide)."""
    for robot, params in ((quadruped, {"shift_margin_m": 0.0}), (hexapod, {"duty": 0.9})):
        plain = plan_gait(robot, flat, "wave", GaitParameters(body_shift=False, **params))
        shifted = plan_gait(robot, flat, "wave", GaitParameters(body_shift=True, **params))
        np.testing.assert_array_equal(shifted.base_world_m, plain.base_world_m)


def test_minimal_shift_matches_a_general_optimiser():
    """The enumerated minimum-norm shift equals SLSQP's on seeded random triangles, in any
    direction and along a given axis."""
    from scipy.optimize import minimize

    from legforce.gait.plan import minimal_shift

    rng = np.random.default_rng(5)
    for _ in range(20):
        triangle = rng.uniform(-0.3, 0.3, size=(3, 2))
        path = rng.uniform(-0.05, 0.05, size=(2, 2)) + triangle.mean(axis=0)
        axis = np.array([np.cos(a := rng.uniform(0, np.pi)), np.sin(a)])
        margin = 0.01
        for along in (None, axis):
            try:
                ours = minimal_shift(triangle, path, margin, along)
            except InputError:
                continue
            edges = [(triangle[i], triangle[(i + 1) % 3]) for i in range(3)]
            (ux, uy), (vx, vy) = triangle[1] - triangle[0], triangle[2] - triangle[0]
            sign = np.sign(ux * vy - uy * vx)  # +1: counter-clockwise

            def inside(d, edges=edges, sign=sign, path=path, margin=margin):
                out = []
                for a, b in edges:
                    normal = sign * np.array([-(b - a)[1], (b - a)[0]]) / np.linalg.norm(b - a)
                    out += [normal @ (c + d - a) - margin for c in path]
                return np.array(out)

            axis_or_none = along
            if axis_or_none is None:
                constraint = {"type": "ineq", "fun": inside}
                ref = minimize(lambda d: d @ d, np.zeros(2), method="SLSQP",
                               constraints=constraint, tol=1e-14).x  # fmt: skip
            else:
                constraint = {"type": "ineq", "fun": lambda s, a=axis_or_none: inside(s[0] * a)}
                ref = minimize(lambda s: s[0] ** 2, np.zeros(1), method="SLSQP",
                               constraints=constraint, tol=1e-14).x[0] * axis_or_none  # fmt: skip
            np.testing.assert_allclose(ours, ref, atol=1e-7)
            assert inside(ours).min() >= -1e-12


# -- the swinging gait -----------------------------------------------------------------------------
_DIAGONAL = {"LF": "RH", "RH": "LF", "RF": "LH", "LH": "RF"}


def _hip_over_foot(robot, q, foot):
    """Height of a leg's first joint above its foot [m]: larger when the leg is extended."""
    import pinocchio as pin

    data = robot.model.createData()
    pin.forwardKinematics(robot.model, data, q)
    hip = data.oMi[robot.model.getJointId(robot.foot(foot).leg_joints[0])].translation
    return float(hip[2] - robot.foot_positions(q)[robot.foot_names.index(foot)][2])


def test_swinging_gait_tilts_the_platform_before_each_lift_off(quadruped, flat):
    params = GaitParameters(instants=48)  # 4 instants of every all-support phase
    plan = plan_gait(quadruped, flat, "swinging", params)
    instants = analyse_plan(quadruped, flat, plan)
    level = analyse_gait(quadruped, flat, "wave", GaitParameters(instants=48, body_shift=False))
    lift_offs = 0
    for k, instant in enumerate(instants):
        # support feet stay on their footholds
        for foot in instant.placement.feet:
            target = plan.targets_world_m[k, quadruped.foot_names.index(foot.name)]
            if foot.support:
                assert np.linalg.norm(foot.position - target) <= 1e-6
        assert instant.residual <= 1e-9
        nxt = instants[(k + 1) % len(instants)]
        if len(instant.support) == 4 and len(nxt.support) == 3:  # the instant before a lift-off
            lift_offs += 1
            angle = np.arccos((np.trace(plan.base_rotation[k]) - 1) / 2)
            assert angle > 0.05
            (foot,) = _lifted(nxt, quadruped.foot_names)
            q, q0 = instant.placement.q, level[k].placement.q
            # the lifting leg extended, the diagonally opposite leg compressed
            assert _hip_over_foot(quadruped, q, foot) > _hip_over_foot(quadruped, q0, foot) + 0.005
            diagonal = _DIAGONAL[foot]
            assert _hip_over_foot(quadruped, q, diagonal) < (
                _hip_over_foot(quadruped, q0, diagonal) - 0.005
            )
        if len(instant.support) == 3:
            assert instant.ssm > 0.5 * params.shift_margin_m
    assert lift_offs == 4


def test_swinging_gait_with_a_given_tilt(quadruped, flat):
    """A fixed tilt is used as given; more tilt, more margin."""
    margins = []
    for tilt in (0.05, 0.15):
        plan = plan_gait(
            quadruped, flat, "swinging", GaitParameters(instants=24, swing_tilt_rad=tilt)
        )
        swinging = ~plan.support.all(axis=1)
        angles = np.arccos((np.trace(plan.base_rotation, axis1=1, axis2=2) - 1) / 2)
        np.testing.assert_allclose(angles[swinging], tilt, atol=1e-12)
        margins.append(min(i.ssm for i in analyse_plan(quadruped, flat, plan)))
    assert margins[1] > margins[0] + 0.005


# -- the report and the command line ---------------------------------------------------------------
def test_cli_writes_the_joint_torques(tmp_path, capsys, quadruped):
    folder = tmp_path / "waved"
    code, _, err = run_cli(capsys, "gait", "quadruped", "--terrain", "flat", "--gait", "swinging",
                             "--instants", "8", "-o", str(folder))  # fmt: skip
    assert code == 0, err
    assert (folder / "gait_joint_torques.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    rows = json.loads((folder / "gait.json").read_text())["instants"]
    lines = (folder / "gait.csv").read_text().splitlines()
    header = lines[0].split(",")
    columns = [f"tau_{j}_Nm" for j in quadruped.joint_names]
    assert [h for h in header if h.startswith("tau_")] == columns
    for line, row in zip(lines[1:], rows, strict=True):
        values = dict(zip(header, line.split(","), strict=False))
        for joint in quadruped.joint_names:
            assert float(values[f"tau_{joint}_Nm"]) == pytest.approx(
                row["joint_torques"][joint], rel=1e-5, abs=1e-12
            )


def test_cli_body_shift_switch(tmp_path, capsys):
    margins = {}
    for switch in ("--body-shift", "--no-body-shift"):
        folder = tmp_path / switch
        code, _, err = run_cli(capsys, "gait", "quadruped", "--terrain", "flat", "--gait", "wave",
                                 "--instants", "8", switch, "-o", str(folder))  # fmt: skip
        assert code == 0, err
        margins[switch] = min(
            r["ssm"] for r in json.loads((folder / "gait.json").read_text())["instants"]
        )
    assert margins["--body-shift"] > margins["--no-body-shift"] + 0.01


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (("hexapod", "--gait", "swinging"), "gait swinging is defined for 4 legs"),
        (("quadruped", "--gait", "wave", "--duty", "0.7"), "a duty factor above 0.75"),
        (("quadruped", "--gait", "swinging", "--duty", "0.75"), "a duty factor above 0.75"),
        (("quadruped", "--gait", "swinging", "--body-shift"), "drop the body shift"),
        (("quadruped", "--gait", "trot"), "unknown gait 'trot'"),
        (("quadruped", "--gait", "wave", "--shift-margin", "0.5"), "support polygon is too small"),
    ],
)
def test_cli_bad_gait_input(argv, message, tmp_path):
    result = run_installed("gait", argv[0], "--terrain", "flat", *argv[1:],
                           "-o", str(tmp_path / "unused"))  # fmt: skip
    assert result.returncode == 2, result.stderr
    assert result.stderr.count("\n") == 1 and "Traceback" not in result.stderr
    assert message in result.stderr
    assert not (tmp_path / "unused").exists()


def test_cli_help_quotes_the_library_default_margin(capsys):
    code, out, _ = run_cli(capsys, "gait", "--help")
    assert code == 0
    default = GaitParameters().shift_margin_m
    assert f"(default {default:g}, legforce's choice)" in " ".join(out.split())
