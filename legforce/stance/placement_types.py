"""The placement's results and errors: a placed stance, its feet, and the frames they share
(:mod:`legforce.stance.placement` places them)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from legforce.core.errors import PlacementError
from legforce.robot.model import RobotModel
from legforce.terrain.surface import ContactFrame, Surface


class SwingClearanceError(PlacementError):
    """A swing foot cannot be lifted clear of the terrain within its leg's joint limits.

    The stance asked for (support set, terrain, position, base height) cannot exist: an input
    error (CLI exit code 2), like a support foot that cannot reach.

    Attributes
    ----------
    foot
        Name of the swing foot.
    clearance_m
        Signed distance asked for [m].
    reached_m
        Signed distance of the foot at the best configuration within the joint limits [m].
    """

    def __init__(self, foot: str, clearance_m: float, reached_m: float, terrain: str) -> None:
        self.foot = foot
        self.clearance_m = float(clearance_m)
        self.reached_m = float(reached_m)
        super().__init__(
            f"swing foot {foot} cannot be lifted {clearance_m:.4g} m clear of terrain {terrain} "
            f"within its joint limits: its signed distance reaches {reached_m:.4g} m"
        )


class JointLimitError(PlacementError):
    """A support foot reaches its foothold only with a joint beyond its position limit.

    The bounded inverse kinematics (the base joining in as the mode allows) stops short; the
    unbounded solve from the same start reaches the foothold with ``joint`` at ``requested``.
    An input error (CLI exit code 2): the stance asked for cannot exist within the limits.

    Attributes
    ----------
    foot, joint
        The foot that stays short and the joint of its leg that would pass its limit.
    limit, requested
        The limit passed and the angle the unbounded solution asks for [rad, or m for a
        prismatic joint].
    gap_m
        Remaining distance of the foot from its foothold within the limits [m].
    """

    def __init__(
        self, foot: str, joint: str, limit: float, requested: float, gap_m: float, unit: str
    ) -> None:
        self.foot, self.joint = foot, joint
        self.limit, self.requested, self.gap_m = float(limit), float(requested), float(gap_m)
        conv = np.degrees if unit == "deg" else (lambda v: v)
        super().__init__(
            f"foot {foot} cannot reach its foothold within the joint limits: joint {joint} "
            f"would need {conv(requested):.4g} {unit}, beyond its limit {conv(limit):.4g} {unit} "
            f"(the foot stays {gap_m:.4g} m short)"
        )


@dataclass(frozen=True)
class FootPlacement:
    """A foot after placement.

    Attributes
    ----------
    name
        Foot name.
    support
        Whether the foot is in the support set.
    position
        (3,) foot point, world [m]: the sole, ``frame origin - sole_m n`` (the frame origin
        where the foot has no ``radius`` or ``offset``), where the contact force acts.
    contact
        Contact frame at the surface point closest to the foot frame origin (its
        ``signed_distance`` is the sole's distance from the surface: the origin's less
        ``sole_m``).
    mu
        Friction coefficient of the contact: ``min(foot mu, terrain mu)`` [-].
    """

    name: str
    support: bool
    position: np.ndarray
    contact: ContactFrame
    mu: float

    def to_dict(self) -> dict[str, object]:
        c = self.contact
        return {
            "name": self.name,
            "support": self.support,
            "point": c.point.tolist(),
            "foot_position": self.position.tolist(),
            "normal": c.normal.tolist(),
            "t1": c.t1.tolist(),
            "t2": c.t2.tolist(),
            "mu": self.mu,
            "signed_distance": c.signed_distance,
        }


@dataclass(frozen=True)
class Placement:
    """A robot standing on a terrain.

    Attributes
    ----------
    robot, surface
        What was placed where.
    q
        (nq,) Pinocchio configuration (base pose and joint angles).
    feet
        Every foot, support or not, in the robot's order.
    residual_m
        Largest |signed distance| of a support foot from the surface [m].
    mode
        ``"joints"`` (joint angles kept, base pose solved) or ``"footholds"`` (leg IK too).
    iterations
        Iterations the solver took.
    """

    robot: RobotModel
    surface: Surface
    q: np.ndarray
    feet: tuple[FootPlacement, ...]
    residual_m: float
    mode: str
    iterations: int

    @property
    def support(self) -> tuple[str, ...]:
        return tuple(f.name for f in self.feet if f.support)

    @property
    def base_position(self) -> np.ndarray:
        return self.q[:3].copy()

    @property
    def base_rotation(self) -> np.ndarray:
        return RobotModel.base_pose(self.q)[1]

    @property
    def support_contacts(self) -> tuple[FootPlacement, ...]:
        return tuple(f for f in self.feet if f.support)

    def to_dict(self) -> dict[str, object]:
        return {
            "robot": self.robot.name,
            "terrain": self.surface.name,
            "mode": self.mode,
            "support": list(self.support),
            "base_position": self.base_position.tolist(),
            "base_rotation": self.base_rotation.tolist(),
            "q": self.robot.joint_angles(self.q),
            "center_of_mass": self.robot.center_of_mass(self.q).tolist(),
            "mass": self.robot.mass,
            "feet": [f.to_dict() for f in self.feet],
            "residual": self.residual_m,
            "iterations": self.iterations,
        }


# -- inputs --------------------------------------------------------------------------------------
def support_feet(robot: RobotModel, support: Sequence[str] | None) -> tuple[str, ...]:
    """Validate a support set (default: every foot): known, distinct names, at least three.

    Raises
    ------
    PlacementError
        Fewer than three support feet, or a foot named twice.
    UnknownNameError
        A name that is not a foot of the robot.
    """
    names = tuple(robot.foot_names if support is None else support)
    for name in names:
        robot.foot(name)
    if len(set(names)) != len(names):
        raise PlacementError(f"support set names a foot twice: {', '.join(names)}")
    if len(names) < 3:
        raise PlacementError(
            f"a stance needs at least 3 support feet, got {len(names)} "
            f"({', '.join(names) or 'none'})"
        )
    return names


def level_rotation(gravity: np.ndarray, yaw_rad: float = 0.0) -> np.ndarray:
    """(3, 3) base rotation with the base z axis opposite to gravity and heading ``yaw_rad``."""
    up = -np.asarray(gravity, dtype=float) / np.linalg.norm(gravity)
    tilt = pin.Quaternion.FromTwoVectors(np.array([0.0, 0.0, 1.0]), up).toRotationMatrix()
    c, s = np.cos(yaw_rad), np.sin(yaw_rad)
    return tilt @ np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def feet_in_base(robot: RobotModel, q: np.ndarray) -> np.ndarray:
    """(n_feet, 3) foot points in the base frame for the joint angles of ``q``."""
    q0 = q.copy()
    q0[:7] = pin.neutral(robot.model)[:7]
    return robot.foot_positions(q0)
