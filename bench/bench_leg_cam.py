"""Benchmark: the gravity-compensation cam of the leg (figures, not assertions).

Times :func:`legforce.leg.cam.solve_cam` (the BD(phi3) integration, the geometry, the checks
and the written profile's residual) on the shipped cam block for several sample counts, as
the median and best of several runs in wall and CPU time, with the residual moment each count
leaves (the written cam is a cubic spline through the samples: the residual, the error of its
slope, falls like h^3), and :func:`~legforce.leg.cam.write_cam_outputs` once (CSV, JSON, PNG).

Run: ``python bench/bench_leg_cam.py [--rounds N]``; writes ``bench/results/leg_cam.json``.
"""

from __future__ import annotations

import argparse
import copy
import json
import os
import platform
import tempfile
from datetime import date
from pathlib import Path

import numpy as np
import yaml
from timing import time_rounds

from legforce.leg.cam import SHIPPED_CAM_YAML, parse_cam, solve_cam, write_cam_outputs

RESULTS = Path(__file__).with_name("results") / "leg_cam.json"
SAMPLES = (36, 71, 141, 281, 1001)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=7)
    args = parser.parse_args()
    block = yaml.safe_load(SHIPPED_CAM_YAML)["cam"]
    load_before = os.getloadavg()
    cases = {}
    for samples in SAMPLES:
        spec = parse_cam(dict(copy.deepcopy(block), samples=samples), "shipped")
        profile = solve_cam(spec)
        cases[str(samples)] = {
            **time_rounds(lambda spec=spec: solve_cam(spec), args.rounds),
            "residual_moment_max_Nm": profile.residual_moment_max_nm,
            "residual_share": profile.residual_share,
            "energy_drift_J": profile.energy_drift_j,
            "ode_evaluations": profile.ode_evaluations,
        }
    spec = parse_cam(block, "shipped")
    with tempfile.TemporaryDirectory() as folder:
        outputs = time_rounds(lambda: write_cam_outputs(spec, folder), max(1, args.rounds // 3))
    result = {
        "machine": f"{platform.machine()} Python {platform.python_version()}",
        "numpy": np.__version__,
        "date": date.today().isoformat(),
        "load_average_before_after": [load_before[0], os.getloadavg()[0]],
        "solve_cam_by_samples": cases,
        "write_cam_outputs_shipped": outputs,
    }
    RESULTS.write_text(json.dumps(result, indent=2) + "\n")
    print(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
