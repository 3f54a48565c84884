"""Malformed and extreme descriptions: each ends with exit code 2 and ONE stderr line naming the
file and key, in bounded time, never a traceback and never an exit-0 answer.

The cases are those of a tester's corpus (project issue 9). Most run the CLI in this process;
those where a hang, a recursion or a memory blow-up is at stake run in a fresh interpreter with a
timeout.
"""

from __future__ import annotations

import copy
import re
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
import yaml
from helpers import ROOT, run_cli, shipped

from legforce.core.limits import (
    HEIGHTMAP_MAX_CELLS,
    MODULAR_MAX_MODULES,
    STAIRS_MAX_STEPS,
    YAML_MAX_DEPTH,
)

#: A refused description must be refused quickly, even on a loaded machine [s].
SUBPROCESS_TIMEOUT_S = 60.0


def dump(path: Path, data: object) -> Path:
    """YAML (``.nan``, ``.inf`` written as YAML 1.2 floats) of ``data`` at ``path``."""
    path.write_text(data if isinstance(data, str) else yaml.safe_dump(data, sort_keys=False))
    return path


def mutated(kind: str, name: str, keys: tuple, value: object) -> dict:
    data = shipped(kind, name)
    target = data
    for key in keys[:-1]:
        target = target[key]
    target[keys[-1]] = value
    return data


def modular_robot(modules: int) -> dict:
    """The hexapod's module, inter-module link and legs repeated ``modules`` times."""
    base = shipped("robots", "hexapod")
    data = copy.deepcopy(base)
    data["modules"] = [dict(base["modules"][0], name=f"M{i + 1}") for i in range(modules)]
    data["inter_module"] = []
    for i in range(modules - 1):
        link = copy.deepcopy(base["inter_module"][0])
        link["parent"], link["child"] = f"M{i + 1}", f"M{i + 2}"
        for j, joint in enumerate(link["joints"]):
            joint["name"] = f"im{i}_{j}"
        data["inter_module"].append(link)
    data["legs"] = []
    for i in range(modules):
        for leg in base["legs"][:2]:
            copy_leg = copy.deepcopy(leg)
            copy_leg["module"], copy_leg["name"] = f"M{i + 1}", f"{leg['name']}{i}"
            for joint in copy_leg["joints"]:
                joint["name"] = f"{joint['name']}{i}"
            data["legs"].append(copy_leg)
    return data


def urdf_robot(tmp: Path, edit: Callable[[str], str]) -> Path:
    """The minipod sidecar beside an edited copy of its URDF."""
    text = (ROOT / "robots" / "minipod.urdf").read_text()
    (tmp / "edited.urdf").write_text(edit(text))
    return dump(tmp / "robot.yaml", mutated("robots", "minipod", ("urdf",), "edited.urdf"))


def first_mass(value: str) -> Callable[[str], str]:
    return lambda text: re.sub(r'<mass value="[^"]*"', f'<mass value="{value}"', text, count=1)


def product_of_sines(n: int) -> str:
    return "*".join(f"sin({i}*x + y)" for i in range(1, n + 1))


def robot_case(data_or_text: object) -> Callable[[Path], tuple[list[str], Path]]:
    def build(tmp: Path) -> tuple[list[str], Path]:
        path = dump(tmp / "robot.yaml", data_or_text)
        return ["solve", str(path), "--terrain", "flat", "--json"], path

    return build


def terrain_case(data_or_text: object) -> Callable[[Path], tuple[list[str], Path]]:
    def build(tmp: Path) -> tuple[list[str], Path]:
        path = dump(tmp / "terrain.yaml", data_or_text)
        return ["solve", "hexapod", "--terrain", str(path), "--json"], path

    return build


def urdf_case(edit: Callable[[str], str]) -> Callable[[Path], tuple[list[str], Path]]:
    def build(tmp: Path) -> tuple[list[str], Path]:
        path = urdf_robot(tmp, edit)
        return ["solve", str(path), "--terrain", "flat", "--json"], path

    return build


