"""The climb of a stair (a step or a flight), its objectives over a robust set of stairs, and the
largest climbable riser: all from the quasi-static march of :mod:`legforce.wmr.march`.

**Objectives** (maximised). The seed's OF1..OF4 are friction margins of its kinetically dominant
states 1, 3, 7 and 10 (eq. 50 for OF1; OF2 "the force difference between N_W2 and F_W2" of state
3-2; OF3 and OF4 cut from the printed text). legforce reads them as *worst-case margins of the
dominant contact sets found by the march* [I]: OF1 = the smallest climbing margin ``mu N - F`` of
the samples labelled state 1 (wheel 1 against the riser), OF2 of those labelled 3-1 or 3-2
(wheel 2 against the riser), OF3 of state 7 (wheel 3 against the riser, wheel 2 lifted, the pin
at its stop) and OF4 of state 10 (wheel 3 against the riser, wheels 1 and 2 on the tread). Over
a set of stairs each objective is the smallest over the set; a contact set that never occurs on
any stair of the set does not constrain (``+inf``). Whether the robot climbs is a constraint,
not an objective.

**Robust set** (:func:`robust_cases`): by default risers from 2 R to 3 R (five heights), treads
0.22, 0.26 and 0.30 m, mu 0.6, 0.7 and 0.8: 45 stairs of one step, nosing radius 5 mm
(legforce's choice of a realistic range; the seed gives two stairs, 150/260 and 165/280 mm).
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace

import numpy as np

from legforce.core.progress import Progress, no_progress
from legforce.terrain.stair_profile import StairProfile
from legforce.wmr.design import WmrDesign, WmrPose
from legforce.wmr.march import Climb, march

__all__ = [
    "OBJECTIVE_STATES",
    "MaxStep",
    "StairCase",
    "climb",
    "climb_poses",
    "climb_to_dict",
    "drive_assumed",
    "max_step",
    "objectives",
    "riser_limit",
    "riser_scan",
    "robust_cases",
]

log = logging.getLogger(__name__)

#: the seed's objectives and the state labels whose climbing margins they take, with the wheel
OBJECTIVE_STATES: dict[str, tuple[tuple[str, ...], int]] = {
    "OF1": (("1",), 1),
    "OF2": (("3-1", "3-2"), 2),
    "OF3": (("7",), 3),
    "OF4": (("10",), 3),
}
#: default robust set: risers as multiples of R, treads [m], friction coefficients
ROBUST_RISERS_R = (2.0, 2.25, 2.5, 2.75, 3.0)
ROBUST_TREADS_M = (0.22, 0.26, 0.30)
ROBUST_MUS = (0.6, 0.7, 0.8)
#: nosing radius and first-riser position of the robust set's stairs [m]
ROBUST_NOSING_M = 0.005
ROBUST_START_M = 0.8


#: the quasi-static climb of a design over a stair: :func:`legforce.wmr.march.march`
climb = march

#: what a verdict of each friction law assumes of the wheels' drive (said in every verdict)
_ASSUMES = {
    "seed": "drive torque: a controller sets each wheel's torque (seed law, redistributed in the "
    "cones)",
    "drive": "drive speed: the wheels follow one rim speed, one rolling at a time (the drive law)",
    "tyre": "drive speed: the wheels follow one rim speed through compliant tyres, several may "
    "roll (the tyre law)",
    "servo": "drive speed: speed-controlled motors of finite gain, several wheels may roll (the "
    "servo law)",
}


def drive_assumed(design: WmrDesign, law: str | None = None) -> str:
    """The sentence a verdict of ``design`` by ``law`` (default: its drive's,
    :data:`~legforce.wmr.march.DRIVE_LAWS`) states about the wheels' drive; a law other than
    the design's drive's says so."""
    from legforce.wmr.march import DRIVE_LAWS

    own = DRIVE_LAWS[design.drive]
    law = own if law is None else law
    text = _ASSUMES[law]
    if law != own:
        text += f"; the design's own drive is {design.drive}"
    return text


def objectives(result: Climb) -> dict[str, float]:
    """OF1..OF4 [N] of one climb (module notes); ``+inf`` for a state that does not occur."""
    return {name: result.worst_margin(labels) for name, (labels, _) in OBJECTIVE_STATES.items()}


@dataclass(frozen=True)
class StairCase:
    """One stair of a robust set: riser and tread [m], friction coefficient, steps."""

    riser_m: float
    tread_m: float
    mu: float
    steps: int = 1

    def profile(self) -> StairProfile:
        return StairProfile(self.riser_m, self.tread_m, self.steps, ROBUST_START_M, ROBUST_NOSING_M)

    def __str__(self) -> str:
        return f"{1e3 * self.riser_m:.1f}/{1e3 * self.tread_m:.0f} mm, mu {self.mu:g}"


def robust_cases(
    R: float,
    risers_R: Sequence[float] = ROBUST_RISERS_R,
    treads_m: Sequence[float] = ROBUST_TREADS_M,
    mus: Sequence[float] = ROBUST_MUS,
    steps: int = 1,
) -> list[StairCase]:
    """The robust set of stairs (module notes) for a wheel radius ``R`` [m]."""
    return [
        StairCase(float(h * R), float(t), float(mu), steps)
        for h in risers_R
        for t in treads_m
        for mu in mus
    ]


# -- reports ------------------------------------------------------------------------------------
_TYRE_LAW = {
    "roll": "rolling (tyre elastic: F from equilibrium, |F| < mu N)",
    "push": "sliding, outrun by the drive (F = +mu N)",
    "brake": "sliding, dragged faster than the drive (F = -mu N)",
}


def tyre_lines(result: Climb) -> list[str]:
    """The tyre law's report: every pose where a tyre's status changes, with which wheels roll
    and which slide (the JSON's ``tyre`` block has every pose)."""
    lines, previous = [], None
    for sample in result.samples:
        tyre = sample.forces.tyre
        if tyre is None:
            status = "(linkage hanging: the seed's forces)"
        else:
            pairs = zip(sample.contact_set.contacts, tyre.status, strict=True)
            status = ", ".join(f"W{c.wheel} {s}" for c, s in pairs)
        if status != previous:
            if not lines:
                lines.append(f"  {'progress [m]':>12}  {'state':<5} tyres (roll | push | brake)")
            lines.append(f"  {sample.progress_m:>12.6f}  {sample.label:<5} {status}")
            previous = status
    return lines if any(s.forces.tyre is not None for s in result.samples) else []


def _law(sample, i: int) -> str:
    forces = sample.forces
    if forces.law == "cone":
        return "redistributed inside the friction cone (|F| <= mu N; largest smallest margin)"
    if forces.law in ("tyre", "servo"):
        return _TYRE_LAW[forces.tyre.status[i]]
    if forces.law == "drive":
        if i == forces.climber:
            return "rolling (F from equilibrium, margin mu N - |F|)"
        if forces.friction_N[i] >= 0:
            return "sliding, outrun by the drive (F = +mu N)"
        return "sliding, dragged faster than the drive (F = -mu N)"
    if forces.climber is None:
        return "rolling (F = 0: nothing resists)"
    if i == forces.climber:
        return "climbing (F from equilibrium, margin mu N - F)"
    if forces.thrust < 1.0:
        return f"driven at {forces.thrust:.4f} of mu N (the full thrust would over-drive)"
    return "driven at the Coulomb limit (F = mu N)"


def _sample_dict(sample) -> dict[str, object]:
    q = sample.q
    pts = sample.points
    contacts = []
    for i, contact in enumerate(sample.contact_set.contacts):
        contacts.append(
            {
                "wheel": contact.wheel,
                "face": contact.face.kind,
                "face_index": contact.face.index,
                "friction_law": _law(sample, i),
                "normal_N": float(sample.forces.normal_N[i]),
                "friction_N": float(sample.forces.friction_N[i]),
            }
        )
    climber = sample.climber
    return {
        "progress_m": sample.progress_m,
        "state": sample.label,
        "contacts": contacts,
        "stop_engaged": sample.contact_set.stop,
        "stop_moment_Nm": sample.forces.stop_moment_Nm,
        "climbing_wheel": None if climber is None else climber.wheel,
        "margin_N": None if climber is None else sample.forces.margin_N,
        "friction_law": sample.forces.law,
        # the drive law's rolling wheel (None with the seed's law)
        "rolling_wheel": sample.contact_set.roller,
        # the seed law's thrust fraction; None where the wheel torques are redistributed
        "thrust": None if sample.forces.law in ("cone", "tyre", "servo") else sample.forces.thrust,
        # the tyre law's per-contact status, deflection [m] and the common rim travel over
        # the increment from the previous pose [m] (None with the other laws)
        "tyre": None if sample.forces.tyre is None else sample.forces.tyre.to_dict(),
        "cone_margin_N": (sample.forces.cone_margin_N if sample.forces.law == "cone" else None),
        "x_C_m": float(q[0]),
        "y_C_m": float(q[1]),
        "theta1_rad": float(q[2]),
        "theta2_rad": float(q[3]),
        "theta3_rad": float(q[4]),
        "theta_b_rad": float(q[5]),
        "pin_angle_rad": sample.pin_angle,
        "G_m": [float(pts[7, 0]), float(pts[7, 1])],
        "P_m": [float(pts[3, 0]), float(pts[3, 1])],
        "pins_N": {k: [float(v) for v in sample.forces.pins_N[i]] for i, k in enumerate("PQRS")},
        "residual_N": sample.forces.residual_N,
        # the smallest gap to a face not touched; None when no face is within a wheel's reach
        "min_clearance_m": (
            sample.min_clearance_m if np.isfinite(sample.min_clearance_m) else None
        ),
    }


def _event_dict(event) -> dict[str, object]:
    return {
        "kind": event.kind,
        "progress_m": event.progress_m,
        "wheel": event.wheel,
        "face": None if event.face is None else event.face.kind,
        "face_index": None if event.face is None else event.face.index,
        "before": event.before,
        "after": event.after,
        "detail": event.detail,
        "failure": event.failure,
    }


def climb_to_dict(result: Climb, samples: bool = True) -> dict[str, object]:
    """The climb as JSON-ready data: units in the keys, angles in radians (``_rad``)."""
    p = result.profile
    failure = result.failure
    of = objectives(result)
    doc: dict[str, object] = {
        "design": result.design.name,
        "stair": {
            "riser_m": p.riser_height_m,
            "tread_m": p.tread_length_m,
            "steps": p.steps,
            "nosing_radius_m": p.nosing_radius_m,
            "first_riser_x_m": p.start_m,
        },
        "mu": result.mu,
        "theta_max_rad": result.design.theta_max,
        "drive": result.design.drive,
        "law": result.law,
        "verdict_assumes": drive_assumed(result.design, result.law),
        "climbs": result.climbs,
        "failure": None if failure is None else _event_dict(failure),
        "periodic_from_step": result.periodic_from_step,
        "objectives_N": {k: (None if not np.isfinite(v) else v) for k, v in of.items()},
        "objective_wheels": {k: wheel for k, (_, wheel) in OBJECTIVE_STATES.items()},
        "units": {
            "progress_m": "m, travel of the body's centre of gravity G in x from the start pose",
            "forces": "N",
            "moments": "N m",
            "angles": "rad",
            "lengths": "m",
        },
        "events": [_event_dict(e) for e in result.events],
    }
    if samples:
        doc["samples"] = [_sample_dict(s) for s in result.samples]
    return doc


def climb_poses(result: Climb, count: int = 12) -> list[tuple[str, WmrPose]]:
    """About ``count`` labelled poses spread over the climb, for a pose strip."""
    from legforce.wmr.linkage import Linkage

    linkage = Linkage(result.design)
    picks = np.unique(np.linspace(0, len(result.samples) - 1, count).round().astype(int))
    return [(f"state {result.samples[i].label}", linkage.pose(result.samples[i].q)) for i in picks]


# -- the largest riser --------------------------------------------------------------------------
@dataclass(frozen=True)
class MaxStep:
    """The largest riser [m] climbed with every riser below it (on the scan grid) also climbed,
    the first riser that fails and why, and risers above it that climb again (gaps)."""

    height_m: float
    first_failure_m: float | None
    first_failure: str | None
    climbs_again_m: tuple[float, ...]
    scanned_m: tuple[float, ...]


def max_step(
    design: WmrDesign,
    profile: StairProfile,
    mu: float | None = None,
    step_m: float = 0.0025,
    top_R: float = 5.0,
    progress: Progress = no_progress,
) -> MaxStep:
    """Scan risers from just above ``R`` to ``top_R`` R every ``step_m`` (the stair's tread,
    steps and nosing), then bisect the first failure to 0.1 mm.

    Returns the largest riser such that every scanned riser below it climbs, and reports the
    risers above the first failure that climb again (a gap in the design's range).
    """

    def climbs(height_m: float) -> tuple[bool, str | None]:
        result = march(design, replace(profile, riser_height_m=height_m), mu)
        return result.climbs, result.failure.detail if result.failure else None

    return riser_limit(climbs, riser_scan(design, profile, step_m, top_R), 1e-4, progress)


def riser_scan(design: WmrDesign, profile: StairProfile, step_m: float, top_R: float) -> np.ndarray:
    """The risers a max-step scan tries [m]: from just above ``R`` (and the nosing radius) to
    ``top_R`` R, every ``step_m``."""
    low = design.R + max(profile.nosing_radius_m, 1e-3) + 1e-3
    return np.arange(low, top_R * design.R + 1e-12, step_m)


def riser_limit(
    climbs: Callable[[float], tuple[bool, str | None]],
    heights_m: np.ndarray,
    tolerance_m: float,
    progress: Progress = no_progress,
) -> MaxStep:
    """The :class:`MaxStep` of a climb test over ``heights_m`` (ascending): ``climbs(h)`` gives
    whether riser ``h`` is climbed and, where not, why. Every height is tried; the first failure
    is bisected against the riser below it to ``tolerance_m``. The quasi-static
    (:func:`max_step`) and the dynamic (:func:`legforce.wmr.dynamic_step.dynamic_max_step`)
    limits share it."""
    heights = [float(h) for h in heights_m]
    gap = heights[1] - heights[0] if len(heights) > 1 else tolerance_m
    bisections = max(0, math.ceil(math.log2(max(gap / tolerance_m, 1.0))))
    total = len(heights) + bisections
    outcomes = []
    for i, h in enumerate(heights):
        progress(i, total)
        outcomes.append((h, *climbs(h)))
    fails = [i for i, (_, ok, _) in enumerate(outcomes) if not ok]
    scanned = tuple(heights)
    if not fails:
        progress(total, total)
        return MaxStep(heights[-1], None, None, (), scanned)
    first = fails[0]
    if first == 0:
        progress(total, total)
        again = tuple(h for h, ok, _ in outcomes if ok)
        return MaxStep(0.0, heights[0], outcomes[0][2], again, scanned)
    lo, (hi, _, why) = outcomes[first - 1][0], outcomes[first]
    done = len(heights)
    while hi - lo >= tolerance_m and done < total:
        progress(done, total)
        done += 1
        mid = 0.5 * (lo + hi)
        ok, detail = climbs(mid)
        if ok:
            lo = mid
        else:
            hi, why = mid, detail
    progress(total, total)
    again = tuple(h for h, ok, _ in outcomes[first:] if ok)
    return MaxStep(lo, hi, why, again, scanned)
