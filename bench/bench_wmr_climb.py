"""Benchmark: one quasi-static climb of the stair WMR (figures, not assertions).

Times :func:`legforce.wmr.march.march` (the whole climb: contact changes located, every pose's
forces) of a design that climbs, on one step and on a 3-step flight of the 150/260 mm stair,
and of the shipped designs (the shipped one also with the drive law), as the median and best
of several runs, in wall time and in this process's CPU time, with the load average before
and after (the machine may be shared). Also the number of poses and events per climb and the
per-pose cost.

The speed laws (tyre, servo) against the seed law, alternated round by round on one step.

Also the optimiser's throughput on this machine: ``--designs`` random designs of
:func:`~legforce.wmr.evaluate.default_bounds` around the shipped design (seeded), each climbed
by :func:`~legforce.wmr.evaluate.evaluate_design` over 10 single-step stairs of the robust set
(every climb run: no stop at the first failure), in one process; the CPU time per climb and
the hours 10,000 designs x 10 stairs would take on two such processes (the issue's sizing).

Run: ``python bench/bench_wmr_climb.py [--rounds N] [--designs N]``; writes
``bench/results/wmr_climb.json``.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import time
from pathlib import Path

import numpy as np
from timing import time_rounds

from legforce.terrain.stair_profile import StairProfile
from legforce.wmr.climb import robust_cases
from legforce.wmr.design import load_wmr
from legforce.wmr.evaluate import default_bounds, evaluate_design
from legforce.wmr.march import march

RESULTS = Path(__file__).with_name("results") / "wmr_climb.json"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--designs", type=int, default=40)
    args = parser.parse_args()
    cases = {}
    load_before = os.getloadavg()
    runs = [
        (name, mu, steps, "seed")
        for name, mu in (
            ("stair_wmr_optimized", 0.7),
            ("stair_wmr_optimized", 0.6),
            ("stair_wmr", 0.6),
        )
        for steps in (1, 3)
    ]
    runs.insert(4, ("stair_wmr_optimized", 0.6, 1, "drive"))  # the drive law, one step
    runs.insert(5, ("stair_wmr_optimized", 0.6, 1, "tyre"))  # the tyre law, one step
    for name, mu, steps, law in runs:
        design = load_wmr(name)
        profile = StairProfile(0.15, 0.26, steps, 0.8, 0.005)
        result = march(design, profile, mu, law=law)
        figures = time_rounds(
            lambda d=design, p=profile, m=mu, w=law: march(d, p, m, law=w), args.rounds
        )
        figures.update(
            climbs=result.climbs,
            poses=len(result.samples),
            events=len(result.events),
            redistributed_poses=sum(s.contact_set.law == "cone" for s in result.samples),
            per_pose_us=1e3 * figures["cpu_median_ms"] / max(1, len(result.samples)),
        )
        label = f"{name} 150/260 mm x {steps}, mu {mu}"
        cases[label + ("" if law == "seed" else f", {law} law")] = figures
    throughput = _throughput(args.designs)
    doc = {
        "laws_alternated": _laws_alternated(3 * args.rounds),
        "throughput": throughput,
        "cores": os.cpu_count(),
        "load_before": load_before,
        "load_after": os.getloadavg(),
        "rounds": args.rounds,
        "cases": cases,
    }
    RESULTS.parent.mkdir(exist_ok=True)
    RESULTS.write_text(json.dumps(doc, indent=2) + "\n")
    for key, value in cases.items():
        print(
            f"{key}: {value['wall_median_ms']:.1f} ms wall (best {value['wall_best_ms']:.1f}), "
            f"{value['cpu_median_ms']:.1f} ms CPU, {value['poses']} poses, "
            f"{value['redistributed_poses']} redistributed, climbs {value['climbs']}"
        )

    a = doc["laws_alternated"]
    print(
        f"laws alternated ({a['rounds']} rounds, one step, mu 0.6): seed "
        f"{a['seed_cpu_ms']['median']:.1f} ms, tyre {a['tyre_over_seed']['median']:.2f} x, "
        f"servo {a['servo_over_seed']['median']:.2f} x (CPU, median of the pairs)"
    )
    t = throughput
    print(
        f"throughput: {t['designs']} designs x {t['stairs']} stairs, {t['cpu_per_climb_ms']:.1f} "
        f"ms CPU a climb ({t['climbed']} of {t['climbs']} climbed); 10,000 x 10 on 2 cores: "
        f"{t['hours_10k_x_10_on_2_cores']:.2f} h"
    )


def _laws_alternated(rounds: int) -> dict:
    """The speed laws' cost against the seed law's: the 150/260 mm step at mu 0.6 by each law
    in turn, ``rounds`` times, in CPU time; the ratios pair by pair (they hold when the
    machine's speed drifts, as separate runs' medians do not)."""
    design, profile = load_wmr("stair_wmr_optimized"), StairProfile(0.15, 0.26, 1, 0.8, 0.005)
    laws = ("seed", "tyre", "servo")
    cpu = {law: [] for law in laws}
    for law in laws:
        march(design, profile, 0.6, law=law)  # warm-up
    for _ in range(rounds):
        for law in laws:
            c0 = time.process_time()
            march(design, profile, 0.6, law=law)
            cpu[law].append(1e3 * (time.process_time() - c0))
    out: dict = {"rounds": rounds}
    for law in laws:
        out[f"{law}_cpu_ms"] = {"median": statistics.median(cpu[law]), "best": min(cpu[law])}
        if law != "seed":
            ratios = [a / b for a, b in zip(cpu[law], cpu["seed"], strict=True)]
            out[f"{law}_over_seed"] = {
                "median": statistics.median(ratios), "range": [min(ratios), max(ratios)]
            }  # fmt: skip
    return out


def _throughput(designs: int) -> dict:
    """CPU time of :func:`evaluate_design` over random designs and 10 single steps."""
    base = load_wmr("stair_wmr_optimized")
    bounds = default_bounds(base)
    rng = np.random.default_rng(7)
    cases = robust_cases(base.R)[::4][:10]  # 10 of the 45 single steps, every riser and mu
    climbs = climbed = 0
    c0 = time.process_time()
    for _ in range(designs):
        x = {name: float(rng.uniform(*span)) for name, span in bounds.items()}
        info = evaluate_design(x, base, cases).info
        climbs += len(cases)
        climbed += len(cases) - int(info.get("failed_cases", len(cases)))
    cpu = time.process_time() - c0
    per_climb = cpu / climbs
    return {
        "designs": designs,
        "stairs": len(cases),
        "climbs": climbs,
        "climbed": climbed,
        "cpu_s": cpu,
        "cpu_per_climb_ms": 1e3 * per_climb,
        "hours_10k_x_10_on_2_cores": per_climb * 10_000 * 10 / 2 / 3600,
    }


if __name__ == "__main__":
    main()
