"""Gaits for any foot names and numbers of legs, failed instants, ``gait --at/--yaw`` and the
poses of gait.json (issue 13).

The lift-off order comes from the feet's positions (or ``gait_order``), so renaming the feet
changes nothing but the names; every instant of gait.json can be re-placed and re-checked with
Pinocchio alone (its URDF read directly, not through legforce).
"""

from __future__ import annotations

import json
import math
import shutil

import numpy as np
import pinocchio as pin
import pytest

from legforce import load_terrain
from legforce.gait import GaitParameters, analyse_plan, gait_phases, plan_gait
from legforce.gait.plan import gait_order
from legforce.robot.load import load_robot
from tests.helpers import ROOT, run_cli, run_installed, shipped, write_yaml

#: The tables of phases legforce used before the order came from positions (legforce's own
#: convention, not the seed's; the seed names no order): the hexapod's tripod and wave, the
#: quadruped's wave (the crawl).
OLD_TRIPOD = {"LF": 0.0, "RM": 0.0, "LH": 0.0, "RF": 0.5, "LM": 0.5, "RH": 0.5}
OLD_HEXAPOD_WAVE = {"RH": 0.0, "RM": 1 / 6, "RF": 2 / 6, "LH": 3 / 6, "LM": 4 / 6, "LF": 5 / 6}
OLD_QUADRUPED_WAVE = {"LH": 0.0, "LF": 0.25, "RH": 0.5, "RF": 0.75}

#: a scrambling of the quadruped's names: the new name says nothing of the position
QUADRUPED_RENAME = {"LF": "RH", "RF": "zeta", "LH": "LF", "RH": "a1"}
HEXAPOD_RENAME = {"LF": "RM", "RF": "L2", "LM": "RH", "RM": "x", "LH": "LF", "RH": "leg_6"}


def _renamed_modular(tmp_path, name: str, rename: dict[str, str]):
    data = shipped("robots", name)
    for leg in data["legs"]:
        leg["name"] = rename[leg["name"]]
    return load_robot(write_yaml(tmp_path / f"{name}_renamed.yaml", data))


def _minipod_copy(tmp_path, **changes):
    """The shipped minipod sidecar and URDF copied to ``tmp_path`` with ``changes`` applied
    (``None`` deletes a key)."""
    shutil.copy(ROOT / "robots" / "minipod.urdf", tmp_path / "minipod.urdf")
    data = shipped("robots", "minipod")
    for key, value in changes.items():
        if value is None:
            data.pop(key, None)
        else:
            data[key] = value
    return write_yaml(tmp_path / "minipod_copy.yaml", data)


# -- the lift-off order ---------------------------------------------------------------------------
def test_derived_phases_equal_the_former_tables(hexapod, quadruped):
    assert gait_phases(hexapod, "tripod") == (OLD_TRIPOD, 0.5)
    assert gait_phases(hexapod, "wave")[0] == pytest.approx(OLD_HEXAPOD_WAVE, abs=1e-15)
    assert gait_phases(quadruped, "wave")[0] == OLD_QUADRUPED_WAVE
    assert gait_phases(quadruped, "swinging")[0] == OLD_QUADRUPED_WAVE


@pytest.mark.parametrize(("name", "rename"), [("hexapod", HEXAPOD_RENAME),
                                              ("quadruped", QUADRUPED_RENAME)])  # fmt: skip
def test_phases_follow_positions_not_names(tmp_path, name, rename):
    """Scrambled names: each foot keeps the phase of its position."""
    original, renamed = load_robot(name), _renamed_modular(tmp_path, name, rename)
    for gait in ("tripod", "wave") if name == "hexapod" else ("wave", "swinging"):
        before, duty = gait_phases(original, gait)
        after, duty_after = gait_phases(renamed, gait)
        assert after == {rename[f]: p for f, p in before.items()} and duty_after == duty


