"""The design problem of the stair WMR: variables, bounds, constraints and objectives.

Variables: the linkage lengths ``L1`` .. ``L12`` (the wheel radius ``R``, the masses and ``mu``
stay those of the base design). ``theta_max`` is not free: eq. (23) gives it for the target
stair, ``theta_max = theta1_max - theta_b(theta1_max)`` with ``theta1_max = asin((H - R) / L12)``,
the link-1 angle at which wheel 1's axle reaches the step edge in state 1.

Constraints (``violation`` > 0 when broken): the four-bar assembles in state 1 up to
``theta1_max``, every modelled state is reached, no configuration over-rotates the pin
(sticking), and no wheel's normal force is negative (lift-off; the violation grows with the
negative normal forces, summed over the sampled configurations, over the half weight).
Objectives (maximised): OF1 .. OF4 of :mod:`legforce.wmr.climb`.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from legforce.errors import InputError
from legforce.terrain.stair_profile import StairProfile
from legforce.wmr.climb import climb
from legforce.wmr.design import WmrDesign
from legforce.wmr.kinematics import STATES, solve_configuration
from legforce.wmr.optimize import Evaluation

__all__ = ["DESIGN_VARIABLES", "default_bounds", "design_from", "evaluate_design", "theta_max_eq23"]

DESIGN_VARIABLES = tuple(f"L{k}" for k in range(1, 13))


def default_bounds(base: WmrDesign, spread: float = 0.35) -> dict[str, tuple[float, float]]:
    """``L_k`` within ``(1 -+ spread)`` of the base design (``+-0.05 m`` around a zero value)."""
    bounds = {}
    for name in DESIGN_VARIABLES:
        value = base.L[int(name[1:])]
        span = abs(value) * spread if value != 0 else 0.05
        bounds[name] = (value - span, value + span)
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


def design_from(x: dict[str, float], base: WmrDesign, profile: StairProfile) -> WmrDesign:
    """The design of variables ``x`` with ``theta_max`` from eq. (23)."""
    design = base.replace(**x)
    return replace(design, theta_max=theta_max_eq23(design, profile))


def evaluate_design(x: dict[str, float], base: WmrDesign, profile: StairProfile) -> Evaluation:
    """Objectives OF1..OF4 [N] and the constraint violation of the design ``x`` (picklable with
    :func:`functools.partial` for a process pool)."""
    try:
        design = design_from(x, base, profile)
    except InputError as exc:
        return Evaluation((np.nan,) * 4, violation=10.0, info={"failure": str(exc)})
    result = climb(design, profile)
    unreached = sum(not scan.reached and scan.skipped is None for scan in result.scans)
    sticking = sum(kind == "sticking" for scan in result.scans for kind in scan.failure_kinds)
    lift = (
        sum(
            max(0.0, -min(normal for _, normal in f.contact.values()))
            for scan in result.scans
            for f in scan.forces
        )
        / design.half_weight
    )
    violation = float(unreached + sticking + lift)
    objectives = tuple(float(v) if np.isfinite(v) else np.nan for v in result.objectives)
    if violation == 0 and not all(np.isfinite(objectives)):
        violation = 1.0
    info = {
        "theta_max_deg": float(np.degrees(design.theta_max)),
        "climbs": result.climbs,
        "first_failure": result.first_failure,
    }
    return Evaluation(objectives, violation=violation, info=info)
