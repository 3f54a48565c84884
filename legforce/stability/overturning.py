"""Overturning about a support line when the centre of mass leaves the support polygon
(seed 001, section 5.1, eqs. (10) to (13); seed-math 2.6).

With one leg lifted and the centre of gravity G outside the support triangle, the robot turns
about the line through two support feet. Lagrange's equation (10) with the kinetic energy
``T = (I + m AG^2) alpha_dot^2 / 2`` (11) and gravity counted once, as the potential
``P = m g AG sin(alpha)``, gives

    (I + m AG^2) alpha_ddot = -m g AG cos(alpha)

where ``alpha`` is the angle of ``AG`` above the horizontal on the outer side of the line
(``alpha = pi/2``: G right above the line), ``m`` the mass, ``I`` the inertia about the axis
through G parallel to the line and ``AG`` the distance of G from the line. The printed eq. (13),
``alpha_ddot = -2 m g AG cos(alpha) / (I + m AG^2)``, counts gravity twice (once in P and once
in the generalised force Q of (12)); legforce implements the single count above, which conserves
``E = (I + m AG^2) alpha_dot^2 / 2 + m g AG sin(alpha)`` (tested to 1e-8). Integrated with scipy.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from scipy.integrate import solve_ivp

from legforce.core.errors import AnalysisError, InputError
from legforce.core.limits import OVERTURN_SWING_MAX_S
from legforce.core.roots import bracketed_root
from legforce.stability.margins import stance_stability
from legforce.stance.placement import Placement

__all__ = ["Overturn", "overturn", "tilt_history"]


@dataclass(frozen=True)
class Overturn:
    """The overturning motion and its consequences for walking speed.

    Attributes
    ----------
    axis_feet
        The two feet of the tipping line.
    mass, inertia, AG
        ``m`` [kg], ``I`` about the axis through G parallel to the line [kg m^2], ``AG`` [m].
    alpha0
        Initial angle of AG above the horizontal, outer side [rad].
    swing_time
        Time the lifted leg needs, step length / speed [s].
    tilt_at_swing_end
        Platform inclination reached at the end of the swing [rad].
    time_to_limit
        When the tilt reaches the limit [s] (``inf`` if never within the horizon).
    min_speed
        Slowest forward speed that crosses the unstable phase within the tilt limit [m/s].
    energy_drift
        Largest relative change of the energy along the integration.
    """

    axis_feet: tuple[str, str]
    mass: float
    inertia: float
    AG: float
    alpha0: float
    swing_time: float
    tilt_at_swing_end: float
    tilt_limit: float
    time_to_limit: float
    min_speed: float
    step_length: float
    speed: float
    energy_drift: float

    def to_dict(self) -> dict[str, object]:
        return {k: (list(v) if isinstance(v, tuple) else v) for k, v in self.__dict__.items()}


def _rhs(mass: float, inertia: float, AG: float, g: float):
    J = inertia + mass * AG * AG

    def f(_t: float, y: np.ndarray) -> list[float]:
        return [y[1], -mass * g * AG * np.cos(y[0]) / J]

    return f


def _integrate(mass: float, inertia: float, AG: float, alpha0: float, g: float, t_end: float):
    """The motion from rest at ``alpha0``: a dense solution ``sol(t) -> (alpha, alpha_dot)``."""
    return solve_ivp(
        _rhs(mass, inertia, AG, g), (0.0, t_end), [alpha0, 0.0], method="DOP853",
        rtol=1e-12, atol=1e-14, dense_output=True,
    ).sol  # fmt: skip


def tilt_history(
    mass: float, inertia: float, AG: float, alpha0: float, g: float, t_end: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Times [s], angles alpha [rad] and rates [rad/s] from rest at ``alpha0``."""
    times = np.linspace(0.0, t_end, 2001)
    alpha, rate = _integrate(mass, inertia, AG, alpha0, g, t_end)(times)
    return times, alpha, rate


