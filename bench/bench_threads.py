"""Benchmark: BLAS threads around the small-matrix paths (figures, not assertions).

In one run, under whatever load the machine has (recorded: load average before and after,
cores, the BLAS libraries and their default thread counts, the ``OPENBLAS_*`` variables):

* tiny dense solves (``scipy.linalg.lu_solve`` 6x6 with one and with 12 right-hand sides,
  ``np.linalg.solve`` 6x6 with one and 13, 12x12) with the BLAS's default threads and one;
* the one-stance flexibility solve (``solve_flexibility`` on a freshly built structure: basic
  system, Mohr integrals, canonical equations, as ``bench_forces.py``'s one-at-a-time figure)
  with ``legforce.core.threads.CALL_LIMIT = None`` (the BLAS's default threads) and ``= 1`` (the
  default), and its parts (basic system, Mohr integrals, the rest); likewise ``solve()``
  (torques and residual) and ``place()``;
* the cost of the limit itself: :class:`legforce.core.threads.single_blas_thread` entered and left
  (outermost and nested), against threadpoolctl's ``ThreadpoolController.limit`` and
  ``threadpool_limits`` (which re-scans the loaded libraries on every call);
* ``flexibility_batch`` over 100,000 stances with default threads and one thread;
* ``legforce solve hexapod --terrain slope-10deg --json`` end to end in fresh processes (median
  and best wall time of several runs).

Every paired figure alternates the two settings round by round (the same machine load for
both) and gives the median over the rounds, as wall time and as this process's CPU time.
``--before REV`` also times ``solve_flexibility`` of git revision REV (the previous
implementation), with default threads and with one, in the same rounds (the one-stance
figures: 100 stances, half the rounds).

Run: ``python bench/bench_threads.py [--before REV]``; writes ``bench/results/threads.json``.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import scipy.linalg
from bench_forces import stances  # the same 200 random slope stances as bench_forces.py
from threadpoolctl import ThreadpoolController, threadpool_info, threadpool_limits

import legforce.core.threads
from legforce import load_robot, load_terrain, place, solve
from legforce.beams.stacked import stack_stances
from legforce.beams.structure import build_structure
from legforce.core.threads import single_blas_thread
from legforce.forces import contact_set, stance_load
from legforce.forces.batch import flexibility_batch
from legforce.forces.flexibility import basic_system, mohr_matrices, solve_flexibility

RESULTS = Path(__file__).parent / "results" / "threads.json"
CLI = ["solve", "hexapod", "--terrain", "slope-10deg", "--json"]


def median(values: list[float]) -> float:
    return float(np.median(values))


def conditions() -> dict[str, object]:
    """Load, cores and BLAS libraries of this run."""
    return {
        "load_average_1_5_15": list(os.getloadavg()),
        "cores": os.cpu_count(),
        "blas": [
            {k: lib[k] for k in ("prefix", "version", "num_threads", "architecture") if k in lib}
            for lib in threadpool_info()
            if lib["user_api"] == "blas"
        ],
        "environment": {k: v for k, v in os.environ.items() if k.startswith("OPENBLAS")},
    }


def paired(
    passes: dict[str, Callable[[], object]], count: int, rounds: int
) -> dict[str, dict[str, float]]:
    """Median wall and CPU time per call [us] of each pass (``count`` calls), in alternation."""
    for run in passes.values():
        run()
    wall: dict[str, list[float]] = {name: [] for name in passes}
    cpu: dict[str, list[float]] = {name: [] for name in passes}
    for _ in range(rounds):
        for name, run in passes.items():
            start, start_cpu = time.perf_counter(), time.process_time()
            run()
            wall[name].append((time.perf_counter() - start) / count * 1e6)
            cpu[name].append((time.process_time() - start_cpu) / count * 1e6)
    return {name: {"wall_us": median(wall[name]), "cpu_us": median(cpu[name])} for name in passes}


def blas_default_vs_one(call: Callable[[], object], count: int, rounds: int):
    """``call`` repeated ``count`` times, with the BLAS's default threads and with one."""
    controller = ThreadpoolController()

    def default():
        for _ in range(count):
            call()

    def one():
        with controller.limit(limits=1, user_api="blas"):
            for _ in range(count):
                call()

    return paired({"default_threads": default, "one_thread": one}, count, rounds)


def with_call_limit(limit: int | None, run: Callable[[], object]) -> Callable[[], object]:
    """``run`` with ``legforce.core.threads.CALL_LIMIT = limit`` (None: the BLAS's default
    threads)."""

    def wrapped():
        saved = legforce.core.threads.CALL_LIMIT
        legforce.core.threads.CALL_LIMIT = limit
        try:
            run()
        finally:
            legforce.core.threads.CALL_LIMIT = saved

    return wrapped


