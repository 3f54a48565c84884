"""Benchmark: the cost of a capacity query (figures, not assertions).

``legforce.capacity`` on placed stances of the shipped hexapod and quadruped on the 10-degree
slope: the payload (straight down at the centre of mass) and a push (along +x) with every limit
(friction, lift-off, torque), and the friction query; each is three flexibility solves (the
stance, the scaled load, the answer) and closed forms. Median and best wall time and median CPU
time of the runs (``bench/timing.py``), with the load average before and after.

Run: ``python bench/bench_capacity.py``; writes ``bench/results/capacity.json``.
"""

from __future__ import annotations

import os
from pathlib import Path

from timing import time_rounds, write_results

from legforce import capacity, load_robot, load_terrain, place

RESULTS = Path(__file__).resolve().parent / "results" / "capacity.json"
REPEAT = 40


def _query(robot: str, query: str, direction=None) -> dict[str, object]:
    placement = place(load_robot(robot), load_terrain("slope-10deg"))
    answer = capacity(placement, query, direction=direction)  # warm-up, and the answer
    timed = time_rounds(lambda: capacity(placement, query, direction=direction), REPEAT)
    limit = None if answer.limit is None else f"{answer.limit.kind} {answer.limit.what}"
    return {"value": answer.value, "unit": answer.unit, "limit": limit, **timed}


def main() -> int:
    load_before = os.getloadavg()[0]
    result = {
        f"{robot}_slope_{name}": _query(robot, query, direction)
        for robot in ("hexapod", "quadruped")
        for name, query, direction in (
            ("payload", "payload", None),
            ("push_x", "push", (1.0, 0.0, 0.0)),
            ("friction", "friction", None),
        )
    }
    return write_results(RESULTS, result, load_before)


if __name__ == "__main__":
    raise SystemExit(main())
