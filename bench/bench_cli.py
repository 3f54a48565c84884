"""Benchmark: what a user waits for (figures, not assertions), measured in one run.

* The CLI's cost: ``legforce solve hexapod --terrain slope-10deg --json`` against
  ``python -c "import numpy, scipy, pinocchio, yaml"`` (the libraries any such tool loads), in
  alternating pairs of fresh processes; each process's CPU time (user + sys, from the kernel's
  accounting of the finished child) and wall time; the figure is the median of the per-pair
  ratios, which holds when the machine's speed drifts. Both run with their bytecode cached, as
  after ``pip install``: ``PYTHONDONTWRITEBYTECODE`` (set on some machines, this one
  included) is removed from the children's environment, so that the warm-up writes
  legforce's ``__pycache__`` where it is missing (else every start of a fresh checkout
  compiles legforce's sources again, about 0.3 s, which an installed package never pays).
* One stance through ``legforce.solve`` (the placed stance given, the flexibility method):
  contacts, load, structure, forces, torques, joint loads, residual; per stance, the median
  and best wall time and the median CPU time over rounds of the 20 distinct stances.
* The batched flexibility method: 100,000 hexapod stances (500 distinct on random slopes and
  headings, tiled), stances per second, median and best of 3.

Run: ``python bench/bench_cli.py``; writes ``bench/results/cli.json``.
"""

from __future__ import annotations

import os
import resource
import statistics
import subprocess
import sys
import time
from pathlib import Path

from bench_forces import stances
from timing import time_rounds, write_results

from legforce import solve
from legforce.beams.stacked import stack_stances
from legforce.beams.structure import build_structure
from legforce.forces import contact_set, stance_load
from legforce.forces.batch import flexibility_batch

RESULTS = Path(__file__).resolve().parent / "results" / "cli.json"
PAIRS = 9
COMMAND = [sys.executable, "-m", "legforce", "solve", "hexapod", "--terrain", "slope-10deg",
           "--json"]  # fmt: skip
BASELINE = [sys.executable, "-c", "import numpy, scipy, pinocchio, yaml"]


def _environment() -> dict[str, str]:
    env = dict(os.environ)
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    return env


def _child(command: list[str], env: dict[str, str]) -> tuple[float, float]:
    """(CPU [s], wall [s]) of one fresh process running ``command``."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    subprocess.run(command, check=True, capture_output=True, env=env)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return cpu, wall


def cli_cost() -> dict[str, object]:
    env = _environment()
    _child(COMMAND, env), _child(BASELINE, env)  # warm the file cache (and the bytecode)
    rows = [(_child(COMMAND, env), _child(BASELINE, env)) for _ in range(PAIRS)]
    cpu_ratio = [a[0] / b[0] for a, b in rows]
    wall_ratio = [a[1] / b[1] for a, b in rows]
    return {
        "command": " ".join(COMMAND[2:]),
        "baseline": 'python -c "import numpy, scipy, pinocchio, yaml"',
        "pairs": PAIRS,
        "command_cpu_s_median": statistics.median(a[0] for a, _ in rows),
        "baseline_cpu_s_median": statistics.median(b[0] for _, b in rows),
        "cpu_ratio_median": statistics.median(cpu_ratio),
        "cpu_ratio_range": [min(cpu_ratio), max(cpu_ratio)],
        "wall_ratio_median": statistics.median(wall_ratio),
    }


def one_stance(placements: list, rounds: int = 25) -> dict[str, float]:
    """Per stance: each round solves every placement once (after a warm-up round)."""
    for p in placements:
        solve(p, "flexibility")  # warm-up
    per_round = time_rounds(lambda: [solve(p, "flexibility") for p in placements], rounds)
    return {key: value / len(placements) for key, value in per_round.items()}


def batched(placements: list, count: int = 100_000) -> dict[str, float]:
    items = [(contact_set(p), stance_load(p), build_structure(p)) for p in placements]
    arrays = stack_stances(items * (count // len(items)))
    flexibility_batch(arrays)  # warm-up
    rates = []
    for _ in range(3):
        start = time.perf_counter()
        flexibility_batch(arrays)
        rates.append(len(arrays) / (time.perf_counter() - start))
    return {"median_per_s": statistics.median(rates), "best_per_s": max(rates)}


def main() -> int:
    load_before = os.getloadavg()[0]
    placements = stances(500)  # bench_forces.py's: the same 500 distinct stances
    result = {
        "date": time.strftime("%Y-%m-%d"),
        "cli": cli_cost(),
        "one_stance_solve": one_stance(placements[:20]),
        "batched_flexibility": batched(placements),
    }
    return write_results(RESULTS, result, load_before)


if __name__ == "__main__":
    raise SystemExit(main())
