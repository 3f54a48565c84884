"""legforce solve / compare / report as users run them."""

from __future__ import annotations

import json

import numpy as np
import pytest
from helpers import run_cli, run_installed

from legforce.forces import METHODS


def test_solve_json_has_the_documented_keys(capsys):
    code, out, err = run_cli(capsys, "solve", "hexapod", "--terrain", "slope-10deg", "--json")
    assert code == 0, err
    doc = json.loads(out)
    assert {
        "method",
        "weight",
        "com",
        "feet",
        "equilibrium_residual",
        "joint_torques",
        "structure",
    } <= set(doc)
    assert doc["method"] == "flexibility" and doc["equilibrium_residual"]["relative"] <= 1e-9
    assert {"name", "point", "normal", "force", "N", "T", "friction_use", "slip"} <= set(
        doc["feet"][0]
    )
    segment = doc["structure"]["legs"][0]["segments"][0]
    assert {"start", "end", "EI_y", "EI_z", "GI_x", "EA", "y_axis"} <= set(segment)
    assert len(doc["joint_torques"]) == 24
    total = np.sum([f["force"] for f in doc["feet"]], axis=0)
    np.testing.assert_allclose(total, [0, 0, doc["weight"]], atol=1e-9 * doc["weight"])


@pytest.mark.parametrize("method", ["flexibility", "stiffness", "least-norm", "qp"])
def test_solve_every_method_with_a_payload(method, capsys):
    code, out, err = run_cli(
        capsys,
        "solve",
        "quadruped",
        "--terrain",
        "wavy",
        "--method",
        method,
        "--load",
        "0,0,-30@-0.1,0,0.2",
        "--json",
    )
    assert code == 0, err
    doc = json.loads(out)
    assert doc["weight"] == pytest.approx(8.8 * 9.81)
    total = np.sum([f["force"] for f in doc["feet"]], axis=0)
    assert total[2] == pytest.approx(doc["weight"] + 30.0, rel=1e-6)


def test_qp_options_reach_the_solver(capsys):
    code, out, _ = run_cli(
        capsys,
        "solve",
        "hexapod",
        "--terrain",
        "slope-10deg",
        "--method",
        "qp",
        "--cone",
        "exact",
        "--objective",
        "min-friction",
        "--json",
    )
    diagnostics = json.loads(out)["diagnostics"]
    assert (
        code == 0 and diagnostics["cone"] == "exact" and diagnostics["objective"] == "min-friction"
    )


def test_compare_table_lists_methods_and_not_applicable(capsys):
    code, out, _ = run_cli(capsys, "compare", "hexapod", "--terrain", "flat")
    assert code == 0
    for method in ("flexibility", "stiffness", "least-norm", "qp"):
        assert method in out.splitlines()[0]
    assert "determinate: not applicable: the determinate method needs exactly 3 support feet" in out


def test_report_writes_every_file(tmp_path, capsys):
    folder = tmp_path / "report"
    code, _, err = run_cli(
        capsys, "report", "hexapod", "--terrain", "stairs", "--at", "0.7,0", "-o", str(folder)
    )
    assert code == 0, err
    names = {p.name for p in folder.iterdir()}
    expected = {
        "report.md",
        "report.json",
        "forces.csv",
        "top_view.png",
        "side_view.png",
        "friction_use.png",
        "forces_by_method.png",
        "moments.png",
        "scene.html",
    }
    assert names == expected
    for png in folder.glob("*.png"):
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    rows = (folder / "forces.csv").read_text().splitlines()
    applicable = len(METHODS) - 1  # every method but determinate (six feet)
    assert rows[0].startswith("method,foot,Fx_N") and len(rows) == 1 + applicable * 6
    markdown = (folder / "report.md").read_text()
    assert (
        "# Foot forces: hexapod on stairs" in markdown
        and "![top_view.png](top_view.png)" in markdown
    )
    assert (
        json.loads((folder / "report.json").read_text())["comparison"]["stiffness"]["method"]
        == "stiffness"
    )


@pytest.mark.parametrize(
    ("argv", "code", "needle"),
    [
        (
            ["solve", "hexapod", "--terrain", "flat", "--method", "qp", "--solver", "gurobo"],
            2,
            "installed: ",
        ),
        (["solve", "hexapod", "--terrain", "flat", "--support", "LF,LM,LH"], 1, "is a mechanism"),
        (
            ["solve", "hexapod", "--terrain", "flat", "--method", "determinate"],
            2,
            "exactly 3 support feet, got 6",
        ),
        (
            ["solve", "hexapod", "--terrain", "flat", "--load", "1,2@0,0,0"],
            2,
            "--load: expected FX,FY,FZ@X,Y,Z",
        ),
        (
            ["solve", "hexapod", "--terrain", "flat", "--method", "magic"],
            2,
            "invalid choice: 'magic'",
        ),
        (
            ["solve", "hexapod", "--terrain", "flat", "--terrain-stiffness=-5,1"],
            2,
            "terrain stiffness must be positive",
        ),
        (
            ["solve", "hexapod", "--terrain", "flat", "--load-module", "M1"],
            2,
            "--load-module: give the load with --load",
        ),
        (
            [
                "solve",
                "hexapod",
                "--terrain",
                "flat",
                "--load",
                "0,0,-5@0,0,0",
                "--load-module",
                "M9",
            ],
            2,
            "robot hexapod has no module 'M9' (modules: M1, M2, M3)",
        ),
        (
            [
                "solve",
                "minipod",
                "--terrain",
                "flat",
                "--load",
                "0,0,-5@0,0,0",
                "--load-module",
                "M1",
            ],
            2,
            "robot minipod has no modules",
        ),
    ],
)
def test_solve_errors_are_one_line(argv, code, needle):
    result = run_installed(*argv)
    assert result.returncode == code, result.stderr
    assert result.stderr.count("\n") == 1 and "Traceback" not in result.stderr
    assert needle in result.stderr


def test_infeasible_qp_exits_1_with_the_needed_friction(tmp_path):
    steep = tmp_path / "steep.yaml"
    steep.write_text("kind: plane\nmu: 0.3\nslope_deg: 30\n")
    result = run_installed(
        "solve",
        "hexapod",
        "--terrain",
        str(steep),
        "--keep-joints",
        "--method",
        "qp",
        "--cone",
        "exact",
    )
    assert result.returncode == 1, result.stderr
    assert "need mu >= 0.577" in result.stderr and result.stderr.count("\n") == 1
