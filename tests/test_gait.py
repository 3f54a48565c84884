"""Gait-cycle analysis: support sequence, equilibrium, margins, bad input."""

from __future__ import annotations

import json

import numpy as np
import pytest
from helpers import run_cli, run_installed

from legforce import load_terrain
from legforce.errors import UnknownNameError
from legforce.gait import GaitParameters, analyse_gait


def test_tripod_on_flat_ground_keeps_a_positive_margin(hexapod):
    instants = analyse_gait(
        hexapod, load_terrain("flat"), "tripod", GaitParameters(instants=24, cycles=2)
    )
    assert len(instants) == 48
    supports = {i.support for i in instants}
    assert supports == {("LF", "RM", "LH"), ("RF", "LM", "RH")} or all(
        len(s) == 3 for s in supports
    )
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
    from legforce.stability import stance_stability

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
    assert "(step too long or body too high): joint LF_hip would be at" in result.stderr


def test_cli_gait_writes_series_and_plots(tmp_path, capsys):
    folder = tmp_path / "gait"
    code, _, err = run_cli(capsys, "gait", "hexapod", "--terrain", "flat", "--gait", "tripod",
                             "--instants", "12", "-o", str(folder))  # fmt: skip
    assert code == 0, err
    names = {p.name for p in folder.iterdir()}
    assert names == {"gait.json", "gait.csv", "gait_time_series.png", "gait_top_view.png"}
    rows = json.loads((folder / "gait.json").read_text())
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
