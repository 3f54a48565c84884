"""Benchmark: leg sizing of the shipped hexapod (figures, not assertions).

``size_robot`` (the fixed point: every stance re-solved per iteration) on flat ground for the
placed stance (continuous, catalogue, ``--mass from-section``, a 2 mm deflection limit) and for
every instant of a 48-instant tripod gait; the stances are placed once, outside the timing;
and ``legforce size`` end to end (fresh process): wall time and peak resident memory. Each
case also records its iterations and the robot mass before and after.

Run: ``python bench/bench_size.py``; writes ``bench/results/size.json``.
"""

from __future__ import annotations

import argparse
import json
import platform
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from probe import fresh_process

from legforce import load_robot, load_terrain, place
from legforce.cli.gait import gait_stances
from legforce.core.description import load_yaml
from legforce.core.library import resolve
from legforce.design.sizing import SizingOptions, SizingStance, size_robot
from legforce.sections.catalogue import load_catalogue
from legforce.sections.materials import material

RESULTS = Path(__file__).resolve().parent / "results" / "size.json"
INSTANTS = 48


def median_time(fn, repeat: int) -> tuple[float, object]:
    """Median wall time of ``fn`` over ``repeat`` runs after a warm-up [s], and its result."""
    result = fn()
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times), result


def gait_args() -> argparse.Namespace:
    return argparse.Namespace(
        gait="tripod", instants=INSTANTS, steps=1, step_length=0.10, step_height=0.04,
        duty=None, speed=0.05, base_height=None, body_shift=None, shift_margin=None, tilt=None,
    )  # fmt: skip


def main() -> None:
    path = resolve("hexapod", "robots")
    document = load_yaml(path)
    robot, flat = load_robot("hexapod"), load_terrain("flat")
    placed = [SizingStance("stance", place(robot, flat))]
    gait, failed = gait_stances(gait_args(), robot, flat)
    assert not failed, failed
    alu = material("aluminium-6061-t6")
    catalogue = load_catalogue("round_tubes")
    cases = {
        "stance_continuous": (placed, SizingOptions(alu, 2.0)),
        "stance_catalogue": (placed, SizingOptions(alu, 2.0, catalogue=catalogue)),
        "stance_from_section": (placed, SizingOptions(alu, 2.0, mass_from_section=True)),
        "stance_deflection_2mm": (placed, SizingOptions(alu, 2.0, max_deflection_m=0.002)),
        f"tripod_{INSTANTS}_instants": (gait, SizingOptions(alu, 2.0)),
    }  # fmt: skip
    results: dict[str, object] = {
        "machine": f"{platform.machine()} Python {platform.python_version()}",
        "numpy": np.__version__,
        "date": time.strftime("%Y-%m-%d"),
    }
    for name, (stances, options) in cases.items():
        seconds, result = median_time(
            lambda s=stances, o=options: size_robot(document, s, o, str(path), path.parent), 5
        )
        results[name] = {
            "size_robot_s": seconds,
            "stances": len(stances),
            "iterations": result.iterations,
            "mass_before_kg": result.mass_before_kg,
            "mass_after_kg": result.mass_after_kg,
            "sections_mm": {
                s.key: [1e3 * v for v in s.section_after["dimensions_m"].values()]
                for s in result.segments
                if s.section_after is not None
            },
            "least_safety": {s.key: s.safety_after for s in result.segments if s.sized},
        }
    with tempfile.TemporaryDirectory() as folder:
        command = [sys.executable, "-m", "legforce", "size", "hexapod", "--terrain", "flat",
                   "--material", "aluminium-6061-t6", "--shape", "tube", "--safety", "2",
                   "-o", folder]  # fmt: skip
        wall, rss = fresh_process(command, repeats=5)
    results["cli_size_flat_wall_s"], results["cli_size_flat_peak_rss_mb"] = wall, rss
    RESULTS.parent.mkdir(exist_ok=True)
    RESULTS.write_text(json.dumps(results, indent=2) + "\n")
    print("hexapod leg sizing, aluminium-6061-t6 tubes, safety 2 (median of 5 runs)")
    for name in cases:
        row = results[name]
        print(f"  {name:<24} {row['stances']:>3} stance(s) {row['iterations']:>2} iterations "
              f"{row['size_robot_s']:.3f} s, mass {row['mass_before_kg']:.3f} -> "
              f"{row['mass_after_kg']:.3f} kg, {row['sections_mm']}")  # fmt: skip
    print(f"  legforce size ... end to end: {wall:.2f} s wall, {rss:.0f} MB")


if __name__ == "__main__":
    main()