def test_renamed_feet_give_the_identical_gait(tmp_path, quadruped, flat):
    """The shipped quadruped and its copy with scrambled foot names: the same numbers at every
    instant of the waved gait (body shift on), up to the names."""
    renamed = _renamed_modular(tmp_path, "quadruped", QUADRUPED_RENAME)
    params = GaitParameters(instants=12)
    results = []
    for robot in (quadruped, renamed):
        plan = plan_gait(robot, flat, "wave", params)
        results.append((plan, analyse_plan(robot, flat, plan)))
    (plan_a, a), (plan_b, b) = results
    np.testing.assert_array_equal(plan_a.base_world_m, plan_b.base_world_m)
    np.testing.assert_array_equal(plan_a.targets_world_m, plan_b.targets_world_m)
    for x, y in zip(a, b, strict=True):
        assert [QUADRUPED_RENAME[f] for f in x.support] == list(y.support)
        assert x.ssm == y.ssm and x.energy == y.energy and x.residual == y.residual
        assert {QUADRUPED_RENAME[f]: v for f, v in x.normal.items()} == y.normal
        assert x.joint_torques == y.joint_torques  # the joints keep their names
        assert y.flags == tuple(_rename_flag(f, QUADRUPED_RENAME) for f in x.flags)


def _rename_flag(flag: str, rename: dict[str, str]) -> str:
    words = flag.split(" ")
    return " ".join(rename.get(w, w) if k == 1 else w for k, w in enumerate(words))


def test_an_explicit_gait_order_is_honoured(tmp_path, flat):
    order = ["FR", "HL", "FL", "HR"]
    robot = load_robot(_minipod_copy(tmp_path, gait_order=order))
    assert gait_order(robot) == tuple(order)
    phases, _ = gait_phases(robot, "wave")
    assert phases == {"FR": 0.0, "HL": 0.25, "FL": 0.5, "HR": 0.75}
    plan = plan_gait(robot, flat, "wave", GaitParameters(instants=8, body_shift=False))
    first_swing = [f for f, on in zip(plan.foot_names, plan.support[0], strict=True) if not on]
    assert first_swing == ["FR"]  # lifts at t = 0


@pytest.mark.parametrize(
    ("order", "needle"),
    [
        (["FL", "FR", "HL"], "gait_order misses the feet HR"),
        (["FL", "FR", "HL", "HL"], "gait_order[3] 'HL' is listed twice"),
        (["FL", "FR", "HL", "XX"], "gait_order[3] 'XX' is not a foot"),
        ("FL", "gait_order"),
    ],
)
def test_a_bad_gait_order_is_one_line_exit_2(tmp_path, order, needle):
    path = _minipod_copy(tmp_path, gait_order=order)
    done = run_installed("gait", str(path), "--terrain", "flat", "--gait", "wave",
                         "-o", str(tmp_path / "out"))  # fmt: skip
    assert done.returncode == 2 and done.stdout == ""
    assert done.stderr.count("\n") == 1 and "Traceback" not in done.stderr
    assert str(path) in done.stderr and needle in done.stderr, done.stderr
    assert not (tmp_path / "out").exists()


def _positioned(monkeypatch, names, xy):
    """A stand-in robot whose nominal feet stand at ``xy`` (base frame, x forward, y left)."""
    from types import SimpleNamespace

    import legforce.gait.plan as gait_plan

    points = np.column_stack([np.asarray(xy, dtype=float), np.full(len(names), -0.2)])
    monkeypatch.setattr(gait_plan, "feet_in_base", lambda robot, q: points)
    return SimpleNamespace(name="stand-in", spec=SimpleNamespace(gait_order=None),
                           foot_names=tuple(names), feet=tuple(names), q_stance=None)  # fmt: skip


def test_eight_legs_order_each_side_rear_to_front(monkeypatch):
    names = ["a", "b", "c", "d", "e", "f", "g", "h"]
    xy = [(0.3, 0.2), (-0.3, -0.2), (0.1, 0.2), (-0.1, -0.2), (-0.1, 0.2), (0.1, -0.2),
          (-0.3, 0.2), (0.3, -0.2)]  # fmt: skip
    robot = _positioned(monkeypatch, names, xy)
    assert gait_order(robot) == ("b", "d", "f", "h", "g", "e", "c", "a")  # right, then left
    tripod, _ = gait_phases(robot, "tripod")
    assert sorted(f for f, p in tripod.items() if p == 0.0) == ["a", "b", "e", "f"]  # alternate


