"""Names from a user's file are text, never markup, in every output (issue 21, part 2).

Every name field of every description format (modular robot YAML, URDF and its sidecar,
terrain YAML, stair-WMR design, leg mechanism, ``size --stances`` file) carries hostile text
(tests/hostile_fixtures.py: HTML that would run script, an HTML comment opener, a CSV formula,
a table pipe, a comma and a quote, a line separator, Markdown and TeX markup, non-ASCII),
through every command that writes HTML, JSON, CSV or Markdown. Each command must do what it
does with ordinary names (same exit code), and what it writes must hold the names as text
(tests/hostile_outputs.py): pages whose data has no ``<`` and whose markup is the page's own,
Markdown without markup and with whole table rows, CSV that parses with every row as wide as
its header and formula cells guarded, JSON that parses strictly; and the names round-trip.

The CLI runs in this process; the gaits are 4 instants, the stances the default ones.
"""

from __future__ import annotations

import json
import re
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import hostile_fixtures as hf
import pytest
from helpers import run_cli, shipped, write_yaml
from hostile_outputs import read_outputs, scene_of_page, strict_json

from legforce.core.limits import NAME_MAX_CHARS
from legforce.core.text import csv_cell, csv_text, file_stem, markdown_text
from legforce.view.html import page_html, script_json

#: an exhaustive sweep: left out of the default run, run by .ci/run (pyproject.toml)
pytestmark = pytest.mark.slow

Argv = Callable[[dict[str, hf.Hostile], Path], list[str]]


def _feet(key: str) -> bool:
    return bool(re.fullmatch(r"(legs|feet)\[\d+\]\.name", key))


def _joints(key: str) -> bool:
    moving = key.startswith("urdf joint") and not key.endswith("_fixed")
    return moving or bool(re.search(r"\.joints\[\d+\]\.name$", key))


#: Groups of fields, by the key path of a hostile name in its file.
SHOWN: dict[str, Callable[[str], bool]] = {
    "name": lambda key: key == "name",
    "feet": _feet,
    "joints": _joints,
    "stances": lambda key: key.startswith("stances["),
    "sole terrains": lambda key: key.startswith("sole_design.terrains"),
}


@dataclass(frozen=True)
class Case:
    """A command run on hostile files: its argv, its exit code with ordinary names, and which
    fields of which file it writes (``file role -> groups of SHOWN``)."""

    argv: Argv
    code: int
    shown: dict[str, tuple[str, ...]]


def _robot_cases(robot: str) -> dict[str, Case]:
    def stance(command: str) -> Argv:
        return lambda f, out: [command, str(f[robot].path), "--terrain", str(f["terrain"].path)]

    every = {robot: ("name", "feet", "joints"), "terrain": ("name",)}
    gait = ["--gait", "wave", "--instants", "4"]
    cases = {
        "view": Case(
            lambda f, out: [*stance("view")(f, out), "-o", str(out / "scene.html")],
            0,
            {robot: ("name", "feet"), "terrain": ("name",)},
        ),
        "view --gait": Case(
            lambda f, out: [*stance("view")(f, out), *gait, "-o", str(out / "gait.html")],
            0,
            {robot: ("name", "feet"), "terrain": ("name",)},
        ),
        "report": Case(lambda f, out: [*stance("report")(f, out), "-o", str(out)], 0, every),
        "solve --json": Case(lambda f, out: [*stance("solve")(f, out), "--json"], 0, every),
        "compare --json": Case(
            lambda f, out: [*stance("compare")(f, out), "--json"], 0, {robot: ("feet", "joints")}
        ),
        "place --json": Case(lambda f, out: [*stance("place")(f, out), "--json"], 0, every),
        "stability --json": Case(
            lambda f, out: [*stance("stability")(f, out), "--json"], 0, {robot: ("feet",)}
        ),
        "gait -o": Case(lambda f, out: [*stance("gait")(f, out), *gait, "-o", str(out)], 0, every),
        "gait --modes -o": Case(
            lambda f, out: [*stance("gait")(f, out), *gait, "--modes", "-o", str(out)], 0, every
        ),
        "envelope --json": Case(lambda f, out: [*stance("envelope")(f, out), "--json"], 0, every),
    }
    return {f"{robot} {k}": v for k, v in cases.items()}


