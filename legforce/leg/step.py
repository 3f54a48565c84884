"""One stance phase of the leg: kinematics, forces, and the foot's slip, lift-off and tipping
margins per instant with their minima (seed 001 sect. 8).

Slip: the seed prints "if T > N, the foot slipped"; the intended condition is ``|T| > mu N``
(seed-math 2.7), so the margin is ``mu N - |T|`` [N] (slips where negative). Lift-off:
``N <= 0``. Tipping: the contact point P reaches an end of the sole (the foot rolls onto its
edge); the margin is the arc length [m] from P to the nearer end of the sole (tipped where <= 0).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from legforce.core.errors import InputError
from legforce.leg.ground import Ground
from legforce.leg.kinematics import LegKinematics, solve_kinematics
from legforce.leg.kinetostatics import DRIVE_NAMES, LegForces, solve_forces
from legforce.leg.model import LegMechanism

__all__ = ["ROW_UNITS", "StepResult", "analyse_step", "with_speed"]

#: Units of the table rows of ``leg step`` (of the drive moments M01, M12, M23 only the driven
#: joints' are in the rows).
ROW_UNITS: dict[str, str] = {
    "t": "s",
    "phi1": "deg",
    "phi2": "deg",
    "phi3": "deg",
    "lambda": "m",
    "P_x": "m",
    "P_y": "m",
    "N": "N",
    "T": "N",
    "slip_margin": "N",
    "tipping_margin": "m",
    "M01": "N m",
    "M12": "N m",
    "M23": "N m",
    "R01_x": "N",
    "R01_y": "N",
    "R12_x": "N",
    "R12_y": "N",
    "R32_x": "N",
    "R32_y": "N",
}


def mean_hip_speed(leg: LegMechanism) -> float:
    """``(X_A(T) - X_A(0)) / T`` [m/s] of the description's step."""
    x = leg.hip_x.derivatives(np.array([0.0, leg.duration]))[0]
    return float((x[1] - x[0]) / leg.duration)


def with_speed(leg: LegMechanism, speed: float) -> LegMechanism:
    """The same step run at mean hip speed ``speed`` [m/s]: every law of time evaluated at
    ``k t`` with ``k = speed / mean_hip_speed`` and the duration divided by k (same path)."""
    if not np.isfinite(speed) or speed <= 0.0:
        raise InputError(f"--speed: the hip speed must be > 0 m/s, got {speed}")
    v0 = mean_hip_speed(leg)
    if v0 <= 0.0:
        raise InputError(
            f"{leg.source}: hip.x: the hip does not move forward over the step (mean speed "
            f"{v0:.3g} m/s), so --speed cannot rescale it"
        )
    k = speed / v0
    return replace(
        leg,
        hip_x=leg.hip_x.scaled(k),
        hip_y=leg.hip_y.scaled(k),
        phi1=leg.phi1.scaled(k),
        duration=leg.duration / k,
    )