def _axis_inertia(placement: Placement, axis: np.ndarray) -> float:
    """Inertia of the whole robot about the line through its centre of mass along ``axis``:
    Pinocchio's centroidal composite inertia (``ccrba``: about the centre of mass, world axes)."""
    model, data = placement.robot.model, placement.robot.model.createData()
    pin.ccrba(model, data, placement.q, np.zeros(model.nv))
    return float(axis @ data.Ig.inertia @ axis)


def overturn(
    placement: Placement,
    step_length_m: float,
    speed_m_s: float,
    tilt_limit_rad: float,
) -> Overturn:
    """Overturning of a stance whose centre of mass is outside its support polygon.

    Raises
    ------
    InputError
        Non-positive step, speed or tilt limit, or a swing (step / speed) longer than
        :data:`~legforce.core.limits.OVERTURN_SWING_MAX_S`.
    AnalysisError
        The stance is statically stable (no overturning), or the tilt limit is never reached
        (the robot would need to be slower than any walking speed to notice).
    """
    for name, value in (
        ("step length", step_length_m),
        ("speed", speed_m_s),
        ("tilt limit", tilt_limit_rad),
    ):
        if not value > 0:
            raise InputError(f"overturn: {name} must be positive, got {value}")
    swing = step_length_m / speed_m_s
    if not swing <= OVERTURN_SWING_MAX_S:
        raise InputError(
            f"overturn: a swing of {swing:.4g} s (step length / speed); at most "
            f"{OVERTURN_SWING_MAX_S:g} s expected"
        )
    report = stance_stability(placement)
    if report.stable:
        raise AnalysisError(
            f"the stance is statically stable (margin {report.margins['ssm'].value:.4g} m): "
            "nothing overturns; lift a leg so that the centre of mass leaves the support polygon"
        )
    a, b = report.margins["ssm"].critical_edge
    feet = {f.name: f.position for f in placement.support_contacts}
    axis = feet[b] - feet[a]
    axis /= np.linalg.norm(axis)
    gravity = np.asarray(placement.surface.gravity, dtype=float)
    g = float(np.linalg.norm(gravity))
    up = -gravity / g
    com = report.com
    arm = (com - feet[a]) - (com - feet[a]).dot(axis) * axis  # from the line to G
    AG = float(np.linalg.norm(arm))
    height = float(arm.dot(up))
    alpha0 = float(np.arcsin(np.clip(height / AG, -1.0, 1.0)))
    mass = placement.robot.mass
    inertia = _axis_inertia(placement, axis)
    horizon = max(10 * swing, 2.0)
    motion = _integrate(mass, inertia, AG, alpha0, g, horizon)  # one integration for everything
    times = np.linspace(0.0, horizon, 2001)
    alpha, rate = motion(times)
    J = inertia + mass * AG * AG
    energy = 0.5 * J * rate**2 + mass * g * AG * np.sin(alpha)
    drift = float(np.max(np.abs(energy - energy[0])) / (mass * g * AG))
    tilt = alpha0 - alpha
    tilt_at = float(alpha0 - motion(swing)[0])  # swing <= horizon by construction
    reached = np.flatnonzero(tilt >= tilt_limit_rad)  # the robot swings back and forth after
    if reached.size == 0:
        raise AnalysisError(f"the tilt stays below {tilt_limit_rad:g} rad for {horizon:g} s")
    first = float(times[reached[0]])
    t_limit = float(
        bracketed_root(lambda t: alpha0 - motion(t)[0] - tilt_limit_rad, 0.0, first, xtol=1e-14)
    )
    return Overturn(
        axis_feet=(a, b), mass=mass, inertia=inertia, AG=AG, alpha0=alpha0, swing_time=swing,
        tilt_at_swing_end=tilt_at, tilt_limit=tilt_limit_rad, time_to_limit=t_limit,
        min_speed=step_length_m / t_limit, step_length=step_length_m, speed=speed_m_s,
        energy_drift=drift,
    )  # fmt: skip
