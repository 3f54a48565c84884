"""Benchmark: the cost of two proved structural and friction verdicts (figures, not assertions).

* the leg frame's linear eigenvalue buckling (``legforce.beams.frame_buckling``) of the shipped
  hexapod's placed stance on flat ground: 72 elements, dense symmetric-definite eigenvalue on
  one BLAS thread; the stance's structure and forces built once, outside the timing;
* the least friction coefficient of the quadruped on the rubble, proved (``qp`` with
  ``objective="min-friction"``: a quick bracket on daqp's answers, then a checked distribution
  and a Farkas certificate), with the inner pyramids (8 facets) and with the exact cone
  (clarabel), through ``legforce.solve`` on a placed stance.

Each figure is the median and the best wall time and the median CPU time of the runs
(``bench/timing.py``), with the load average before and after (the machine may be shared:
the other core busy doubles the eigenvalue's time).

Run: ``python bench/bench_verdicts.py``; writes ``bench/results/verdicts.json``.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
from timing import time_rounds, write_results

from legforce import load_robot, load_terrain, place, solve
from legforce.beams.frame_buckling import frame_buckling, load_point
from legforce.beams.structure import build_structure
from legforce.forces import QpOptions

RESULTS = Path(__file__).resolve().parent / "results" / "verdicts.json"
REPEAT = 30


def _timed(call, repeat: int = REPEAT) -> dict[str, float]:
    call()  # warm-up
    return time_rounds(call, repeat)


def _frame_buckling() -> dict[str, object]:
    placement = place(load_robot("hexapod"), load_terrain("flat"))
    solution = solve(placement, "flexibility")
    structure = build_structure(placement)
    forces = np.array([solution.forces_world_by_foot[leg.foot] for leg in structure.legs])
    point = load_point(solution.load)
    found = frame_buckling(structure, forces, point)
    return {"factor": found.factor, **_timed(lambda: frame_buckling(structure, forces, point))}


def _least_friction(cone: str) -> dict[str, object]:
    placement = place(load_robot("quadruped"), load_terrain("rubble"))
    options = QpOptions(objective="min-friction", cone=cone)
    if cone == "exact":
        options = QpOptions(objective="min-friction", cone=cone, solver="clarabel")
    found = solve(placement, "qp", qp=options)
    scale = found.diagnostics["friction_scale"]  # the least mu is this times each foot's mu
    return {"friction_scale": float(scale),
            **_timed(lambda: solve(placement, "qp", qp=options), repeat=10)}  # fmt: skip


def main() -> int:
    load_before = os.getloadavg()[0]
    result = {
        "frame_buckling_hexapod_flat": _frame_buckling(),
        "least_friction_quadruped_rubble_pyramid": _least_friction("inner"),
        "least_friction_quadruped_rubble_exact": _least_friction("exact"),
    }
    return write_results(RESULTS, result, load_before)


if __name__ == "__main__":
    raise SystemExit(main())
