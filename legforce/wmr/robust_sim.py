"""The dynamic verdict over a range of contact models (issue 26, item 3): a flight counts as
climbed in MuJoCo only if it is climbed at every contact setting of the range, and each run says
how quiet its contacts were.

The range (legforce's choice, the issue's "plausible contact range"): the contacts' solref time
constant 0.02 s (MuJoCo's default, a stiff tyre), 0.05 s and 0.1 s (the soft tyre
:func:`~legforce.wmr.simulate.simulate` uses by default), each with the elliptic cones'
``impratio`` 1 (MuJoCo's default) and 10 (friction stiffer than the normal: less creep). Not
covered: the wheel-speed and torque-limit tolerances (the model's speed control is ideal and its
torque unlimited; ``rim_speeds_m_s`` and ``torque_limits_Nm`` widen the grid, ``wmr simulate
--robust --rim-speeds --torque-limit``) and the other settings of the model (timestep,
solver), which stay :mod:`legforce.wmr.mjcf`'s.

Chatter: a run's contacts chatter where a wheel's normal force reverses its trend between two
samples (10 ms apart) with a change above :data:`CHATTER_STEP_FRACTION` of the side's weight more
than :data:`CHATTER_MAX_PER_S` times a second (after the drive's ramp, the largest over the
wheels). On the shipped design's corner stairs of the robust set (measured 2026-12-25) at most
0.7 a second at every setting, with the tyre's soft first touch of
:data:`~legforce.wmr.mjcf.CONTACT_SOLIMP`; 13-31 at 0.02 s with the contact hard from the first
touch, as it was before. A chattering run's verdict is reported with its rate: its forces are
not those of a quiet contact, so such a run is a weaker referee.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from legforce.core.progress import Progress, no_progress
from legforce.terrain.stair_profile import StairProfile
from legforce.wmr.design import WmrDesign
from legforce.wmr.mjcf import DEFAULT_RIM_SPEED_M_S, SOFT_TYRE, ContactSettings

__all__ = [
    "CHATTER_MAX_PER_S",
    "CHATTER_STEP_FRACTION",
    "ROBUST_IMPRATIOS",
    "ROBUST_TIME_CONSTANTS_S",
    "RobustRun",
    "RobustSimulation",
    "chatter_per_s",
    "corner_cases",
    "simulate_robust",
]

#: the range's contact time constants [s] and impratios (module notes)
ROBUST_TIME_CONSTANTS_S = (0.02, 0.05, 0.1)
ROBUST_IMPRATIOS = (1.0, 10.0)
#: a normal-force reversal counts toward chatter when its change between samples exceeds this
#: fraction of the side's weight (legforce's choice: 2 %, about 1 N on the shipped design)
CHATTER_STEP_FRACTION = 0.02
#: more reversals a second than this is chatter (legforce's choice: a quiet climb shows at most
#: one a second, a chattering one over ten)
CHATTER_MAX_PER_S = 2.0


def side_weight_N(design: WmrDesign) -> float:
    """The weight of the simulated side: ``M_W1`` at A and B, ``M_W2`` at C, ``M_b / 2`` [N]."""
    return float((2 * design.M_W1 + design.M_W2 + design.M_b / 2) * design.g)


def chatter_per_s(result, weight_N: float) -> float:
    """The largest over the wheels of the normal force's trend reversals a second, each a change
    above :data:`CHATTER_STEP_FRACTION` of ``weight_N``, after the drive's ramp; 0 for a run too
    short to tell."""
    from legforce.wmr.simulate import RAMP_S, SETTLE_S, WHEELS

    times = np.array([s.t_s for s in result.samples])
    driven = times > SETTLE_S + RAMP_S
    if driven.sum() < 3:
        return 0.0
    normal = np.array([[s.normal(w) for w in WHEELS] for s in result.samples])[driven]
    step = np.diff(normal, axis=0)
    reversal = (np.sign(step[1:]) * np.sign(step[:-1]) < 0) & (
        np.abs(step[1:]) > CHATTER_STEP_FRACTION * weight_N
    )
    duration = times[driven][-1] - times[driven][0]
    return float(reversal.sum(axis=0).max() / duration) if duration > 0 else 0.0


@dataclass(frozen=True)
class RobustRun:
    """One setting's run: its ``contact``, ``outcome`` (``climbs``, ``stalls``, ...), the
    outcome's ``detail`` and time [s], its ``chatter_per_s``, the drive's rim speed [m/s] and
    the motors' torque limit [N m] (``None``: unlimited)."""

    contact: ContactSettings
    outcome: str
    detail: str
    t_s: float
    chatter_per_s: float
    rim_speed_m_s: float = DEFAULT_RIM_SPEED_M_S
    torque_limit_Nm: float | None = None

    def setting(self) -> str:
        """``0.02 s / impratio 1`` (and the speed and limit where not the defaults)."""
        text = f"{self.contact.time_constant_s:g} s / impratio {self.contact.impratio:g}"
        if self.rim_speed_m_s != DEFAULT_RIM_SPEED_M_S:
            text += f" / {100 * self.rim_speed_m_s:g} cm/s"
        if self.torque_limit_Nm is not None:
            text += f" / {self.torque_limit_Nm:g} N m"
        return text

    @property
    def quiet(self) -> bool:
        return self.chatter_per_s <= CHATTER_MAX_PER_S

    def to_dict(self) -> dict[str, object]:
        return {
            "contact": self.contact.to_dict(),
            "outcome": self.outcome,
            "detail": self.detail,
            "t_s": self.t_s,
            "chatter_per_s": self.chatter_per_s,
            "quiet": self.quiet,
            "rim_speed_m_s": self.rim_speed_m_s,
            "torque_limit_Nm": self.torque_limit_Nm,
        }


