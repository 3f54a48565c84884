"""The stair WMR's march keeps every accepted pose inside the friction cones (issue 26): the
climber's slip is watched on both sides, and an event function that dips below zero within a
step is located, not stepped over."""

from __future__ import annotations

import numpy as np
import pytest

from legforce.terrain.stair_profile import StairProfile
from legforce.wmr.climb import StairCase
from legforce.wmr.design import load_wmr
from legforce.wmr.march import march

#: a pose is outside a cone when |F| - mu N or -N exceeds this fraction of the half weight
#: (the march's own thresholds are 1e-9 of it, 1e-8 for a new roller: see CONE_TOL_REL)
CONE_TOL_REL = 2e-8


def _lengths(*values: float) -> dict[str, float]:
    return {f"L{k}": v for k, v in enumerate(values, start=1)}


#: random design #105 of ``tools/scan_wmr_cones.py --random 120`` (seed 13): the shipped
#: design's lengths within 15 %; with the seed's law the linkage hangs on wheels 2 and 3 over
#: the first nosing with wheel 2 braking past -mu N (to -26.7 N at N = 19.1 N, mu 0.744), and
#: the march before issue 26 climbed through it
HANGING_BRAKE = dict(
    theta_deg=81.435,
    stair=(0.1245, 0.276, 1, 0.0),
    mu=0.744,
    lengths=_lengths(
        0.0589, 0.12546, 0.08391, 0.26829, 0.03502, 0.10513,
        0.09617, 0.21308, 0.00172, 0.15534, 0.34076, 0.19287,
    ),
)  # fmt: skip
#: random design #10: hanging on wheels 1 and 3 over the nosing, wheel 1 braking past -mu N for
#: ten poses before the old march reported a drop
HANGING_BRAKE_DROP = dict(
    theta_deg=64.237,
    stair=(0.1481, 0.2855, 1, 0.0),
    mu=0.665,
    lengths=_lengths(
        0.05801, 0.14867, 0.08529, 0.2733, 0.04371, 0.11322,
        0.09586, 0.16417, 0.00164, 0.14604, 0.32981, 0.20365,
    ),
)  # fmt: skip


def _random_climb(case: dict, law: str = "seed"):
    base = load_wmr("stair_wmr_optimized")
    design = base.replace(theta_max=np.radians(case["theta_deg"]), **case["lengths"])
    riser, tread, steps, nosing = case["stair"]
    return march(
        design, StairProfile(riser, tread, steps, nosing_radius_m=nosing), case["mu"], law=law
    )


def _shipped_climb(riser_over_r: float, tread: float, mu: float, law: str):
    design = load_wmr("stair_wmr_optimized")
    case = StairCase(riser_over_r * design.R, tread, mu, 1)
    return march(design, case.profile(), mu, law=law)


def _outside(climb) -> list[tuple[int, str, float]]:
    """(pose, contact, excess [N]) of every pose the climb passed through (a failed climb's
    last pose, its failure's, aside) with a contact outside its cone; computed here from the
    forces alone (not with the march's own Climb.cone_violations)."""
    tol = CONE_TOL_REL * climb.design.half_weight
    samples = climb.samples if climb.climbs else climb.samples[:-1]
    out = []
    for i, s in enumerate(samples):
        n, f = s.forces.normal_N, s.forces.friction_N
        for c, excess in zip(
            s.contact_set.contacts, np.maximum(np.abs(f) - climb.mu * n, -n), strict=True
        ):
            if excess > tol:
                out.append((i, str(c), float(excess)))
    return out


def test_a_hanging_climber_braking_past_its_cone_is_a_slip_there():
    """The old march accepted F < -mu N in the hanging set {W2-nosing 0, W3-tread 0} and
    climbed; now the climb fails there: a slip of wheel 2 on nosing 0, braking."""
    climb = _random_climb(HANGING_BRAKE)
    assert not climb.climbs
    failure = climb.failure
    assert (failure.kind, failure.wheel, str(failure.face)) == ("slip", 2, "nosing 0")
    assert "brake harder than mu N" in failure.detail and "hangs on two supports" in failure.detail
    assert failure.before == "{W2-nosing 0, W3-tread 0}"
    # at the last pose before it wheel 2 brakes at its limit: F = -mu N to the event threshold
    last = climb.samples[-1]
    (j,) = [k for k, c in enumerate(last.contact_set.contacts) if c.wheel == 2]
    hw = climb.design.half_weight
    n, f = last.forces.normal_N[j], last.forces.friction_N[j]
    assert f + climb.mu * n == pytest.approx(0.0, abs=1e-6 * hw)
    assert n > 0.1 * hw  # a slip, not a lift-off
    assert failure.progress_m == pytest.approx(last.progress_m, abs=1e-12)


