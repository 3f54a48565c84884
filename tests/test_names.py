"""Names as users write them (issue 25, item 4): URDF joints named by digits, as the Vision 60's
and Spirit 40's are, in a sidecar whose YAML reads those names as integers; an unknown name
(robot, terrain, foot, joint, choice, option) gets a "did you mean" where one is close; every
``-o`` says what it wrote."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest
import yaml
from helpers import run_cli, shipped

from legforce import load_robot, load_terrain, place
from legforce.core.text import did_you_mean

ROOT = Path(__file__).resolve().parent.parent
URDF = (ROOT / "robots" / "minipod.urdf").read_text()


def _digit_named(tmp_path: Path) -> tuple[Path, dict[str, str]]:
    """The minipod with its moving joints renamed 0, 1, ... in the URDF and the sidecar's stance
    written with bare integer keys (``0: 0.6``, read by YAML as the integer 0)."""
    names = [n for n in re.findall(r'<joint name="([A-Za-z_]+)"', URDF) if "fixed" not in n]
    digits = {name: str(k) for k, name in enumerate(names)}
    text = URDF
    for name, digit in digits.items():
        text = text.replace(f'<joint name="{name}"', f'<joint name="{digit}"')
    (tmp_path / "robot.urdf").write_text(text)
    data = shipped("robots", "minipod")
    lines = ["stance:"] + [f"  {digits[k]}: {v}" for k, v in data.pop("stance").items()]
    data["urdf"] = "robot.urdf"
    body = yaml.safe_dump(data, sort_keys=False) + "\n".join(lines) + "\n"
    (tmp_path / "robot.yaml").write_text(body)
    assert "\n  1: 0.6" in body  # a bare integer key, as a user writes it
    return tmp_path / "robot.yaml", digits


def test_integer_joint_names_in_a_sidecar_are_the_urdfs_digit_names(tmp_path):
    path, digits = _digit_named(tmp_path)
    robot = load_robot(str(path))
    reference = load_robot("minipod")
    assert set(robot.joint_names) == set(digits.values())
    terrain = load_terrain("flat")
    ours, theirs = place(robot, terrain), place(reference, terrain)
    angles, expected = robot.joint_angles(ours.q), reference.joint_angles(theirs.q)
    for name, digit in digits.items():
        assert np.isclose(angles[digit], expected[name], rtol=0, atol=1e-12), (digit, name)


@pytest.mark.parametrize(
    ("argv", "hint"),
    [
        (["solve", "hexapd", "--terrain", "flat"], "; did you mean 'hexapod'?"),
        (["solve", "hexapod", "--terrain", "slop-10deg"], "; did you mean 'slope-10deg'?"),
        (["solve", "hexapod", "--terrain", "flat", "--support", "LF,RF,LHH"], "'LH'"),
        (["solve", "hexapod", "--terrain", "flat", "--joints", "LF_kne=10"], "'LF_knee'"),
        (["solve", "hexapod", "--terrain", "flat", "--method", "flexibilty"], "'flexibility'?"),
        (["solve", "hexapod", "--terrain", "flat", "--metod", "qp"], "did you mean '--method'"),
        (["slove", "hexapod"], "; did you mean 'solve'?"),
    ],
)
def test_an_unknown_name_gets_a_did_you_mean(capsys, argv, hint):
    code, out, err = run_cli(capsys, *argv)
    assert code == 2 and out == ""
    assert len(err.strip().splitlines()) == 1 and hint in err


def test_no_hint_where_nothing_is_close(capsys):
    code, _, err = run_cli(capsys, "solve", "hexapod", "--terrain", "flat", "--method", "zzz")
    assert code == 2 and "did you mean" not in err
    assert did_you_mean("zzz", ["flexibility", "qp"]) == ""
    assert did_you_mean("LF_kne", ["LF_knee", "RF_hip"]) == "; did you mean 'LF_knee'?"


@pytest.mark.parametrize(
    "argv",
    [
        ["solve", "hexapod", "--terrain", "flat"],
        ["place", "hexapod", "--terrain", "flat"],
        ["stability", "hexapod", "--terrain", "flat"],
        ["export-urdf", "hexapod"],
        ["schema", "robot"],
    ],
)
def test_every_output_file_is_named_on_stdout(capsys, tmp_path, argv):
    target = tmp_path / "out.file"
    code, out, _ = run_cli(capsys, *argv, "-o", str(target))
    assert code == 0 and target.is_file()
    assert out == f"wrote {target}\n"


def test_repeated_warnings_are_one_line_per_kind_with_a_count(capsys, monkeypatch):
    """Warnings of one kind (a log record's template, or a warning's text but for its numbers)
    print once, when the command ends, with how many came (a gait's per-instant warnings)."""
    import logging
    import warnings

    from legforce.cli import catalog
    from legforce.core.errors import LegforceWarning

    def noisy(kind, args):
        log = logging.getLogger("legforce.gait.batch")
        for k, depth in enumerate((0.001, 0.004, 0.002)):
            log.warning("swing foot %s is %.3g m inside the terrain", ("LF", "RF", "LF")[k], depth)
        log.warning("base moved %.4g m", 0.01)
        for rotation in (0.12, 0.31):
            warnings.warn(f"springs turn {rotation} rad", LegforceWarning, stacklevel=1)
        return 0

    monkeypatch.setattr(catalog, "_cmd_list", noisy)
    with warnings.catch_warnings():
        warnings.simplefilter("always", LegforceWarning)  # the suite's filter raises them
        code, _, err = run_cli(capsys, "terrains")
    assert code == 0
    assert err.splitlines() == [
        "legforce terrains: warning: swing foot LF is 0.001 m inside the terrain (3 times; the "
        "first shown)",
        "legforce terrains: warning: base moved 0.01 m",
        "legforce terrains: warning: springs turn 0.12 rad (2 times; the first shown)",
    ]
