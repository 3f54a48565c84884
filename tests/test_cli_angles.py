"""Angles on the command line: degrees, or with an explicit unit suffix (``deg``, ``rad``)."""

from __future__ import annotations

import json
import math

import pytest
from helpers import run_cli

from legforce.cli.common import to_degrees


@pytest.mark.parametrize(
    ("text", "degrees"),
    [("35", 35.0), ("35deg", 35.0), (" -12.5 deg ", -12.5), ("0.5rad", math.degrees(0.5))],
)
def test_to_degrees(text, degrees):
    assert to_degrees(text) == pytest.approx(degrees, rel=1e-15)


@pytest.mark.parametrize("text", ["", "rad", "1e400", "nan", "10grad", "35 degrees"])
def test_to_degrees_refuses(text):
    with pytest.raises(ValueError):
        to_degrees(text)


def _place(capsys, *extra):
    code, out, err = run_cli(
        capsys, "place", "hexapod", "--terrain", "slope-10deg", "--json", *extra
    )
    assert code == 0, err
    return json.loads(out)


def test_a_radian_yaw_and_joint_angle_place_as_their_degrees(capsys):
    radians = _place(capsys, "--yaw", "0.3rad", "--joints", "LF_hip=0.2rad")
    degrees = _place(
        capsys, "--yaw", repr(math.degrees(0.3)), "--joints", f"LF_hip={math.degrees(0.2)!r}"
    )
    assert radians == degrees
