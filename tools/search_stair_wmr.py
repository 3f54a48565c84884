"""The last stage of the search that produced ``robots/stair_wmr_optimized.yaml`` (2026-12-20).

A hill-climb on the number of the robust set's 45 three-step flights the quasi-static march
climbs, over designs that also climb all 45 single steps in the march and, in MuJoCo (the
model of ``legforce wmr simulate``), the 3-step flights 165 / 280 mm and 150 / 260 mm at mu 0.6
and 150 / 220 mm at mu 0.7. Each proposal multiplies every length of the current design by
``1 + U(-s, s)`` (``s`` drawn from 0.01, 0.02, 0.04, 0.08) and moves ``theta_max`` by
``N(0, 50 s)`` deg within [40, 85] deg; it is kept when the march climbs at least as many
flights and MuJoCo climbs the three. It starts from the design below (``START``), found by the
two earlier stages recorded in the YAML's header (a random search around the design shipped
before, and perturbations of its best checked in MuJoCo); those are not rerun here.

Deterministic (``numpy.random.default_rng(seed)``; the march and MuJoCo are deterministic on
one machine): with ``--seed 3`` it reached 45 flights at its 50th proposal, the shipped design,
in about 13 minutes on one core. Floating-point differences between machines may change
the path.

Usage::

    python tools/search_stair_wmr.py [--seed 3] [--minutes 75] [-o candidate.yaml]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from legforce.core.errors import InputError
from legforce.terrain.stair_profile import StairProfile
from legforce.wmr.climb import robust_cases
from legforce.wmr.design import WmrDesign, load_wmr
from legforce.wmr.march import march
from legforce.wmr.simulate import simulate

#: the hill-climb's start [m, deg]: design 31 of the second stage (numpy default_rng(1))
START = (
    {
        "L1": 0.05466024938027349,
        "L2": 0.14904249433426892,
        "L3": 0.09427183265936599,
        "L4": 0.27588552879305556,
        "L5": 0.03807648095207288,
        "L6": 0.10776241749164236,
        "L7": 0.11899187613255235,
        "L8": 0.18587674516209077,
        "L9": 0.0016919072526111127,
        "L10": 0.14257325733386292,
        "L11": 0.3679954435785588,
        "L12": 0.21200316568256208,
    },
    81.29955625558267,
)
#: MuJoCo's test flights: riser [m], tread [m], mu
MUJOCO_FLIGHTS = ((0.165, 0.28, 0.6), (0.15, 0.26, 0.6), (0.15, 0.22, 0.7))
SPREADS = (0.01, 0.02, 0.04, 0.08)


def flights_climbed(design: WmrDesign, cases, need: int = 0) -> int:
    """How many of ``cases`` the march climbs (stops once ``need`` is out of reach)."""
    climbed = 0
    for k, case in enumerate(cases):
        climbed += march(design, case.profile(), case.mu).climbs
        if climbed + len(cases) - k - 1 < need:
            break
    return climbed


def climbs_all(design: WmrDesign, cases) -> bool:
    return all(march(design, case.profile(), case.mu).climbs for case in cases)


def mujoco_climbs(design: WmrDesign) -> bool:
    for riser, tread, mu in MUJOCO_FLIGHTS:
        run = simulate(design, StairProfile(riser, tread, 5, 0.8, 0.005), steps=3, mu=mu)
        print(f"   MuJoCo {riser * 1e3:.0f}/{tread * 1e3:.0f} mm mu {mu}: {run.outcome['result']}")
        if not run.climbs:
            return False
    return True


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seed", type=int, default=3)
    parser.add_argument("--minutes", type=float, default=75.0)
    parser.add_argument("-o", "--output", default=None, help="write the best design's YAML")
    args = parser.parse_args()
    rng = np.random.default_rng(args.seed)
    base = load_wmr("stair_wmr_optimized")
    flights, singles = robust_cases(base.R, steps=3), robust_cases(base.R, steps=1)
    lengths, theta = START
    best = flights_climbed(base.replace(theta_max=np.radians(theta), **lengths), flights)
    print(f"start: {best} of 45 flights")
    deadline = time.time() + 60 * args.minutes
    proposal = 0
    while best < len(flights) and time.time() < deadline:
        proposal += 1
        spread = rng.choice(SPREADS)
        trial = {k: v * (1 + rng.uniform(-spread, spread)) for k, v in lengths.items()}
        trial_theta = float(np.clip(theta + rng.normal(0, 50 * spread), 40, 85))
        if trial["L12"] >= trial["L11"]:
            continue
        design = base.replace(theta_max=np.radians(trial_theta), **trial)
        try:
            climbed = flights_climbed(design, flights, need=best)
            if climbed < best or not climbs_all(design, singles):
                continue
        except (InputError, ValueError, np.linalg.LinAlgError):
            continue
        print(f"{proposal}: {climbed} of 45 flights, theta_max {trial_theta:.2f} deg")
        if mujoco_climbs(design):
            lengths, theta, best = trial, trial_theta, climbed
            print(f"   kept: {best} of 45")
    print(f"best: {best} of 45 flights after {proposal} proposals")
    if args.output:
        body = "".join(f"{k}: {v!r}\n" for k, v in lengths.items())
        with open(args.output, "w", encoding="utf-8") as out:
            out.write(f"kind: stair_wmr\nname: candidate\n{body}theta_max: {theta!r}\n")
            out.write("R: 0.05\nM_b: 6.0\nM_W1: 0.8\nM_W2: 0.8\nmu: 0.7\n")


if __name__ == "__main__":
    main()
