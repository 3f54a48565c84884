"""Benchmark: foot-force distribution on the hexapod (figures, not assertions).

* flexibility method one stance at a time (``solve_flexibility`` on a freshly built structure:
  basic system, Mohr integrals, canonical equations) and through ``legforce.solve`` (placement
  given: contacts, load, structure, torques, residual);
* flexibility method batched over 100,000 stances (``flexibility_batch``: delta assembly
  included). The batch tiles 500 distinct stances (random slopes and headings) 200 times: every
  stance is computed in full, nothing is cached between them;
* the friction-cone QP per stance for every installed backend, through legforce (matrices built
  per stance, as along a gait) and the raw backend called natively on prebuilt matrices. For the
  hot-path backends (daqp, quadprog) both run over the same 100 distinct stances, in
  alternating rounds; the figures are medians over the rounds, the ratio the median of the
  per-round ratios. The daqp hot path is also broken down (constraints written, native solve on
  the buffers, the rest: world forces, diagnostics, dispatch);
* ``legforce solve`` end to end (fresh process): wall time and peak resident memory.

Run: ``python bench/bench_forces.py``; writes ``bench/results/forces.json``.
"""

from __future__ import annotations

import json
import platform
import sys
import time
from pathlib import Path

import numpy as np
from probe import fresh_process

from legforce import load_robot, place, solve
from legforce.beams.stacked import stack_stances
from legforce.beams.structure import build_structure
from legforce.forces import QpOptions, contact_set, installed_solvers, stance_load
from legforce.forces.batch import flexibility_batch
from legforce.forces.flexibility import solve_flexibility
from legforce.forces.qp import (
    _constraints,
    _daqp,
    _fill_constraints,
    _objective,
    _workspace_for,
    solve_qp,
)
from legforce.terrain.plane import Plane, normal_from_slope
from legforce.terrain.surface import FrictionMap

RESULTS = Path(__file__).parent / "results" / "forces.json"
#: backends timed over distinct stances in alternating rounds (the others: one stance, best of 5)
HOT_PATH = ("daqp", "quadprog")


def best_time(fn, number: int, repeat: int = 5) -> float:
    """Smallest mean time of ``fn`` over ``repeat`` runs of ``number`` calls [s]."""
    fn()
    best = float("inf")
    for _ in range(repeat):
        start = time.perf_counter()
        for _ in range(number):
            fn()
        best = min(best, (time.perf_counter() - start) / number)
    return best


def stances(count: int, seed: int = 0):
    robot = load_robot("hexapod")
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(count):
        surface = Plane(
            name="plane",
            friction=FrictionMap(0.7),
            point=np.zeros(3),
            unit_normal=normal_from_slope(rng.uniform(0, 12), rng.uniform(-180, 180)),
        )
        out.append(place(robot, surface, yaw_rad=rng.uniform(-np.pi, np.pi)))
    return out


def native_calls():
    """The raw backends, on matrices in each one's own form."""
    calls = {}

    def add(name, make):
        if name in installed_solvers():
            calls[name] = make

    def quadprog_call(P, q, M, rhs):
        import quadprog

        return lambda: quadprog.solve_qp(P.copy(), -q, M.T, rhs, 6)

    def daqp_call(P, q, M, rhs):
        import daqp

        upper = np.full(len(rhs), 1e30)
        upper[:6] = rhs[:6]
        sense = np.zeros(len(rhs), dtype=np.intc)
        sense[:6] = 5
        return lambda: daqp.solve(P, q, M, upper, rhs, sense)

    def osqp_call(P, q, M, rhs):
        import osqp
        import scipy.sparse as sp

        upper = np.full(len(rhs), np.inf)
        upper[:6] = rhs[:6]

        def run():
            solver = osqp.OSQP()
            solver.setup(
                sp.csc_matrix(P),
                q,
                sp.csc_matrix(M),
                rhs,
                upper,
                verbose=False,
                eps_abs=1e-10,
                eps_rel=1e-10,
                polishing=True,
                max_iter=100000,
            )
            return solver.solve(raise_error=False)

        return run

    def proxqp_call(P, q, M, rhs):
        import proxsuite

        def run():
            return proxsuite.proxqp.dense.solve(
                P, q, M[:6], rhs[:6], -M[6:], None, -rhs[6:], eps_abs=1e-10
            )

        return run

    def piqp_call(P, q, M, rhs):
        import piqp

        def run():
            solver = piqp.DenseSolver()
            solver.settings.eps_abs = 1e-10
            solver.settings.eps_rel = 0.0
            solver.setup(P, q, M[:6], rhs[:6], -M[6:], -rhs[6:])
            return solver.solve()

        return run

    def clarabel_call(P, q, M, rhs):
        import clarabel
        import scipy.sparse as sp

        def run():
            settings = clarabel.DefaultSettings()
            settings.verbose = False
            A = sp.csc_matrix(np.vstack([M[:6], -M[6:]]))
            b = np.concatenate([rhs[:6], -rhs[6:]])
            cones = [clarabel.ZeroConeT(6), clarabel.NonnegativeConeT(len(rhs) - 6)]
            return clarabel.DefaultSolver(
                sp.csc_matrix(np.triu(P)), q, A, b, cones, settings
            ).solve()

        return run

    for name, make in (
        ("quadprog", quadprog_call),
        ("daqp", daqp_call),
        ("osqp", osqp_call),
        ("proxqp", proxqp_call),
        ("piqp", piqp_call),
        ("clarabel", clarabel_call),
    ):
        add(name, make)
    return calls


