"""``legforce leg step`` and the leg description's bad input: one line, exit 2."""

from __future__ import annotations

import json

import numpy as np
import pytest
import yaml

from legforce.core.description import load_yaml
from legforce.core.errors import DescriptionError
from legforce.leg.model import leg_from_dict
from legforce.robot.load import robot_from_dict
from tests.helpers import ROOT, run_cli, write_yaml
from tests.leg_fixtures import leg_data


def test_step_table(capsys):
    code, out, err = run_cli(capsys, "leg", "step", "leg_mechanism", "--terrain", "flat")
    assert code == 0, err
    assert "slip_margin [N]" in out and "M01 [N m]" in out and "M12 [N m]" in out
    assert "hip load 49.05 N down on A" in out
    assert "smallest slip margin" in out and "power balance" in out


def test_step_json_is_complete(capsys):
    code, out, err = run_cli(
        capsys,
        "leg",
        "step",
        "leg_mechanism",
        "--terrain",
        "slope-10deg",
        "--instants",
        "7",
        "--json",
    )
    assert code == 0, err
    data = json.loads(out)
    assert len(data["instants"]) == 7
    row = data["instants"][3]
    for key in ("A", "B", "C", "P", "G", "phi", "dphi", "ddphi", "lambda", "N", "T", "R01"):
        assert key in row
    assert set(row["G"]) == {"AB", "BC", "foot"}
    assert [b["mass_kg"] for b in data["bodies"]] == [0.7, 0.5, 0.3]
    assert data["summary"]["power_residual_max_rel"] <= 1e-8
    assert data["hip_load"] == {"vertical_N": 49.05, "R01_y_N": -49.05}
    assert data["drive_joints"] == ["A", "B"] and set(row["drives"]) == {"M01", "M12"}
    assert data["units"]["M01"] == "N m" and "M23" not in data["units"]
    assert set(data["summary"]["max_abs_drive_Nm"]) == {"M01", "M12"}


def test_step_folder(tmp_path, capsys):
    out_dir = tmp_path / "step"
    code, _, err = run_cli(
        capsys,
        "leg",
        "step",
        "leg_mechanism",
        "--terrain",
        "stairs",
        "--speed",
        "0.4",
        "--instants",
        "21",
        "-o",
        str(out_dir),
    )
    assert code == 0, err
    assert {p.name for p in out_dir.iterdir()} == {"step.json", "step.csv", "step.png"}
    lines = (out_dir / "step.csv").read_text().splitlines()
    assert lines[0].startswith("t [s],phi1 [deg]") and len(lines) == 22
    assert "M01 [N m],M12 [N m],R01_x [N]" in lines[0]
    data = json.loads((out_dir / "step.json").read_text())
    assert data["instants"][-1]["t"] == pytest.approx(0.15 / 0.4)


def _bad(tmp_path, capsys, data, *extra, terrain="flat"):
    path = write_yaml(tmp_path / "leg.yaml", data)
    code, out, err = run_cli(capsys, "leg", "step", str(path), "--terrain", terrain, *extra)
    assert code == 2, (out, err)
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    return err


def test_bad_self_intersecting_sole(tmp_path, capsys):
    sole = {
        "family": "expression",
        "x": "0.1*sin(2*lam)",
        "y": "-0.05 - 0.05*sin(lam)",
        "range": [-0.3, 3.4],
    }
    err = _bad(tmp_path, capsys, leg_data(foot__sole=sole, foot__start=0.0))
    assert "foot.sole" in err and "intersects itself" in err


def test_bad_vanishing_tangent(tmp_path, capsys):
    sole = {"family": "expression", "x": "lam**3", "y": "-0.05 + lam**3", "range": [-0.1, 0.1]}
    err = _bad(tmp_path, capsys, leg_data(foot__sole=sole, foot__start=0.0))
    assert "tangent vanishes at lam = 0" in err


def test_bad_linkage_cannot_close(tmp_path, capsys):
    err = _bad(tmp_path, capsys, leg_data(hip={"x": "0.3*t", "y": "0.30 + 0.5*t"}))
    assert "cannot close at t = " in err and " m" in err and "gap" in err


