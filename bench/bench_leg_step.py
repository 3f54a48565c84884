"""Benchmark: ``leg step`` analysis of 1,000 instants (figures, not assertions).

Times :func:`legforce.leg.step.analyse_step` (kinematics with the rolling sole, the batched
kinetostatics with inertia, margins) of the shipped leg on each terrain with 1,000 instants,
the analysis only (the description and terrain loaded once, outside the timing; the first
call, which compiles the expressions' derivatives, is left out), as the median and best of
several runs in wall and CPU time, with the load average (the machine may be shared). Also the
same with one planar assembler system per instant (``method="planar"``), for comparison. The
issue's target: 1,000 instants in <= 0.5 s.

Run: ``python bench/bench_leg_step.py [--rounds N]``; writes ``bench/results/leg_step.json``.
"""

from __future__ import annotations

import argparse
import json
import os
from pathlib import Path

from timing import time_rounds

from legforce.leg.ground import ground_of_terrain
from legforce.leg.model import load_leg
from legforce.leg.step import analyse_step
from legforce.terrain.load import load_terrain

RESULTS = Path(__file__).with_name("results") / "leg_step.json"
INSTANTS = 1000


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=7)
    args = parser.parse_args()
    leg = load_leg("leg_mechanism")
    load_before = os.getloadavg()
    cases = {}
    for terrain in ("flat", "slope-10deg", "stairs"):
        ground = ground_of_terrain(load_terrain(terrain))
        analyse_step(leg, ground, instants=INSTANTS)  # warm-up (compiled expressions)
        figures = time_rounds(lambda g=ground: analyse_step(leg, g, instants=INSTANTS), args.rounds)
        planar = time_rounds(
            lambda g=ground: analyse_step(leg, g, instants=INSTANTS, method="planar"), 1
        )
        figures["planar_assembler_wall_ms"] = planar["wall_median_ms"]
        figures["per_instant_us"] = 1e3 * figures["wall_median_ms"] / INSTANTS
        cases[f"{terrain}, {INSTANTS} instants"] = figures
    out = {
        "cores": os.cpu_count(),
        "load_before": list(load_before),
        "load_after": list(os.getloadavg()),
        "rounds": args.rounds,
        "target_ms": 500.0,
        "cases": cases,
    }
    RESULTS.parent.mkdir(exist_ok=True)
    RESULTS.write_text(json.dumps(out, indent=2) + "\n")
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