def median(values: list[float]) -> float:
    ordered = sorted(values)
    return ordered[len(ordered) // 2]


def per_call_us(passes: dict[str, object], count: int, rounds: int) -> dict[str, list[float]]:
    """Time every pass (a callable over ``count`` stances) once per round, in turn [us / stance].

    Alternating the passes within each round exposes them to the same machine load.
    """
    for run in passes.values():
        for _ in range(3):
            run()
    times: dict[str, list[float]] = {name: [] for name in passes}
    for _ in range(rounds):
        for name, run in passes.items():
            start = time.perf_counter_ns()
            run()
            times[name].append((time.perf_counter_ns() - start) / count / 1e3)
    return times


def hot_path_rows(items, natives, rounds: int = 200) -> dict[str, dict[str, float]]:
    """legforce vs native on the same distinct stances, for the hot-path backends."""
    rows = {}
    for solver in (s for s in HOT_PATH if s in natives):
        options = QpOptions(solver=solver)
        prebuilt = []
        for contacts, load in items:
            P, q = _objective(contacts, options, load.weight_N)
            M, rhs = _constraints(contacts, load, options, 1.0)
            prebuilt.append(natives[solver](P, q, M.copy(), rhs.copy()))

        def ours(options=options):
            for contacts, load in items:
                solve_qp(contacts, load, options)

        def native(prebuilt=prebuilt):
            for call in prebuilt:
                call()

        times = per_call_us({"legforce": ours, "native": native}, len(items), rounds)
        ratios = [a / b for a, b in zip(times["legforce"], times["native"], strict=True)]
        rows[solver] = {
            "legforce_us": median(times["legforce"]),
            "native_us": median(times["native"]),
            "legforce_over_native": median(ratios),
        }
    return rows


def daqp_breakdown(items, rounds: int = 200) -> dict[str, float]:
    """Where the daqp hot path spends its time, by differences of nested passes [us / stance]."""
    options = QpOptions(solver="daqp")
    ws = _workspace_for(items[0][0], options, pyramid=True)

    def fill():
        for contacts, load in items:
            _fill_constraints(ws, contacts, load, options, 1.0)

    def fill_solve():
        for contacts, load in items:
            _fill_constraints(ws, contacts, load, options, 1.0)
            _daqp(ws, None)

    def full():
        for contacts, load in items:
            solve_qp(contacts, load, options)

    t = {
        k: median(v)
        for k, v in per_call_us(
            {"fill": fill, "fill_solve": fill_solve, "full": full}, len(items), rounds
        ).items()
    }
    return {
        "constraints_us": t["fill"],
        "daqp_solve_on_buffers_us": t["fill_solve"] - t["fill"],
        "world_forces_diagnostics_dispatch_us": t["full"] - t["fill_solve"],
        "total_us": t["full"],
    }


def cli_end_to_end() -> tuple[float, float]:
    """``legforce solve`` in a fresh process: best wall time [s], peak RSS [MB]."""
    return fresh_process(
        [sys.executable, "-m", "legforce", "solve", "hexapod", "--terrain", "slope-10deg", "--json"]
    )


def main() -> None:
    wall, rss = cli_end_to_end()
    placements = stances(500)
    items = [(contact_set(p), stance_load(p), build_structure(p)) for p in placements]
    results: dict[str, object] = {
        "machine": f"{platform.machine()} Python {platform.python_version()}",
        "numpy": np.__version__,
        "date": time.strftime("%Y-%m-%d"),
    }

    # the QP first, on a fresh heap (before the 100k-stance batch is allocated)
    contacts, load = items[0][0], items[0][1]
    natives = native_calls()
    distinct = [(c, ld) for c, ld, _ in items[:100]]
    rows = hot_path_rows(distinct, natives)
    for solver in installed_solvers():
        if solver in rows:
            continue
        options = QpOptions(solver=solver)
        row = {
            "legforce_us": best_time(lambda options=options: solve_qp(contacts, load, options), 30)
            * 1e6
        }
        if solver in natives:
            P, q = _objective(contacts, options, load.weight_N)
            M, rhs = _constraints(contacts, load, options, 1.0)
            row["native_us"] = best_time(natives[solver](P, q, M.copy(), rhs.copy()), 30) * 1e6
            row["legforce_over_native"] = row["legforce_us"] / row["native_us"]
        rows[solver] = row
    rows = dict(sorted(rows.items()))
    fastest = min((r for r in rows.values() if "native_us" in r), key=lambda r: r["native_us"])
    fastest_ours = min(rows.values(), key=lambda r: r["legforce_us"])
    results["qp_per_stance"] = rows
    # the interleaved per-round ratio when one backend is fastest both ways (daqp), else the
    # ratio of the two medians
    results["qp_hot_path_over_fastest_native"] = (
        fastest["legforce_over_native"]
        if fastest is fastest_ours and "legforce_over_native" in fastest
        else fastest_ours["legforce_us"] / fastest["native_us"]
    )
    if "daqp" in rows:
        results["qp_daqp_breakdown"] = daqp_breakdown(distinct)

    # one at a time: a fresh structure per call, so no cached segment geometry is reused
    fresh = [(c, ld, build_structure(p)) for p, (c, ld, _) in zip(placements, items, strict=True)]
    start = time.perf_counter()
    for contacts, load, structure in fresh:
        solve_flexibility(contacts, load, structure)
    one = (time.perf_counter() - start) / len(fresh)
    results["flexibility_one_at_a_time_per_s"] = 1.0 / one
    results["solve_flexibility_with_torques_per_s"] = 1.0 / best_time(
        lambda: solve(placements[0]), 200
    )

    batch = stack_stances(items * 200)
    flexibility_batch(batch)
    start = time.perf_counter()
    flexibility_batch(batch)
    results["flexibility_batched_100k_per_s"] = len(batch) / (time.perf_counter() - start)

    results["cli_solve_wall_s"] = wall
    results["cli_solve_peak_rss_mb"] = rss

    RESULTS.parent.mkdir(exist_ok=True)
    RESULTS.write_text(json.dumps(results, indent=2) + "\n")
    for label, key in (
        ("flexibility, one stance at a time", "flexibility_one_at_a_time_per_s"),
        ("solve() with torques and residual", "solve_flexibility_with_torques_per_s"),
        ("flexibility, batched (100k stances)", "flexibility_batched_100k_per_s"),
    ):
        print(f"{label:<38} {results[key]:>10.0f} /s")
    print(f"{'QP backend':<12} {'legforce [us]':>14} {'native [us]':>12} {'ratio':>6}")
    for solver, row in rows.items():
        native = f"{row['native_us']:.1f}" if "native_us" in row else "-"
        ratio = f"{row['legforce_over_native']:.2f}" if "native_us" in row else "-"
        print(f"{solver:<12} {row['legforce_us']:>14.1f} {native:>12} {ratio:>6}")
    for part, value in results.get("qp_daqp_breakdown", {}).items():
        print(f"  daqp hot path: {part:<40} {value:6.2f}")
    print(
        f"QP hot path / fastest native backend   {results['qp_hot_path_over_fastest_native']:.2f}"
    )
    print(f"legforce solve end to end: {wall:.2f} s wall, {rss:.0f} MB peak RSS")


if __name__ == "__main__":
    main()