@pytest.mark.parametrize(
    ("xy", "needle"),
    [
        ([(0.3, 0.2), (0.3, -0.2), (-0.3, 0.0), (0.0, 0.0)], "foot c is on the centre line"),
        ([(0.3, 0.2), (0.3, -0.2), (0.3, 0.25), (-0.3, -0.2)], "feet a and c are level"),
    ],
)
def test_an_order_positions_cannot_give_asks_for_gait_order(monkeypatch, xy, needle):
    from legforce.core.errors import InputError

    robot = _positioned(monkeypatch, ["a", "b", "c", "d"], xy)
    with pytest.raises(InputError, match="gait_order") as info:
        gait_order(robot)
    assert needle in str(info.value)


def test_tripod_is_refused_on_four_legs(capsys, tmp_path):
    code, out, err = run_cli(capsys, "gait", "minipod", "--terrain", "flat", "--gait", "tripod",
                             "-o", str(tmp_path / "t"))  # fmt: skip
    assert code == 2 and out == "" and err.count("\n") == 1
    assert "gait tripod is defined for an even number of legs, 6 or more" in err


# -- minipod as shipped ---------------------------------------------------------------------------
@pytest.mark.parametrize("gait", ["wave", "swinging"])
def test_minipod_walks_as_shipped(capsys, tmp_path, gait, minipod):
    folder = tmp_path / gait
    code, out, err = run_cli(capsys, "gait", "minipod", "--terrain", "flat", "--gait", gait,
                             "--instants", "12", "-o", str(folder))  # fmt: skip
    assert code == 0, err
    assert out.startswith("12 instants, ") and ", 0 failed;" in out
    doc = json.loads((folder / "gait.json").read_text())
    assert doc["summary"]["failed"] == 0 and doc["lift_off_order"] == ["HL", "FL", "HR", "FR"]
    weight = minipod.mass * float(np.linalg.norm(load_terrain("flat").gravity))
    for row in doc["instants"]:
        assert row["status"] == "ok" and row["equilibrium_residual"] < 1e-9
        assert sum(row["normal"].values()) == pytest.approx(weight, rel=0.05)


# -- failed instants ------------------------------------------------------------------------------
def test_failed_instants_are_listed_not_fatal(capsys, tmp_path, minipod):
    """Leg HR without sections: the flexibility method fails whenever HR supports, succeeds
    while it swings; the files are written, the failures listed with their reason."""
    legs = [leg for leg in shipped("robots", "minipod")["legs"] if leg["foot"] != "HR"]
    path = _minipod_copy(tmp_path, legs=legs)
    folder = tmp_path / "g"
    code, out, err = run_cli(capsys, "gait", str(path), "--terrain", "flat", "--gait", "wave",
                             "--instants", "12", "-o", str(folder))  # fmt: skip
    assert code == 0, err
    text = (folder / "gait.json").read_text()
    assert "NaN" not in text and "Infinity" not in text
    doc = json.loads(text)
    rows = doc["instants"]
    failed = [r for r in rows if r["status"] == "failed"]
    ok = [r for r in rows if r["status"] == "ok"]
    assert failed and ok and len(failed) + len(ok) == 12
    assert all("HR" in r["support"] for r in failed) and all("HR" not in r["support"] for r in ok)
    for r in failed:
        assert "leg HR has no beam sections" in r["failure"]
        assert r["ssm"] is None and r["energy"] is None and r["joint_torques"] == {}
        assert r["pose"] is not None  # placed; only the forces failed
    summary = doc["summary"]
    assert (summary["failed"], summary["analysed"]) == (len(failed), len(ok))
    assert f"12 instants, {summary['flagged']} flagged, {len(failed)} failed;" in out
    assert err.count("\n") == 1 and f"{len(failed)} instants failed" in err
    header, *lines = (folder / "gait.csv").read_text().splitlines()
    columns = header.split(",")
    assert "nan" not in "\n".join(lines).lower().replace("no beam", "")
    for line, row in zip(lines, rows, strict=True):
        cells = dict(zip(columns, line.split(","), strict=False))
        assert cells["status"] == row["status"]
        if row["status"] == "failed":
            assert cells["ssm_m"] == "" and cells["N_FL"] == "" and cells["tau_FL_hip_Nm"] == ""
        else:
            assert float(cells["ssm_m"]) == pytest.approx(row["ssm"], rel=1e-5)


