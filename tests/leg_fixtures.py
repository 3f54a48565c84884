"""Shared builders of leg-mechanism test cases (a module, not a test file)."""

from __future__ import annotations

import copy

from legforce.leg.ground import ground_of_terrain
from legforce.leg.model import LegMechanism, leg_from_dict
from legforce.terrain.load import load_terrain
from tests.helpers import shipped

TERRAINS = ("flat", "slope-10deg", "stairs")

#: Soles of other families, each fitting the shipped leg's step on flat ground.
SOLES = {
    "polynomial": {
        "family": "polynomial",
        "coefficients": [-0.05, 0.0, 3.0, 2.0],
        "range": [-0.06, 0.14],
    },
    "expression": {  # an ellipse, semi-axes 0.16 (x3) and 0.09 (y3), by its angle
        "family": "expression",
        "x": "0.16*sin(lam)",
        "y": "0.04 - 0.09*cos(lam)",
        "range": [-0.4, 0.9],
    },
}


def leg_data(**changes) -> dict:
    """The shipped leg as data, with top-level keys (or ``foot.sole`` etc.) replaced."""
    data = copy.deepcopy(shipped("robots", "leg_mechanism"))
    for key, value in changes.items():
        target = data
        parts = key.split("__")
        for part in parts[:-1]:
            target = target[part]
        target[parts[-1]] = value
    return data


def make_leg(**changes) -> LegMechanism:
    return leg_from_dict(leg_data(**changes), source="<test leg>")


def ground(name: str):
    return ground_of_terrain(load_terrain(name))


#: Driven-joint sets: one drive (no hip load) and two drives (with a hip load).
DRIVES = (("A",), ("B",), ("C",), ("A", "B"), ("A", "C"), ("B", "C"))


def drive_data(joints: tuple[str, ...], hip_load_n: float = 49.05, **changes) -> dict:
    """The shipped leg with ``joints`` driven: one joint and no hip load, or two joints and
    the hip load ``hip_load_n`` [N]."""
    data = leg_data(**changes)
    data["drive"].pop("joint", None)
    data["drive"].pop("joints", None)
    if len(joints) == 1:
        data.pop("hip_load", None)
        data["drive"]["joint"] = joints[0]
    else:
        data["hip_load"] = {"vertical_N": hip_load_n}
        data["drive"]["joints"] = list(joints)
    return data


def drive_leg(joints: tuple[str, ...], hip_load_n: float = 49.05, **changes) -> LegMechanism:
    return leg_from_dict(drive_data(joints, hip_load_n, **changes), source="<test leg>")
