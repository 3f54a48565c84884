"""The torque drive checked dynamically (issue 26, item 1): MuJoCo with torque motors that
follow the march's wheel torques, instead of velocity actuators.

A ``drive: torque`` verdict assumes a force-distribution controller that sets each wheel's
torque as the march distributes it (the seed's law, redistributed inside the friction cones
where it fails). Here each wheel's motor applies, at every sample (10 ms), the torque
``tau_w = R sum_j F_j`` of the march's pose nearest to the simulated one (``F_j`` the friction
the march puts on the wheel's contacts along their tangents; positive rolls forward), ramped in
with the drive, plus a weak speed loop ``k (omega_cmd - omega_w)`` (:data:`TORQUE_FEEDBACK_NMS`,
2.5 % of the velocity actuators' gain; a velocity actuator beside each motor, inside MuJoCo's
integrator: updated every 10 ms in Python it would be unstable against the wheels' 1e-3 kg m^2)
that keeps the climb slow: a quasi-static distribution balances the loads exactly, so without
it the robot would not move, and with a stiff one the loop, not the distribution, would set
the torques. The run reports the share of the wheel torques the loop supplied over the climb
(``feedback_share``, the median and the largest over the samples after the ramp): near 0, the
climb is the march's distribution's.

The march's pose is the one at the simulated robot's progress, the x of the body's centre of
gravity G (the march's running maximum of it, so that the lookup is monotone): a lookup by the
nearest configuration lost the climb where the simulated path left the march's (wheel 3 against
the first riser while the march's stayed on the tread) and stalled the robot on the torques of a
pose behind it; by progress the commanded distribution is the march's at the same stage of the
climb. :func:`torque_reference` compares the simulated normal forces with the march's at the
same progress, where the wheels touch the same faces.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from legforce.terrain.stair_profile import StairProfile
from legforce.wmr.design import WmrDesign

__all__ = [
    "TORQUE_FEEDBACK_NMS",
    "TorqueDrive",
    "march_wheel_torques",
    "simulate_torque_drive",
    "torque_reference",
]

#: the speed loop's gain [N m s/rad]: 2.5 % of the velocity actuators' 200 (legforce's
#: choice). Measured 2026-12-25 on the shipped design's 150 / 260 mm step at mu 0.7 with the
#: tyre's soft first touch (:data:`~legforce.wmr.mjcf.CONTACT_SOLIMP`): with 2 (1 %, the
#: value before) the robot stalls with wheel 2 on the first nosing; with 5, 10 and 20 it climbs
#: in 44 s, the loop supplying a median 26 % of the torque at 5. The climb is marginal in the
#: loop's gain: the distribution alone does not carry wheel 2 over the nosing.
TORQUE_FEEDBACK_NMS = 5.0
WHEELS = (1, 2, 3)


def march_wheel_torques(climb) -> np.ndarray:
    """(n, 3) each march pose's wheel torques ``R sum_j F_j`` [N m] (positive rolls forward)."""
    R = climb.design.R
    out = np.zeros((len(climb.samples), 3))
    for i, sample in enumerate(climb.samples):
        for contact, friction in zip(
            sample.contact_set.contacts, sample.forces.friction_N, strict=True
        ):
            out[i, contact.wheel - 1] += R * float(friction)
    return out


def _progress_m(climb) -> np.ndarray:
    """(n,) the march poses' progress: the running maximum of G's x [m]."""
    return np.maximum.accumulate(np.array([s.points[7, 0] for s in climb.samples]))


@dataclass
class TorqueDrive:
    """The controller of :func:`simulate_torque_drive` and what it saw."""

    progress_m: np.ndarray  # (n,) the march poses' progress (x of G, nondecreasing)
    torques_Nm: np.ndarray  # (n, 3)
    speed_rad_s: float
    shares: list[float] = field(default_factory=list)

    def index(self, x_G_m: float) -> int:
        """The march pose at progress ``x_G_m``."""
        return min(int(np.searchsorted(self.progress_m, x_G_m)), len(self.progress_m) - 1)

    def __call__(self, sample, data) -> np.ndarray:
        from legforce.wmr.simulate import _ramp

        ramp = _ramp(sample.t_s)
        if ramp >= 1.0:  # the loop's share of the torques applied over the last interval
            applied = np.abs(np.asarray(data.actuator_force, dtype=float))
            if applied.sum() > 0:
                self.shares.append(float(applied[3:].sum() / applied.sum()))
        torques = ramp * self.torques_Nm[self.index(sample.points["G"][0])]
        return np.concatenate([torques, np.full(3, ramp * self.speed_rad_s)])

    @property
    def feedback_share(self) -> tuple[float, float]:
        """(median, largest) share of the wheel torques the speed loop supplied."""
        if not self.shares:
            return 0.0, 0.0
        return float(np.median(self.shares)), float(max(self.shares))


def torque_reference(climb):
    """``reference(sample)`` for :func:`legforce.wmr.sim_compare.compare`: the march's normal
    forces at the sample's progress where each wheel touches the same faces (the commanded
    distribution's own, redistributed poses included), ``None`` elsewhere and once the
    simulation has passed the pose where the march fails."""
    progress = _progress_m(climb)
    faces = [
        tuple(tuple(str(c.face) for c in s.contact_set.contacts if c.wheel == w) for w in WHEELS)
        for s in climb.samples
    ]
    end = None if climb.climbs else float(progress[-1])

    def reference(sample):
        x = sample.points["G"][0]
        if end is not None and x >= end - 1e-3:
            return None
        i = min(int(np.searchsorted(progress, x)), len(progress) - 1)
        if faces[i] != tuple(sample.faces(w) for w in WHEELS):
            return None
        return {w: climb.samples[i].normal(w) for w in WHEELS}

    return reference


def simulate_torque_drive(
    design: WmrDesign,
    profile: StairProfile,
    steps: int | None = None,
    mu: float | None = None,
    **options,
):
    """The climb in MuJoCo with the wheels' torques the march's (module notes): the
    :class:`~legforce.wmr.simulate.SimulationResult`, the :class:`TorqueDrive` (its
    ``feedback_share``) and the march. ``options`` go to
    :func:`~legforce.wmr.simulate.simulate`.

    The march is the torque drive's (the seed's law with redistribution), whatever the
    design's ``drive``."""
    from legforce.wmr.march import march
    from legforce.wmr.mjcf import DEFAULT_RIM_SPEED_M_S
    from legforce.wmr.simulate import simulate

    climb = march(design, profile, mu, law="seed")
    speed = options.get("wheel_speed_rad_s") or DEFAULT_RIM_SPEED_M_S / design.R
    controller = TorqueDrive(_progress_m(climb), march_wheel_torques(climb), float(speed))
    result = simulate(
        design, profile, steps=steps, mu=mu, control=controller,
        feedback_kv=TORQUE_FEEDBACK_NMS, **options,
    )  # fmt: skip
    return result, controller, climb
