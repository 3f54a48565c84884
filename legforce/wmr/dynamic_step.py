"""The largest riser the robot climbs in MuJoCo (:func:`legforce.wmr.simulate.simulate`), the
dynamic counterpart of the march's :func:`legforce.wmr.climb.max_step`, reported beside it by
``legforce wmr max-step --dynamic`` (issue 26: where the march reports a drop at 3.8 R, the
dynamic models climb higher).

The scan is that of the march (risers from just above ``R`` to ``top_R`` R, each one climbed
from the floor, the stair's tread, steps and nosing), coarser because each run simulates the
whole climb (about 5 s of CPU for one step): every :data:`DYNAMIC_SCAN_STEP_M`, the first failure
bisected to :data:`DYNAMIC_TOLERANCE_M`. A riser counts as climbed when the simulation's outcome
is ``climbs`` (wheel 3 on the goal tread); stalls, flips, folds and timeouts fail. Each contact
setting (:class:`~legforce.wmr.mjcf.ContactSettings`) gives its own limit; the robust dynamic
limit over several is the smallest.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from legforce.core.progress import Progress, no_progress
from legforce.terrain.stair_profile import StairProfile
from legforce.wmr.climb import MaxStep, riser_limit, riser_scan
from legforce.wmr.design import WmrDesign
from legforce.wmr.mjcf import SOFT_TYRE, ContactSettings

__all__ = [
    "DYNAMIC_SCAN_STEP_M",
    "DYNAMIC_TOLERANCE_M",
    "DynamicMaxStep",
    "dynamic_max_step",
    "dynamic_max_steps",
]

#: the dynamic scan's riser step [m]: legforce's choice, 4 times the march's 2.5 mm, so that a
#: scan to 5 R costs about 20 simulations
DYNAMIC_SCAN_STEP_M = 0.01
#: the dynamic limit's bisection tolerance [m]
DYNAMIC_TOLERANCE_M = 0.001


@dataclass(frozen=True)
class DynamicMaxStep:
    """The dynamic limit of one contact setting: ``limit`` (as the march's, the first failure
    a simulation outcome ``result: detail``), the ``contact`` settings, the scan step and the
    bisection tolerance [m]."""

    limit: MaxStep
    contact: ContactSettings
    scan_step_m: float
    tolerance_m: float

    def to_dict(self) -> dict[str, object]:
        return {
            "contact": self.contact.to_dict(),
            "max_riser_m": self.limit.height_m,
            "first_failure_riser_m": self.limit.first_failure_m,
            "first_failure": self.limit.first_failure,
            "climbs_again_above_m": list(self.limit.climbs_again_m),
            "scanned_risers_m": list(self.limit.scanned_m),
            "scan_step_m": self.scan_step_m,
            "tolerance_m": self.tolerance_m,
        }


def _failure(outcome: dict[str, object]) -> str:
    """One line of a simulation's failed outcome."""
    return (
        f"{outcome['result']}: {outcome['detail']} (wheel {outcome['wheel']} on "
        f"{outcome['face']}, t = {float(outcome['t_s']):.1f} s)"  # type: ignore[arg-type]
    )


def dynamic_max_step(
    design: WmrDesign,
    profile: StairProfile,
    mu: float | None = None,
    contact: ContactSettings = SOFT_TYRE,
    step_m: float = DYNAMIC_SCAN_STEP_M,
    tolerance_m: float = DYNAMIC_TOLERANCE_M,
    top_R: float = 5.0,
    progress: Progress = no_progress,
) -> DynamicMaxStep:
    """The largest riser MuJoCo climbs with ``contact``, every scanned riser below it climbed
    too (:func:`~legforce.wmr.climb.riser_limit` over :func:`~legforce.wmr.climb.riser_scan`).

    Raises
    ------
    InputError
        mujoco missing, or settings or a stair the simulation refuses.
    """
    from dataclasses import replace

    from legforce.wmr.simulate import simulate

    def climbs(height_m: float) -> tuple[bool, str | None]:
        result = simulate(design, replace(profile, riser_height_m=height_m), mu=mu, contact=contact)
        return result.climbs, None if result.climbs else _failure(result.outcome)

    heights = riser_scan(design, profile, step_m, top_R)
    limit = riser_limit(climbs, heights, tolerance_m, progress)
    return DynamicMaxStep(limit, contact, step_m, tolerance_m)


def dynamic_max_steps(
    design: WmrDesign,
    profile: StairProfile,
    mu: float | None,
    contacts: Sequence[ContactSettings],
    progress: Progress = no_progress,
) -> list[DynamicMaxStep]:
    """:func:`dynamic_max_step` for each of ``contacts``, in order (one progress over all)."""
    out = []
    per = len(riser_scan(design, profile, DYNAMIC_SCAN_STEP_M, 5.0)) + 4
    for k, contact in enumerate(contacts):

        def step_progress(done: int, total: int, k: int = k) -> None:
            progress(k * per + round(done * per / max(total, 1)), per * len(contacts))

        out.append(dynamic_max_step(design, profile, mu, contact, progress=step_progress))
    return out