def test_the_rolling_wheel_reaching_its_braking_limit_passes_the_roll():
    """The drive law on the shipped design, 125 / 220 mm at mu 0.7: wheel 1 rolls over the
    first nosing braking ever harder; the old march stepped from F = -0.61 mu N to the nosing's
    end, F = -1.18 mu N (7.9 N past its cone: its margin is undefined past the end, where the
    step's end fell), and climbed through it. Now the roll passes where wheel 1's friction
    reaches -mu N, to the wheel the drive then lags less (wheel 3, whose ``b`` is below wheel
    1's: wheel 1 is dragged), and wheel 1 keeps braking."""
    climb = _shipped_climb(2.5, 0.22, 0.7, "drive")
    hw = climb.design.half_weight
    (change,) = [
        e for e in climb.events if e.kind == "roll-change" and "wheel 1 slides" in e.detail
    ][:1]
    assert "W1-nosing 0" in change.before and "W1 rolls" in change.before
    assert "W3 rolls" in change.after
    at = [s for s in climb.samples if s.progress_m == change.progress_m]
    old, new = at[0], at[-1]
    assert old.contact_set.roller == 1 and new.contact_set.roller == 3
    w1 = [c.wheel for c in old.contact_set.contacts].index(1)
    n, f = old.forces.normal_N[w1], old.forces.friction_N[w1]
    assert f == pytest.approx(-climb.mu * n, abs=1e-6 * hw) and n > 0.1 * hw
    assert new.contact_set.signs[w1] == -1.0  # wheel 1 slides braking, as it reached its limit
    speeds = new.forces.speeds
    assert speeds[2] < speeds[w1]  # the drive lags wheel 1: it is dragged
    assert not [
        e
        for e in climb.events
        if e.kind == "reversal" and e.wheel == 1 and e.progress_m == change.progress_m
    ]
    assert not _outside(climb)


@pytest.mark.parametrize(
    "make",
    [
        lambda: _random_climb(HANGING_BRAKE),
        lambda: _random_climb(HANGING_BRAKE_DROP),
        lambda: _shipped_climb(2.5, 0.22, 0.6, "drive"),
        lambda: _shipped_climb(3.0, 0.26, 0.6, "drive"),
        lambda: _shipped_climb(3.0, 0.26, 0.6, "seed"),
    ],
    ids=["hanging-brake", "hanging-brake-drop", "drive-125-0.6", "drive-150", "seed-150"],
)  # fmt: skip
def test_every_accepted_pose_is_inside_the_cones(make):
    """Each of these climbs passed through poses outside a cone before issue 26 (but the
    seed-law 150 mm step, a control)."""
    climb = make()
    assert not _outside(climb)
    last = len(climb.samples) - 1
    assert all(i == last and not climb.climbs for i, *_ in climb.cone_violations())


def test_a_set_still_breaking_a_condition_after_the_chained_changes_ends_the_climb(monkeypatch):
    """Where the changes at one pose do not resolve the new set (here: from the first contact
    change on, every set is made to break a condition that its change leaves as it was), the
    climb ends as a jam at that pose instead of accepting a set that breaks a condition."""
    import legforce.wmr.march as march_module

    marcher = march_module._Marcher
    real_broken, real_transition = marcher._broken, marcher._transition
    sentinel = object()
    calls = {"n": 0}

    def broken(self, sample):
        if self.climb.events:  # from the first change on
            calls["n"] += 1
            return [("lift-off", sentinel)]
        return real_broken(self, sample)

    def transition(self, s, q, cset, kind, what, sample):
        if what is sentinel:
            return cset, q  # the change keeps the set: nothing is resolved
        return real_transition(self, s, q, cset, kind, what, sample)

    monkeypatch.setattr(marcher, "_broken", broken)
    monkeypatch.setattr(marcher, "_transition", transition)
    design = load_wmr("stair_wmr_optimized")
    result = march(design, StairProfile(0.15, 0.26, 1, 0.8, 0.005), 0.7)
    assert not result.climbs and result.failure is not None
    assert result.failure.kind == "jam" and "not resolved at this pose" in result.failure.detail
    assert calls["n"] == march_module.MAX_CHAINED + 1  # every try, then the last check