def _size(f: dict[str, hf.Hostile], out: Path) -> list[str]:
    return ["size", str(f["modular"].path), "--terrain", str(f["terrain"].path),
            "--material", "aluminium-6061-t6", "--safety", "2",
            "--stances", str(f["stances"].path), "-o", str(out)]  # fmt: skip


def _wmr(command: str, *options: str) -> Argv:
    return lambda f, out: ["wmr", command, str(f["wmr"].path), "--stair", str(f["stairs"].path),
                           *options, "-o", str(out / f"{command}.json")]  # fmt: skip


def _leg(command: str, *options: str) -> Argv:
    return lambda f, out: ["leg", command, str(f["leg"].path), *options, "-o", str(out)]


CASES: dict[str, Case] = {
    **_robot_cases("modular"),
    **_robot_cases("urdf"),
    "modular size": Case(
        _size, 0, {"modular": ("name", "feet"), "terrain": ("name",), "stances": ("stances",)}
    ),
    "wmr forces -o": Case(_wmr("forces", "--state", "1", "--theta1", "0:10:5"), 0, {}),
    # the shipped design does not climb the shipped stairs (exit 1) with ordinary names too
    "wmr climb -o": Case(_wmr("climb"), 1, {"wmr": ("name",), "stairs": ("name",)}),
    "leg step -o": Case(
        lambda f, out: [
            *_leg("step", "--instants", "5")(f, out),
            "--terrain",
            str(f["terrain"].path),
        ],
        0,
        {"leg": ("name",), "terrain": ("name",)},
    ),
    "leg sole-design -o": Case(_leg("sole-design"), 0, {"leg": ("sole terrains",)}),
    "leg cam -o": Case(_leg("cam"), 0, {}),
}


def hostile_files(folder: Path, hostile: str) -> dict[str, hf.Hostile]:
    """Every format's file with ``hostile`` names, by role (``stairs``: the stairs terrain)."""
    files = {}
    for role, build in hf.FORMATS.items():
        (folder / role).mkdir(parents=True, exist_ok=True)
        files[role] = build(folder / role, hostile)
    (folder / "stairs").mkdir(exist_ok=True)
    files["stairs"] = hf.terrain(folder / "stairs", hostile, "stairs")
    return files


@pytest.fixture(scope="module")
def strongest(tmp_path_factory) -> dict[str, hf.Hostile]:
    return hostile_files(tmp_path_factory.mktemp("hostile"), hf.STRONGEST)


def check_run(case: Case, files: dict[str, hf.Hostile], out: Path, capsys) -> None:
    """Run ``case`` on ``files``; its exit code is the ordinary one, every output is checked
    and holds the names of the fields it shows."""
    out.mkdir(parents=True, exist_ok=True)
    argv = case.argv(files, out)
    code, stdout, stderr = run_cli(capsys, *argv)
    assert code == case.code, f"legforce {' '.join(argv[:2])}: exit {code}: {stderr[-600:]}"
    written = read_outputs([out], stdout if "--json" in argv else "")
    assert written.kinds, "nothing written"
    # a name is no path: every file in the output folder itself (size names one by the robot)
    assert all(p.parent == out and p.is_file() for p in out.rglob("*")), sorted(out.rglob("*"))
    for role, groups in case.shown.items():
        for key, text in files[role].names.items():
            if any(SHOWN[g](key) for g in groups):
                assert written.holds(text), f"{role} {key} not written as itself"


@pytest.mark.parametrize("case", CASES, ids=list(CASES))
def test_every_name_field_through_every_writer(case, strongest, tmp_path, capsys):
    """Every name field of every format at once (each name the strongest hostile text and the
    field's ordinary name) through each command that writes HTML, JSON, CSV or Markdown."""
    check_run(CASES[case], strongest, tmp_path / "out", capsys)


@pytest.mark.parametrize("hostile", hf.HOSTILE, ids=list(hf.HOSTILE))
def test_every_hostile_string_through_the_view_and_the_report(hostile, tmp_path, capsys):
    """Each hostile string in every name of the modular robot and the terrain, through the
    3-D page and the report (report.md, report.json, forces.csv, scene.html)."""
    files = hostile_files(tmp_path / "in", hf.HOSTILE[hostile])
    for command in ("modular view", "modular report"):
        check_run(CASES[command], files, tmp_path / command.replace(" ", "-"), capsys)