def previous_solver(revision: str) -> Callable | None:
    """``solve_flexibility`` of git revision ``revision`` (None without git or that file)."""
    root = Path(__file__).resolve().parent.parent
    try:
        source = subprocess.run(
            ["git", "-C", str(root), "show", f"{revision}:legforce/forces/flexibility.py"],
            check=True,
            capture_output=True,
            text=True,
        ).stdout
    except (OSError, subprocess.CalledProcessError):
        return None
    path = Path(tempfile.mkdtemp()) / "previous_flexibility.py"
    path.write_text(source)
    spec = importlib.util.spec_from_file_location("previous_flexibility", path)
    module = importlib.util.module_from_spec(spec)  # type: ignore[arg-type]
    sys.modules[spec.name] = module  # type: ignore[union-attr] (dataclasses look it up)
    spec.loader.exec_module(module)  # type: ignore[union-attr]
    return module.solve_flexibility


def one_stance(placements, revision: str | None, rounds: int) -> dict[str, object]:
    """The one-stance flexibility solve on fresh structures, default threads vs one, by part.

    Each round builds new structures for every pass (untimed): no pass sees segment geometry
    cached by another.
    """
    items = [(contact_set(p), stance_load(p)) for p in placements]

    def fresh():
        return [(c, ld, build_structure(p)) for (c, ld), p in zip(items, placements, strict=True)]

    solvers: dict[str, tuple[Callable, int | None]] = {
        "default_threads": (solve_flexibility, None),
        "one_thread": (solve_flexibility, 1),
    }
    previous = previous_solver(revision) if revision else None
    if previous is not None:
        solvers[f"previous_{revision}_default_threads"] = (previous, None)
        solvers[f"previous_{revision}_one_thread"] = (single_blas_thread()(previous), 1)
    wall: dict[str, list[float]] = {name: [] for name in solvers}
    cpu: dict[str, list[float]] = {name: [] for name in solvers}
    saved = legforce.core.threads.CALL_LIMIT
    try:
        for _ in range(rounds + 1):  # the first round warms up
            for name, (solver, limit) in solvers.items():
                structures = fresh()
                legforce.core.threads.CALL_LIMIT = limit
                start, start_cpu = time.perf_counter(), time.process_time()
                for contacts, load, structure in structures:
                    solver(contacts, load, structure)
                wall[name].append((time.perf_counter() - start) / len(items) * 1e3)
                cpu[name].append((time.process_time() - start_cpu) / len(items) * 1e3)
    finally:
        legforce.core.threads.CALL_LIMIT = saved
    out: dict[str, object] = {
        name: {"wall_ms": median(wall[name][1:]), "cpu_ms": median(cpu[name][1:])}
        for name in solvers
    }

    # its parts, one thread (differences of nested passes; structures reused: the parts only)
    structures = fresh()
    cases = []
    for contacts, load in items:
        system = basic_system(contacts, load)
        cases.append(np.column_stack([system.f0, system.unit_cases]))

    def basic():
        for contacts, load in items:
            basic_system(contacts, load)

    def mohr():
        for (contacts, _), (_, _, structure), c in zip(items, structures, cases, strict=True):
            mohr_matrices(structure, contacts, c)

    def total():
        for contacts, load, structure in structures:
            solve_flexibility(contacts, load, structure)

    with single_blas_thread():
        parts = paired({"basic": basic, "mohr": mohr, "total": total}, len(items), rounds)
    out["parts_one_thread_cpu_us"] = {
        "basic_system": parts["basic"]["cpu_us"],
        "mohr_integrals": parts["mohr"]["cpu_us"],
        "canonical_equations_and_rest": parts["total"]["cpu_us"]
        - parts["basic"]["cpu_us"]
        - parts["mohr"]["cpu_us"],
        "total": parts["total"]["cpu_us"],
    }
    return out


