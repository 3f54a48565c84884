"""The design problem of the stair WMR: variables, bounds, constraints and objectives.

Variables: the linkage lengths ``L1`` .. ``L12`` and the pin limit ``theta_max`` [deg] (the wheel
radius ``R`` and the masses stay those of the base design). Eq. (23) gives the seed's
``theta_max`` for one stair (:func:`theta_max_eq23`); over a robust set of stairs it is a bound,
not a target, so legforce lets the optimiser choose it.

Evaluated over a set of stairs (:func:`legforce.wmr.climb.robust_cases`), each climbed by the
quasi-static march. Constraint (``violation`` > 0 when broken): the robot climbs every stair of
the set; the violation sums, over the stairs it fails, ``1 +`` the part of the stair's travel
it did not make, so that an optimiser is guided towards designs that get further. Objectives
(maximised): the worst-case OF1 .. OF4 over the set (:mod:`legforce.wmr.climb`), a contact set
that never occurs counting as :data:`UNCONSTRAINED_MARGIN_N`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace

import numpy as np

from legforce.core.errors import InputError
from legforce.terrain.stair_profile import StairProfile
from legforce.wmr.climb import StairCase, objectives
from legforce.wmr.design import WmrDesign
from legforce.wmr.kinematics import STATES, solve_configuration
from legforce.wmr.march import march
from legforce.wmr.optimize import Evaluation

__all__ = [
    "DESIGN_VARIABLES",
    "default_bounds",
    "design_from",
    "evaluate_design",
    "theta_max_eq23",
]

DESIGN_VARIABLES = (*(f"L{k}" for k in range(1, 13)), "theta_max")
#: the objective value of a dominant state that does not occur on any stair of the set [N]
UNCONSTRAINED_MARGIN_N = 1000.0
#: bounds of theta_max [deg]
THETA_MAX_BOUNDS_DEG = (10.0, 85.0)


def default_bounds(base: WmrDesign, spread: float = 0.35) -> dict[str, tuple[float, float]]:
    """``L_k`` within ``(1 -+ spread)`` of the base design (``+-0.05 m`` around a zero value);
    ``theta_max`` [deg] within ``(1 -+ spread)`` of the base's, inside
    :data:`THETA_MAX_BOUNDS_DEG`."""
    bounds = {}
    for name in DESIGN_VARIABLES[:12]:
        value = base.L[int(name[1:])]
        span = abs(value) * spread if value != 0 else 0.05
        bounds[name] = (value - span, value + span)
    theta = float(np.degrees(base.theta_max))
    low, high = THETA_MAX_BOUNDS_DEG
    low, high = min(low, theta), max(high, theta)  # the base design is always inside
    bounds["theta_max"] = (max(low, theta * (1 - spread)), min(high, theta * (1 + spread)))
    return bounds


def theta_max_eq23(design: WmrDesign, profile: StairProfile) -> float:
    """``theta_max`` [rad] of eq. (23) for the profile's riser height.

    Raises
    ------
    InputError
        Wheel 1 cannot reach the step edge (``H - R > L12``) or the linkage does not assemble there.
    """
    ratio = (profile.riser_height_m - design.R) / design.L[12]
    if not -1.0 < ratio < 1.0:
        raise InputError(
            f"eq. (23): (H - R) / L12 = {ratio:.3g}: wheel 1 cannot reach the step edge"
        )
    theta1_max = float(np.arcsin(ratio))
    pose = solve_configuration(design, profile, STATES["1"], theta1_max, check_domain=False)
    return theta1_max - pose.theta_b


def design_from(x: dict[str, float], base: WmrDesign) -> WmrDesign:
    """The design of variables ``x`` (``theta_max`` in degrees)."""
    lengths = {k: v for k, v in x.items() if k != "theta_max"}
    design = base.replace(**lengths)
    if "theta_max" in x:
        design = replace(design, theta_max=float(np.radians(x["theta_max"])))
    return design


def _unfinished(result, case: StairCase) -> float:
    """The part [0, 1] of the stair's travel a failed climb did not make: wheel 3's axle from
    its start to the last riser (plus R)."""
    start = result.samples[0].q[0]
    goal = case.profile().riser_s(case.steps - 1) + result.design.R
    done = (result.samples[-1].q[0] - start) / (goal - start)
    return float(np.clip(1.0 - done, 0.0, 1.0))


def evaluate_design(
    x: dict[str, float],
    base: WmrDesign,
    cases: Sequence[StairCase],
    stop_at_first_failure: bool = False,
) -> Evaluation:
    """Worst-case objectives OF1..OF4 [N] over ``cases`` and the constraint violation of the
    design ``x`` (picklable with :func:`functools.partial` for a process pool). With
    ``stop_at_first_failure`` the cases after the first failed one are not climbed and count
    as failed (a cheaper screen for a search; the violation still orders designs by how far
    they got)."""
    design = design_from(x, base)
    worst = dict.fromkeys(("OF1", "OF2", "OF3", "OF4"), UNCONSTRAINED_MARGIN_N)
    violation, failures = 0.0, []
    for n, case in enumerate(cases):
        if failures and stop_at_first_failure:
            violation += 2.0 * (len(cases) - n)
            break
        try:
            result = march(design, case.profile(), case.mu)
        except InputError as exc:
            return Evaluation(
                (np.nan,) * 4, violation=10.0 * len(cases), info={"failure": str(exc)}
            )
        for name, value in objectives(result).items():
            worst[name] = min(worst[name], value)
        if not result.climbs:
            violation += 1.0 + _unfinished(result, case)
            failure = result.failure
            failures.append(f"{case}: " + (failure.kind if failure else "did not arrive"))
    values = tuple(float(v) for v in worst.values())
    if not all(np.isfinite(values)):
        violation = max(violation, 1.0)
    info = {
        "theta_max_deg": float(np.degrees(design.theta_max)),
        "climbs": not failures,
        "cases": len(cases),
        "failures": failures[:5],
        "failed_cases": len(failures),
    }
    return Evaluation(values, violation=violation, info=info)
