"""Wall and CPU time of repeated calls, shared by the benchmark scripts (run them from the
repository root: ``python bench/bench_leg_step.py``; this folder is then on ``sys.path``)."""

from __future__ import annotations

import json
import os
import statistics
import time
from collections.abc import Callable
from pathlib import Path


def time_rounds(fn: Callable[[], object], rounds: int) -> dict[str, float]:
    """Call ``fn`` ``rounds`` times: median and best wall time, median CPU time [ms]."""
    wall, cpu = [], []
    for _ in range(rounds):
        t0, c0 = time.perf_counter(), time.process_time()
        fn()
        wall.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    return {
        "wall_median_ms": 1e3 * statistics.median(wall),
        "wall_best_ms": 1e3 * min(wall),
        "cpu_median_ms": 1e3 * statistics.median(cpu),
    }


def write_results(path: Path, result: dict[str, object], load_before: float) -> int:
    """``result`` with the load average before (``load_before``) and after, written to ``path``
    as JSON and printed; the exit code 0 of a benchmark's ``main``."""
    result = {**result, "load_average": [load_before, os.getloadavg()[0]]}
    path.write_text(json.dumps(result, indent=2) + "\n")
    print(json.dumps(result, indent=2))
    return 0