@dataclass(frozen=True)
class StepResult:
    """A stance phase analysed; margins (n,) per instant (see the module notes)."""

    leg: LegMechanism
    ground: Ground
    kinematics: LegKinematics
    forces: LegForces
    slip_margin: np.ndarray
    tipping_margin: np.ndarray

    @property
    def slips(self) -> np.ndarray:
        return self.slip_margin < 0.0

    @property
    def lifts_off(self) -> np.ndarray:
        return self.forces.N <= 0.0

    @property
    def tips(self) -> np.ndarray:
        return self.tipping_margin <= 0.0

    def summary(self) -> dict[str, Any]:
        """Minima over the step and where they occur, flags and residuals."""
        t = self.kinematics.t
        i_slip = int(np.argmin(self.slip_margin))
        i_tip = int(np.argmin(self.tipping_margin))
        i_n = int(np.argmin(self.forces.N))
        f = self.forces
        power_scale = np.max(np.abs(f.energy_rate) + np.abs(f.hip_power) + np.abs(f.drive_power))
        return {
            "min_slip_margin_N": float(self.slip_margin[i_slip]),
            "min_slip_margin_t_s": float(t[i_slip]),
            "min_N_N": float(f.N[i_n]),
            "min_N_t_s": float(t[i_n]),
            "min_tipping_margin_m": float(self.tipping_margin[i_tip]),
            "min_tipping_margin_t_s": float(t[i_tip]),
            "slips": bool(np.any(self.slips)),
            "lifts_off": bool(np.any(self.lifts_off)),
            "tips": bool(np.any(self.tips)),
            "drive_joints": list(f.drive_joints),
            "hip_load_N": f.hip_load_N,
            "max_abs_drive_Nm": {
                DRIVE_NAMES[j]: float(np.max(np.abs(m)))
                for j, m in zip(f.drive_joints, f.drives, strict=True)
            },
            "max_abs_R01_x_N": float(np.max(np.abs(f.R01[0]))),
            "closure_residual_max_m": float(np.max(self.kinematics.closure_residual)),
            "equilibrium_residual_max_rel": float(
                np.max(np.abs(f.body_residual) / f.residual_scale[:, None, :])
            ),
            "power_residual_max_rel": float(np.max(np.abs(f.power_residual)) / power_scale)
            if power_scale > 0
            else 0.0,
        }

    def rows(self) -> list[dict[str, float]]:
        """One row per instant, the keys and units of :data:`ROW_UNITS`."""
        k, f = self.kinematics, self.forces
        phi = np.degrees(k.phi)
        cols = {
            "t": k.t,
            "phi1": phi[0],
            "phi2": phi[1],
            "phi3": phi[2],
            "lambda": k.lam,
            "P_x": k.P[0],
            "P_y": k.P[1],
            "N": f.N,
            "T": f.T,
            "slip_margin": self.slip_margin,
            "tipping_margin": self.tipping_margin,
            **{DRIVE_NAMES[j]: m for j, m in zip(f.drive_joints, f.drives, strict=True)},
            "R01_x": f.R01[0],
            "R01_y": f.R01[1],
            "R12_x": f.R12[0],
            "R12_y": f.R12[1],
            "R32_x": f.R32[0],
            "R32_y": f.R32[1],
        }
        return [{key: float(v[i]) for key, v in cols.items()} for i in range(k.t.size)]

    def to_json(self) -> dict[str, Any]:
        """What an independent check needs: per instant the points A, B, C, P and the centres
        of mass, the angles with their first and second derivatives, the sole parameter, the
        forces; the bodies' masses, centres of mass and inertias; the residuals."""
        leg, k, f = self.leg, self.kinematics, self.forces
        G, _, _ = k.com(leg)
        instants = []
        for i in range(k.t.size):
            instants.append(
                {
                    "t": k.t[i],
                    "A": k.A[:, i],
                    "dA": k.dA[:, i],
                    "ddA": k.ddA[:, i],
                    "B": k.B[:, i],
                    "C": k.C[:, i],
                    "P": k.P[:, i],
                    "G": {b.name: G[j][:, i] for j, b in enumerate(leg.links)},
                    "phi": k.phi[:, i],
                    "dphi": k.dphi[:, i],
                    "ddphi": k.ddphi[:, i],
                    "lambda": [k.lam[i], k.dlam[i], k.ddlam[i]],
                    "s": k.s[i],
                    "normal": k.normal[:, i],
                    "N": f.N[i],
                    "T": f.T[i],
                    "drives": {
                        DRIVE_NAMES[j]: m[i] for j, m in zip(f.drive_joints, f.drives, strict=True)
                    },
                    "R01": f.R01[:, i],
                    "R12": f.R12[:, i],
                    "R32": f.R32[:, i],
                    "slip_margin": self.slip_margin[i],
                    "tipping_margin": self.tipping_margin[i],
                }
            )
        return {
            "leg": leg.name,
            "terrain": self.ground.name,
            "mu": leg.mu,
            "gravity": leg.gravity,
            "drive_joints": list(leg.drive_joints),
            "hip_load": None
            if leg.hip_load_N is None
            else {"vertical_N": leg.hip_load_N, "R01_y_N": -leg.hip_load_N},
            "conventions": (
                "SI units, x forward, y up; angles absolute from +x, CCW [rad]; phi = (phi1, "
                "phi2, phi3), dphi [rad/s], ddphi [rad/s^2]; lambda = (lam, dlam/dt, d2lam/dt2); "
                "R01 on AB from the hip, R12 on BC from AB, R32 on BC from the foot [N]; N along "
                "normal, T along the ground tangent (forward) on the foot at P [N]; drives: the "
                "driven joints' moments, M01 on AB from the hip, M12 on BC from AB, M23 on the "
                "foot from BC [N m]; hip_load: the body's downward force on the hip, R01_y = "
                "-vertical_N (known), R01_x unknown"
            ),
            "bodies": [
                {
                    "name": b.name,
                    "length_m": b.length,
                    "mass_kg": b.mass,
                    "com_local_m": b.com,
                    "inertia_kg_m2": b.inertia,
                }
                for b in leg.links
            ],
            "sole": {"family": leg.sole.family, "lam_range": list(leg.sole.lam_range)},
            "hip_anchor_x_m": k.anchor_x,
            "summary": self.summary(),
            "units": {k: u for k, u in ROW_UNITS.items() if k in self.rows()[0]},
            "instants": instants,
        }


def tipping_margin(leg: LegMechanism, lam: np.ndarray) -> np.ndarray:
    """Arc length [m] from the contact to the nearer end of the sole (negative beyond it)."""
    lo, hi = leg.sole.lam_range
    sigma = leg.sole.arc_length(lam)
    total = leg.sole.arc_length(np.array([hi]))[0]
    del lo, hi
    return np.minimum(sigma, total - sigma)


def analyse_step(
    leg: LegMechanism,
    ground: Ground,
    instants: int | None = None,
    speed: float | None = None,
    method: str = "batched",
) -> StepResult:
    """Kinematics, forces and margins over the description's stance phase.

    Parameters
    ----------
    instants
        Number of instants (default: the description's ``step.instants``), evenly spaced over
        ``[0, duration]``.
    speed
        Mean hip speed [m/s] (default: the description's, see :func:`with_speed`).
    method
        ``"batched"`` or ``"planar"`` (:func:`legforce.leg.kinetostatics.solve_forces`).
    """
    if speed is not None:
        leg = with_speed(leg, speed)
    n = leg.instants if instants is None else int(instants)
    if n < 2:
        raise InputError(f"--instants: need at least 2 instants, got {n}")
    t = np.linspace(0.0, leg.duration, n)
    kin = solve_kinematics(leg, ground, t)
    forces = solve_forces(leg, kin, method=method)
    slip = leg.mu * forces.N - np.abs(forces.T)
    return StepResult(leg, ground, kin, forces, slip, tipping_margin(leg, kin.lam))
