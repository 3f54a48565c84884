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

from legforce.core.errors import InputError
from legforce.terrain.stair_profile import StairProfile
from legforce.wmr.design import WmrDesign, WmrPose, wmr_pose

__all__ = [
    "STATES",
    "ContactSpec",
    "StateSpec",
    "check_stair",
    "pose_variables",
    "solve_configuration",
    "solve_point_state",
    "sweep",
]


@dataclass(frozen=True)
class ContactSpec:
    """A wheel touching a face: ``wheel`` 1, 2 or 3; ``face`` ``tread`` or ``riser``; ``index``
    of that face in the profile (tread 0 is the lower floor, riser 0 the first riser; a tread index
    of -1 is whichever tread is under the wheel, for wheels ahead by more than a tread); ``law`` of
    its friction: ``coulomb`` (driven wheel at the Coulomb limit, ``F = mu N``) or ``unknown``
    (friction found from equilibrium; the margin ``mu N - F`` is checked)."""

    wheel: int
    face: str
    index: int
    law: str


@dataclass(frozen=True)
class StateSpec:
    """A climbing state: its contacts and whether the pin at P sits at its limit.

    ``progress`` names the variable that moves the robot through the state; ``None`` for a state
    whose constraints fix one configuration (3-1: three contacts and the pin limit leave the
    linkage no freedom). ``stop_moment``: whether the pin's stop carries a moment (an unknown of
    the kinetics) when ``pin_at_limit``.
    """

    name: str
    contacts: tuple[ContactSpec, ...]
    pin_at_limit: bool = False
    description: str = ""
    progress: str | None = "theta1"
    stop_moment: bool = True

    @property
    def free_pin(self) -> StateSpec:
        """The same contacts with the pin off its limit (the family a point state ends)."""
        return StateSpec(f"{self.name} (free pin)", self.contacts, False, self.description)


#: The kinetically dominant states of seed 000 whose contacts the text states (Figs. 6, 9): state 1,
#: wheel 1 against the first riser, wheels 2 and 3 on the floor, Coulomb at C2 and C3 (eq. 14);
#: state 3, wheel 1 on the first tread, wheel 2 against the riser, wheel 3 on the floor, split into
#: 3-1 (pin P at its limit, Coulomb fails at C3: eq. 24) and 3-2 (Coulomb fails at C2; at C1 and C3
#: it holds [I]). With three contacts and the pin at its limit the linkage has no freedom left, so
#: 3-1 is one configuration: where state 3's free-pin family meets the limit (link 1 lands on the
#: tread with the pin at its stop, then the pin leaves the stop and 3-2 runs with theta1 falling).
#: Its kinetics take the stop at the instant it releases, carrying no moment: 12 unknowns (N_W1,
#: N_W2, N_W3, F_W3 and the pins) for 12 equations, the count of the seed's (25)-(28) [I]; a stop
#: moment would add a 13th unknown the rigid model cannot fix. State 4 is "kinetically analogous to
#: state 1" (group G2 [T]): legforce reads it as wheel 1 against the second riser with wheels 2 and
#: 3 on whichever treads are under them [I]. It checks the second riser of a robot whose wheelbase
#: exceeds the tread (wheel 1 climbs riser 2 before wheel 3 has climbed riser 1); for a short robot
#: it is state 1 one step up. It is not in the climb sequence: its contact set is not always the
#: physical one (wheel 3 can lift off), and the states that would follow are not modelled;
#: ``legforce wmr forces --state 4`` shows it. The printed text is cut for states 7 and 10; from
#: Fig. 13 (contacts C1 and C3 only) and the climbing order legforce takes [I]: state 7, wheel 1 on
#: the first tread, wheel 2 lifted by the linkage with the pin P at its limit, wheel 3 against the
#: riser; state 10, wheels 1 and 2 on the first tread, wheel 3 against the riser. In both the rear
#: wheel's friction is the unknown one (its margin gives OF3 and OF4) and the progress variable is
#: theta2 (link 2 turns as wheel 3 climbs).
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
        description="wheel 1 on the first tread, wheel 2 against the riser, wheel 3 on the floor, "
        "pin P at its limit (the stop releasing)",
        progress=None,
        stop_moment=False,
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
    "4": StateSpec(
        "4",
        (
            ContactSpec(1, "riser", 1, "unknown"),
            ContactSpec(2, "tread", -1, "coulomb"),
            ContactSpec(3, "tread", -1, "coulomb"),
        ),
        description="wheel 1 against the second riser, wheels 2 and 3 on the treads under them",
    ),
    "7": StateSpec(
        "7",
        (ContactSpec(1, "tread", -1, "coulomb"), ContactSpec(3, "riser", 0, "unknown")),
        pin_at_limit=True,
        description="wheel 1 on the first tread, wheel 2 lifted (pin P at its limit), "
        "wheel 3 against the riser",
        progress="theta2",
    ),
    "10": StateSpec(
        "10",
        (
            ContactSpec(1, "tread", -1, "coulomb"),
            ContactSpec(2, "tread", -1, "coulomb"),
            ContactSpec(3, "riser", 0, "unknown"),
        ),
        description="wheels 1 and 2 on the first tread, wheel 3 against the riser",
        progress="theta2",
    ),
}


