"""Climb the robust set with the stair WMR and list every accepted pose outside a friction cone.

For ``robots/stair_wmr_optimized.yaml`` (or the design given) on the stairs of ``legforce wmr
robust`` (risers 2, 2.25, 2.5, 2.75, 3 R; treads 0.22, 0.26, 0.30 m; mu 0.6, 0.7, 0.8; one
and three steps): the march with the seed's law (redistribution on, the default) and with the
drive law (``law="drive"``). For each climb the verdict, and every accepted pose where a
contact has ``|F| > mu N + tol`` or ``N < -tol`` (``tol`` = :data:`CONE_TOL_REL` of the half
weight; :meth:`legforce.wmr.march.Climb.cone_violations`): poses the verdict passed through
that the friction cones do not allow (a failed climb's last pose, where a set entered already
slipping is reported, is counted apart). Ends with the counts per law and step count.

With ``--random N``: instead, N random designs and stairs (seeded, ``--seed S``, default 13):
lengths within 15 % of one of the baseline, the state-driven fixture and the shipped design,
``theta_max`` 20-85 deg, risers 0.10-0.165 m, treads 0.22-0.30 m, one or two steps, nosing 0 or
5 mm, mu 0.6-0.8; each climbed with both laws.

Usage::

    python tools/scan_wmr_cones.py [DESIGN] [--quiet]
    python tools/scan_wmr_cones.py --random 120 [--seed 13] [--quiet]
"""

from __future__ import annotations

import sys
import time

import numpy as np

from legforce.core.errors import InputError
from legforce.terrain.stair_profile import StairProfile
from legforce.wmr.climb import robust_cases
from legforce.wmr.design import load_wmr
from legforce.wmr.march import march
from legforce.wmr.march_types import CONE_TOL_REL

BASES = ("stair_wmr", "tests/data/stair_wmr_state_driven.yaml", "stair_wmr_optimized")


def _report(label: str, result, quiet: bool) -> tuple[int, int, float, bool]:
    """Print one climb's verdict and poses outside a cone; ``(passed poses, climbs with any,
    worst excess [N], failure pose outside)``."""
    found = result.cone_violations()
    failure = result.failure
    verdict = (
        "climbs"
        if result.climbs
        else f"fails ({failure.kind} at {failure.progress_m:.4f} m, wheel {failure.wheel} on "
        f"{failure.face})"
    )
    # the failure's own pose (a set entered already slipping is reported there) is not a
    # pose the climb passed through
    last = len(result.samples) - 1 if failure is not None else None
    passed = [(i, j, w, e) for i, j, w, e in found if i != last]
    poses = sorted({i for i, *_ in passed})
    if not quiet or poses:
        print(f"{label}: {verdict}; {len(poses)} poses passed outside a cone")
    for i, j, what, excess in passed if not quiet else ():
        s = result.samples[i]
        c = s.contact_set.contacts[j]
        print(
            f"    pose {i:4d} at {s.progress_m:.4f} m {s.contact_set} (state {s.label}): {c} "
            f"{what} N={s.forces.normal_N[j]:.4g} F={s.forces.friction_N[j]:.4g}, out by "
            f"{excess:.4g} N"
        )
    worst = max((e for *_, e in passed), default=0.0)
    return len(poses), int(bool(poses)), worst, any(i == last for i, *_ in found)


def random_scan(n: int, seed: int, quiet: bool) -> int:
    rng = np.random.default_rng(seed)
    bases = [load_wmr(b) for b in BASES]
    totals = {law: [0, 0, 0, 0.0, 0, 0] for law in ("seed", "drive")}
    done = 0
    while done < n:
        base = bases[int(rng.integers(len(bases)))]
        lengths = {f"L{k}": base.L[k] * rng.uniform(0.85, 1.15) for k in range(1, 13)}
        theta = np.radians(rng.uniform(20.0, 85.0))
        riser, tread = rng.uniform(0.10, 0.165), rng.uniform(0.22, 0.30)
        steps, nosing, mu = int(rng.integers(1, 3)), float(rng.choice([0.0, 0.005])), 0.0
        mu = rng.uniform(0.6, 0.8)
        if lengths["L12"] >= lengths["L11"]:
            continue
        design = base.replace(theta_max=theta, **lengths)
        profile = StairProfile(riser, tread, steps, nosing_radius_m=nosing)
        label = (
            f"#{done} {base.name}*, theta_max {np.degrees(theta):.2f}, {1e3 * riser:.1f}/"
            f"{1e3 * tread:.0f} mm x{steps}, nosing {nosing:g}, mu {mu:.3f}"
        )
        try:
            results = {law: march(design, profile, mu, law=law) for law in totals}
        except InputError:
            continue
        done += 1
        for law, result in results.items():
            poses, bad, worst, at_failure = _report(f"{law:5s} {label}", result, quiet)
            t = totals[law]
            t[0] += result.climbs
            t[1] += bad
            t[2] += poses
            t[3] = max(t[3], worst)
            t[4] += at_failure
    print("law   climbs  climbs-passing-outside  poses-passed-outside  worst-excess[N]")
    for law, (climbed, bad, poses, worst, _, _) in totals.items():
        print(f"{law:5s} {climbed:3d}/{n}  {bad:22d}  {poses:20d}  {worst:15.4g}")
    return 0


def main(argv: list[str]) -> int:
    quiet = "--quiet" in argv
    if "--random" in argv:
        n = int(argv[argv.index("--random") + 1])
        seed = int(argv[argv.index("--seed") + 1]) if "--seed" in argv else 13
        return random_scan(n, seed, quiet)
    names = [a for a in argv if not a.startswith("--")]
    design = load_wmr(names[0] if names else "stair_wmr_optimized")
    print(
        f"design {design.name}; cone tolerance {CONE_TOL_REL:g} of the half weight "
        f"({CONE_TOL_REL * design.half_weight:.3g} N)"
    )
    totals = []
    for law in ("seed", "drive"):
        for steps in (1, 3):
            climbed = bad_climbs = bad_poses = at_failure = 0
            worst = 0.0
            started = time.perf_counter()
            cases = robust_cases(design.R, steps=steps)
            for case in cases:
                result = march(design, case.profile(), case.mu, law=law)
                climbed += result.climbs
                poses, bad, w, failed_outside = _report(
                    f"{law:5s} {steps} step(s) {case}", result, quiet
                )
                bad_climbs += bad
                bad_poses += poses
                worst = max(worst, w)
                at_failure += failed_outside
            seconds = time.perf_counter() - started
            totals.append(
                (law, steps, len(cases), climbed, bad_climbs, bad_poses, worst, at_failure, seconds)
            )
    print(
        "law   steps  climbs  climbs-passing-outside  poses-passed-outside  worst-excess[N]  "
        "failure-pose-outside  s"
    )
    for law, steps, n, climbed, bad, poses, worst, at_failure, seconds in totals:
        print(
            f"{law:5s} {steps:5d}  {climbed:2d}/{n}  {bad:22d}  {poses:20d}  {worst:15.4g}  "
            f"{at_failure:20d}  {seconds:.1f}"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