def test_every_instant_failed_is_exit_1_with_the_files(capsys, tmp_path):
    path = _minipod_copy(tmp_path, legs=None)
    folder = tmp_path / "g"
    code, out, err = run_cli(capsys, "gait", str(path), "--terrain", "flat", "--gait", "wave",
                             "--instants", "8", "-o", str(folder))  # fmt: skip
    assert code == 1 and "8 instants, 8 flagged, 8 failed;" in out
    assert err.startswith("legforce gait: every instant failed (first at t = 0 s: flexibility")
    assert json.loads((folder / "gait.json").read_text())["summary"]["analysed"] == 0
    # the QP method needs no sections: the same robot walks
    code, out, err = run_cli(capsys, "gait", str(path), "--terrain", "flat", "--gait", "wave",
                             "--instants", "8", "--method", "qp",
                             "-o", str(tmp_path / "qp"))  # fmt: skip
    assert code == 0 and ", 0 failed;" in out, err


# -- --at and --yaw -------------------------------------------------------------------------------
def test_at_and_yaw_move_the_whole_gait_rigidly(quadruped, flat):
    """On flat ground a gait started at (x0, y0) heading yaw is the default gait turned and
    moved: same forces in the base, margins and torques; base path and footholds transformed."""
    at, yaw = (0.3, -0.2), math.radians(35.0)
    base = GaitParameters(instants=8)
    moved = GaitParameters(instants=8, start_xy_m=at, yaw_rad=yaw)
    plans = [plan_gait(quadruped, flat, "wave", p) for p in (base, moved)]
    turn = pin.rpy.rpyToMatrix(0.0, 0.0, yaw)
    shift = np.array([*at, 0.0])
    np.testing.assert_allclose(plans[1].base_world_m, plans[0].base_world_m @ turn.T + shift,
                               atol=1e-12)  # fmt: skip
    np.testing.assert_allclose(plans[1].targets_world_m,
                               plans[0].targets_world_m @ turn.T + shift, atol=1e-12)  # fmt: skip
    np.testing.assert_allclose(plans[1].base_rotation, turn @ plans[0].base_rotation, atol=1e-12)
    a, b = (analyse_plan(quadruped, flat, p) for p in plans)
    weight = quadruped.mass * float(np.linalg.norm(flat.gravity))
    for x, y in zip(a, b, strict=True):
        assert x.support == y.support
        assert y.ssm == pytest.approx(x.ssm, abs=1e-9)
        for f in x.normal:
            assert y.normal[f] == pytest.approx(x.normal[f], abs=1e-9 * weight)
        for j in x.joint_torques:
            assert y.joint_torques[j] == pytest.approx(x.joint_torques[j], abs=1e-8)


def test_cli_at_and_yaw_reach_gait_json(capsys, tmp_path):
    folder = tmp_path / "g"
    code, _, err = run_cli(capsys, "gait", "minipod", "--terrain", "flat", "--gait", "wave",
                           "--instants", "4", "--at", "-0.5,0.25", "--yaw", "90",
                           "-o", str(folder))  # fmt: skip
    assert code == 0, err
    doc = json.loads((folder / "gait.json").read_text())
    assert doc["parameters"]["start_xy_m"] == [-0.5, 0.25]
    assert doc["parameters"]["yaw_rad"] == pytest.approx(math.pi / 2, abs=1e-15)
    feet = np.array([r["pose"]["feet_world_m"][f] for r in doc["instants"][:1] for f in
                     doc["robot"]["feet"]])  # fmt: skip
    np.testing.assert_allclose(feet[:, :2].mean(axis=0), [-0.5, 0.25], atol=0.05)  # start
    R = np.array(doc["instants"][0]["pose"]["base_rotation"])
    np.testing.assert_allclose(R[:, 0], [0.0, 1.0, 0.0], atol=1e-12)  # heading +y


