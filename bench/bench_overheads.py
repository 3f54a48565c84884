"""Benchmark: per-call overheads on hot paths (figures, not assertions).

* ``solve_qp`` (daqp) on the hexapod's slope stance, bare and inside ``single_blas_thread``
  (what the thread limit would cost on a method kernel: the reason it sits only at the
  millisecond-scale entry points);
* ``Expression.derivatives`` of the ``wavy`` terrain at one point;
* ``to_json`` of 1,000 tripod-gait rows, and the key-path walk ``first_non_finite`` that it runs
  only when ``json.dumps`` refuses a NaN or an infinity.

Each figure is the best of 5 rounds. Run: ``python bench/bench_overheads.py``; writes
``bench/results/overheads.json``.
"""

from __future__ import annotations

import json
import os
import platform
import time
from collections.abc import Callable
from pathlib import Path

from legforce import load_robot, load_terrain, place
from legforce.core.io import first_non_finite, to_json, write_atomic
from legforce.core.threads import single_blas_thread
from legforce.forces import QpOptions, contact_set, stance_load
from legforce.forces.qp import solve_qp
from legforce.gait import GaitParameters, analyse_gait

RESULTS = Path(__file__).parent / "results" / "overheads.json"


def best_us(fn: Callable[[], object], number: int, rounds: int = 5) -> float:
    """Best mean time of ``number`` calls over ``rounds`` rounds [us]."""
    for _ in range(max(1, number // 10)):
        fn()
    best = float("inf")
    for _ in range(rounds):
        start = time.perf_counter()
        for _ in range(number):
            fn()
        best = min(best, (time.perf_counter() - start) / number)
    return best * 1e6


def main() -> None:
    robot, slope = load_robot("hexapod"), load_terrain("slope-10deg")
    stance = place(robot, slope)
    contacts, load = contact_set(stance), stance_load(stance)
    daqp = QpOptions(solver="daqp")

    def limited() -> object:
        with single_blas_thread():
            return solve_qp(contacts, load, daqp)

    wavy = load_terrain("wavy").height_expression
    rows = [
        i.to_row()
        for i in analyse_gait(robot, load_terrain("flat"), "tripod", GaitParameters(instants=1000))
    ]
    results = {
        "machine": {
            "python": platform.python_version(),
            "cores": os.cpu_count(),
            "load_average": os.getloadavg(),
        },
        "solve_qp_daqp_us": best_us(lambda: solve_qp(contacts, load, daqp), 5000),
        "solve_qp_daqp_in_single_blas_thread_us": best_us(limited, 5000),
        "wavy_derivatives_us": best_us(lambda: wavy.derivatives(0.1, 0.2), 20000),
        "to_json_1000_gait_rows_ms": best_us(lambda: to_json(rows), 5) / 1e3,
        "first_non_finite_1000_gait_rows_ms": best_us(lambda: first_non_finite(rows), 5) / 1e3,
    }
    write_atomic(RESULTS, json.dumps(results, indent=2) + "\n")
    for key, value in results.items():
        if key != "machine":
            print(f"{key:<40} {value:10.2f}")


if __name__ == "__main__":
    main()
