"""The command line as users meet it: outputs, exit codes and one-line errors."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import jsonschema
import pytest
from helpers import ROOT, run_cli, run_installed, shipped, write_yaml

from legforce.core.description import load_yaml
from legforce.core.library import data_dir, list_shipped


def test_help_and_version(capsys):
    code, out, _ = run_cli(capsys, "--help")
    assert code == 0 and "place" in out and "export-urdf" in out and "schema" in out
    code, out, _ = run_cli(capsys, "--version")
    assert code == 0 and out.startswith("legforce ")


def test_lists_shipped_names(capsys):
    code, out, _ = run_cli(capsys, "robots")
    assert code == 0 and all(name in out for name in ("hexapod", "quadruped", "minipod"))
    code, out, _ = run_cli(capsys, "terrains", "--json")
    names = [row["name"] for row in json.loads(out)]
    assert code == 0 and names == list_shipped("terrain") and "slope-10deg" in names


def test_the_listings_fit_100_columns_one_entry_per_block(capsys):
    """Each entry's description wraps under its own column (a YAML block's line breaks and
    trailing newline are not the listing's: no blank line between entries)."""
    code, out, _ = run_cli(capsys, "terrains")
    assert code == 0
    lines = out.splitlines()
    assert all(0 < len(line) <= 100 for line in lines)
    starts = [line.split()[0] for line in lines if not line.startswith(" ")]
    assert starts == list_shipped("terrain")
    indent = {len(line) - len(line.lstrip()) for line in lines if line.startswith(" ")}
    column = lines[0].index(lines[0].split()[2])  # where the first description starts
    assert indent == {column}


def test_place_json_to_file_atomically(tmp_path, capsys):
    target = tmp_path / "out" / "stance.json"
    code, out, _ = run_cli(
        capsys, "place", "quadruped", "--terrain", "slope-10deg", "-o", str(target)
    )
    assert code == 0 and out == f"wrote {target}\n"  # every -o says what it wrote
    result = json.loads(target.read_text())
    assert result["robot"] == "quadruped" and result["terrain"] == "slope-10deg"
    assert [f["name"] for f in result["feet"]] == ["LF", "RF", "LH", "RH"]
    assert not list(target.parent.glob(".*.tmp"))


def test_place_refuses_to_overwrite_its_input(tmp_path, capsys):
    robot = write_yaml(tmp_path / "robot.yaml", shipped("robots", "quadruped"))
    before = robot.read_text()
    code, _, err = run_cli(
        capsys, "place", str(robot), "--terrain", "flat", "--json", "-o", str(robot)
    )
    assert code == 2 and "refusing to overwrite the input file" in err
    assert robot.read_text() == before


def test_place_paths_and_stdin(capsys, monkeypatch):
    import io

    robot_path = str(data_dir("robots") / "hexapod.yaml")
    code, out, _ = run_cli(
        capsys, "place", robot_path, "--terrain", str(data_dir("terrain") / "slope-10deg.yaml")
    )
    assert code == 0 and "residual" in out
    monkeypatch.setattr(sys, "stdin", io.StringIO(Path(robot_path).read_text()))
    code, out, err = run_cli(capsys, "place", "-", "--terrain", "flat", "--json")
    assert code == 0, err
    assert json.loads(out)["robot"] == "hexapod"


def test_support_subset(capsys):
    code, out, _ = run_cli(
        capsys, "place", "hexapod", "--terrain", "flat", "--support", "LF,RM,LH", "--json"
    )
    feet = {f["name"]: f["support"] for f in json.loads(out)["feet"]}
    assert code == 0 and feet == {
        "LF": True,
        "RF": False,
        "LM": False,
        "RM": True,
        "LH": True,
        "RH": False,
    }


@pytest.mark.parametrize(
    ("argv", "needle"),
    [
        (
            ["place", "octopod", "--terrain", "flat"],
            "no such robot file or shipped robot name (shipped: hexapod",
        ),
        (["place", "hexapod", "--terrain", "moon"], "no such terrain file or shipped terrain name"),
        (
            ["place", "hexapod", "--terrain", "flat", "--support", "LF,RF"],
            "at least 3 support feet, got 2",
        ),
        (
            ["place", "hexapod", "--terrain", "flat", "--base-height", "0.5"],
            "cannot reach its foothold: gap 0.178",
        ),
        (
            ["place", "hexapod", "--terrain", "flat", "--at", "1;2"],
            "--at: expected 2 comma-separated numbers",
        ),
        (["place", "hexapod", "--terrain", "flat", "--support", "LF,RF,QQ"], "no foot 'QQ'"),
        (["place", "hexapod"], "the following arguments are required: --terrain"),
    ],
)
def test_bad_input_exit_2_one_line_no_traceback(argv, needle):
    result = run_installed(*argv)
    assert result.returncode == 2, result.stderr
    assert result.stdout == ""
    assert result.stderr.count("\n") == 1, result.stderr
    assert "Traceback" not in result.stderr
    assert needle in result.stderr


def test_root_shim_behaves_like_the_command():
    result = subprocess.run(
        [sys.executable, str(ROOT / "cli.py"), "place", "quadruped", "--terrain", "flat", "--json"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert result.returncode == 0, result.stderr
    assert json.loads(result.stdout)["robot"] == "quadruped"


@pytest.mark.skipif(
    shutil.which("legforce") is None, reason="legforce console script not installed"
)
def test_installed_console_script():
    result = subprocess.run(
        ["legforce", "place", "hexapod", "--terrain", "slope-10deg", "--json"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert result.returncode == 0, result.stderr
    assert json.loads(result.stdout)["residual"] <= 1e-9


@pytest.mark.parametrize("which", ["robot", "terrain"])
def test_schema_validates_every_shipped_file(which, capsys):
    code, out, _ = run_cli(capsys, "schema", which)
    assert code == 0
    schema = json.loads(out)
    jsonschema.Draft202012Validator.check_schema(schema)
    kind = "robots" if which == "robot" else "terrain"
    for name in list_shipped(kind):
        jsonschema.validate(load_yaml(data_dir(kind) / f"{name}.yaml"), schema)
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate({"kind": "plane", "mu": -1}, schema) if which == "terrain" else (
            jsonschema.validate({"kind": "modular", "name": "x"}, schema)
        )


def test_cli_cone_and_objective_names_are_the_library_ones():
    """The CLI keeps its own copy of the cone and objective names (to stay light at start):
    they must match. The method names come from the leaf module both import."""
    from legforce.cli import common as cli
    from legforce.forces.qp import CONES, DEFAULT_SOLVER, OBJECTIVES

    assert cli.CONES == CONES and cli.OBJECTIVES == OBJECTIVES
    assert cli.DEFAULT_SOLVER == DEFAULT_SOLVER
