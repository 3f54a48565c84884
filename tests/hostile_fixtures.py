"""Descriptions whose every name field carries a hostile string (markup, script, a CSV formula,
a table pipe, a line separator, non-ASCII): one writer of each format that a user can hand to
legforce. Each name is the hostile text followed by the field's ordinary name (``... LF``),
so names stay unique where the format wants them unique, and a test can tell them apart."""

from __future__ import annotations

import shutil
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from xml.etree import ElementTree

from helpers import shipped, write_yaml

from legforce.core.library import data_dir
from legforce.core.limits import NAME_MAX_CHARS

#: Hostile strings every name field is tried with (the issue's, and a few more kinds).
HOSTILE = {
    "img-onerror": "<img src=x onerror=window.__pwned=1>",
    "comment-script": "<!--<script>window.__pwned=1</script>",
    "end-script": "</script><script>window.__pwned=1</script>",
    "attribute-svg": '"><svg onload=window.__pwned=1>',
    "pipe": "a|b",
    "line-separator": "x\u2028y",
    "formula": '=HYPERLINK("http://e")',
    "markdown": "*[x](javascript:alert(1))* `c` _u_ ~s~ # h &amp;",
    "mathtext": "$\\frac{a$ $x",
    "csv-quote": 'a,b"c',
    "non-ascii": "Fuß 足",
    "long": "<img src=x onerror=window.__pwned=1>" * 6,  # cut to NAME_MAX_CHARS by name()
}
#: Every kind at once (the test of every field through every writer uses it).
STRONGEST = (
    '=HYPERLINK("http://e")|a,b"c\u2028</script><!--<script>window.__pwned=1</script>'
    '<img src=x onerror=window.__pwned=1>"><svg onload=window.__pwned=1>$x$ *[l](j:x)* Fuß足'
)


def name(hostile: str, tag: str) -> str:
    """``hostile`` and the field's ordinary name ``tag``: at most NAME_MAX_CHARS characters."""
    return hostile[: NAME_MAX_CHARS - len(tag) - 1] + " " + tag


@dataclass
class Hostile:
    """A description written with hostile names.

    Attributes
    ----------
    path
        The file to hand to legforce.
    names
        Field (key path) -> the hostile name written there.
    """

    path: Path
    names: dict[str, str] = field(default_factory=dict)

    def set(self, where: str, hostile: str, tag: str) -> str:
        text = name(hostile, tag)
        self.names[where] = text
        return text


def _texts(doc: dict, out: Hostile, hostile: str) -> None:
    """The description's ``name`` and its free texts ``description`` and ``provenance``."""
    for key in ("name", "description", "provenance"):
        doc[key] = out.set(key, hostile, key)


def modular_robot(folder: Path, hostile: str) -> Hostile:
    """The shipped quadruped (modular YAML) with every name hostile: robot, modules, legs (the
    feet), leg and inter-module joints, and their references (module, parent, child)."""
    doc = shipped("robots", "quadruped")
    out = Hostile(folder / "quadruped.yaml")
    _texts(doc, out, hostile)
    modules = {}
    for k, module in enumerate(doc["modules"]):
        modules[module["name"]] = module["name"] = out.set(
            f"modules[{k}].name", hostile, module["name"]
        )
    for k, link in enumerate(doc["inter_module"]):
        link["parent"], link["child"] = modules[link["parent"]], modules[link["child"]]
        for j, joint in enumerate(link["joints"]):
            joint["name"] = out.set(f"inter_module[{k}].joints[{j}].name", hostile, joint["name"])
    feet = {}
    for k, leg in enumerate(doc["legs"]):
        feet[leg["name"]] = leg["name"] = out.set(f"legs[{k}].name", hostile, leg["name"])
        leg["module"] = modules[leg["module"]]
        for j, joint in enumerate(leg["joints"]):
            joint["name"] = out.set(f"legs[{k}].joints[{j}].name", hostile, joint["name"])
    if doc.get("gait_order"):
        doc["gait_order"] = [feet[f] for f in doc["gait_order"]]
    write_yaml(out.path, doc)
    return out