def check_stair(design: WmrDesign, profile: StairProfile) -> None:
    """The wheels must be able to meet the riser face (riser higher than the wheel radius).

    Raises
    ------
    InputError
        The robot cannot touch the stair's risers with its wheels.
    """
    if profile.riser_height_m <= design.R:
        raise InputError(
            f"stair riser {profile.riser_height_m:.4g} m is not higher than the wheel radius "
            f"{design.R:.4g} m: the wheels cannot touch the riser face (no climbing states)"
        )


def _axle(pose: WmrPose, wheel: int) -> np.ndarray:
    return {1: pose.A, 2: pose.B, 3: pose.C}[wheel]


def contact_gap(pose: WmrPose, contact: ContactSpec, profile: StairProfile, radius: float) -> float:
    """Distance from the wheel's rim to its face [m] (zero when it touches)."""
    axle = _axle(pose, contact.wheel)
    if contact.face == "tread":
        height = (
            profile.tread_height(float(axle[0]))
            if contact.index < 0
            else contact.index * profile.riser_height_m
        )
        return float(axle[1] - height - radius)
    if contact.face == "riser":
        return float(profile.riser_s(contact.index) - axle[0] - radius)
    raise InputError(f"unknown stair face {contact.face!r} (expected tread or riser)")


VARIABLES = ("x_C", "y_C", "theta1", "theta2", "theta3", "theta_b")
#: grid of a progress variable scanned for a state's domain [deg]
PROGRESS_GRID_DEG = np.arange(-60.0, 90.0001, 2.0)


def _pose(variables: np.ndarray, design: WmrDesign) -> WmrPose:
    x_c, y_c, theta1, theta2, theta3, theta_b = variables
    return wmr_pose(design, theta1, theta2, theta3, theta_b, np.array([x_c, y_c]))


def _all_variables(free: np.ndarray, given: float | None, state: StateSpec) -> np.ndarray:
    """The six variables from the five free ones and the given progress value (all six free
    for a state without a progress variable)."""
    if state.progress is None:
        return free
    index = VARIABLES.index(state.progress)
    return np.concatenate((free[:index], (given,), free[index:]))


def _residuals(
    free: np.ndarray,
    given: float | None,
    design: WmrDesign,
    profile: StairProfile,
    state: StateSpec,
) -> np.ndarray:
    pose = _pose(_all_variables(free, given, state), design)
    gaps = [contact_gap(pose, c, profile, design.R) for c in state.contacts]
    if state.pin_at_limit:
        gaps.append(pose.theta1 - pose.theta_b - design.theta_max)
    return np.concatenate([pose.closure_residual, gaps])


def rest_guess(design: WmrDesign, profile: StairProfile) -> np.ndarray:
    """All six variables of the rest pose with wheel 1 at the first riser (angles 0)."""
    L, R = design.L, design.R
    theta3 = float(np.arctan2(-(L[8] - L[10]), L[7] + L[9] - R))
    return np.array([profile.riser_s(0) - R - L[11], R, 0.0, 0.0, theta3, 0.0])


