"""The march's verdicts against MuJoCo's over the contact range on held-out stairs (issue 26).

``python tools/scan_wmr_heldout.py [COUNT]``: ``COUNT`` (default 10) seeded random stairs of the
held-out grid (risers 2-3.8 R, treads 200-340 mm, mu 0.5-0.9; single steps and three-step
flights in turn) for the shipped design ``robots/stair_wmr_optimized.yaml``: the march's verdict
with the seed's law (the design's ``drive: torque``), the servo law and the tyre law, beside
MuJoCo's (speed-driven wheels) at every setting of ``wmr simulate --robust`` and the largest
chatter. About 25 s of CPU per stair.
"""

from __future__ import annotations

import sys
import time

import numpy as np

from legforce.wmr.climb import StairCase
from legforce.wmr.design import load_wmr
from legforce.wmr.march import march
from legforce.wmr.robust_sim import simulate_robust


def main(count: int = 10) -> None:
    design = load_wmr("stair_wmr_optimized")
    rng = np.random.default_rng(26)
    start = time.process_time()
    for i in range(count):
        case = StairCase(
            float(rng.uniform(2.0, 3.8) * design.R),
            float(rng.uniform(0.20, 0.34)),
            float(rng.uniform(0.5, 0.9)),
            1 if i % 2 else 3,
        )
        laws = {law: march(design, case.profile(), case.mu, law=law).climbs
                for law in ("seed", "servo", "tyre")}  # fmt: skip
        robust = simulate_robust(design, case.profile(), mu=case.mu)
        chatter = max(run.chatter_per_s for run in robust.runs)
        outcomes = ", ".join(run.outcome for run in robust.runs)
        print(
            f"{case}, {case.steps} step(s): march seed {laws['seed']}, servo {laws['servo']}, "
            f"tyre {laws['tyre']} | MuJoCo {'climbs' if robust.climbs else 'does not climb'} "
            f"({outcomes}; chatter at most {chatter:.1f}/s)",
            flush=True,
        )
    print(f"{time.process_time() - start:.0f} s of CPU")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 10)
