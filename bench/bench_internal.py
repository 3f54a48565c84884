"""Benchmark: batched internal forces and stresses against the batched foot forces (issue 11,
deliverable 8; figures, not assertions).

The batch is bench_forces.py's: 500 distinct hexapod stances (random slopes and headings) tiled
200 times, 100,000 stances computed in full. Timed, in alternating rounds (the same machine
load for both): ``flexibility_batch`` (the foot forces) and ``internal_batch`` on those forces
(N, V_y, V_z, T, M_y, M_z at five stations of every segment of every leg, von Mises, safety
factors, each segment's extremes and each stance's critical point), best and median of the
rounds; the goal is an internal-forces throughput of at least half the forces'. Also the
chunk size of ``internal_batch`` (the default :data:`~legforce.beams.internal.CHUNK`
is the best of these), every station's arrays for one chunk (``internal_stations``), and
memory: the peak of numpy's allocations during each call (tracemalloc, in a separate untimed
run) and the process's peak RSS.

Run: ``python bench/bench_internal.py``; writes ``bench/results/internal.json``.
"""

from __future__ import annotations

import json
import os
import platform
import resource
import time
import tracemalloc
from pathlib import Path

import numpy as np
from bench_forces import stances

from legforce.beams.internal import (
    CHUNK,
    internal_batch,
    internal_stations,
    stack_sections,
)
from legforce.beams.stacked import stack_stances
from legforce.beams.structure import build_structure
from legforce.core.io import write_atomic
from legforce.forces import contact_set, stance_load
from legforce.forces.batch import flexibility_batch

RESULTS = Path(__file__).parent / "results" / "internal.json"
ROUNDS = 5
CHUNKS = (512, 1024, 2048, 4096, 10000, 20000)


def timed(fn) -> float:
    start = time.perf_counter()
    fn()
    return time.perf_counter() - start


def best_of(fn, repeat: int) -> float:
    """Smallest wall time of ``repeat`` calls of ``fn`` [s]."""
    return min(timed(fn) for _ in range(repeat))


def peak_mb(fn) -> float:
    """Peak of the memory allocated during ``fn()`` above what was allocated before [MB]."""
    tracemalloc.start()
    base = tracemalloc.get_traced_memory()[0]
    fn()
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    return (peak - base) / 1e6


def main() -> None:
    load_before = list(os.getloadavg())
    placements = stances(500)
    items = [(contact_set(p), stance_load(p), build_structure(p)) for p in placements]
    batch = stack_stances(items * 200)
    sections = stack_sections(items[0][2])
    count = len(batch)
    forces = flexibility_batch(batch)[0]
    internal_batch(batch, sections, forces)  # warm-up

    times: dict[str, list[float]] = {"forces": [], "internal": []}
    for _ in range(ROUNDS):
        times["forces"].append(timed(lambda: flexibility_batch(batch)))
        times["internal"].append(timed(lambda: internal_batch(batch, sections, forces)))
    best = {k: count / min(v) for k, v in times.items()}
    median = {k: count / sorted(v)[len(v) // 2] for k, v in times.items()}
    ratios = sorted(f / i for f, i in zip(times["forces"], times["internal"], strict=True))

    chunks = {
        str(c): count / best_of(lambda c=c: internal_batch(batch, sections, forces, c), 3)
        for c in CHUNKS
    }
    stations = best_of(lambda: internal_stations(batch, sections, forces, 0, CHUNK), 20)

    inputs_mb = (
        sum(getattr(batch, name).nbytes for name in ("starts", "ends", "y_axes", "foot_points"))
        / 1e6
        + forces.nbytes / 1e6
    )
    result = internal_batch(batch, sections, forces)
    result_mb = sum(v.nbytes for v in vars(result).values() if isinstance(v, np.ndarray)) / 1e6
    results = {
        "machine": f"{platform.machine()} Python {platform.python_version()}",
        "numpy": np.__version__,
        "date": time.strftime("%Y-%m-%d %H:%M"),
        "load_average_1_5_15_before": load_before,
        "stances": count,
        "distinct_stances": len(items),
        "legs_segments_stations": [*sections.stressed.shape, 5],
        "rounds": ROUNDS,
        "forces_flexibility_batch_per_s": {"best": best["forces"], "median": median["forces"]},
        "internal_batch_per_s": {"best": best["internal"], "median": median["internal"]},
        "internal_over_forces_throughput": {
            "median_of_rounds": ratios[len(ratios) // 2],
            "min": ratios[0],
            "max": ratios[-1],
            "goal": 0.5,
        },
        "internal_batch_per_s_by_chunk": chunks,
        "default_chunk": CHUNK,
        "internal_stations_one_chunk_per_s": CHUNK / stations,
        "memory_mb": {
            "batch_inputs": inputs_mb,
            "peak_allocated_forces": peak_mb(lambda: flexibility_batch(batch)),
            "peak_allocated_internal": peak_mb(lambda: internal_batch(batch, sections, forces)),
            "internal_result": result_mb,
            "process_peak_rss": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0,
        },
        "load_average_1_5_15_after": list(os.getloadavg()),
    }
    RESULTS.parent.mkdir(exist_ok=True)
    write_atomic(RESULTS, json.dumps(results, indent=2) + "\n")
    print(f"{count} stances, {len(items)} distinct, load {load_before[0]:.2f} before")
    for label, key in (
        ("foot forces (flexibility_batch)", "forces"),
        ("internal forces (internal_batch)", "internal"),
    ):
        print(f"{label:<34} {best[key]:>8.0f} /s best, {median[key]:.0f} median")
    ratio = ratios[len(ratios) // 2]
    print(f"internal / forces: {ratio:.2f} (median; {ratios[0]:.2f}-{ratios[-1]:.2f}; goal 0.5)")
    print("by chunk: " + ", ".join(f"{c}: {v:.0f}/s" for c, v in chunks.items()))
    print(f"every station of one chunk ({CHUNK}): {CHUNK / stations:.0f} stances/s")
    memory = results["memory_mb"]
    print(", ".join(f"{k} {v:.1f} MB" for k, v in memory.items()))


if __name__ == "__main__":
    main()
