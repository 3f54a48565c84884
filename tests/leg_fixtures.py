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
