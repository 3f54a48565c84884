"""Robot descriptions: validation at load with one clear message (file, key path, problem)."""

from __future__ import annotations

import pytest
from helpers import run_cli, shipped, write_yaml

from legforce import DescriptionError, UnknownNameError, load_robot, robot_from_dict
from legforce.core.description import load_yaml


def robot_error(data: dict) -> str:
    with pytest.raises(DescriptionError) as info:
        robot_from_dict(data, source="robot.yaml")
    return str(info.value)


def test_unknown_key_names_path_and_allowed_keys():
    data = shipped("robots", "quadruped")
    data["legs"][2]["segments"][1]["EIy"] = 300.0
    message = robot_error(data)
    assert message.startswith("robot.yaml: legs[2].segments[1].EIy: unknown key (expected one of:")
    assert "EI_y" in message


def test_missing_key():
    data = shipped("robots", "quadruped")
    del data["modules"][1]["platform"]["mass"]
    assert robot_error(data) == "robot.yaml: modules[1].platform.mass: missing required key"


def test_wrong_type():
    data = shipped("robots", "quadruped")
    data["legs"][0]["joints"][1]["a"] = "long"
    message = robot_error(data)
    assert message.startswith("robot.yaml: legs[0].joints[1].a: must be a valid number")
    assert "got 'long'" in message


@pytest.mark.parametrize(
    ("mutate", "path"),
    [
        (
            lambda d: d["legs"][1]["segments"][0].__setitem__("mass", 0.0),
            "legs[1].segments[0].mass",
        ),
        (
            lambda d: d["modules"][0]["platform"].__setitem__("mass", -3.0),
            "modules[0].platform.mass",
        ),
        (
            lambda d: d["legs"][2]["segments"][0].__setitem__("EI_y", -800.0),
            "legs[2].segments[0].EI_y",
        ),
        (lambda d: d["legs"][3]["segments"][1].__setitem__("E", 0.0), "legs[3].segments[1].E"),
        (lambda d: d.__setitem__("foot_mu", 0.0), "foot_mu"),
        (lambda d: d["legs"][0].__setitem__("mu", -0.5), "legs[0].mu"),
    ],
)
def test_non_positive_mass_stiffness_mu(mutate, path):
    data = shipped("robots", "quadruped")
    mutate(data)
    message = robot_error(data)
    assert message.startswith(f"robot.yaml: {path}: must be greater than 0, got ")


def test_incomplete_or_mixed_section():
    data = shipped("robots", "quadruped")
    del data["legs"][0]["segments"][0]["GI_x"]
    assert "incomplete beam section: missing GI_x" in robot_error(data)
    data = shipped("robots", "quadruped")
    data["legs"][0]["segments"][1]["EI_y"] = 100.0
    assert "not both" in robot_error(data)


def test_unphysical_inertia():
    data = shipped("robots", "quadruped")
    data["modules"][0]["platform"]["inertia"] = [0.01, 0.01, 0.05]
    assert "triangle inequality" in robot_error(data)


def test_structure_rules():
    data = shipped("robots", "quadruped")
    data["legs"][3]["module"] = "M1"
    assert "module M1 must carry 2 legs, got 3" in robot_error(data)
    data = shipped("robots", "quadruped")
    data["legs"][0]["joints"] = data["legs"][0]["joints"][:2]
    assert "legs[0].joints: a modular leg has exactly 3 joints, got 2" in robot_error(data)
    data = shipped("robots", "quadruped")
    data["legs"][1]["joints"][0]["name"] = "LF_hip"
    assert "joint name 'LF_hip' is used twice" in robot_error(data)
    data = shipped("robots", "quadruped")
    data["legs"][0]["joints"][0]["limits"] = [45, -45]
    assert "legs[0].joints[0].limits: limits must be [min, max] with min < max" in robot_error(data)


def test_unknown_kind_and_not_a_mapping():
    assert "expected one of: modular, urdf" in robot_error({"kind": "wheeled"})
    with pytest.raises(DescriptionError, match="expected a mapping"):
        robot_from_dict([1, 2, 3], source="robot.yaml")


def test_yaml_duplicate_key_and_syntax(tmp_path):
    path = tmp_path / "dup.yaml"
    path.write_text("kind: modular\nname: a\nname: b\n")
    with pytest.raises(DescriptionError, match=r"duplicate key 'name' \(line 3\)"):
        load_yaml(path)
    path.write_text("kind: [modular\n")
    with pytest.raises(DescriptionError, match="invalid YAML"):
        load_yaml(path)


def test_yaml_12_floats(tmp_path):
    path = tmp_path / "f.yaml"
    path.write_text("a: 1e-3\nb: 2.5E+2\nc: 7\n")
    assert load_yaml(path) == {"a": 1e-3, "b": 250.0, "c": 7}


def test_unknown_robot_name_lists_shipped():
    with pytest.raises(
        UnknownNameError,
        match="shipped: hexapod, hexapod_compliant, leg_mechanism, minipod, quadruped",
    ):
        load_robot("octopod")


def test_urdf_sidecar_errors(tmp_path):
    data = shipped("robots", "minipod")
    data["feet"][2]["frame"] = "HL_toe"
    data["urdf"] = str(load_robot("minipod").source).replace("minipod.yaml", "minipod.urdf")
    with pytest.raises(DescriptionError, match=r"feet\[2\]\.frame: no frame 'HL_toe'"):
        robot_from_dict(data, "side.yaml", tmp_path)
    data = shipped("robots", "minipod")
    data["urdf"] = "missing.urdf"
    with pytest.raises(DescriptionError, match=r"urdf: file .*missing\.urdf not found"):
        robot_from_dict(data, "side.yaml", tmp_path)


def test_cli_bad_robot_file_exit_2_one_line(tmp_path, capsys):
    data = shipped("robots", "hexapod")
    data["legs"][2]["segments"][1]["EI_y"] = -1.0
    path = write_yaml(tmp_path / "bad.yaml", data)
    before = path.read_text()
    code, out, err = run_cli(capsys, "place", str(path), "--terrain", "flat", "--json")
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and "Traceback" not in err
    assert f"{path}: legs[2].segments[1]" in err
    assert path.read_text() == before


def test_shipped_robots_carry_provenance():
    for name in ("hexapod", "quadruped", "minipod"):
        spec = load_robot(name).spec
        assert "legforce" in spec.provenance and "seed" in spec.provenance
