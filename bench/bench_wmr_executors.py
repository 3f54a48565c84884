"""Benchmark: per-design overhead of the optimiser's executors (figures, not assertions).

A whole :func:`legforce.wmr.optimize.optimize` run on an analytic evaluator that costs a few
microseconds (Schaffer N.1 with a constraint), so its wall time per design is the executor's
overhead: pickling, the round trip to a worker and back, and the archive. Compared:

* ``process``: a 2-process :class:`~concurrent.futures.ProcessPoolExecutor` (the default of
  ``wmr optimize --workers 2``);
* ``dask``: ``client.get_executor(pure=False)`` on a 2-worker dask.distributed LocalCluster
  (processes, one thread each; ``wmr optimize --executor dask``), started once, outside the
  timing; its start and shut-down are timed separately.

Each figure is the best of 3 runs of the same seed (same designs on both). Run:
``python bench/bench_wmr_executors.py``; writes ``bench/results/wmr_executors.json``.
"""

from __future__ import annotations

import json
import os
import platform
import time
from concurrent.futures import Executor, ProcessPoolExecutor
from functools import partial
from pathlib import Path

from legforce.core.io import write_atomic
from legforce.wmr.executors import make_executor
from legforce.wmr.optimize import Evaluation, optimize

RESULTS = Path(__file__).parent / "results" / "wmr_executors.json"
BOUNDS = {"x": (-5.0, 5.0)}
#: 32 initial designs + 4 weight vectors x 16 x (10 + 1) = 736 designs per run.
BUDGET = {"n_weights": 4, "population": 16, "generations": 10, "seed": 1}
WORKERS = 2


def schaffer_gap(x: dict[str, float], gap: float) -> Evaluation:
    v = x["x"]
    return Evaluation((-(v**2), -((v - 2.0) ** 2)), violation=max(0.0, gap - abs(v - 1.0)))


def best_run(executor: Executor, rounds: int = 3) -> tuple[float, int, list]:
    """Best wall time of ``rounds`` optimisations [s], the designs per run, the front."""
    best, evaluations, pareto = float("inf"), 0, []
    for _ in range(rounds):
        start = time.perf_counter()
        result = optimize(partial(schaffer_gap, gap=0.3), BOUNDS, executor=executor, **BUDGET)
        best = min(best, time.perf_counter() - start)
        evaluations, pareto = result.evaluations, result.pareto
    return best, evaluations, pareto


def main() -> None:
    with ProcessPoolExecutor(max_workers=WORKERS) as pool:
        process_s, evaluations, process_front = best_run(pool)
    start = time.perf_counter()
    with make_executor("dask", None, WORKERS) as executor:
        started_s = time.perf_counter() - start
        dask_s, _, dask_front = best_run(executor)
        stop = time.perf_counter()
    stopped_s = time.perf_counter() - stop
    results = {
        "machine": {
            "python": platform.python_version(),
            "cores": os.cpu_count(),
            "load_average": os.getloadavg(),
        },
        "designs_per_run": evaluations,
        "batches_per_run": 1 + BUDGET["n_weights"] * (BUDGET["generations"] + 1),
        "workers": WORKERS,
        "process_pool_us_per_design": process_s / evaluations * 1e6,
        "dask_local_cluster_us_per_design": dask_s / evaluations * 1e6,
        "process_pool_run_s": process_s,
        "dask_local_cluster_run_s": dask_s,
        "dask_local_cluster_start_s": started_s,
        "dask_local_cluster_shutdown_s": stopped_s,
        "same_front": process_front == dask_front,
    }
    write_atomic(RESULTS, json.dumps(results, indent=2) + "\n")
    for key, value in results.items():
        if key != "machine":
            print(f"{key:<36} {value:10.3f}" if isinstance(value, float) else f"{key:<36} {value}")


if __name__ == "__main__":
    main()