#: format -> (a field set too long, the command that reads it, the key path it is named by)
TOO_LONG = {
    "modular": ("legs[0].name", lambda f: ["solve", str(f["modular"].path), "--terrain", "flat"]),
    "urdf": ("feet[0].name", lambda f: ["solve", str(f["urdf"].path), "--terrain", "flat"]),
    "terrain": ("name", lambda f: ["solve", "quadruped", "--terrain", str(f["terrain"].path)]),
    "wmr": (
        "name",
        lambda f: [
            "wmr",
            "forces",
            str(f["wmr"].path),
            "--stair",
            "stairs",
            "--state",
            "1",
            "--theta1",
            "0:10:5",
        ],
    ),
    "leg": ("name", lambda f: ["leg", "step", str(f["leg"].path), "--terrain", "flat"]),
    "stances": ("stances[0].name", lambda f: _size(f, Path(f["stances"].path).parent / "o")),
}


@pytest.mark.parametrize("role", TOO_LONG, ids=list(TOO_LONG))
def test_a_name_longer_than_the_limit_is_refused_on_one_line(role, tmp_path, capsys):
    """A name of NAME_MAX_CHARS + 1 characters: exit 2, one line naming the field (a name of
    NAME_MAX_CHARS, the "long" hostile string, is written safely above)."""
    key, argv = TOO_LONG[role]
    files = hostile_files(tmp_path, "ordinary")
    path = files[role].path
    doc = json.loads(path.read_text(encoding="utf-8"))
    where, _, leaf = key.rpartition(".")
    holder = doc
    for part in re.findall(r"(\w+)(?:\[(\d+)\])?", where):
        holder = holder[part[0]] if not part[1] else holder[part[0]][int(part[1])]
    holder[leaf or key] = "<img src=x onerror=window.__pwned=1>" * 6 + "x" * NAME_MAX_CHARS
    path.write_text(json.dumps(doc), encoding="utf-8")  # JSON is YAML
    code, _, stderr = run_cli(capsys, *argv(files))
    assert code == 2
    assert len(stderr.strip().splitlines()) == 1 and key in stderr, stderr


def test_a_sole_design_terrain_is_its_column_and_listed_once(tmp_path, capsys):
    """``sole_design.terrains`` entries key the margins (a path, or two files of one terrain
    name, once crashed the CSV with a KeyError); an entry listed twice is refused."""
    doc = shipped("robots", "leg_mechanism")
    doc["sole_design"]["terrains"] = ["flat", "flat"]
    path = write_yaml(tmp_path / "leg.yaml", doc)
    code, _, stderr = run_cli(capsys, "leg", "sole-design", str(path), "-o", str(tmp_path / "o"))
    assert code == 2 and "listed twice" in stderr and len(stderr.strip().splitlines()) == 1


# -- the escaping functions themselves ----------------------------------------------------------


@pytest.mark.parametrize("ordinary", ["LF", "hip_1", "M1.leg", "theta7", "LF.upper", "Fuß 足"])
def test_ordinary_names_are_unchanged(ordinary):
    assert markdown_text(ordinary) == ordinary
    assert csv_cell(ordinary) == ordinary


@pytest.mark.parametrize(
    ("text", "markdown"),
    [
        ("a|b", "a\\|b"),
        ("<img src=x>", "&lt;img src=x&gt;"),
        ("&amp;", "&amp;amp;"),
        ("_a_ b_c", "\\_a\\_ b_c"),
        ("*[x](j:y)* `c` ~s~ $m$", "\\*\\[x\\](j:y)\\* \\`c\\` \\~s\\~ \\$m\\$"),
        ("# h", "\\# h"),
        ("- item", "\\- item"),
        ("1. item", "1\\. item"),
        ("x\u2028y\nz", "x y z"),
        ("a\\b", "a\\\\b"),
    ],
)
def test_markdown_text_escapes_markup(text, markdown):
    assert markdown_text(text) == markdown


