"""Climb the robust set with the tyre law at several tyre stiffnesses (and the drive law).

``python tools/scan_wmr_tyre.py [DESIGN] [--steps 1,3] [--stiffness 3e3,3e4,3e5]``: for every
stair of the robust set (``legforce.wmr.climb.robust_cases``: risers 2-3 R, treads 0.22-0.30 m,
mu 0.6-0.8) the march with ``law="drive"`` and with ``law="tyre"`` at each stiffness; prints
per law the climbs, the failures by kind, the poses outside a cone
(``Climb.cone_violations``) and the stairs whose verdict changes with the stiffness.
"""

from __future__ import annotations

import collections
import sys
import time

from legforce.wmr.climb import robust_cases
from legforce.wmr.design import load_wmr
from legforce.wmr.march import march


def _option(argv: list[str], name: str, default: str) -> str:
    return argv[argv.index(name) + 1] if name in argv else default


def main(argv: list[str]) -> int:
    names = [
        a
        for i, a in enumerate(argv)
        if not a.startswith("--") and (i == 0 or not argv[i - 1].startswith("--"))
    ]
    design = load_wmr(names[0] if names else "stair_wmr_optimized")
    steps_list = [int(v) for v in _option(argv, "--steps", "1,3").split(",")]
    stiffnesses = [float(v) for v in _option(argv, "--stiffness", "3e3,1e4,3e4,1e5,3e5").split(",")]
    laws = [("drive", None)] + [("tyre", k) for k in stiffnesses]
    for steps in steps_list:
        cases = robust_cases(design.R, steps=steps)
        verdicts: dict[str, list[bool]] = collections.defaultdict(list)
        for law, k in laws:
            name = law if k is None else f"tyre {k:.0e}"
            started = time.perf_counter()
            kinds: collections.Counter = collections.Counter()
            outside = 0
            for case in cases:
                extra = {} if k is None else {"stiffness_N_per_m": k}
                result = march(design, case.profile(), case.mu, law=law, **extra)
                verdicts[name].append(result.climbs)
                outside += len(result.cone_violations())
                if not result.climbs:
                    kinds[result.failure.kind if result.failure else "?"] += 1
            seconds = time.perf_counter() - started
            print(
                f"{steps} step(s) {name:10s} climbs {sum(verdicts[name]):2d}/{len(cases)}  "
                f"failures {dict(kinds)}  poses outside a cone {outside}  {seconds:.1f} s"
            )
        tyre = [n for n in verdicts if n.startswith("tyre")]
        flips = [
            str(case) for i, case in enumerate(cases) if len({verdicts[n][i] for n in tyre}) > 1
        ]
        print(f"{steps} step(s): verdict changes with the stiffness on {len(flips)}: {flips}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
