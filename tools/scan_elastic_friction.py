"""Scan ``elastic-friction`` (convex, associated flow) against the incremental stick-slip
computation, with the same flow rule and with Coulomb's, on seeded random stances.

For the shipped hexapod and quadruped on flat, slope-10deg, wavy and stairs terrain: 6 random
stances each per seed (position, heading; with probability 0.6 one foot given a random foothold
error of up to 1 mm per component). For each: the convex program, the incremental computation
with associated flow (10 load steps; it must reproduce the convex program) and with Coulomb's
non-associated law (10 steps). Prints how many stances slide or lift a foot, the largest
difference associated-incremental vs convex, the Coulomb-vs-convex force differences where a
foot slides (fractions of the weight) and how often Coulomb's law finds no consistent contact
state, and the median times per solve.

Usage::

    python tools/scan_elastic_friction.py [SEEDS]   # default 3 seeds: 0, 1, 2
"""

from __future__ import annotations

import sys
import time

import numpy as np

from legforce import load_robot, load_terrain, place
from legforce.beams.structure import build_structure
from legforce.core.errors import LegforceError
from legforce.forces import contact_set, stance_load
from legforce.forces.distribute import imposed_displacements
from legforce.forces.elastic_friction import solve_elastic_friction
from legforce.forces.stick_slip import solve_stick_slip

ROBOTS = ("hexapod", "quadruped")
TERRAINS = ("flat", "slope-10deg", "wavy", "stairs")


def _stances(rng):
    for robot_name in ROBOTS:
        robot = load_robot(robot_name)
        for terrain_name in TERRAINS:
            surface = load_terrain(terrain_name)
            for _ in range(6):
                x = rng.uniform(-0.2, 0.8) if terrain_name == "stairs" else rng.uniform(-0.3, 0.3)
                at, yaw = (x, rng.uniform(-0.2, 0.2)), rng.uniform(-0.5, 0.5)
                error = rng.random() < 0.6
                foot, value = rng.integers(6), tuple(rng.uniform(-1e-3, 1e-3, 3))
                try:
                    placement = place(robot, surface, at_xy=at, yaw_rad=yaw)
                except LegforceError:
                    continue
                yield placement, (foot, value) if error else None


def main(seeds: int) -> None:
    count = {"stances": 0, "slide": 0, "lift": 0, "coulomb_none": 0, "associated_none": 0}
    worst_associated, differences = 0.0, []
    times = {"convex": [], "associated": [], "coulomb": []}
    for seed in range(seeds):
        rng = np.random.default_rng(seed)
        for placement, error in _stances(rng):
            contacts, load = contact_set(placement), stance_load(placement, None)
            structure = build_structure(placement)
            imposed = None
            if error is not None:
                foot, value = error
                name = contacts.names[foot % len(contacts)]
                imposed = imposed_displacements(contacts, {name: value})
            start = time.perf_counter()
            convex, diagnostics = solve_elastic_friction(contacts, load, structure, imposed)
            times["convex"].append(time.perf_counter() - start)
            states = set(diagnostics["contact_states"].values())
            count["stances"] += 1
            count["slide"] += "slide" in states
            count["lift"] += "lift" in states
            weight = load.weight_N
            try:
                start = time.perf_counter()
                stepped, _ = solve_stick_slip(contacts, load, structure, imposed, 10, True)
                times["associated"].append(time.perf_counter() - start)
                worst_associated = max(worst_associated, np.abs(stepped - convex).max() / weight)
            except LegforceError:
                count["associated_none"] += 1
            try:
                start = time.perf_counter()
                coulomb, coulomb_diag = solve_stick_slip(contacts, load, structure, imposed, 10)
                times["coulomb"].append(time.perf_counter() - start)
            except LegforceError:
                count["coulomb_none"] += 1
                continue
            if "slide" in states or "slide" in coulomb_diag["contact_states"].values():
                differences.append(np.abs(coulomb - convex).max() / weight)
    print(f"seeds 0..{seeds - 1}: {count}")
    print(f"associated incremental vs convex: largest |df| = {worst_associated:.2e} W")
    if differences:
        print(
            f"Coulomb vs convex where a foot slides ({len(differences)} stances): median "
            f"{np.median(differences):.3f} W, largest {max(differences):.3f} W"
        )
    for key, values in times.items():
        if values:
            print(f"median time {key}: {1e3 * np.median(values):.2f} ms ({len(values)} solves)")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 3)