def heightmap_case(shape: tuple[int, int], suffix: str) -> Callable[[Path], tuple[list[str], Path]]:
    def build(tmp: Path) -> tuple[list[str], Path]:
        if suffix == ".npy":
            np.save(tmp / "grid.npy", np.zeros(shape))
        else:
            (tmp / "grid.csv").write_text(("0," * (shape[1] - 1) + "0\n") * shape[0])
        terrain = {"kind": "heightmap", "file": f"grid{suffix}", "x": [-2, 2], "y": [-2, 2]}
        return terrain_case(terrain)(tmp)

    return build


def mesh_case(**changes: object) -> Callable[[Path], tuple[list[str], Path]]:
    data = shipped("terrain", "rubble")
    data.update(changes, file=str(ROOT / "terrain" / "rubble.stl"))
    return terrain_case(data)


HEXAPOD_YAML = yaml.safe_dump(shipped("robots", "hexapod"), sort_keys=False)
WAVY = "terrain", "wavy"
NAN, INF = float("nan"), float("inf")

# id -> (case builder, text the one stderr line must hold (the key path), run in a subprocess)
CASES: dict[str, tuple[Callable[[Path], tuple[list[str], Path]], str, bool]] = {
    "robot kind is a mapping": (
        robot_case(mutated("robots", "hexapod", ("kind",), {"a": 1})),
        "kind:",
        False,
    ),
    "robot kind is a list": (
        robot_case(mutated("robots", "hexapod", ("kind",), [1])),
        "kind:",
        False,
    ),
    "terrain kind is a mapping": (terrain_case({"kind": {"a": 1}}), "kind:", False),
    "terrain kind is a list": (terrain_case({"kind": ["plane"]}), "kind:", False),
    "mass 1e308": (
        robot_case(mutated("robots", "hexapod", ("modules", 0, "platform", "mass"), 1e308)),
        "modules[0].platform.mass:",
        False,
    ),
    "mass NaN": (
        robot_case(mutated("robots", "hexapod", ("modules", 0, "platform", "mass"), NAN)),
        "modules[0].platform.mass:",
        False,
    ),
    "mass inf": (
        robot_case(mutated("robots", "hexapod", ("legs", 1, "segments", 2, "mass"), INF)),
        "legs[1].segments[2].mass:",
        False,
    ),
    "centre of mass 1e308": (
        robot_case(mutated("robots", "hexapod", ("modules", 0, "platform", "com"), [1e308, 0, 0])),
        "modules[0].platform.com[0]:",
        False,
    ),
    "centre of mass NaN": (
        robot_case(mutated("robots", "quadruped", ("legs", 0, "segments", 1, "com"), [0, NAN, 0])),
        "legs[0].segments[1].com[1]:",
        False,
    ),
    "Young's modulus 1e308": (
        robot_case(mutated("robots", "hexapod", ("legs", 0, "segments", 1, "E"), 1e308)),
        "legs[0].segments[1].E:",
        False,
    ),
    "gravity 1e308": (
        terrain_case({"kind": "plane", "gravity": [0, 0, -1e308]}),
        "gravity[2]:",
        False,
    ),
    "gravity NaN": (
        terrain_case({"kind": "plane", "gravity": [0, NAN, -9.81]}),
        "gravity[1]:",
        False,
    ),
    "gravity inf": (terrain_case({"kind": "plane", "gravity": [0, 0, -INF]}), "gravity[2]:", False),
    "gravity 1e-300": (
        terrain_case({"kind": "plane", "gravity": [0, 0, -1e-300]}),
        "gravity:",
        False,
    ),
    "mesh scale 1e308": (mesh_case(scale=1e308), "scale:", False),
    "mesh scale NaN": (mesh_case(scale=NAN), "scale:", False),
    "mesh scale inf": (mesh_case(scale=INF), "scale:", False),
    "robot YAML 20000 deep": (robot_case("[" * 20000 + "]" * 20000), "nested deeper", True),
    "terrain YAML 20000 deep": (
        terrain_case("a: " + "{b: " * 20000 + "1" + "}" * 20000),
        "nested deeper",
        True,
    ),
    "YAML alias bomb": (
        terrain_case(
            "a: &a [1, 1, 1, 1, 1, 1, 1, 1, 1, 1]\n"
            + "".join(
                f"{c}: &{c} [{', '.join(['*' + p] * 10)}]\n"
                for p, c in zip("abcdefg", "bcdefgh", strict=True)
            )
        ),
        "more than",
        False,
    ),
    "YAML recursive alias": (
        terrain_case("kind: plane\nloop: &a [*a]\n"),
        "refers to itself",
        False,
    ),
    "YAML list as a key": (terrain_case("kind: plane\n? [a, b]\n: 1\n"), "used as a key", False),
    "150 nested sin": (
        terrain_case(mutated(*WAVY, ("z",), "sin(" * 150 + "x" + ")" * 150)),
        "z:",
        True,
    ),
    "1500-digit integer": (terrain_case(mutated(*WAVY, ("z",), "1" * 1500 + "*x")), "z:", False),
    "sqrt(-1)": (terrain_case(mutated(*WAVY, ("z",), "sqrt(-1)")), "z:", False),
    "log(-1)": (terrain_case(mutated(*WAVY, ("z",), "log(-1)")), "z:", False),
    "0*x + log(-1)": (terrain_case(mutated(*WAVY, ("z",), "0*x + log(-1)")), "z:", False),
    "log(x - 100) where evaluated": (
        terrain_case(mutated(*WAVY, ("z",), "log(x - 100)")),
        "log(x - 100)",
        False,
    ),
    "derivative blows up": (terrain_case(mutated(*WAVY, ("z",), product_of_sines(59))), "z:", True),
    "power tower derivative": (
        terrain_case(mutated(*WAVY, ("z",), "**".join(["(x*y)"] * 8))),
        "z:",
        True,
    ),
    "string parameter": (terrain_case(mutated(*WAVY, ("params", "a"), "abc")), "params.a:", False),
    "boolean parameter": (terrain_case(mutated(*WAVY, ("params", "a"), True)), "params.a:", False),
    "100 modules": (robot_case(modular_robot(100)), "bytes", True),
    "30 modules": (robot_case(modular_robot(30)), "modules:", True),
    "URDF masses all zero": (
        urdf_case(lambda t: re.sub(r'<mass value="[^"]*"', '<mass value="0"', t)),
        "urdf:",
        False,
    ),
    "URDF infinite inertia": (
        urdf_case(lambda t: re.sub(r'ixx="[^"]*"', 'ixx="inf"', t, count=1)),
        "urdf:",
        False,
    ),
    "URDF negative mass": (urdf_case(first_mass("-1")), "urdf:", False),
    "URDF NaN mass": (urdf_case(first_mass("nan")), "urdf:", False),
    "URDF mass not a number": (urdf_case(first_mass("abc")), "urdf:", False),
    "URDF truncated": (urdf_case(lambda t: t[: len(t) // 2]), "urdf:", False),
    "URDF not XML": (urdf_case(lambda t: "hello <robot"), "urdf:", False),
    "URDF empty": (urdf_case(lambda t: ""), "urdf:", False),
    "URDF joint without parent": (
        urdf_case(lambda t: t.replace("<parent link", "<parnt link", 1)),
        "urdf:",
        False,
    ),
    "URDF root not robot": (
        urdf_case(lambda t: t.replace("<robot ", "<robut ").replace("</robot>", "</robut>")),
        "urdf:",
        False,
    ),
    "URDF name with a newline": (
        urdf_case(lambda t: t.replace('name="FL_hip"', 'name="FL&#10;hip"')),
        "urdf:",
        False,
    ),
    "robot name with a newline": (
        robot_case(mutated("robots", "hexapod", ("name",), "hexa\npod")),
        "name:",
        False,
    ),
    "joint name with a newline": (
        robot_case(mutated("robots", "hexapod", ("legs", 0, "joints", 0, "name"), "LF\nhip")),
        "legs[0].joints[0].name:",
        False,
    ),
    "leg name with a newline": (
        robot_case(mutated("robots", "quadruped", ("legs", 0, "name"), "L\nF")),
        "legs[0].name:",
        False,
    ),
    "URDF foot name with a newline": (
        robot_case(
            dict(
                mutated("robots", "minipod", ("feet", 0, "name"), "F\nL"),
                urdf=str(ROOT / "robots" / "minipod.urdf"),
            )
        ),
        "feet[0].name:",
        False,
    ),
    "foot_mu true": (
        robot_case(mutated("robots", "hexapod", ("foot_mu",), True)),
        "foot_mu:",
        False,
    ),
    "mass yes (YAML 1.1 boolean)": (
        robot_case(HEXAPOD_YAML.replace("mass: 3.0", "mass: yes", 1)),
        "modules[0].platform.mass:",
        False,
    ),
    "mass as a string": (
        robot_case(mutated("robots", "hexapod", ("modules", 0, "platform", "mass"), "3.0")),
        "modules[0].platform.mass:",
        False,
    ),
    "friction region NaN": (
        terrain_case({"kind": "plane", "friction_regions": [{"mu": 0.5, "x": [NAN, 1]}]}),
        "friction_regions[0].x[0]:",
        False,
    ),
    "friction region reversed": (
        terrain_case({"kind": "plane", "friction_regions": [{"mu": 0.5, "y": [1, -1]}]}),
        "friction_regions[0].y:",
        False,
    ),
    "stair of 1e6 steps": (
        terrain_case(mutated("terrain", "stairs", ("steps",), 1_000_000)),
        "steps:",
        True,
    ),
    "height map 2000 x 2000 npy": (heightmap_case((2000, 2000), ".npy"), "file:", False),
    "height map 2000 x 2000 CSV": (heightmap_case((2000, 2000), ".csv"), "file:", False),
}


def check_refused(code: int, out: str, err: str, path: Path, needle: str) -> None:
    assert "Traceback" not in err, err
    assert code == 2, (code, err)
    assert out == ""
    lines = err.splitlines()
    assert len(lines) == 1 and lines[0].strip() and err.endswith("\n"), err
    assert str(path) in lines[0] or path.name in lines[0], lines[0]
    assert needle in lines[0], lines[0]


@pytest.mark.parametrize("case", list(CASES))
def test_bad_description_is_refused_on_one_line(case, tmp_path, capsys):
    build, needle, isolate = CASES[case]
    argv, path = build(tmp_path)
    start = time.monotonic()
    if isolate:
        result = subprocess.run(
            [sys.executable, "-m", "legforce", *argv],
            capture_output=True,
            text=True,
            timeout=SUBPROCESS_TIMEOUT_S,
        )
        code, out, err = result.returncode, result.stdout, result.stderr
    else:
        code, out, err = run_cli(capsys, *argv)
    assert time.monotonic() - start < SUBPROCESS_TIMEOUT_S
    check_refused(code, out, err, path, needle)


def test_the_limits_sit_between_the_shipped_data_and_the_corpus():
    """The corpus above exceeds each size limit, the shipped descriptions stay within them."""
    assert 3 <= MODULAR_MAX_MODULES < 30
    assert 5 <= STAIRS_MAX_STEPS < 1_000_000
    assert 41 * 41 <= HEIGHTMAP_MAX_CELLS < 2000 * 2000
    assert 6 < YAML_MAX_DEPTH < 20000


def test_largest_modular_robot_solves(tmp_path, capsys):
    """A robot of MODULAR_MAX_MODULES modules is accepted and solved (in bounded time)."""
    path = dump(tmp_path / "robot.yaml", modular_robot(MODULAR_MAX_MODULES))
    start = time.monotonic()
    code, out, err = run_cli(capsys, "solve", str(path), "--terrain", "flat", "--json")
    assert code == 0, err
    assert time.monotonic() - start < 30.0
    assert '"feet"' in out and "NaN" not in out and "Infinity" not in out


def test_one_module_too_many_is_refused(tmp_path, capsys):
    path = dump(tmp_path / "robot.yaml", modular_robot(MODULAR_MAX_MODULES + 1))
    code, out, err = run_cli(capsys, "solve", str(path), "--terrain", "flat", "--json")
    check_refused(code, out, err, path, f"at most {MODULAR_MAX_MODULES}")


def test_largest_stair_is_accepted(tmp_path, capsys):
    data = mutated("terrain", "stairs", ("steps",), STAIRS_MAX_STEPS)
    path = dump(tmp_path / "terrain.yaml", data)
    code, _, err = run_cli(capsys, "place", "hexapod", "--terrain", str(path), "--json")
    assert code == 0, err
    data["steps"] = STAIRS_MAX_STEPS + 1
    dump(path, data)
    code, out, err = run_cli(capsys, "place", "hexapod", "--terrain", str(path), "--json")
    check_refused(code, out, err, path, "steps:")


@pytest.mark.parametrize(
    ("module", "constant", "value", "argv", "needle"),
    [
        (
            "legforce.terrain.mesh",
            "MESH_MAX_FACES",
            100,
            ("place", "hexapod", "--terrain", "rubble"),
            "triangles; at most 100",
        ),
        (
            "legforce.terrain.heightmap",
            "HEIGHTMAP_MAX_CELLS",
            100,
            ("place", "hexapod", "--terrain", "heightmap"),
            "at most 100 are supported",
        ),
        (
            "legforce.robot.urdf_check",
            "ROBOT_MAX_JOINTS",
            5,
            ("place", "minipod", "--terrain", "flat"),
            "12 moving joints; at most 5",
        ),
        (
            "legforce.core.description",
            "DESCRIPTION_MAX_BYTES",
            100,
            ("place", "hexapod", "--terrain", "flat"),
            "at most 100 bytes",
        ),
    ],
)
def test_size_limits_refuse_shipped_data_when_lowered(
    monkeypatch, capsys, module, constant, value, argv, needle
):
    """Each size check refuses a shipped description once its limit is set below it (the limits
    themselves were chosen by the measurements in legforce/core/limits.py)."""
    monkeypatch.setattr(f"{module}.{constant}", value)
    code, out, err = run_cli(capsys, *argv)
    assert code == 2 and out == "" and "Traceback" not in err, err
    assert len(err.splitlines()) == 1 and needle in err, err


def test_json_output_refuses_non_finite_numbers_naming_the_key():
    from legforce.core.errors import NonFiniteResultError
    from legforce.core.io import first_non_finite, to_json

    document = {"robot": "x", "feet": [{"force": [1.0, 2.0]}, {"force": np.array([0.0, np.inf])}]}
    assert first_non_finite(document) == ("feet[1].force[1]", float("inf"))
    with pytest.raises(NonFiniteResultError, match=r"at feet\[1\]\.force\[1\]"):
        to_json(document)
    with pytest.raises(NonFiniteResultError, match=r"at \[0\]\.ssm"):
        to_json([{"ssm": float("nan")}])
    assert to_json({"friction_use": None, "n": np.float64(2.5)}) == (
        '{\n  "friction_use": null,\n  "n": 2.5\n}\n'
    )


def test_error_text_is_one_line_whatever_it_quotes():
    from legforce.core.errors import DescriptionError, InputError

    error = DescriptionError("a\nb.yaml", "legs[0].name", "bad\r\nname\t")
    assert str(error) == "a\\nb.yaml: legs[0].name: bad\\r\\nname\\t"
    assert "\n" not in str(InputError("two\nlines"))