@dataclass(frozen=True)
class RobustSimulation:
    """The runs over the range; ``climbs`` only if every run climbs."""

    runs: tuple[RobustRun, ...]

    @property
    def climbs(self) -> bool:
        return all(r.outcome == "climbs" for r in self.runs)

    def range_text(self) -> str:
        """``time constants 0.02-0.1 s, impratio 1-10`` of the runs."""
        tcs = sorted({r.contact.time_constant_s for r in self.runs})
        imps = sorted({r.contact.impratio for r in self.runs})
        text = f"time constants {tcs[0]:g}-{tcs[-1]:g} s, impratio {imps[0]:g}-{imps[-1]:g}"
        speeds = sorted({r.rim_speed_m_s for r in self.runs})
        if speeds != [DEFAULT_RIM_SPEED_M_S]:
            text += f", rim speeds {100 * speeds[0]:g}-{100 * speeds[-1]:g} cm/s"
        limits = sorted({r.torque_limit_Nm for r in self.runs if r.torque_limit_Nm is not None})
        if limits:
            text += f", torque limits {', '.join(f'{t:g}' for t in limits)} N m"
        return text

    def _not_covered(self) -> list[str]:
        """What the runs did not vary: the model's timestep and solver always; the rim speed
        and the torque limit where every run had the default's."""
        out = ["the timestep", "the solver"]
        if len({r.rim_speed_m_s for r in self.runs}) == 1:
            out.append("the wheel-speed tolerance")
        if all(r.torque_limit_Nm is None for r in self.runs):
            out.append("a torque limit (the motors unlimited)")
        return out

    def to_dict(self) -> dict[str, object]:
        return {
            "climbs": self.climbs,
            "range": self.range_text(),
            "chatter_step_fraction": CHATTER_STEP_FRACTION,
            "chatter_max_per_s": CHATTER_MAX_PER_S,
            "not_covered": ", ".join(self._not_covered()),
            "runs": [r.to_dict() for r in self.runs],
        }


def _run(result, setting: tuple, weight_N: float) -> RobustRun:
    contact, speed, limit = setting
    outcome = result.outcome
    return RobustRun(
        contact,
        str(outcome["result"]),
        str(outcome["detail"]),
        float(outcome["t_s"]),
        chatter_per_s(result, weight_N),
        speed,
        limit,
    )


def simulate_robust(
    design: WmrDesign,
    profile: StairProfile,
    steps: int | None = None,
    mu: float | None = None,
    time_constants_s: Sequence[float] = ROBUST_TIME_CONSTANTS_S,
    impratios: Sequence[float] = ROBUST_IMPRATIOS,
    done: dict[ContactSettings, object] | None = None,
    progress: Progress = no_progress,
    rim_speeds_m_s: Sequence[float] = (DEFAULT_RIM_SPEED_M_S,),
    torque_limits_Nm: Sequence[float | None] = (None,),
) -> RobustSimulation:
    """:func:`~legforce.wmr.simulate.simulate` at every combination of ``time_constants_s``,
    ``impratios`` (critically damped), the drive's ``rim_speeds_m_s`` and the motors'
    ``torque_limits_Nm`` (``None``: unlimited); ``done`` maps contact settings already
    simulated at the default speed without a limit (the command's own run at
    :data:`~legforce.wmr.mjcf.SOFT_TYRE`) to their results, which are reused."""
    from legforce.wmr.simulate import simulate

    done = dict(done or {})
    weight = side_weight_N(design)
    grid = [
        (ContactSettings(tc, SOFT_TYRE.damping_ratio, imp), speed, limit)
        for tc, imp, speed, limit in itertools.product(
            time_constants_s, impratios, rim_speeds_m_s, torque_limits_Nm
        )
    ]
    runs = []
    for k, setting in enumerate(grid):
        progress(k, len(grid))
        contact, speed, limit = setting
        default = speed == DEFAULT_RIM_SPEED_M_S and limit is None
        result = done.get(contact) if default else None
        if result is None:
            result = simulate(
                design, profile, steps=steps, mu=mu, contact=contact,
                wheel_speed_rad_s=speed / design.R, torque_limit_Nm=limit,
            )  # fmt: skip
        runs.append(_run(result, setting, weight))
    progress(len(grid), len(grid))
    return RobustSimulation(tuple(runs))


def corner_cases(cases: Sequence) -> list:
    """The corners of a robust set of stairs (:class:`~legforce.wmr.climb.StairCase`), the
    flights a dynamic confirmation runs: the lowest and the highest riser on the shortest and
    the longest tread at the lowest friction, and the highest riser on the shortest tread at
    the highest friction (legforce's choice: where the march's margins are smallest; the
    whole set over the contact range would cost an hour), without repeats, in that order."""
    risers = sorted({c.riser_m for c in cases})
    treads = sorted({c.tread_m for c in cases})
    mus = sorted({c.mu for c in cases})
    steps = cases[0].steps
    picks = [
        (risers[0], treads[0], mus[0]),
        (risers[0], treads[-1], mus[0]),
        (risers[-1], treads[0], mus[0]),
        (risers[-1], treads[-1], mus[0]),
        (risers[-1], treads[0], mus[-1]),
    ]
    out: list = []
    for riser, tread, mu in picks:
        case = type(cases[0])(riser, tread, mu, steps)
        if case not in out:
            out.append(case)
    return out
