"""Stair-WMR kinetics: state 1 against the closed form of seed-math 1.6, through the CLI."""

from __future__ import annotations

import json

import numpy as np
import pytest
from helpers import STATE_DRIVEN_WMR, run_cli, run_installed, write_yaml
from wmr_reference import closed_form, coefficients

from legforce.core.description import load_yaml
from legforce.core.library import data_dir

DESIGN = load_yaml(data_dir("robots") / "stair_wmr.yaml")


def rows(capsys, *extra):
    code, out, err = run_cli(
        capsys,
        "wmr",
        "forces",
        "robots/stair_wmr.yaml",
        "--stair",
        "terrain/stairs.yaml",
        *extra,
        "--json",
    )
    assert code == 0, err
    return json.loads(out)


def test_state1_reproduces_the_closed_form(capsys):
    """The issue's command: state 1, theta1 from 0 to 30 deg, against seed-math 1.6 to 1e-9."""
    result = rows(capsys, "--state", "1", "--theta1", "0:30:1")
    assert len(result) == 31
    for row in result:
        C = coefficients(DESIGN, row["theta1"], row["theta2"], row["theta3"], row["theta_b"])
        expected = closed_form(DESIGN, C)
        for key in ("F_W1", "N_W1", "N_W2", "N_W3"):
            assert row[key] == pytest.approx(expected[key], abs=1e-9)
        for pin in ("P", "Q", "R", "S"):
            assert row[pin] == pytest.approx([expected[f"{pin}.x"], expected[f"{pin}.y"]], abs=1e-9)
        assert row["F_W2"] == pytest.approx(DESIGN["mu"] * row["N_W2"], rel=1e-12)
        assert row["margin"] == pytest.approx(DESIGN["mu"] * row["N_W1"] - row["F_W1"], abs=1e-12)
        assert row["residual"] <= 1e-12


def test_state1_trends_of_figs_7_and_8(capsys):
    result = rows(capsys, "--state", "1", "--theta1", "0:30:2")
    for key, sign in (("N_W1", 1), ("F_W1", -1), ("N_W2", 1), ("N_W3", -1), ("margin", 1)):
        values = np.array([r[key] for r in result])
        assert np.all(sign * np.diff(values) > 0), key
    assert (
        result[0]["margin"] < 0 < result[-1]["margin"]
    )  # passing state 1 is decided at theta1 = 0


def test_state_3_2_whole_robot_equilibrium(capsys):
    result = rows(capsys, "--state", "3-2", "--theta1", "30:60:5")
    weight = (2 * DESIGN["M_W1"] + DESIGN["M_W2"] + DESIGN["M_b"] / 2) * 9.81
    for row in result:
        assert row["residual"] <= 1e-12
        # vertical balance: treads carry N, the riser carries friction F_W2 upwards
        assert row["N_W1"] + row["N_W3"] + row["F_W2"] == pytest.approx(weight, rel=1e-12)
        assert row["F_W1"] == pytest.approx(DESIGN["mu"] * row["N_W1"], rel=1e-12)


def test_plot_is_written(tmp_path, capsys):
    target = tmp_path / "fig7.png"
    rows(capsys, "--state", "1", "--theta1", "0:30:5", "--plot", str(target))
    assert target.read_bytes()[:4] == b"\x89PNG"


@pytest.mark.parametrize(
    ("extra", "needle"),
    [
        (
            ["--state", "9", "--theta1", "0:30:5"],
            "unknown state '9' (defined: 1, 3-1, 3-2, 4, 7, 10)",
        ),
        (["--state", "3-1", "--theta1", "0:30:5"], "state 3-1 has one configuration"),
        (["--state", "3-1"], "state 3-1: the pin never reaches its limit"),
        (["--state", "1"], "--theta1: state 1 needs a range START:STOP:STEP"),
        (
            ["--state", "1", "--theta1", "0:60:5"],
            "outside state 1's domain: wheel 1 would touch riser 0",
        ),
        (
            ["--state", "3-2", "--theta1", "0:10:5"],
            "state 3-2: the linkage cannot assemble at theta1 = 0.000",
        ),
        (
            ["--state", "1", "--theta1", "0:30:5", "--mu", "0"],
            "--mu: the friction coefficient must be > 0",
        ),
        (["--state", "1", "--theta1", "30:0:5"], "--theta1: need STEP > 0 and STOP >= START"),
    ],
)
def test_bad_input_exit_2(extra, needle):
    result = run_installed("wmr", "forces", "stair_wmr", "--stair", "stairs", *extra)
    assert result.returncode == 2, result.stderr
    assert result.stderr.count("\n") == 1 and "Traceback" not in result.stderr
    assert needle in result.stderr


def test_stair_the_robot_cannot_touch(tmp_path):
    low = write_yaml(
        tmp_path / "low.yaml",
        {"kind": "stairs", "riser_height": 0.04, "tread_length": 0.3, "steps": 3, "start": 0.8},
    )
    result = run_installed(
        "wmr", "forces", "stair_wmr", "--stair", str(low), "--state", "1", "--theta1", "0:10:5"
    )
    assert result.returncode == 2 and "not higher than the wheel radius" in result.stderr
    flat = run_installed(
        "wmr", "forces", "stair_wmr", "--stair", "flat", "--state", "1", "--theta1", "0:10:5"
    )
    assert flat.returncode == 2 and "is not a stair" in flat.stderr


def test_bad_design_value(tmp_path):
    data = dict(DESIGN)
    data["mu"] = -0.2
    bad = write_yaml(tmp_path / "wmr.yaml", data)
    result = run_installed(
        "wmr", "forces", str(bad), "--stair", "stairs", "--state", "1", "--theta1", "0:10:5"
    )
    assert result.returncode == 2 and f"{bad}: mu: must be greater than 0" in result.stderr


def test_table_of_a_theta2_state_is_by_theta2(capsys):
    """States 7 and 10 progress in theta2: the table's first column is theta2, as in the JSON."""
    args = ("wmr", "forces", STATE_DRIVEN_WMR, "--stair", "stairs", "--state", "7")
    code, out, err = run_cli(capsys, *args, "--theta1", "10:16:3")
    assert code == 0, err
    header, *lines = out.splitlines()[1:]
    assert header.split()[0] == "theta2"
    code, out, _ = run_cli(capsys, *args, "--theta1", "10:16:3", "--json")
    expected = [np.degrees(r["theta2"]) for r in json.loads(out)]
    assert [float(line.split()[0]) for line in lines] == pytest.approx(expected, abs=5e-3)
