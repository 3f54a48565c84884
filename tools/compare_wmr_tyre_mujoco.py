"""MuJoCo against the drive, servo and tyre laws' marches on a few stairs (issue 26, item 2).

``python tools/compare_wmr_tyre_mujoco.py [--stiffness 3e3,3e4,3e5] [CASE ...]``, a case
``RISER_MM/TREAD_MM/MU/STEPS`` (default: the 150/260 mm step at mu 0.6 on the test's stair,
then robust-set stairs). For each: MuJoCo's outcome (``legforce.wmr.simulate.simulate``, the
shipped design ``robots/stair_wmr_optimized.yaml``), each march's verdict, and the normal-force
agreement over the compared slow samples (``compare`` with ``march_reference``): the worst
relative error and the count. About 5 s of CPU per MuJoCo step.
"""

from __future__ import annotations

import sys
import time

from legforce.terrain.stair_profile import StairProfile
from legforce.wmr.climb import StairCase
from legforce.wmr.design import load_wmr
from legforce.wmr.march import march
from legforce.wmr.sim_compare import compare, march_reference
from legforce.wmr.simulate import simulate

DEFAULT_CASES = (
    "test",
    "137.5/220/0.6/1",
    "112.5/260/0.8/1",
    "150/300/0.6/3",
    "150/260/0.6/3",
    "150/300/0.7/3",
)


def _profile(case: str) -> tuple[StairProfile, float]:
    if case == "test":  # the stair of tests/test_wmr_simulate.py
        return StairProfile(0.15, 0.26, 1, 0.8, 0.005), 0.6
    riser, tread, mu, steps = case.split("/")
    stair = StairCase(float(riser) / 1e3, float(tread) / 1e3, float(mu), int(steps))
    return stair.profile(), stair.mu


def main(argv: list[str]) -> int:
    stiffnesses = [3e3, 3e4, 3e5]
    if "--stiffness" in argv:
        i = argv.index("--stiffness")
        stiffnesses = [float(v) for v in argv[i + 1].split(",")]
        argv = argv[:i] + argv[i + 2 :]
    design = load_wmr("stair_wmr_optimized")
    for case in argv or DEFAULT_CASES:
        profile, mu = _profile(case)
        started = time.perf_counter()
        result = simulate(design.replace(mu=mu), profile, steps=profile.steps)
        seconds = time.perf_counter() - started
        o = result.outcome
        print(f"{case}: MuJoCo {o['result']} at {o['t_s']:.1f} s ({seconds:.1f} s CPU)")
        laws = [("drive", {}), ("servo", {})]
        laws += [("tyre", {"stiffness_N_per_m": k}) for k in stiffnesses]
        for law, options in laws:
            climb = march(design, profile, mu, law=law, **options)
            verdict = "climbs" if climb.climbs else f"fails ({climb.failure.kind})"
            got = compare(result, march_reference(design, profile, mu, law=law, **options))
            worst = got["worst_rel_error"]
            text = "-" if worst is None else f"{100 * worst:.1f} %"
            medians = [w["median_rel_error"] for w in got["wheels"].values()]
            median = f"{100 * max(medians):.1f} %" if medians else "-"
            name = law if not options else f"tyre {options['stiffness_N_per_m']:.0e}"
            print(
                f"  {name:10s} march {verdict:14s} worst {text:>8s}, largest median per wheel "
                f"{median:>7s}, over {got['compared']}"
            )
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