def pose_variables(pose: WmrPose) -> np.ndarray:
    """The six variables ``x_C, y_C, theta1, theta2, theta3, theta_b`` of a pose (a guess)."""
    return np.array([*pose.C, pose.theta1, pose.theta2, pose.theta3, pose.theta_b])


def solve_configuration(
    design: WmrDesign,
    profile: StairProfile,
    state: StateSpec,
    progress: float | None,
    guess: np.ndarray | None = None,
    check_domain: bool = True,
) -> WmrPose:
    """The pose of ``state`` at the value ``progress`` of its progress variable (``theta1`` for
    states 1 and 3-2, ``theta2`` for 7 and 10) [rad].

    The other five of ``x_C, y_C, theta1, theta2, theta3, theta_b`` solve the loop closure, the
    state's contacts and, where the state has it, the pin limit ``theta1 - theta_b = theta_max``.
    ``guess`` holds all six variables. A state without a progress variable (3-1) ignores
    ``progress`` and solves all six; :func:`solve_point_state` finds its guess. Without
    ``check_domain`` the pose is the geometric solution even where a contact is off its face's
    flat part (eq. 23 places wheel 1's axle at the very step edge).

    Raises
    ------
    InputError
        The linkage cannot assemble with those contacts (closure impossible; names the residual)
        or ``progress`` is outside the state's domain.
    """
    check_stair(design, profile)
    start = state_guess(design, profile, state) if guess is None else np.asarray(guess, dtype=float)
    if state.progress is None:
        progress, free = None, start
    else:
        free = np.delete(start, VARIABLES.index(state.progress))
    solution = root(
        _residuals, free, args=(progress, design, profile, state), method="hybr", tol=1e-14
    )
    residual = _residuals(solution.x, progress, design, profile, state)
    if not np.max(np.abs(residual)) < 1e-10:
        raise InputError(
            f"state {state.name}: the linkage cannot assemble{_at(state, progress)} with its "
            f"contacts (residual {np.max(np.abs(residual)):.3g} m)"
        )
    pose = _pose(_all_variables(solution.x, progress, state), design)
    if check_domain:
        _check_domain(pose, state, profile, design, progress)
    return pose


def _at(state: StateSpec, progress: float | None) -> str:
    if state.progress is None or progress is None:
        return ""
    return f" at {state.progress} = {np.degrees(progress):.3f} deg"


def solve_point_state(
    design: WmrDesign,
    profile: StairProfile,
    state: StateSpec,
    grid_deg: np.ndarray | None = None,
) -> WmrPose:
    """The one configuration of a pin-limit state without a progress variable (3-1).

    Follows the state's free-pin family along ``theta1`` over ``grid_deg`` (default -60..90 deg
    in 2 deg steps) to the first sign change of ``theta1 - theta_b - theta_max`` and solves the
    point state from the pose there.

    Raises
    ------
    InputError
        The pin never reaches its limit while the free-pin family assembles (the state does not
        occur for this design and stair), or the point state does not assemble.
    """
    grid = PROGRESS_GRID_DEG if grid_deg is None else grid_deg
    family, guess, previous = state.free_pin, state_guess(design, profile, state), None
    for value in np.radians(grid):
        try:
            pose = solve_configuration(design, profile, family, float(value), guess)
        except InputError:
            if previous is not None:
                break
            continue
        guess = pose_variables(pose)
        over = pose.theta1 - pose.theta_b - design.theta_max
        if previous is not None and np.sign(over) != np.sign(previous[1]):
            # start from the side inside the limit, interpolated towards the crossing
            weight = previous[1] / (previous[1] - over)
            start = previous[0] + weight * (guess - previous[0])
            return solve_configuration(design, profile, state, None, start)
        previous = (guess, over)
    raise InputError(
        f"state {state.name}: the pin never reaches its limit theta_max = "
        f"{np.degrees(design.theta_max):.2f} deg while the state's contacts hold with the pin "
        "free (the state does not occur)"
    )