def _urdf(folder: Path, hostile: str, out: Hostile) -> dict[str, str]:
    """The minipod's URDF with every link and joint renamed (and the references to them:
    ``parent``, ``child``); returns old -> new names."""
    tree = ElementTree.parse(data_dir("robots") / "minipod.urdf")
    root = tree.getroot()
    renamed = {}
    for element in root:
        if element.tag in ("link", "joint"):
            old = element.get("name")
            new = out.set(f"urdf {element.tag} {old}", hostile, old)
            renamed[old] = new
            element.set("name", new)
    for element in root.iter():
        if element.tag in ("parent", "child"):
            element.set("link", renamed[element.get("link")])
    tree.write(folder / "minipod.urdf", encoding="unicode")
    return renamed


def urdf_robot(folder: Path, hostile: str) -> Hostile:
    """The shipped minipod (URDF and sidecar) with every name hostile: the URDF's links and
    joints, the sidecar's robot name, feet, their frames, the stance's joints, the legs'
    feet."""
    doc = shipped("robots", "minipod")
    out = Hostile(folder / "minipod.yaml")
    renamed = _urdf(folder, hostile, out)
    _texts(doc, out, hostile)
    feet = {}
    for k, foot in enumerate(doc["feet"]):
        feet[foot["name"]] = foot["name"] = out.set(f"feet[{k}].name", hostile, foot["name"])
        foot["frame"] = renamed[foot["frame"]]
    doc["stance"] = {renamed[j]: v for j, v in doc["stance"].items()}
    for leg in doc.get("legs", []):
        leg["foot"] = feet[leg["foot"]]
    write_yaml(out.path, doc)
    return out


def terrain(folder: Path, hostile: str, shipped_name: str = "flat") -> Hostile:
    """A shipped terrain (``flat`` or ``stairs``) with a hostile name and texts."""
    doc = shipped("terrain", shipped_name)
    out = Hostile(folder / f"{shipped_name}.yaml")
    _texts(doc, out, hostile)
    write_yaml(out.path, doc)
    return out


def wmr_design(folder: Path, hostile: str) -> Hostile:
    """The shipped stair-WMR design with a hostile name and texts."""
    doc = shipped("robots", "stair_wmr")
    out = Hostile(folder / "stair_wmr.yaml")
    _texts(doc, out, hostile)
    write_yaml(out.path, doc)
    return out


def leg_mechanism(folder: Path, hostile: str) -> Hostile:
    """The shipped leg mechanism with a hostile name and texts, its sole design over one
    terrain whose path (``sole_design.terrains``, a CSV column) holds a comma, a quote and a
    formula prefix."""
    doc = shipped("robots", "leg_mechanism")
    out = Hostile(folder / "leg_mechanism.yaml")
    _texts(doc, out, hostile)
    place = folder / '=a,b"c|d'
    place.mkdir(exist_ok=True)
    shutil.copy(data_dir("terrain") / "flat.yaml", place / "flat.yaml")
    doc["sole_design"]["terrains"] = [str(place / "flat.yaml")]
    doc["sole_design"]["candidates"] = 2
    out.names["sole_design.terrains[0]"] = str(place / "flat.yaml")
    write_yaml(out.path, doc)
    return out


def stances_file(folder: Path, hostile: str) -> Hostile:
    """A ``size --stances`` file of two stances with hostile names."""
    import json

    out = Hostile(folder / "stances.json")
    stances = [
        {"name": out.set("stances[0].name", hostile, "high"), "base_height": 0.14},
        {"name": out.set("stances[1].name", hostile, "low"), "base_height": 0.12},
    ]
    out.path.write_text(json.dumps({"stances": stances}), encoding="utf-8")
    return out


#: format -> the builder of its hostile file
FORMATS: dict[str, Callable[[Path, str], Hostile]] = {
    "modular": modular_robot,
    "urdf": urdf_robot,
    "terrain": terrain,
    "wmr": wmr_design,
    "leg": leg_mechanism,
    "stances": stances_file,
}