def test_bad_drive_outside_limits(tmp_path, capsys):
    err = _bad(tmp_path, capsys, leg_data(drive__phi1="-1.22 - 0.9*t", drive__limits_deg=[-85, 0]))
    assert "drive.phi1" in err and "outside the joint limits" in err


def _no_hip_load(**changes) -> dict:
    return {k: v for k, v in leg_data(**changes).items() if k != "hip_load"}


@pytest.mark.parametrize(
    ("data", "key", "words"),
    [
        (lambda: leg_data(drive__joints=None, drive__joint="A"), "drive.joint", "exactly two"),
        (lambda: leg_data(drive__joints=["A", "B", "C"]), "drive.joints", "exactly two"),
        (lambda: _no_hip_load(), "drive.joints", "exactly one"),
        (lambda: leg_data(drive__joint="A"), "drive", "not both"),
        (lambda: leg_data(drive__joints=["A", "A"]), "drive", "distinct"),
        (lambda: leg_data(drive__joints=["A", "D"]), "drive.joints", "'A', 'B' or 'C'"),
        (
            lambda: leg_data(hip_load={"vertical_N": -5.0}),
            "hip_load.vertical_N",
            "greater than or equal to 0",
        ),
        (lambda: leg_data(hip_load={"vertical_N": 49.05, "x": 1}), "hip_load.x", "unknown key"),
    ],
)
def test_bad_drives_and_hip_load(tmp_path, capsys, data, key, words):
    """A hip load needs exactly two driven joints, none exactly one: one line naming the key."""
    err = _bad(tmp_path, capsys, data())
    assert f": {key}" in err and words in err, err


@pytest.mark.parametrize("mu", [0, -0.3])
def test_bad_mu(tmp_path, capsys, mu):
    err = _bad(tmp_path, capsys, leg_data(mu=mu))
    assert "mu" in err and "> 0" in err


def test_bad_terrain_without_profile(tmp_path, capsys):
    err = _bad(tmp_path, capsys, leg_data(), terrain="wavy")
    assert "no 2-D profile in the leg's plane" in err


def test_bad_unknown_sole_family(tmp_path, capsys):
    err = _bad(tmp_path, capsys, leg_data(foot__sole={"family": "oval", "radius": 0.1}))
    assert "foot.sole" in err


def test_cam_block_is_validated_at_load(tmp_path, capsys):
    """The ``cam:`` block is parsed with the rest of the description: the shipped one loads as a
    CamSpec, a bad one is refused at load with its key path (exit 2 from any leg command)."""
    from legforce.leg.cam import SHIPPED_CAM_YAML, CamSpec

    block = yaml.safe_load(SHIPPED_CAM_YAML)["cam"]
    assert isinstance(leg_from_dict(leg_data(cam=block)).cam, CamSpec)
    assert leg_from_dict({k: v for k, v in leg_data().items() if k != "cam"}).cam is None
    err = _bad(tmp_path, capsys, leg_data(cam={**block, "roller_radius": -0.01}))
    assert "cam.roller_radius" in err


def test_robot_commands_refuse_a_leg_mechanism(capsys):
    with pytest.raises(DescriptionError, match="legforce leg step"):
        robot_from_dict(load_yaml(ROOT / "robots" / "leg_mechanism.yaml"), "leg_mechanism.yaml")


def test_schema_lists_the_kind(capsys):
    code, out, _ = run_cli(capsys, "schema", "robot")
    assert code == 0
    assert "leg_mechanism" in json.loads(out)["discriminator"]["mapping"]


def test_table_law_drive(tmp_path, capsys):
    t = np.linspace(0.0, 0.5, 11)
    table = {"t": t.tolist(), "value": (-1.22 - 0.9 * t + 0.3 * t**2).tolist()}
    path = write_yaml(tmp_path / "leg.yaml", leg_data(drive__phi1=table))
    code, out, err = run_cli(capsys, "leg", "step", str(path), "--terrain", "flat", "--json")
    assert code == 0, err
    ref = run_cli(capsys, "leg", "step", "leg_mechanism", "--terrain", "flat", "--json")[1]
    a, b = json.loads(out)["instants"], json.loads(ref)["instants"]
    # a cubic spline reproduces a quadratic exactly (not-a-knot): same step
    assert np.allclose([r["phi"] for r in a], [r["phi"] for r in b], atol=1e-12)
