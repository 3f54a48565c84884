"""Benchmark: stance placement (figures, not assertions).

Measures, for the hexapod: placements per second through the Python API on each shipped terrain,
and ``legforce place`` end to end (wall time and peak resident memory of a fresh process).
Writes ``bench/results/place.json`` and prints a table.

Run: ``python bench/bench_place.py``
"""

from __future__ import annotations

import json
import platform
import sys
import time
from pathlib import Path

from probe import fresh_process

import legforce
from legforce.core.library import list_shipped

RESULTS = Path(__file__).parent / "results" / "place.json"


def api_rate(robot: legforce.RobotModel, terrain: str, seconds: float = 1.0) -> float:
    surface = legforce.load_terrain(terrain)
    legforce.place(robot, surface)  # warm-up
    count, start = 0, time.perf_counter()
    while time.perf_counter() - start < seconds:
        legforce.place(robot, surface)
        count += 1
    return count / (time.perf_counter() - start)


def cli_end_to_end(terrain: str) -> tuple[float, float]:
    """``legforce place`` in a fresh process: best wall time [s], peak RSS [MB]."""
    return fresh_process(
        [sys.executable, "-m", "legforce", "place", "hexapod", "--terrain", terrain, "--json"]
    )


def main() -> None:
    # the CLI first, each terrain in a fresh process measured on its own
    cli = {t: cli_end_to_end(t) for t in ("slope-10deg", "rubble")}
    robot = legforce.load_robot("hexapod")
    rows = {t: {"placements_per_s": api_rate(robot, t)} for t in list_shipped("terrain")}
    for terrain, (wall, rss) in cli.items():
        rows[terrain].update({"cli_wall_s": wall, "cli_peak_rss_mb": rss})
    result = {
        "machine": f"{platform.machine()} Python {platform.python_version()}",
        "date": time.strftime("%Y-%m-%d"),
        "hexapod": rows,
    }
    RESULTS.parent.mkdir(exist_ok=True)
    RESULTS.write_text(json.dumps(result, indent=2) + "\n")
    print(f"{'terrain':<14} {'place/s':>9} {'CLI wall [s]':>13} {'CLI RSS [MB]':>13}")
    for name, row in rows.items():
        wall = f"{row['cli_wall_s']:.2f}" if "cli_wall_s" in row else ""
        rss = f"{row['cli_peak_rss_mb']:.0f}" if "cli_peak_rss_mb" in row else ""
        print(f"{name:<14} {row['placements_per_s']:>9.0f} {wall:>13} {rss:>13}")


if __name__ == "__main__":
    main()
