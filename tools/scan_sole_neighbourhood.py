"""Scan the soles around the one `legforce leg sole-design leg_mechanism` chooses (radius
73.4 mm, pin height 75.4 mm): every combination of -2, -0.5, 0, +0.5, +2 mm on both parameters
(25 soles), each over the step on flat ground, the 10 degree slope and the step edge. Prints the
number of step analyses, the smallest and largest slip margin [N] and the soles that slip, tip
or lift off (none is the robust answer the README quotes).

Usage::

    python tools/scan_sole_neighbourhood.py
"""

from __future__ import annotations

import copy
import itertools
from pathlib import Path

from legforce.core.description import load_yaml
from legforce.leg import analyse_step, ground_of_terrain, leg_from_dict
from legforce.terrain.load import load_terrain

CHOSEN_M = {"radius": 0.0734, "pin_height": 0.0754}
OFFSETS_M = (-0.002, -0.0005, 0.0, 0.0005, 0.002)
TERRAINS = ("flat", "slope-10deg", "stairs")


def main() -> None:
    base = load_yaml(Path(__file__).resolve().parents[1] / "robots" / "leg_mechanism.yaml")
    grounds = {t: ground_of_terrain(load_terrain(t)) for t in TERRAINS}
    margins, failing = [], []
    for d_radius, d_pin in itertools.product(OFFSETS_M, repeat=2):
        data = copy.deepcopy(base)
        data["foot"]["sole"].update(
            radius=CHOSEN_M["radius"] + d_radius, pin_height=CHOSEN_M["pin_height"] + d_pin
        )
        leg = leg_from_dict(data, source="scan")
        for name, ground in grounds.items():
            summary = analyse_step(leg, ground).summary()
            margins.append(summary["min_slip_margin_N"])
            if summary["slips"] or summary["tips"] or summary["lifts_off"]:
                failing.append((d_radius, d_pin, name))
    print(
        f"{len(margins)} step analyses: smallest slip margin {min(margins):.2f} N, largest "
        f"{max(margins):.2f} N; slipping, tipping or lifting soles: {failing or 'none'}"
    )


if __name__ == "__main__":
    main()
