"""Quasi-static kinetics of the stair WMR's climbing states (seed 000, eqs. (1)-(19)).

Each state becomes a :class:`~legforce.planar.PlanarSystem`: link 1 (moments about P), link 2
(about C), link 3 (about S) and the body (about S), as in the seed; pins P (on link 1 from the
body), Q (on link 1 from link 2), R (on link 2 from link 3), S (on link 3 from the body); the
wheels' contacts from the shared stair profile, with their friction laws (a driven wheel at the
Coulomb limit ``F = mu N``, or friction unknown with its margin ``mu N - F`` checked); weights
``M_W1 g`` at A and B, ``M_W2 g`` at C and ``M_b g / 2`` at G. For state 1 this is exactly the
12 x 12 system (15).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from legforce.planar import Body, Contact, Load, Pin, PlanarSolution, PlanarSystem
from legforce.wmr.design import WmrDesign, WmrPose
from legforce.wmr.kinematics import STATES, ContactSpec, StateSpec, sweep

__all__ = [
    "StateForces",
    "state_forces",
    "state_system",
    "stop_moment_range",
    "sweep_forces",
]

#: outward normal and friction direction of each face in the profile plane
_FACES = {"tread": ((0.0, 1.0), (1.0, 0.0)), "riser": ((-1.0, 0.0), (0.0, 1.0))}


def _contact(pose: WmrPose, spec: ContactSpec, design: WmrDesign) -> Contact:
    axle = {1: pose.A, 2: pose.B, 3: pose.C}[spec.wheel]
    normal, tangent = _FACES[spec.face]
    point = axle - design.R * np.asarray(normal)
    body = "link1" if spec.wheel in (1, 2) else "link2"
    return Contact(f"W{spec.wheel}", body, tuple(point), normal, tangent, spec.law, mu=design.mu)


def state_system(
    design: WmrDesign, pose: WmrPose, state: StateSpec, stop_moment_Nm: float = 0.0
) -> PlanarSystem:
    """The planar equilibrium of ``state`` in ``pose`` (for state 1: system (15)).

    ``stop_moment_Nm`` is a known moment the pin's stop puts on link 1 (CCW positive; the
    opposite one on the body), for a pin-limit state whose stop moment is not an unknown (3-1).
    """
    g = design.g
    stop = (
        [
            Load("link1", tuple(pose.P), moment=stop_moment_Nm, name="stop"),
            Load("body", tuple(pose.P), moment=-stop_moment_Nm, name="stop"),
        ]
        if stop_moment_Nm
        else []
    )
    return PlanarSystem(
        bodies=[
            Body("link1", tuple(pose.P)),
            Body("link2", tuple(pose.C)),
            Body("link3", tuple(pose.S)),
            Body("body", tuple(pose.S)),
        ],
        pins=[
            Pin(
                "P", "link1", "body", tuple(pose.P), torque=state.pin_at_limit and state.stop_moment
            ),
            Pin("Q", "link1", "link2", tuple(pose.Q)),
            Pin("R", "link2", "link3", tuple(pose.R)),
            Pin("S", "link3", "body", tuple(pose.S)),
        ],
        contacts=sorted((_contact(pose, c, design) for c in state.contacts), key=lambda c: c.name),
        loads=[
            Load.weight("link1", tuple(pose.A), design.M_W1, g),
            Load.weight("link1", tuple(pose.B), design.M_W1, g),
            Load.weight("link2", tuple(pose.C), design.M_W2, g),
            Load.weight("body", tuple(pose.G), design.M_b / 2, g),
            *stop,
        ],
    )


@dataclass(frozen=True)
class StateForces:
    """Forces of one state at one progress angle (the row of ``legforce wmr forces``).

    Attributes
    ----------
    state
        State name.
    pose
        The configuration.
    solution
        The planar solution (unknowns by name, residuals).
    contact
        Wheel -> (F, N) [N]: friction along the face's positive tangent, normal force.
    margin
        ``mu N - F`` [N] of the contact whose friction is unknown (state 1: wheel 1, OF1).
    stop_moment_range
        For 3-1 only: the stop moments [N m] for which the state would hold
        (:func:`stop_moment_range`; ``None`` when none does, or for other states).
    """

    state: str
    pose: WmrPose
    solution: PlanarSolution
    contact: dict[int, tuple[float, float]]
    margin: float
    stop_moment_range: tuple[float, float] | None = None

    def to_row(self) -> dict[str, object]:
        row: dict[str, object] = {
            "state": self.state,
            "theta1": self.pose.theta1,
            "theta2": self.pose.theta2,
            "theta3": self.pose.theta3,
            "theta_b": self.pose.theta_b,
        }
        for wheel in (1, 2, 3):  # a wheel off the stair carries nothing
            friction, normal = self.contact.get(wheel, (0.0, 0.0))
            row[f"F_W{wheel}"], row[f"N_W{wheel}"] = friction, normal
        for pin in ("P", "Q", "R", "S"):
            row[pin] = [self.solution[f"{pin}.x"], self.solution[f"{pin}.y"]]
        row["margin"] = self.margin
        if STATES[self.state].pin_at_limit and not STATES[self.state].stop_moment:
            row["stop_moment_range"] = (
                list(self.stop_moment_range) if self.stop_moment_range else None
            )
        row["residual"] = float(np.max(np.abs(self.solution.system_residual)))
        return row


def state_forces(
    design: WmrDesign, pose: WmrPose, state: StateSpec, stop_moment_Nm: float = 0.0
) -> StateForces:
    """Solve the state's equilibrium in ``pose`` (with a known stop moment, see
    :func:`state_system`). For a pin-limit state whose stop moment is not an unknown (3-1) the
    result also carries :func:`stop_moment_range`."""
    result = _state_forces(design, pose, state, stop_moment_Nm)
    if state.pin_at_limit and not state.stop_moment:
        result = replace(result, stop_moment_range=stop_moment_range(design, pose, state))
    return result


def _state_forces(
    design: WmrDesign, pose: WmrPose, state: StateSpec, stop_moment_Nm: float
) -> StateForces:
    solution = state_system(design, pose, state, stop_moment_Nm).solve()
    contact = {}
    for spec in state.contacts:
        normal = solution[f"N_W{spec.wheel}"]
        friction = design.mu * normal if spec.law == "coulomb" else solution[f"F_W{spec.wheel}"]
        contact[spec.wheel] = (float(friction), float(normal))
    free = [c.wheel for c in state.contacts if c.law == "unknown"]
    margin = design.mu * contact[free[0]][1] - contact[free[0]][0] if free else float("nan")
    return StateForces(state.name, pose, solution, contact, float(margin))


def sweep_forces(
    design: WmrDesign, profile, state: StateSpec, theta1_values: np.ndarray
) -> list[StateForces]:
    """Forces along ``theta1_values`` [rad] (configurations by continuation)."""
    return [
        state_forces(design, pose, state) for pose in sweep(design, profile, state, theta1_values)
    ]


def _holds(result: StateForces) -> np.ndarray:
    """The quantities that must be >= 0 for the state to hold: the margin, every normal force."""
    return np.array([result.margin, *(normal for _, normal in result.contact.values())])


def stop_moment_range(
    design: WmrDesign, pose: WmrPose, state: StateSpec
) -> tuple[float, float] | None:
    """The stop moments on link 1 [N m] for which a pin-limit state without a moment unknown
    (3-1) holds: margin and every normal force >= 0.

    The rigid model leaves the stop moment ``M`` undetermined (a 13th unknown); the forces are
    affine in ``M`` (superposition of the solutions at ``M = 0`` and ``M = 1``). The stop pushes
    link 1 back from the limit (``theta1 - theta_b`` falling), i.e. clockwise: ``M <= 0``. ``0``
    is the releasing stop that :func:`state_forces` uses by default. Returns ``(low, high)``
    with ``high <= 0``, or ``None`` when no stop moment makes the state hold.
    """
    at_zero = _holds(_state_forces(design, pose, state, 0.0))
    rate = _holds(_state_forces(design, pose, state, 1.0)) - at_zero  # per N m
    low, high = -np.inf, 0.0
    for value, slope in zip(at_zero, rate, strict=True):  # value + slope M >= 0
        if abs(slope) < 1e-12 * max(1.0, abs(value)):
            if value < 0:
                return None
        elif slope > 0:
            low = max(low, -value / slope)
        else:
            high = min(high, -value / slope)
    return (float(low), float(high)) if low <= high else None
