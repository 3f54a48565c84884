"""Benchmark: ``legforce view`` scenes (figures, not assertions).

Times building the scene and its page (:func:`legforce.view.build_scene`,
:func:`legforce.view.page_html`) from solved stances, outside the placement and force solve:
the hexapod on rubble and on the saddle (one stance), the hexapod's tripod gait on flat ground
(48 instants, analysed once outside the timing), and, where the robot library is installed,
Go1 on wavy ground with its URDF meshes (the first call reads and thins the meshes, 680,000
triangles; later calls in the process reuse them) and without. Also the page's size.

Run: ``python bench/bench_view.py [--rounds N]``; writes ``bench/results/view.json``.
"""

from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path

from timing import time_rounds

from legforce import load_robot, load_terrain
from legforce.core.library import data_package_available
from legforce.forces import solve
from legforce.gait import GaitParameters, analyse_plan, plan_gait
from legforce.stance.placement import place
from legforce.view import build_scene, frame_input_of_instant, frame_input_of_solution, page_html
from legforce.view import meshes as view_meshes

RESULTS = Path(__file__).with_name("results") / "view.json"


def _stance_case(robot_name: str, terrain_name: str, rounds: int, meshes: bool = True) -> dict:
    robot, surface = load_robot(robot_name), load_terrain(terrain_name)
    placement = place(robot, surface)
    frames = [frame_input_of_solution(placement, solve(placement, "flexibility"))]
    figures = time_rounds(
        lambda: page_html(build_scene(robot, surface, frames, "bench", meshes=meshes)), rounds
    )
    figures["page_kB"] = (
        len(page_html(build_scene(robot, surface, frames, "b", meshes=meshes))) / 1e3
    )
    return figures


def _gait_case(rounds: int) -> dict:
    robot, surface = load_robot("hexapod"), load_terrain("flat")
    plan = plan_gait(robot, surface, "tripod", GaitParameters())
    instants = analyse_plan(robot, surface, plan, "flexibility")
    frames = [frame_input_of_instant(i, "flexibility") for i in instants]
    figures = time_rounds(lambda: page_html(build_scene(robot, surface, frames, "bench")), rounds)
    figures["instants"] = len(frames)
    figures["page_kB"] = len(page_html(build_scene(robot, surface, frames, "b"))) / 1e3
    return figures


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=5)
    args = parser.parse_args()
    load_before = os.getloadavg()
    cases = {
        "hexapod on rubble, one stance": _stance_case("hexapod", "rubble", args.rounds),
        "hexapod on saddle, one stance": _stance_case("hexapod", "saddle", args.rounds),
        "hexapod tripod gait on flat, 48 instants": _gait_case(args.rounds),
    }
    if data_package_available("example-robot-data"):
        view_meshes._READ.clear()
        robot, surface = load_robot("go1"), load_terrain("wavy")
        placement = place(robot, surface)
        frames = [frame_input_of_solution(placement, solve(placement, "flexibility"))]
        start = time.perf_counter()
        page = page_html(build_scene(robot, surface, frames, "bench"))
        first_ms = 1e3 * (time.perf_counter() - start)
        again = _stance_case("go1", "wavy", args.rounds)
        again["first_call_ms"] = first_ms
        again["page_kB"] = len(page) / 1e3
        cases["go1 on wavy with URDF meshes, one stance"] = again
        cases["go1 on wavy, --no-meshes"] = _stance_case("go1", "wavy", args.rounds, meshes=False)
    out = {
        "cores": os.cpu_count(),
        "load_before": list(load_before),
        "load_after": list(os.getloadavg()),
        "rounds": args.rounds,
        "cases": cases,
    }
    RESULTS.parent.mkdir(exist_ok=True)
    RESULTS.write_text(json.dumps(out, indent=2) + "\n")
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
