"""Benchmark: the design envelope of the shipped hexapod's tripod gait (figures, not assertions).

Issue 22's case: the 48-instant tripod gait x every support foot within +-0.05 mm in t1 and n
(3 feet x 2 components: 2^6 vertices per instant) x a friction range (3 values asked; the
forces do not depend on mu, the friction use is largest at the least) on 1e6 N/m terrain
springs, dynamic factor 1.5. Times :func:`legforce.design.design_envelope.envelope` (the
instants placed once, outside the timing): median and best wall time and median CPU time of
the runs (``bench/timing.py``), with the load average (the machine may be shared); and the
whole command in a fresh process.

Run: ``python bench/bench_envelope.py``; writes ``bench/results/envelope.json``.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

from probe import fresh_process
from timing import time_rounds, write_results

from legforce import load_robot, load_terrain
from legforce.beams.structure import TerrainCompliance
from legforce.cli.gait import gait_stances
from legforce.design.design_envelope import EnvelopeOptions, envelope

RESULTS = Path(__file__).resolve().parent / "results" / "envelope.json"
REPEAT = 5


def _instants():
    """The gait's instants, placed as ``legforce envelope --gait tripod`` places them."""
    from legforce.cli.app import build_parser

    args = build_parser().parse_args(["envelope", "hexapod", "--terrain", "flat", "--gait",
                                      "tripod", "--instants", "48"])  # fmt: skip
    stances, failed = gait_stances(args, load_robot("hexapod"), load_terrain("flat"))
    assert not failed, failed
    return [(s.label, s.placement) for s in stances]


def main() -> int:
    instants = _instants()
    options = EnvelopeOptions(foothold_tolerance_m=(5e-5, 0.0, 5e-5), mu_range=(0.4, 0.8),
                              dynamic_factor=1.5,
                              terrain_compliance=TerrainCompliance(1e6, 1e6))  # fmt: skip
    found = envelope(instants, options)  # warm-up
    load_before = os.getloadavg()[0]
    library = time_rounds(lambda: envelope(instants, options), REPEAT)
    command = [sys.executable, "-m", "legforce", "envelope", "hexapod", "--terrain", "flat",
               "--gait", "tripod", "--instants", "48", "--foothold-tolerance", "5e-5,0,5e-5",
               "--mu-range", "0.4,0.8", "--terrain-stiffness", "1e6,1e6", "--json"]  # fmt: skip
    wall, rss = fresh_process(command)
    result = {
        "case": "hexapod tripod, 48 instants x 2^6 foothold vertices x mu 0.4-0.8, F 1.5",
        "instants": len(instants),
        "cases": found.cases,
        "library": library,
        "command": {"wall_s": wall, "peak_rss_MB": rss},
    }
    return write_results(RESULTS, result, load_before)


if __name__ == "__main__":
    raise SystemExit(main())