def limit_cost(rounds: int) -> dict[str, float]:
    """CPU time of entering and leaving each kind of limit [us]."""
    controller = ThreadpoolController()
    outer = single_blas_thread()

    def ours():
        for _ in range(200):
            with single_blas_thread():
                pass

    def nested():
        with outer:
            for _ in range(200):
                with single_blas_thread():
                    pass

    def controller_limit():
        for _ in range(200):
            with controller.limit(limits=1, user_api="blas"):
                pass

    def rescanning():
        for _ in range(20):
            with threadpool_limits(1, user_api="blas"):
                pass

    timed = paired(
        {"single_blas_thread": ours, "nested": nested, "controller_limit": controller_limit},
        200,
        rounds,
    )
    timed.update(paired({"threadpool_limits": rescanning}, 20, max(3, rounds // 10)))
    return {
        "single_blas_thread_outermost_us": timed["single_blas_thread"]["cpu_us"],
        "single_blas_thread_nested_us": timed["nested"]["cpu_us"],
        "threadpoolctl_controller_limit_us": timed["controller_limit"]["cpu_us"],
        "threadpoolctl_threadpool_limits_us": timed["threadpool_limits"]["cpu_us"],
    }


def cli_end_to_end(runs: int) -> dict[str, float]:
    """Wall time of ``legforce solve`` in fresh processes [s]: median and best."""
    command = [sys.executable, "-m", "legforce", *CLI]
    walls = []
    for _ in range(runs):
        start = time.perf_counter()
        subprocess.run(command, check=True, capture_output=True)
        walls.append(time.perf_counter() - start)
    return {"median_s": median(walls), "best_s": min(walls), "runs": runs}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--before", help="git revision whose solve_flexibility is timed too")
    parser.add_argument("--rounds", type=int, default=30, help="rounds of each paired figure")
    parser.add_argument("--cli-runs", type=int, default=9)
    args = parser.parse_args()
    results: dict[str, object] = {
        "machine": f"{platform.machine()} Python {platform.python_version()}",
        "numpy": np.__version__,
        "date": time.strftime("%Y-%m-%d %H:%M"),
        "conditions_before": conditions(),
    }
    rng = np.random.default_rng(0)
    A6, b6 = rng.standard_normal((6, 6)), rng.standard_normal(6)
    B6 = rng.standard_normal((6, 12))
    A12, b12 = rng.standard_normal((12, 12)) + 12 * np.eye(12), rng.standard_normal(12)
    lu6 = scipy.linalg.lu_factor(A6)
    results["tiny_solves_us"] = {
        "scipy_lu_solve_6x6": blas_default_vs_one(
            lambda: scipy.linalg.lu_solve(lu6, b6), 200, args.rounds
        ),
        # the previous basic system's call: the 12 unit load cases of a hexapod at once
        "scipy_lu_solve_6x6_12_rhs": blas_default_vs_one(
            lambda: scipy.linalg.lu_solve(lu6, B6), 200, args.rounds
        ),
        "numpy_solve_6x6": blas_default_vs_one(lambda: np.linalg.solve(A6, b6), 200, args.rounds),
        "numpy_solve_6x6_13_rhs": blas_default_vs_one(
            lambda: np.linalg.solve(A6, np.column_stack([b6, B6])), 200, args.rounds
        ),
        "numpy_solve_12x12": blas_default_vs_one(
            lambda: np.linalg.solve(A12, b12), 200, args.rounds
        ),
    }
    placements = stances(200)
    results["flexibility_one_stance"] = one_stance(
        placements[:100], args.before, max(5, args.rounds // 2)
    )

    few = placements[:20]

    def solve_all():
        for p in few:
            solve(p)

    robot, slope = load_robot("hexapod"), load_terrain("slope-10deg")

    def place_all():
        for _ in range(5):
            place(robot, slope)

    rounds = max(5, args.rounds // 3)
    results["solve_with_torques_us"] = paired(
        {"default_threads": with_call_limit(None, solve_all), "one_thread": solve_all},
        len(few),
        rounds,
    )
    results["place_us"] = paired(
        {"default_threads": with_call_limit(None, place_all), "one_thread": place_all},
        5,
        rounds,
    )
    results["limit_cost"] = limit_cost(args.rounds)

    items = [(contact_set(p), stance_load(p), build_structure(p)) for p in placements]
    batch = stack_stances(items * 500)  # 100,000 stances, 200 distinct
    batch_times = blas_default_vs_one(lambda: flexibility_batch(batch), 1, 3)
    results["flexibility_batched_100k_per_s"] = {
        name: len(batch) / (t["wall_us"] / 1e6) for name, t in batch_times.items()
    }
    results["cli_solve_wall"] = cli_end_to_end(args.cli_runs)
    results["conditions_after"] = conditions()

    RESULTS.parent.mkdir(exist_ok=True)
    RESULTS.write_text(json.dumps(results, indent=2) + "\n")
    report(results)


def report(results: dict) -> None:
    """The figures on stdout."""
    before, after = results["conditions_before"], results["conditions_after"]
    print(
        f"load average {before['load_average_1_5_15'][0]:.2f} -> "
        f"{after['load_average_1_5_15'][0]:.2f} on {before['cores']} cores; BLAS "
        + ", ".join(f"{b['prefix']} {b['num_threads']} threads" for b in before["blas"])
    )
    print(f"{'[us per call, median]':<34} {'default wall':>12} {'one wall':>9} {'one cpu':>8}")
    rows = dict(results["tiny_solves_us"])
    rows["solve() with torques"] = results["solve_with_torques_us"]
    rows["place()"] = results["place_us"]
    for name, t in rows.items():
        print(
            f"{name:<34} {t['default_threads']['wall_us']:>12.1f} "
            f"{t['one_thread']['wall_us']:>9.1f} {t['one_thread']['cpu_us']:>8.1f}"
        )
    print("one-stance flexibility solve [ms]:")
    for name, t in results["flexibility_one_stance"].items():
        if "wall_ms" in t:
            print(f"  {name:<40} wall {t['wall_ms']:.3f}  cpu {t['cpu_ms']:.3f}")
    for part, us in results["flexibility_one_stance"]["parts_one_thread_cpu_us"].items():
        print(f"  part {part:<35} {us:8.1f} us cpu")
    for name, us in results["limit_cost"].items():
        print(f"limit cost {name:<40} {us:8.2f} us")
    for name, rate in results["flexibility_batched_100k_per_s"].items():
        print(f"flexibility_batch 100k, {name:<16} {rate:>10.0f} stances/s")
    cli = results["cli_solve_wall"]
    print(f"legforce solve end to end: median {cli['median_s']:.2f} s, best {cli['best_s']:.2f} s")


if __name__ == "__main__":
    main()
