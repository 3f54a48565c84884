"""Configurations of the stair WMR in its climbing states (seed 000, section 3; seed-math 1.7).

For a progress angle ``theta1`` the unknowns are the wheel-3 axle ``C`` and the angles
``theta2, theta3, theta_b``: five numbers fixed by the four-bar loop closure
(``R`` reached from link 2 equals ``R`` reached from link 3: two equations) and by the state's
three wheel contacts, each "the wheel of radius R touches that face of the stair profile"
(an axle at distance R from a tread, a riser, or a nosing arc). The stair is the 2-D profile of
the shared terrain layer (:class:`~legforce.terrain.stair_profile.StairProfile`). States whose
geometry leaves a degree of freedom fix it by the pin limit ``theta1 - theta_b = theta_max``.
Solved by Newton (scipy ``root``) from the previous configuration along ``theta1``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import root

from legforce.errors import AnalysisError, InputError
from legforce.terrain.stair_profile import StairProfile
from legforce.wmr.design import WmrDesign, WmrPose, wmr_pose

__all__ = ["STATES", "ContactSpec", "StateSpec", "solve_configuration", "sweep"]


@dataclass(frozen=True)
class ContactSpec:
    """A wheel touching a face: ``wheel`` 1, 2 or 3; ``face`` ``tread`` or ``riser``; ``index``
    of that face in the profile (tread 0 is the lower floor, riser 0 the first riser); ``law`` of
    its friction: ``coulomb`` (driven wheel at the Coulomb limit, ``F = mu N``) or ``unknown``
    (friction found from equilibrium; the margin ``mu N - F`` is checked)."""

    wheel: int
    face: str
    index: int
    law: str


@dataclass(frozen=True)
class StateSpec:
    """A climbing state: its contacts and whether the pin at P sits at its limit."""

    name: str
    contacts: tuple[ContactSpec, ...]
    pin_at_limit: bool = False
    description: str = ""


#: The kinetically dominant states of seed 000 whose contacts the text states (Figs. 6, 9):
#: state 1, wheel 1 against the first riser, wheels 2 and 3 on the floor, Coulomb at C2 and C3
#: (eq. 14); state 3, wheel 1 on the first tread, wheel 2 against the riser, wheel 3 on the
#: floor, split into 3-1 (pin P at its limit, Coulomb fails at C3: eq. 24) and 3-2 (Coulomb fails
#: at C2; at C1 and C3 it holds [I]).
STATES: dict[str, StateSpec] = {
    "1": StateSpec(
        "1",
        (
            ContactSpec(1, "riser", 0, "unknown"),
            ContactSpec(2, "tread", 0, "coulomb"),
            ContactSpec(3, "tread", 0, "coulomb"),
        ),
        description="wheel 1 against the first riser, wheels 2 and 3 on the floor",
    ),
    "3-1": StateSpec(
        "3-1",
        (
            ContactSpec(1, "tread", 1, "coulomb"),
            ContactSpec(2, "riser", 0, "coulomb"),
            ContactSpec(3, "tread", 0, "unknown"),
        ),
        pin_at_limit=True,
        description="wheel 1 on the first tread, wheel 2 against the riser, pin P at its limit",
    ),
    "3-2": StateSpec(
        "3-2",
        (
            ContactSpec(1, "tread", 1, "coulomb"),
            ContactSpec(2, "riser", 0, "unknown"),
            ContactSpec(3, "tread", 0, "coulomb"),
        ),
        description="wheel 1 on the first tread, wheel 2 against the riser, wheel 3 on the floor",
    ),
}


def _axle(pose: WmrPose, wheel: int) -> np.ndarray:
    return {1: pose.A, 2: pose.B, 3: pose.C}[wheel]


def contact_gap(pose: WmrPose, contact: ContactSpec, profile: StairProfile, radius: float) -> float:
    """Distance from the wheel's rim to its face [m] (zero when it touches)."""
    axle = _axle(pose, contact.wheel)
    if contact.face == "tread":
        return float(axle[1] - contact.index * profile.riser_height_m - radius)
    if contact.face == "riser":
        return float(profile.riser_s(contact.index) - axle[0] - radius)
    raise InputError(f"unknown stair face {contact.face!r} (expected tread or riser)")


def _residuals(
    unknowns: np.ndarray,
    theta1: float,
    design: WmrDesign,
    profile: StairProfile,
    state: StateSpec,
) -> np.ndarray:
    x_c, y_c, theta2, theta3, theta_b = unknowns
    pose = wmr_pose(design, theta1, theta2, theta3, theta_b, np.array([x_c, y_c]))
    gaps = [contact_gap(pose, c, profile, design.R) for c in state.contacts]
    return np.concatenate([pose.closure_residual, gaps])


def rest_guess(design: WmrDesign, profile: StairProfile) -> np.ndarray:
    """Unknowns of the rest pose with wheel 1 at the first riser (theta1 = theta2 = theta_b = 0)."""
    L, R = design.L, design.R
    theta3 = float(np.arctan2(-(L[8] - L[10]), L[7] + L[9] - R))
    return np.array([profile.riser_s(0) - R - L[11], R, 0.0, theta3, 0.0])


def solve_configuration(
    design: WmrDesign,
    profile: StairProfile,
    state: StateSpec,
    theta1: float,
    guess: np.ndarray | None = None,
) -> WmrPose:
    """The pose of ``state`` at progress angle ``theta1`` [rad].

    Raises
    ------
    AnalysisError
        The linkage cannot assemble with those contacts (closure impossible), names the residual.
    """
    start = rest_guess(design, profile) if guess is None else guess
    solution = root(
        _residuals, start, args=(theta1, design, profile, state), method="hybr", tol=1e-14
    )
    residual = _residuals(solution.x, theta1, design, profile, state)
    if not np.max(np.abs(residual)) < 1e-10:
        raise AnalysisError(
            f"state {state.name}: the linkage cannot assemble at theta1 = "
            f"{np.degrees(theta1):.3f} deg with its contacts "
            f"(residual {np.max(np.abs(residual)):.3g} m)"
        )
    x_c, y_c, theta2, theta3, theta_b = solution.x
    return wmr_pose(design, theta1, theta2, theta3, theta_b, np.array([x_c, y_c]))


def sweep(
    design: WmrDesign, profile: StairProfile, state: StateSpec, theta1_values: np.ndarray
) -> list[WmrPose]:
    """Poses along ``theta1_values`` [rad], each solved from the previous one (continuation)."""
    poses, guess = [], None
    for theta1 in theta1_values:
        pose = solve_configuration(design, profile, state, float(theta1), guess)
        guess = np.array([*pose.C, pose.theta2, pose.theta3, pose.theta_b])
        poses.append(pose)
    return poses