# -- re-checking an instant from gait.json with Pinocchio alone -----------------------------------
#: the shipped terrains' heights, from their YAML (z of x, y [m])
HEIGHTS = {
    "flat": lambda x, y: 0.0,
    "slope-10deg": lambda x, y: math.tan(math.radians(10.0)) * x,
    "wavy": lambda x, y: 0.03 * math.sin(2 * math.pi * x / 1.2) * math.cos(2 * math.pi * y / 1.2),
}


@pytest.mark.parametrize("terrain", list(HEIGHTS))
def test_gait_json_instants_recheck_with_pinocchio(capsys, tmp_path, terrain):
    """Every instant of a minipod gait, from gait.json alone and the URDF read by Pinocchio:
    the feet where gait.json says and the support feet on the terrain plane, the centre of mass,
    the equilibrium of the forces with the weight, and the joint torques
    ``tau = g(q) - sum J^T f`` (Pinocchio's RNEA with zero velocity and acceleration)."""
    folder = tmp_path / "g"
    code, _, err = run_cli(capsys, "gait", "minipod", "--terrain", terrain, "--gait", "wave",
                           "--instants", "8", "--method", "qp", "--step-length", "0.06",
                           "--at", "0.2,0.1", "--yaw", "0" if "slope" in terrain else "20",
                           "-o", str(folder))  # fmt: skip
    assert code == 0, err
    doc = json.loads((folder / "gait.json").read_text())
    assert doc["terrain"]["name"] == terrain and doc["method"] == "qp"
    model = pin.buildModelFromUrdf(str(ROOT / "robots" / "minipod.urdf"),
                                   pin.JointModelFreeFlyer())  # fmt: skip
    data = model.createData()
    assert list(model.names)[2:] == doc["robot"]["joints"]
    frames = {f["name"]: f["frame"] for f in shipped("robots", "minipod")["feet"]}
    mass = sum(i.mass for i in model.inertias)
    assert doc["robot"]["mass_kg"] == pytest.approx(mass, rel=1e-12)
    g = float(np.linalg.norm(load_terrain(terrain).gravity))
    for row in doc["instants"]:
        pose = row["pose"]
        q = np.array(pose["q"])
        np.testing.assert_allclose(q[:3], pose["base_position_m"], atol=0)
        np.testing.assert_allclose(pin.Quaternion(q[3:7]).toRotationMatrix(),
                                   pose["base_rotation"], atol=1e-12)  # fmt: skip
        for j, name in enumerate(doc["robot"]["joints"]):
            assert q[7 + j] == pose["joint_angles_rad"][name]
        pin.framesForwardKinematics(model, data, q)
        feet = {n: data.oMf[model.getFrameId(f)].translation.copy() for n, f in frames.items()}
        for name, p in feet.items():
            np.testing.assert_allclose(p, pose["feet_world_m"][name], atol=1e-12)
        for name in row["support"]:
            assert feet[name][2] == pytest.approx(HEIGHTS[terrain](*feet[name][:2]), abs=1e-9)
        com = pin.centerOfMass(model, data, q)
        np.testing.assert_allclose(com, row["com"], atol=1e-12)
        forces = {n: np.array(f) for n, f in row["forces_world_N"].items()}
        assert sorted(forces) == sorted(row["support"])
        total = sum(forces.values()) + np.array([0.0, 0.0, -mass * g])
        moment = sum(np.cross(feet[n] - com, f) for n, f in forces.items())
        assert np.linalg.norm(total) <= 1e-9 * mass * g
        assert np.linalg.norm(moment) <= 1e-9 * mass * g * 0.3
        tau = pin.rnea(model, data, q, np.zeros(model.nv), np.zeros(model.nv)).copy()
        pin.computeJointJacobians(model, data, q)
        for n, f in forces.items():
            J = pin.getFrameJacobian(model, data, model.getFrameId(frames[n]),
                                     pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)[:3]  # fmt: skip
            tau -= J.T @ f
        assert np.abs(tau[:6]).max() <= 1e-9 * mass * g  # the base: the equilibrium again
        for j, name in enumerate(doc["robot"]["joints"]):
            assert row["joint_torques"][name] == pytest.approx(tau[6 + j], abs=1e-8)