@pytest.mark.parametrize(
    ("cell", "written"),
    [("=1+2", "'=1+2"), ("+x", "'+x"), ("-x", "'-x"), ("@x", "'@x"), ("\tx", "'\tx"),
     ("-0.25", "-0.25"), ("-inf", "-inf"), ("+1e-3", "+1e-3"), (-1.5, -1.5), ("", "")],
)  # fmt: skip
def test_a_formula_cell_gets_an_apostrophe_and_a_number_does_not(cell, written):
    assert csv_cell(cell) == written


@pytest.mark.parametrize(
    ("name", "stem"),
    [("hexapod", "hexapod"), ("stair_wmr-2.1", "stair_wmr-2.1"), ("../x", "_._x"),
     (".hidden", "_hidden"), ("a/b\\c", "a_b_c"), ("Fuß", "Fu_")],
)  # fmt: skip
def test_a_file_stem_of_a_name_stays_in_its_folder(name, stem):
    assert file_stem(name) == stem


def test_csv_text_quotes_what_would_shift_a_column():
    text = csv_text([["name", "N"], ['a,b"c\nd', "1.5"], ["=HYPERLINK(1)", "-2"]])
    assert text == 'name,N\n"a,b""c\nd",1.5\n\'=HYPERLINK(1),-2\n'


def test_script_json_escapes_what_could_end_or_comment_out_the_script():
    value = {"foot": "</script><!--<script>x</script>&\u2028\u2029>"}
    text = script_json(json.dumps(value, ensure_ascii=False))
    assert not set("<>&\u2028\u2029") & set(text)
    assert strict_json(text) == value


def test_the_page_holds_hostile_text_as_data_only():
    """page_html of a scene whose every text is hostile: the data has no markup characters, the
    page's markup is its own, the title is escaped."""
    texts = list(hf.HOSTILE.values())
    scene = {"title": texts[0], "robot": texts[1], "frames": [{"label": t} for t in texts]}
    parsed = scene_of_page(page_html(scene))
    assert parsed["frames"] == [{"label": t} for t in texts] and parsed["title"] == texts[0]


# -- names that collide with the model's own ------------------------------------------------


def _urdf_named(folder: Path, tag: str, old: str, new: str) -> Path:
    """The minipod with its URDF ``tag`` ``old`` renamed ``new`` (the sidecar following)."""
    from xml.etree import ElementTree

    from legforce.core.library import data_dir

    tree = ElementTree.parse(data_dir("robots") / "minipod.urdf")
    for element in tree.getroot().iter():
        if element.tag == tag and element.get("name") == old:
            element.set("name", new)
        if element.tag in ("parent", "child") and element.get("link") == old:
            element.set("link", new)
    tree.write(folder / "minipod.urdf", encoding="unicode")
    doc = shipped("robots", "minipod")
    doc["stance"] = {new if k == old else k: v for k, v in doc["stance"].items()}
    for foot in doc["feet"]:
        foot["frame"] = new if foot["frame"] == old else foot["frame"]
    return write_yaml(folder / "minipod.yaml", doc)


@pytest.mark.parametrize(
    ("kind", "name", "said"),
    [
        ("modular", "universe", "legs[0].joints[0].name"),
        ("modular", "root", "legs[0].joints[0].name"),
        ("urdf joint", "universe", "<joint name='universe'>"),
        ("urdf link", "root_joint", "<link name='root_joint'>"),
    ],
)
def test_a_name_of_the_models_own_is_refused(kind, name, said, tmp_path, capsys):
    """A joint (or URDF link) named like the model's world or free-flyer would resolve to them
    by name: a joint named ``universe`` once read and wrote the last joint's angle (its torque
    and angle in the JSON were another joint's, the stance silently wrong). Refused, one line."""
    if kind == "modular":
        doc = shipped("robots", "quadruped")
        doc["legs"][0]["joints"][0]["name"] = name
        path = write_yaml(tmp_path / "robot.yaml", doc)
    else:
        tag = kind.split()[1]
        path = _urdf_named(tmp_path, tag, "FL_hip" if tag == "joint" else "FL_foot", name)
    code, _, stderr = run_cli(capsys, "solve", str(path), "--terrain", "flat")
    assert code == 2 and said in stderr and len(stderr.strip().splitlines()) == 1, stderr