def state_guess(design: WmrDesign, profile: StairProfile, state: StateSpec) -> np.ndarray:
    """A starting configuration for ``state``: the rest pose moved to the state's stair faces."""
    guess = rest_guess(design, profile)
    wheels_on_upper = [c.wheel for c in state.contacts if c.face == "tread" and c.index != 0]
    if 3 in {c.wheel for c in state.contacts if c.face == "riser"}:
        # wheel 3 at the riser: the robot stands ahead, front wheels up on the first tread
        L, R, H = design.L, design.R, profile.riser_height_m
        guess[0] = profile.riser_s(0) - R
        guess[1] = R
        tilt = np.arcsin(min(0.99, H / L[11])) if wheels_on_upper else 0.0
        guess[2], guess[3], guess[5] = 0.0, tilt, tilt
    front = [c.index for c in state.contacts if c.wheel == 1 and c.face == "riser"]
    if front and front[0] > 0:
        # wheel 1 at a later riser: the rest pose one or more treads ahead; wheels 2 and 3 on
        # the treads under them, link 2 tilted when the first riser falls between them
        L, R, H = design.L, design.R, profile.riser_height_m
        guess[0] += front[0] * profile.tread_length_m
        x_b = guess[0] + L[11]
        steps_c = profile.tread_height(float(guess[0])) / H
        steps_b = profile.tread_height(float(x_b)) / H
        guess[1] = R + steps_c * H
        tilt = float(np.arcsin(min(0.99, (steps_b - steps_c) * H / L[11])))
        guess[3], guess[5] = tilt, tilt
    return guess


#: slack of the domain checks [m]
_DOMAIN_TOL_M = 1e-9


def _check_domain(
    pose: WmrPose,
    state: StateSpec,
    profile: StairProfile,
    design: WmrDesign,
    progress: float | None,
) -> None:
    """The state's contacts must lie on their faces, the other wheels clear of the stair.

    Raises
    ------
    InputError
        ``theta1`` is outside the state's domain (names the wheel and what goes wrong).
    """
    where = (
        f"state {state.name}'s configuration is outside its domain"
        if state.progress is None or progress is None
        else f"{state.progress} = {np.degrees(progress):.3f} deg is outside state "
        f"{state.name}'s domain"
    )
    if _branch(pose) != _branch(_pose(rest_guess(design, profile), design)):
        raise InputError(
            f"{where}: the four-bar would be assembled on its other branch (pin R on the other "
            "side of the line QS than in the rest pose)"
        )
    touching = set()
    for contact in state.contacts:
        axle = _axle(pose, contact.wheel)
        touching.add(contact.wheel)
        if contact.face == "tread" and contact.index < 0:
            continue  # whichever tread is under the wheel
        if contact.face == "tread":  # the flat part of the face (nosing arcs excluded)
            start, end = (point[0] for point in profile.tread(contact.index))
            if not (start - _DOMAIN_TOL_M <= axle[0] <= end + _DOMAIN_TOL_M):
                raise InputError(f"{where}: wheel {contact.wheel} leaves tread {contact.index}")
        else:
            low, high = (point[1] for point in profile.riser(contact.index))
            if not (low - _DOMAIN_TOL_M <= axle[1] <= high + _DOMAIN_TOL_M):
                raise InputError(
                    f"{where}: wheel {contact.wheel} would touch riser {contact.index} "
                    f"outside its height ({axle[1]:.4f} m not in [{low:.4f}, {high:.4f}] m)"
                )
    for wheel in {1, 2, 3} - touching:
        axle = _axle(pose, wheel)
        clearance = profile.signed_distance_2d(float(axle[0]), float(axle[1])) - design.R
        if clearance < -_DOMAIN_TOL_M:
            raise InputError(f"{where}: wheel {wheel} would sink {-clearance:.4f} m into the stair")


def _branch(pose: WmrPose) -> float:
    """Assembly branch of the four-bar P-Q-R-S: the side of the diagonal QS on which R lies."""
    (ax, ay), (bx, by) = pose.R - pose.Q, pose.S - pose.R
    return float(np.sign(ax * by - ay * bx))


def sweep(
    design: WmrDesign, profile: StairProfile, state: StateSpec, progress_values: np.ndarray
) -> list[WmrPose]:
    """Poses along ``progress_values`` [rad], each solved from the previous one (continuation)."""
    poses, guess = [], None
    for value in progress_values:
        pose = solve_configuration(design, profile, state, float(value), guess)
        guess = pose_variables(pose)
        poses.append(pose)
    return poses
