"""Benchmark: the gait-cycle analysis of 1,000 hexapod tripod instants (figures, not assertions).

For flat ground and the wavy terrain, the median over several runs of

* ``plan_gait`` (supports, foot targets, base path);
* ``analyse_plan``, batched (the default) and one instant at a time (``batched=False``);
* the stages of the batched analysis: leg inverse kinematics and forward kinematics, contact
  frames on the terrain, forces (flexibility method), residuals and margins per support set,
  joint loads and torques, and building the ``GaitInstant`` objects (the private functions of
  :mod:`legforce.gait.batch`, called in the order ``analyse_plan`` calls them);

and ``legforce gait hexapod --terrain flat --gait tripod --instants 1000 -o DIR`` end to end in a
fresh process (imports, analysis, ``gait.json``, ``gait.csv`` and the two plots): wall time and
peak resident memory.

Run: ``python bench/bench_gait.py``; writes ``bench/results/gait.json``.
"""

from __future__ import annotations

import json
import platform
import statistics
import sys
import tempfile
import time
from functools import partial
from pathlib import Path

import numpy as np
from probe import fresh_process

import legforce.gait.batch as gb
from legforce import load_robot, load_terrain
from legforce.gait import GaitParameters, analyse_plan, plan_gait
from legforce.robot.joint_loads import split_wrench

RESULTS = Path(__file__).parent / "results" / "gait.json"
INSTANTS = 1000


def median_time(fn, repeat: int) -> tuple[float, float]:
    """Median and smallest wall time of ``fn`` over ``repeat`` runs after a warm-up [s]."""
    fn()
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times), min(times)


def stages(robot, surface, plan) -> dict[str, float]:
    """Time of each stage of the batched analysis over the whole plan [s] (one run)."""
    model = gb.batch_model(robot)
    index = np.arange(len(plan.times_s))
    names = ("kinematics (IK, FK, centre of mass)", "contact frames",
             "forces, residuals, margins", "joint loads and torques",
             "GaitInstant objects")  # fmt: skip
    out = dict.fromkeys(names, 0.0)
    for chunk in np.array_split(index, int(np.ceil(len(index) / gb.CHUNK))):
        marks = [time.perf_counter()]
        kin = gb._place(model, plan, chunk)
        marks.append(time.perf_counter())
        contacts = gb._contacts(model, surface, kin.feet_m)
        marks.append(time.perf_counter())
        support = plan.support[kin.rows]
        statics = gb._Statics.empty(*support.shape)
        for mask in np.unique(support, axis=0):
            rows = np.flatnonzero(np.all(support == mask, axis=1))
            gb._support_set(model, surface, kin, rows, np.flatnonzero(mask), contacts, statics)
        marks.append(time.perf_counter())
        gravity = np.einsum("mji,j->mi", kin.rotation, surface.gravity)
        forces_base = np.einsum("mji,mfj->mfi", kin.rotation, statics.forces)
        force, moment = model.chains.static_wrenches(kin.poses, forces_base, gravity)
        parts = np.stack(split_wrench(force, moment, kin.poses.joint_axis), axis=-1)
        marks.append(time.perf_counter())
        gb._instants(model, surface, plan, kin, contacts, statics, parts, statics.good)
        marks.append(time.perf_counter())
        for name, start, stop in zip(names, marks, marks[1:], strict=False):
            out[name] += stop - start
    return out


def main() -> None:
    robot = load_robot("hexapod")
    results: dict[str, object] = {
        "machine": f"{platform.machine()} Python {platform.python_version()}",
        "numpy": np.__version__,
        "date": time.strftime("%Y-%m-%d"),
        "instants": INSTANTS,
    }
    with tempfile.TemporaryDirectory() as folder:
        command = [sys.executable, "-m", "legforce", "gait", "hexapod", "--terrain", "flat",
                   "--gait", "tripod", "--instants", str(INSTANTS), "-o", folder]  # fmt: skip
        wall, rss = fresh_process(command, repeats=5)
    results["cli_gait_flat_wall_s"], results["cli_gait_flat_peak_rss_mb"] = wall, rss
    for terrain in ("flat", "wavy"):
        surface = load_terrain(terrain)
        params = GaitParameters(instants=INSTANTS)
        plan = plan_gait(robot, surface, "tripod", params)
        row: dict[str, object] = {}
        row["plan_gait_s"] = median_time(partial(plan_gait, robot, surface, "tripod", params), 7)[0]
        batched, fastest = median_time(partial(analyse_plan, robot, surface, plan), 9)
        row["analyse_batched_s"], row["analyse_batched_min_s"] = batched, fastest
        runs = [stages(robot, surface, plan) for _ in range(7)]
        row["batched_stages_s"] = {k: statistics.median(r[k] for r in runs) for k in runs[0]}
        one = partial(analyse_plan, robot, surface, plan, batched=False)
        row["analyse_one_at_a_time_s"] = median_time(one, 3)[0]
        row["speed_up"] = row["analyse_one_at_a_time_s"] / batched
        results[f"hexapod_tripod_{terrain}"] = row

    RESULTS.parent.mkdir(exist_ok=True)
    RESULTS.write_text(json.dumps(results, indent=2) + "\n")
    print(f"hexapod tripod gait, {INSTANTS} instants (median of runs)")
    for terrain in ("flat", "wavy"):
        row = results[f"hexapod_tripod_{terrain}"]
        print(f"  {terrain}: plan_gait {row['plan_gait_s']:.3f} s, analysis batched "
              f"{row['analyse_batched_s']:.3f} s, one at a time "
              f"{row['analyse_one_at_a_time_s']:.2f} s ({row['speed_up']:.0f}x)")  # fmt: skip
        for stage, seconds in row["batched_stages_s"].items():
            print(f"      {stage:<38} {1e3 * seconds:7.1f} ms")
    print(f"  legforce gait ... --instants {INSTANTS} end to end: {wall:.2f} s wall, {rss:.0f} MB")


if __name__ == "__main__":
    main()
